//! Helpers shared by the subcommands: scene loading, position parsing,
//! atomic file writes.

use anyhow::{Context, Result};
use aoba_channel::{positions, Scene, Vec3};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Load a preset or a scene file.
pub fn load_scene(name_or_path: &str) -> Result<Arc<Scene>> {
    Ok(Arc::new(Scene::load(name_or_path)?))
}

/// Parse a `--at x,y,z` value.
pub fn parse_at(s: &str) -> Result<Vec3> {
    Ok(positions::parse_position(s, "--at")?)
}

/// Write `bytes` to `path` atomically: a temporary file in the same folder,
/// then a rename, so a reader never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_sibling(path);
    let mut f =
        std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
    f.write_all(bytes)
        .and_then(|_| f.sync_all())
        .with_context(|| format!("writing {}", tmp.display()))?;
    commit(&tmp, path)
}

/// A temporary name next to `path` that keeps its extension (plotters picks
/// the image format from it); creates the folder.
pub fn temp_sibling(path: &Path) -> PathBuf {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let _ = std::fs::create_dir_all(dir);
    let stem = path.file_stem().and_then(|n| n.to_str()).unwrap_or("out");
    let ext = path.extension().and_then(|n| n.to_str()).unwrap_or("tmp");
    dir.join(format!(".{stem}.{}.tmp.{ext}", std::process::id()))
}

/// Move a finished temporary file onto its final name.
pub fn commit(tmp: &Path, path: &Path) -> Result<()> {
    std::fs::rename(tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

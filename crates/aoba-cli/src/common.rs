//! Helpers shared by the subcommands: scene loading, position parsing
//! (checked against the scene, or the site), streamed atomic output (through
//! `aoba_channel::outdir::write_atomic_with`), and output folders (the
//! lock of a long job's folder, the removal of killed runs' temporary files,
//! and the check, before any work, that an `--out` can be written).

use anyhow::{Context, Result};
use aoba_channel::outdir::{remove_stale_temps, temp_path, write_atomic_with, OutputLock};
use aoba_channel::{parse_position, parse_position_in, read_positions_csv, read_positions_csv_in};
use aoba_channel::{Scene, Vec3};
use aoba_experiments::{Site, SiteScene};
use std::io::{BufWriter, Write};
use std::path::Path;

/// Parse the `x,y,z` value of option `flag` (`--at`) and check it is a
/// usable position in `scene` (finite, near the scene, above the ground,
/// outside the buildings).
pub fn parse_at(flag: &str, s: &str, scene: &Scene) -> Result<Vec3> {
    Ok(parse_position_in(s, flag, scene)?)
}

/// Parse the `x,y,z` value of option `flag` and check it is a usable
/// position of `site` (against a box scene's buildings, or a mesh scene's
/// bounds: `Site::check_position`).
pub fn parse_at_site(flag: &str, s: &str, site: &Site) -> Result<Vec3> {
    match &site.scene {
        SiteScene::Box(scene) => parse_at(flag, s, scene),
        SiteScene::Mesh(_) => {
            let p = parse_position(s, flag)?;
            site.check_position(p)
                .with_context(|| format!("{flag} `{}`", s.trim()))?;
            Ok(p)
        }
    }
}

/// Read a positions CSV file for `site`, each position checked as
/// [`parse_at_site`] checks it (the error names the file and the line, or
/// on a mesh scene the position's number).
pub fn read_positions_site(path: &Path, site: &Site) -> Result<Vec<Vec3>> {
    Ok(match &site.scene {
        SiteScene::Box(scene) => read_positions_csv_in(path, scene)?,
        SiteScene::Mesh(_) => {
            let pts = read_positions_csv(path)?;
            for (i, &p) in pts.iter().enumerate() {
                site.check_position(p)
                    .with_context(|| format!("{}: position {}", path.display(), i + 1))?;
            }
            pts
        }
    })
}

/// Write to `out` (atomically: a temporary sibling renamed when `write`
/// succeeds, removed when it fails) or, without `out`, to stdout; `write`
/// streams into a buffered writer, so nothing needs to fit in memory.
pub fn write_streamed(
    out: Option<&Path>,
    write: impl FnOnce(&mut dyn Write) -> Result<()>,
) -> Result<()> {
    let Some(path) = out else {
        let mut w = BufWriter::new(std::io::stdout().lock());
        write(&mut w)?;
        return w.flush().context("writing to stdout");
    };
    remove_stale_beside(path);
    write_atomic_with(path, |file| {
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        w.flush()
            .with_context(|| format!("writing {}", path.display()))
    })
}

/// Lock the output folder `dir` of a long job (created if needed) for this
/// process, and remove the temporary files that killed runs left in it (down
/// to `depth` sub-folders), saying so on stderr. Held until the guard drops.
pub fn lock_output(dir: &Path, depth: usize) -> Result<OutputLock> {
    let lock = OutputLock::acquire(dir)?;
    if let Some(pid) = lock.taken_over() {
        eprintln!(
            "note: {} was locked by PID {pid}, which is no longer running; took the lock over",
            dir.display()
        );
    }
    for f in remove_stale_temps(dir, depth) {
        eprintln!("note: removed {}, left by a killed run", f.display());
    }
    Ok(lock)
}

/// Remove the temporary files that killed runs left beside the output file `path`.
pub fn remove_stale_beside(path: &Path) {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    for f in remove_stale_temps(dir, 0) {
        eprintln!("note: removed {}, left by a killed run", f.display());
    }
}

/// Checks, before any work, that `path` (the value of `flag`) can become the
/// output file: not a folder, and in a folder that exists or can be made and
/// that this process can write into. `example` is a file name to suggest.
pub fn check_out_file(flag: &str, path: &Path, example: &str) -> Result<()> {
    if path.is_dir() {
        anyhow::bail!(
            "{flag} {}: is a folder, and this command writes one file there; name a file, \
             e.g. {flag} {}",
            path.display(),
            path.join(example).display()
        );
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_writable(flag, path, parent)
}

/// Checks, before any work, that `path` (the value of `flag`) can become the
/// output folder: a folder already, or one that can be made, and writable.
pub fn check_out_dir(flag: &str, path: &Path) -> Result<()> {
    if path.exists() && !path.is_dir() {
        anyhow::bail!(
            "{flag} {}: is a file, and this command writes a folder of results; name a \
             new folder or an existing one (the file is left as it is)",
            path.display()
        );
    }
    check_writable(flag, path, path)
}

/// `dir`, or the nearest folder above it that exists, is a folder this process
/// can write into, with room left (tried with a temporary file of
/// [`PROBE_BYTES`], synced to disk and removed at once, so a full disk is found
/// before the work and not after it); `path` is the value of `flag`, named in
/// the error.
fn check_writable(flag: &str, path: &Path, dir: &Path) -> Result<()> {
    let at = existing_folder(dir);
    if !at.is_dir() {
        anyhow::bail!(
            "{flag} {}: {} is a file, so no folder can be made there; choose another {flag}",
            path.display(),
            at.display()
        );
    }
    let probe = temp_path(&at.join("aoba-write-check"));
    let tried = std::fs::File::create(&probe).and_then(|mut f| {
        use std::io::Write;
        let written = f
            .write_all(&[0u8; PROBE_BYTES])
            .and_then(|()| f.sync_data());
        let _ = std::fs::remove_file(&probe);
        written
    });
    match tried {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::StorageFull => anyhow::bail!(
            "{flag} {}: {} has no room left ({e}); free some space or choose a folder on \
             another disk",
            path.display(),
            at.display()
        ),
        Err(e) => anyhow::bail!(
            "{flag} {}: cannot write into {} ({e}); choose a folder you can write to",
            path.display(),
            at.display()
        ),
    }
}

/// Bytes the output check writes (and removes) to find a full disk before the work.
const PROBE_BYTES: usize = 64 * 1024;

/// `dir`, or the nearest folder above it that exists (`.` at the top of a
/// relative path).
fn existing_folder(dir: &Path) -> &Path {
    let mut at = dir;
    while !at.exists() {
        match at.parent().filter(|p| !p.as_os_str().is_empty()) {
            Some(up) => at = up,
            None => return Path::new("."),
        }
    }
    at
}

/// Bytes free for this process on the file system holding `dir` (`statvfs`:
/// available blocks times the fragment size); `None` where it cannot be read.
#[cfg(unix)]
fn free_bytes(dir: &Path) -> Option<u128> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    // SAFETY: `c` is a NUL-terminated path and `st` a zeroed statvfs the call fills.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
    (rc == 0).then(|| st.f_bavail as u128 * st.f_frsize as u128)
}

#[cfg(not(unix))]
fn free_bytes(_dir: &Path) -> Option<u128> {
    None
}

/// Checks, before any work, that the file system of output file `path` (the
/// value of `flag`) has room for `needed` bytes, the estimate of `what`; `remedy`
/// says how to need less. Nothing is refused where the free space cannot be read.
pub fn check_room(flag: &str, path: &Path, needed: u128, what: &str, remedy: &str) -> Result<()> {
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let at = existing_folder(parent);
    match free_bytes(at) {
        Some(free) if needed > free => anyhow::bail!(
            "{flag} {}: {what} needs about {}, but {} has only {} free; free some space, \
             choose a folder on another disk, or {remedy}",
            path.display(),
            aoba_dataset::show_bytes(needed),
            at.display(),
            aoba_dataset::show_bytes(free)
        ),
        _ => Ok(()),
    }
}

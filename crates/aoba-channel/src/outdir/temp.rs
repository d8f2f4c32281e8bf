//! Names of atomic writers' temporary files, `.NAME.PID.tmp` (or
//! `.STEM.PID.tmp.EXT` where a writer needs the extension), and the removal
//! of those a dead process left behind.

use super::pid::pid_alive;
use std::path::{Path, PathBuf};

fn dir_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The temporary sibling `.NAME.PID.tmp` of `path` for this process.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    dir_of(path).join(format!(".{name}.{}.tmp", std::process::id()))
}

/// The temporary sibling `.STEM.PID.tmp.EXT` of `path` (the extension kept,
/// for writers that choose the format by it).
pub fn temp_path_keeping_extension(path: &Path) -> PathBuf {
    let stem = path.file_stem().and_then(|n| n.to_str()).unwrap_or("out");
    let ext = path.extension().and_then(|n| n.to_str()).unwrap_or("tmp");
    dir_of(path).join(format!(".{stem}.{}.tmp.{ext}", std::process::id()))
}

/// The writer's PID if `name` is a temporary file name of [`temp_path`] or
/// [`temp_path_keeping_extension`].
pub fn temp_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let before = match rest.rsplit_once(".tmp") {
        Some((before, "")) => before,
        Some((before, ext)) if ext.starts_with('.') && !ext[1..].contains('.') => before,
        _ => return None,
    };
    let (stem, pid) = before.rsplit_once('.')?;
    if stem.is_empty() || pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Removes the temporary files in `dir` (and in its sub-folders down to
/// `depth` levels) whose writer is dead; returns the files removed. Files of
/// running processes and every other file are left alone; unreadable folders
/// are skipped.
pub fn remove_stale_temps(dir: &Path, depth: usize) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return removed;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() {
            if depth > 0 {
                removed.extend(remove_stale_temps(&path, depth - 1));
            }
            continue;
        }
        let stale = kind.is_file()
            && entry
                .file_name()
                .to_str()
                .and_then(temp_pid)
                .is_some_and(|pid| !pid_alive(pid));
        if stale && std::fs::remove_file(&path).is_ok() {
            removed.push(path);
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_carry_the_pid() {
        let me = std::process::id();
        let p = temp_path(Path::new("a/set.npz"));
        assert_eq!(p, Path::new("a").join(format!(".set.npz.{me}.tmp")));
        let name = p.file_name().unwrap().to_str().unwrap();
        assert_eq!(temp_pid(name), Some(me));
        let q = temp_path_keeping_extension(Path::new("fig.png"));
        assert_eq!(q, Path::new(".").join(format!(".fig.{me}.tmp.png")));
        assert_eq!(temp_pid(q.file_name().unwrap().to_str().unwrap()), Some(me));
        for other in [
            "set.npz",
            ".set.npz",
            ".tmp",
            "..12.tmp",
            ".a.12x.tmp",
            ".a.12.tmp.b.c",
            ".aoba.lock",
        ] {
            assert_eq!(temp_pid(other), None, "{other}");
        }
    }
}

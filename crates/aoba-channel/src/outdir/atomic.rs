//! Atomic file writes: the contents go to a temporary sibling named by
//! [`temp_path`] (or [`temp_path_keeping_extension`]), which is synced to
//! disk, renamed onto the final name, and the folder synced so the rename
//! survives a crash. A reader sees the old file or the whole new one, never
//! a part; a failed or panicking writer leaves neither the target nor its
//! temporary file (a killed one leaves a temporary file that
//! [`super::remove_stale_temps`] removes).

use super::temp::{temp_path, temp_path_keeping_extension};
use std::fs::File;
use std::path::{Path, PathBuf};

/// A file or folder that could not be written: the path at fault and the cause.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {error}")]
pub struct WriteError {
    /// The temporary file, the target (for the rename) or the folder.
    pub path: PathBuf,
    /// The cause. Shown in the message and so deliberately not chained as
    /// `source`, or `{:#}` would print it twice.
    pub error: std::io::Error,
}

impl WriteError {
    fn at(path: &Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |error| Self {
            path: path.to_path_buf(),
            error,
        }
    }
}

/// Writes `bytes` to `path` atomically: to the temporary sibling
/// [`temp_path`], synced to disk, renamed onto `path`, then the folder synced
/// (where the platform can). A reader sees the old file or the whole new
/// one; a failure leaves `path` as it was and no temporary file. The folder
/// is created if needed.
///
/// # Errors
/// A [`WriteError`] naming the folder, the temporary file or `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    use std::io::Write;
    write_atomic_with(path, |file| {
        let tmp = temp_path(path);
        file.write_all(bytes).map_err(WriteError::at(&tmp))
    })
}

/// Writes `path` atomically through `write`, which gets the open temporary
/// file (for writers that take a `Write`, such as an npz writer) and may
/// return a value. If `write` fails (or panics) the temporary file is
/// removed and `path` is left as it was.
///
/// # Errors
/// `write`'s error, or a [`WriteError`] (converted into `E`) naming the
/// folder, the temporary file or `path`.
pub fn write_atomic_with<T, E: From<WriteError>>(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<T, E>,
) -> Result<T, E> {
    let tmp = Temp::new(path, temp_path(path))?;
    let mut file = File::create(&tmp.path).map_err(WriteError::at(&tmp.path))?;
    let value = write(&mut file)?;
    file.sync_all().map_err(WriteError::at(&tmp.path))?;
    drop(file);
    tmp.commit(path)?;
    Ok(value)
}

/// Writes `path` atomically through `write`, which gets the temporary path
/// to create (with `path`'s extension, for writers that choose the format by
/// it, such as image encoders) and may return a value. If `write` fails (or
/// panics) the temporary file is removed and `path` is left as it was.
///
/// # Errors
/// `write`'s error, or a [`WriteError`] (converted into `E`) naming the
/// folder, the temporary file (also when `write` did not create it) or `path`.
pub fn write_atomic_at<T, E: From<WriteError>>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<T, E>,
) -> Result<T, E> {
    let tmp = Temp::new(path, temp_path_keeping_extension(path))?;
    let value = write(&tmp.path)?;
    // Opened for writing: some platforms only sync files opened so.
    std::fs::OpenOptions::new()
        .write(true)
        .open(&tmp.path)
        .and_then(|f| f.sync_all())
        .map_err(WriteError::at(&tmp.path))?;
    tmp.commit(path)?;
    Ok(value)
}

/// Syncs folder `dir`, making a rename in it durable. Returns `false` where
/// that is not possible (the platform cannot open a folder, or its file
/// system cannot sync one): a best effort there.
fn sync_dir(dir: &Path) -> Result<bool, WriteError> {
    let synced = File::open(dir).and_then(|d| d.sync_all());
    match synced {
        Ok(()) => Ok(true),
        Err(e) if cfg!(not(unix)) || folder_sync_unsupported(&e) => Ok(false),
        Err(e) => Err(WriteError::at(dir)(e)),
    }
}

/// Whether a folder's sync failed because the file system does not sync
/// folders (some network and FUSE file systems), not because it is broken.
fn folder_sync_unsupported(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::InvalidInput | std::io::ErrorKind::Unsupported
    )
}

/// The folder of `path` (`.` for a bare file name).
fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// A temporary file that is removed when dropped unless committed.
struct Temp {
    path: PathBuf,
    committed: bool,
}

impl Temp {
    /// The temporary file `tmp` of `target`, its folder created.
    fn new(target: &Path, tmp: PathBuf) -> Result<Self, WriteError> {
        let dir = folder_of(target);
        std::fs::create_dir_all(dir).map_err(WriteError::at(dir))?;
        Ok(Self {
            path: tmp,
            committed: false,
        })
    }

    /// Renames the (synced) temporary file onto `target` and syncs the folder.
    fn commit(mut self, target: &Path) -> Result<(), WriteError> {
        std::fs::rename(&self.path, target).map_err(WriteError::at(target))?;
        self.committed = true;
        sync_dir(folder_of(target))?;
        Ok(())
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        if !self.committed {
            // Never leave a partial temporary file behind.
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_is_synced_and_a_missing_one_is_an_error_naming_it() {
        let d = std::env::temp_dir().join(format!("aoba-sync-dir-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        #[cfg(unix)]
        assert!(sync_dir(&d).unwrap(), "unix opens and syncs folders");
        #[cfg(not(unix))]
        let _ = sync_dir(&d).unwrap();
        let missing = d.join("missing");
        #[cfg(unix)]
        {
            let err = sync_dir(&missing).unwrap_err();
            assert_eq!(err.path, missing);
            assert!(err.to_string().starts_with(&missing.display().to_string()));
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn folder_of_a_bare_name_is_the_current_folder() {
        assert_eq!(folder_of(Path::new("x.json")), Path::new("."));
        assert_eq!(folder_of(Path::new("a/x.json")), Path::new("a"));
    }
}

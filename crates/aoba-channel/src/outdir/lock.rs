//! An exclusive lock on an output folder: the file `.aoba.lock` holding the
//! PID of the process that writes the folder. A second writer is refused
//! with the folder and the holder's PID; a lock whose holder is dead is
//! taken over with a notice. The lock is released when the guard drops.

use super::pid::pid_alive;
use super::temp::temp_path;
use std::path::{Path, PathBuf};

/// File name of the lock inside a locked folder.
pub const LOCK_FILE: &str = ".aoba.lock";

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another running process holds the folder.
    #[error(
        "{dir} is in use by another aoba process (PID {pid}, lock file {lock}); wait for it \
         to finish, or, if no such process writes there, delete {lock}"
    )]
    Held {
        /// The folder.
        dir: PathBuf,
        /// The holder's process id.
        pid: u32,
        /// The lock file.
        lock: PathBuf,
    },
    /// The lock file exists but holds no process id.
    #[error("{lock}: not a lock file of aoba (no process id in it); delete it if no aoba process writes to {dir}")]
    Unreadable {
        /// The folder.
        dir: PathBuf,
        /// The lock file.
        lock: PathBuf,
    },
    /// The folder exists (or was created) but this process cannot create files
    /// in it.
    #[error("{dir}: cannot write in this folder ({error}); choose another output folder or make it writable")]
    NotWritable {
        /// The folder the user gave.
        dir: PathBuf,
        /// The cause (shown in the message, not chained).
        error: std::io::Error,
    },
    /// The folder or the lock file could not be created.
    #[error("{path}: {error}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause (shown in the message, not chained).
        error: std::io::Error,
    },
}

/// The guard of a locked output folder; dropping it removes the lock file.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    pid: u32,
    /// The PID of a dead holder whose lock this one took over.
    taken_over: Option<u32>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> LockError + '_ {
    move |error| LockError::Io {
        path: path.to_path_buf(),
        error,
    }
}

fn read_pid(lock: &Path) -> Result<Option<u32>, std::io::Error> {
    match std::fs::read_to_string(lock) {
        Ok(text) => Ok(text.trim().parse().ok()),
        Err(e) => Err(e),
    }
}

impl OutputLock {
    /// Creates `dir` if needed and locks it for this process.
    ///
    /// # Errors
    /// [`LockError::Held`] when a running process holds it (the PID in
    /// [`LOCK_FILE`] names a live process, this one included),
    /// [`LockError::Unreadable`] when the lock file holds no PID,
    /// [`LockError::NotWritable`] when no file can be created in the folder, and
    /// [`LockError::Io`] when the folder or the lock cannot be made.
    pub fn acquire(dir: &Path) -> Result<Self, LockError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let path = dir.join(LOCK_FILE);
        let pid = std::process::id();
        // The PID goes into a private file first (a temporary name, so a kill
        // here leaves nothing that the next run does not remove), then is linked
        // to the lock name: the lock appears whole or not at all, and linking
        // fails if it exists.
        let mine = temp_path(&path);
        // Named by the folder the user gave: the private file is an internal name.
        std::fs::write(&mine, format!("{pid}\n")).map_err(|error| LockError::NotWritable {
            dir: dir.to_path_buf(),
            error,
        })?;
        let result = Self::link(dir, &path, &mine, pid);
        let _ = std::fs::remove_file(&mine);
        result
    }

    fn link(dir: &Path, path: &Path, mine: &Path, pid: u32) -> Result<Self, LockError> {
        let mut taken_over = None;
        for _ in 0..3 {
            match std::fs::hard_link(mine, path) {
                Ok(()) => {
                    return Ok(Self {
                        path: path.to_path_buf(),
                        pid,
                        taken_over,
                    })
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io(path)(e)),
            }
            let holder = match read_pid(path) {
                Ok(Some(holder)) => holder,
                Ok(None) => {
                    return Err(LockError::Unreadable {
                        dir: dir.to_path_buf(),
                        lock: path.to_path_buf(),
                    })
                }
                // Released between the link and the read: try again.
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(io(path)(e)),
            };
            if pid_alive(holder) {
                return Err(LockError::Held {
                    dir: dir.to_path_buf(),
                    pid: holder,
                    lock: path.to_path_buf(),
                });
            }
            match std::fs::remove_file(path) {
                Ok(()) => taken_over = Some(holder),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(io(path)(e)),
            }
        }
        // Three rounds lost to other processes: someone else is taking it.
        match read_pid(path) {
            Ok(Some(holder)) => Err(LockError::Held {
                dir: dir.to_path_buf(),
                pid: holder,
                lock: path.to_path_buf(),
            }),
            _ => Err(LockError::Unreadable {
                dir: dir.to_path_buf(),
                lock: path.to_path_buf(),
            }),
        }
    }

    /// The PID of the dead process whose stale lock was taken over, if any
    /// (the caller tells the user).
    pub fn taken_over(&self) -> Option<u32> {
        self.taken_over
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Remove it only while it is still ours.
        if matches!(read_pid(&self.path), Ok(Some(p)) if p == self.pid) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_that_takes_no_file_is_named_as_given() {
        // Regression: the error named the internal `..aoba.lock.PID.tmp` file.
        // `/proc/1` exists and takes no new file, even for root.
        let dir = Path::new("/proc/1");
        if !dir.is_dir() {
            return; // No /proc here.
        }
        let e = OutputLock::acquire(dir).unwrap_err();
        assert!(matches!(e, LockError::NotWritable { .. }), "{e}");
        let msg = e.to_string();
        assert!(
            msg.starts_with("/proc/1: cannot write in this folder (")
                && msg.ends_with("); choose another output folder or make it writable"),
            "{msg}"
        );
        assert!(!msg.contains(".tmp"), "{msg}");
    }
}

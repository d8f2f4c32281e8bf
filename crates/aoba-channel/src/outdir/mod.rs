//! Output folders shared by every long job: an exclusive lock per folder
//! ([`OutputLock`]), the one naming scheme of atomic writers' temporary
//! files ([`temp_path`]), whose leftovers from killed runs
//! [`remove_stale_temps`] deletes, and the atomic writers themselves:
//! [`write_atomic`] (bytes), [`write_atomic_with`] (a writer given the open
//! temporary file) and [`write_atomic_at`] (a writer given the temporary
//! path, extension kept). Each syncs the temporary file, renames it onto the
//! target and syncs the folder, so a file appears whole or not at all; errors
//! are a [`WriteError`] naming the path at fault. A folder of several files
//! is written as a whole through [`OutputFolder`] (staged, then moved in with
//! its manifest [`MANIFEST_FILE`] last; [`read_manifest`] tells a complete
//! folder).

mod atomic;
mod folder;
mod lock;
mod pid;
mod temp;

pub use atomic::{write_atomic, write_atomic_at, write_atomic_with, WriteError};
pub use folder::{read_manifest, OutputFolder, MANIFEST_FILE};
pub use lock::{LockError, OutputLock, LOCK_FILE};
pub use pid::pid_alive;
pub use temp::{remove_stale_temps, temp_path, temp_path_keeping_extension, temp_pid};

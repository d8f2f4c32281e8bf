//! Output folders shared by every long job: an exclusive lock per folder
//! ([`OutputLock`]), the one naming scheme of atomic writers' temporary
//! files ([`temp_path`]), whose leftovers from killed runs
//! [`remove_stale_temps`] deletes, and the atomic writers themselves
//! ([`write_atomic`], [`write_atomic_with`], [`write_atomic_at`]).

mod atomic;
mod lock;
mod pid;
mod temp;

pub use atomic::{write_atomic, write_atomic_at, write_atomic_with, WriteError};
pub use lock::{LockError, OutputLock, LOCK_FILE};
pub use pid::pid_alive;
pub use temp::{remove_stale_temps, temp_path, temp_path_keeping_extension, temp_pid};

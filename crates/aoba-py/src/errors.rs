//! Rust errors as Python exceptions: `FileNotFoundError` or `OSError` where a
//! file could not be read or written, `MemoryError` where a job's memory
//! estimate exceeds the memory available, `ValueError` for everything else (bad
//! input, a file with the wrong content), each with the message the command
//! line prints (`{:#}`: the chain of causes, outermost first).

use aoba_channel::outdir::WriteError;
use aoba_channel::ChannelError;
use aoba_dataset::DatasetError;
use aoba_predict::bridge::SamplesError;
use aoba_predict::ModelFileError;
use pyo3::exceptions::{PyFileNotFoundError, PyMemoryError, PyOSError, PyValueError};
use pyo3::PyErr;
use std::io::ErrorKind;

/// The I/O error kind behind `e`, if a file operation failed.
fn io_kind(e: &anyhow::Error) -> Option<ErrorKind> {
    e.chain().find_map(|c| {
        if let Some(io) = c.downcast_ref::<std::io::Error>() {
            return Some(io.kind());
        }
        if let Some(w) = c.downcast_ref::<WriteError>() {
            return Some(w.error.kind());
        }
        let channel = |c: &ChannelError| match c {
            ChannelError::Io { error, .. } => Some(error.kind()),
            _ => None,
        };
        if let Some(ch) = c.downcast_ref::<ChannelError>() {
            return channel(ch);
        }
        match c.downcast_ref::<DatasetError>() {
            Some(DatasetError::Channel(ch)) => return channel(ch),
            Some(DatasetError::Write(w)) => return Some(w.error.kind()),
            _ => {}
        }
        match c.downcast_ref::<ModelFileError>() {
            Some(ModelFileError::Io { cause, .. }) => Some(cause.kind()),
            _ => None,
        }
    })
}

/// Whether `e` is a refusal for memory ([`DatasetError::Memory`], also inside
/// the training samples' [`SamplesError::Memory`]).
fn is_memory(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        matches!(
            c.downcast_ref::<DatasetError>(),
            Some(DatasetError::Memory { .. })
        ) || matches!(
            c.downcast_ref::<SamplesError>(),
            Some(SamplesError::Memory(DatasetError::Memory { .. }))
        )
    })
}

/// `e` as the Python exception of its kind.
pub fn to_py(e: anyhow::Error) -> PyErr {
    let message = format!("{e:#}");
    if is_memory(&e) {
        return PyMemoryError::new_err(message);
    }
    match io_kind(&e) {
        Some(ErrorKind::NotFound) => PyFileNotFoundError::new_err(message),
        Some(_) => PyOSError::new_err(message),
        None => PyValueError::new_err(message),
    }
}

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// `?` for Rust results inside the bindings.
pub trait OrPy<T> {
    /// The value, or the error as a Python exception ([`to_py`]).
    fn or_py(self) -> Result<T, PyErr>;
}

impl<T, E: Into<anyhow::Error>> OrPy<T> for Result<T, E> {
    fn or_py(self) -> Result<T, PyErr> {
        self.map_err(|e| to_py(e.into()))
    }
}

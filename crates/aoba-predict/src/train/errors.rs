//! Errors of training ([`TrainError`]) and of its checkpoint files ([`CheckpointError`]).
//!
//! Each message names its cause in full (a wrapped error's text is part of the
//! `Display`), so these errors do not also report the cause as `source()`: a chain
//! printer such as anyhow's `{:#}` would print it twice. The typed cause stays in the
//! variant for callers that match on it.

use crate::batch::BatchError;
use crate::engine::files::{join_diffs, FieldDiff, ModelFileError};
use crate::error::BatchShapeError;
use std::path::PathBuf;
use thiserror::Error;

/// What to do about a damaged checkpoint.
pub(crate) const REMEDY: &str = "delete it to train afresh (or restore it from a copy)";

/// Errors of training.
#[derive(Debug, Error)]
pub enum TrainError {
    /// The loss of a batch was NaN or infinite; the weights were not updated by it.
    #[error(
        "non-finite training loss {value} at epoch {epoch}, batch {batch}: \
         training stopped before applying this batch (lower the learning rate, \
         enable gradient clipping, or check the input for NaN/inf)"
    )]
    NonFiniteLoss {
        /// Epoch index.
        epoch: usize,
        /// Batch index within the epoch.
        batch: usize,
        /// The loss value.
        value: f64,
    },
    /// A batch source failed.
    #[error("batch source failed at epoch {epoch}, batch {batch}: {cause}")]
    Source {
        /// Epoch index.
        epoch: usize,
        /// Batch index within the epoch.
        batch: usize,
        /// The cause.
        cause: BatchError,
    },
    /// A batch had inconsistent shapes or labels.
    #[error("bad batch at epoch {epoch}, batch {batch}: {problem}")]
    BadBatch {
        /// Epoch index.
        epoch: usize,
        /// Batch index within the epoch.
        batch: usize,
        /// What is wrong.
        problem: BatchShapeError,
    },
    /// A source yielded no batch in a pass.
    #[error("batch source yielded no batch in epoch {epoch}")]
    EmptySource {
        /// Epoch index.
        epoch: usize,
    },
    /// Reading or writing a checkpoint failed.
    #[error("checkpoint: {0}")]
    Checkpoint(CheckpointError),
    /// A checkpoint was made by a run with other settings (model, training
    /// configuration other than `epochs`, or the caller's context).
    #[error(
        "{}: the checkpoint was made with other settings, so this run cannot \
         resume it (resume with the same settings, or train into another folder); \
         {} differing (expected: this run, found: the checkpoint): {}",
        path.display(),
        diffs.len(),
        join_diffs(diffs)
    )]
    ResumeMismatch {
        /// The checkpoint.
        path: PathBuf,
        /// Each differing setting: expected (this run) and found (the checkpoint).
        diffs: Vec<FieldDiff>,
    },
    /// The burn engine was asked for in a build without burn.
    #[error(
        "the burn training engine is not in this build: train with `--engine native`, or \
         rebuild with the `burn` cargo feature (`cargo build --release -p aoba-cli --features burn`)"
    )]
    NoBurn,
    /// A precision other than FP32 was asked of the burn engine.
    #[error(
        "training precision `{precision}` is an option of the native engine, not of \
         `{engine}`: train with `--engine native --precision {precision}`, or with \
         `--precision fp32`"
    )]
    PrecisionEngine {
        /// The precision asked for.
        precision: crate::TrainPrecision,
        /// The engine asked for.
        engine: crate::TrainEngine,
    },
    /// The native engine could not read the model.
    #[error("native training engine: {0}")]
    Native(#[from] crate::error::NativeError),
}

impl From<CheckpointError> for TrainError {
    fn from(e: CheckpointError) -> Self {
        TrainError::Checkpoint(e)
    }
}

impl From<ModelFileError> for TrainError {
    fn from(e: ModelFileError) -> Self {
        TrainError::Checkpoint(CheckpointError::Model(e))
    }
}

/// Errors of a checkpoint file: its framing (magic, lengths, checksum), its metadata,
/// and the weights and optimizer state it holds.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// Reading the file failed.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// The file is not a checkpoint of this aoba (bad magic, or an older layout).
    #[error("{}: {reason}", path.display())]
    NotCheckpoint {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The file is shorter (or longer) than its parts say.
    #[error(
        "{}: {found} bytes where {expected} were written: the file is truncated \
         or damaged; {}",
        path.display(),
        REMEDY
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Bytes expected.
        expected: u64,
        /// Bytes found.
        found: u64,
    },
    /// The file's contents do not match its CRC-32 trailer.
    #[error(
        "{}: checksum mismatch (recorded crc32 {stored:08x}, the file has \
         {found:08x}): the file is damaged; {}",
        path.display(),
        REMEDY
    )]
    Checksum {
        /// The file.
        path: PathBuf,
        /// CRC-32 recorded when it was written.
        stored: u32,
        /// CRC-32 of what is there now.
        found: u32,
    },
    /// The metadata (or the model configuration in it) cannot be parsed.
    #[error("{}: {message}", path.display())]
    Metadata {
        /// The file.
        path: PathBuf,
        /// What failed to parse, and why.
        message: String,
    },
    /// The optimizer state cannot be encoded or decoded.
    #[error("weights: optimizer state: {0}")]
    Optimizer(String),
    /// The weights (or writing the file) failed as a model file would.
    #[error(transparent)]
    Model(#[from] ModelFileError),
}

//! Errors of the bridge: building training samples by running the protocol
//! ([`SamplesError`]) and training a model into its folder ([`TrainModelError`]).
//!
//! A wrapped error of another layer is kept whole and shown as itself
//! (`#[error(transparent)]`), so callers can match on it and a chain printer such as
//! anyhow's `{:#}` prints each cause once.

use crate::engine::files::{join_diffs, FieldDiff, ModelFileError};
use crate::error::BatchShapeError;
use crate::train::TrainError;
use aoba_protocol::AlignError;
use std::path::PathBuf;
use thiserror::Error;

/// Training samples that cannot be made from a data set.
#[derive(Debug, Error)]
pub enum SamplesError {
    /// The protocol failed on a trajectory.
    #[error(transparent)]
    Protocol(#[from] AlignError),
    /// A stage the protocol chose has no view for the model.
    #[error("a stage has no view for this model")]
    NoView,
    /// The samples do not form batches.
    #[error(transparent)]
    Batch(#[from] BatchShapeError),
    /// The samples would not fit in the memory available
    /// ([`aoba_dataset::check_memory`]).
    #[error(transparent)]
    Memory(#[from] aoba_dataset::DatasetError),
}

/// A model that cannot be trained (or resumed, or reused) in its folder.
#[derive(Debug, Error)]
pub enum TrainModelError {
    /// The folder cannot be created.
    #[error("{}: {cause}", path.display())]
    CreateDir {
        /// The folder.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// The folder holds a model of another recipe, which is neither resumed nor
    /// overwritten.
    #[error(
        "{}: the model there was trained for another recipe (expected: this run, \
         found: the file): {}; train into another folder",
        path.display(),
        join_diffs(diffs)
    )]
    OtherRecipe {
        /// Its `protocol.json`.
        path: PathBuf,
        /// Each differing setting: expected (this run) and found (the file).
        diffs: Vec<FieldDiff>,
    },
    /// The training samples cannot be made.
    #[error(transparent)]
    Samples(#[from] SamplesError),
    /// Training failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// A model file cannot be read or written.
    #[error(transparent)]
    Model(#[from] ModelFileError),
}

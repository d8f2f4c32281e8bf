//! Errors of the data-set crate, naming the field, value or file at fault.

/// Data-set errors.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// From the channel layer (scene, tracer, positions).
    #[error(transparent)]
    Channel(#[from] aoba_channel::ChannelError),
    /// A file that could not be written atomically (the path at fault and the cause).
    #[error(transparent)]
    Write(#[from] aoba_channel::outdir::WriteError),
    /// An invalid setting.
    #[error("invalid {field} = {value}: {reason}")]
    Config {
        /// The setting.
        field: String,
        /// Its value.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A file that cannot be read or written, or has the wrong content.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// An array whose length does not match the shape of the set (a set whose
    /// trajectories disagree with its spec).
    #[error("array `{array}`: {message}")]
    Shape {
        /// The array, named as in the `.npz` file.
        array: String,
        /// What does not fit.
        message: String,
    },
    /// A non-finite number where a finite one is needed.
    #[error("non-finite value in {what} (trajectory {trajectory})")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// Trajectory index.
        trajectory: usize,
    },
    /// A `best_beam` label that is not the strongest beam of its instant.
    #[error(
        "best_beam of trajectory {trajectory}, period {period}, instant {instant} is {label}, \
         but beam_gains peak at beam {best}: labels and gains disagree"
    )]
    Label {
        /// Trajectory index.
        trajectory: usize,
        /// Period index.
        period: usize,
        /// Instant within the period.
        instant: usize,
        /// The stored label.
        label: usize,
        /// The arg-max of the stored gains.
        best: usize,
    },
    /// Members of a set that disagree with each other or with its spec (a
    /// file edited apart: no generator makes such a set).
    #[error(
        "{members} disagree at trajectory {trajectory}, period {period}, instant {instant}: \
         {detail}; the file was edited or damaged: write the set again with `aoba dataset`"
    )]
    Inconsistent {
        /// The members (and spec fields) that disagree, as named in the file.
        members: String,
        /// Trajectory index.
        trajectory: usize,
        /// Period index.
        period: usize,
        /// Instant within the period (0 = the pilot).
        instant: usize,
        /// What each says.
        detail: String,
    },
    /// A job whose memory estimate exceeds the memory available
    /// ([`crate::check_memory`]).
    #[error(
        "{what} needs about {needed} of memory, more than the {available} available \
         ({basis}): {remedy}"
    )]
    Memory {
        /// The job.
        what: String,
        /// Its estimate, as text.
        needed: String,
        /// The memory available, as text.
        available: String,
        /// Where that figure comes from.
        basis: String,
        /// What to do.
        remedy: String,
    },
    /// A generation stopped by its caller ([`crate::DatasetGenerator::generate_with`]'s
    /// cancel flag, set on Ctrl-C) before the set was complete.
    #[error("data-set generation cancelled after {done} of {total} trajectories")]
    Cancelled {
        /// Trajectories finished when it stopped (a lower bound).
        done: usize,
        /// Trajectories of the whole set.
        total: usize,
    },
}

/// Result alias.
pub type Result<T, E = DatasetError> = std::result::Result<T, E>;

impl DatasetError {
    /// Shorthand for a config error.
    pub fn config(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Self::Config {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
    /// Shorthand for a file error.
    pub fn file(path: &std::path::Path, message: impl std::fmt::Display) -> Self {
        Self::File {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

//! # aoba-dataset
//!
//! Mobility and data sets: user trajectories on the street (the authors'
//! kinematics), the train / val / test / long sets of the paper generated
//! deterministically and in parallel from any channel source, streaming of
//! batches, `.npz` storage that numpy reads, and a summary.

#![deny(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod generate;
pub mod limits;
pub mod mobility;
pub mod npz;
pub mod sample;
pub mod spec;
pub mod summary;
mod values;

pub use error::{DatasetError, Result};
pub use generate::DatasetGenerator;
pub use mobility::{MobilityConfig, SpeedProfile, Trajectory};
pub use sample::{Dataset, TrajectorySample};
pub use spec::{DatasetKind, DatasetSpec, QueryInstants};
pub use summary::Summary;

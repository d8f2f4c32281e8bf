//! # aoba-dataset
//!
//! Mobility and data sets: user trajectories on the street (the authors'
//! kinematics) or through a mesh scene's free space (a [`UserArea`]), the train / val / test / long sets of the paper generated
//! deterministically and in parallel from any channel source, streaming of
//! batches, `.npz` storage that numpy reads, a summary, and the memory a
//! job needs, estimated and checked against the memory available before it
//! starts ([`check_memory`], [`dataset_memory_estimate`]).
//!
//! The modules are private and the API is the list re-exported here, except
//! [`limits`] (the ranges every setting is checked against), a namespace of
//! constants named by the setting.

#![deny(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod area;
mod blockers;
mod consistency;
mod error;
mod generate;
pub mod limits;
mod memory;
mod mobility;
mod npz;
mod routes;
mod sample;
mod spec;
mod summary;
mod users;
mod values;

pub use error::{DatasetError, Result};
// What a data set is.
pub use sample::{Dataset, TrajectorySample};
pub use spec::{DatasetKind, DatasetSpec, QueryInstants};
// How it is made: trajectories of users, then their channels.
pub use generate::{trajectory_rng, DatasetGenerator};
pub use memory::{
    available_memory, check_dataset_memory, check_memory, check_memory_against,
    dataset_memory_estimate, npz_bytes_estimate, npz_read_estimate, parse_address_space_limit,
    parse_mem_available, parse_vm_size, show_bytes, training_samples_estimate, AvailableMemory,
    MemorySource,
};
pub use mobility::{MobilityConfig, MobilityModel, SpeedProfile, Trajectory, SAMPLE_DT_S};
pub use routes::{RouteConfig, RouteMotion, RoutePath};
// Where users move: a box scene's grid, or a mesh scene's free, covered area.
pub use area::{AreaConfig, AreaCounts, AreaExtent, AreaRecord, UserArea};
pub use users::Users;
// Vehicles that drive through the scene and block paths.
pub use blockers::{blocker_rng, BlockerConfig, BlockerTrack, MAX_BLOCKERS};
// Its `.npz` file, as numpy writes and reads it.
pub use npz::{for_each_npz_array, read_npz, write_npz, NpzArray};
// What it holds, in a few numbers.
pub use summary::Summary;
pub use values::compact;

//! # aoba-channel
//!
//! Channels for a moving millimetre-wave user: the scene (buildings as boxes,
//! the built-in O1 street), an image-method ray tracer, uniform linear
//! arrays, DFT codebooks and noisy pilots.
//!
//! ```
//! use std::sync::Arc;
//! use aoba_channel::{Scene, Tracer, TraceConfig, Ula, Codebook, CodebookKind, Vec3};
//! use aoba_channel::channel::{narrowband_channel, BeamSnapshot, PathGain};
//!
//! let scene = Arc::new(Scene::preset("o1").unwrap());
//! let tracer = Tracer::new(scene, 1, TraceConfig::default()).unwrap();
//! let paths = tracer.trace(Vec3::new(250.0, 400.0, 2.0)).unwrap();
//! let gains: Vec<PathGain> = paths.iter().map(PathGain::from).collect();
//! let h = narrowband_channel(&gains, &Ula::default());
//! let cb = Codebook::dft(CodebookKind::Centered, 64, 64).unwrap();
//! let snap = BeamSnapshot::new(&h, &cb);
//! assert!(snap.best_beam < 64);
//! ```

#![deny(missing_docs)]
// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod angles;
pub mod array;
pub mod channel;
pub mod codebook;
pub mod deepmimo;
pub mod error;
pub mod geometry;
pub mod limits;
pub mod material;
pub mod nearest;
pub mod npz;
pub mod outdir;
pub mod pilots;
pub mod positions;
pub mod raytrace;
pub mod report;
pub mod scene;
mod scene_check;
pub mod source;

pub use array::Ula;
pub use codebook::{Codebook, CodebookKind};
pub use error::{ChannelError, Result};
pub use geometry::Vec3;
pub use pilots::{LinkBudget, NoiseModel};
pub use raytrace::{Path, Polarization, TraceConfig, Tracer};
pub use scene::Scene;
pub use source::PathSource;

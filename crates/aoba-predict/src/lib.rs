//! `aoba-predict`: the continuous-time beam predictor of AOBA (arXiv 2311.01752) — an
//! ODE-LSTM — and its one-step LSTM baseline, with their training core, single-user
//! inference and model files, on burn 0.22.
//!
//! Data layout used throughout:
//! - pilots `[batch, 2, P, beams]`: real and imaginary part of the received pilot on each
//!   probed beam, for `P` periods (one pilot at the start of each period);
//! - query offsets `[batch, P, K]`: instants inside each period as fractions of the period
//!   `T`, in `(0, 1)`, increasing along `K`;
//! - labels `[batch, P, K]`: index of the best beam within the probed set
//!   ([`labels::candidate_label`]);
//! - logits `[batch, P, K, beams]`.
//!
//! Devices: [`cpu_device`] (burn's pure-Rust `flex` backend) is the default; with the cargo
//! feature `wgpu`, `wgpu_device()` gives burn's wgpu backend. Training wraps whichever
//! device it is given with autodiff.

#![warn(missing_docs)]

pub mod act;
pub mod batch;
pub mod bench;
pub mod bridge;
pub mod bump;
pub mod cell;
mod checkpoint;
pub mod dropout;
pub mod extractor;
pub mod files;
pub mod infer;
pub mod labels;
pub mod loss;
pub mod lstm_baseline;
pub mod model;
pub mod native;
pub mod ode;
pub mod predictor;
pub mod rng;
pub mod train;

pub use batch::{BatchError, BatchSource, HostBatch, InMemorySource};
pub use cell::{LstmCell, LstmCellConfig, LstmState};
pub use extractor::{ExtractorConfig, FeatureExtractor, Pooling};
pub use files::{load_model, load_model_any, save_model, FieldDiff, ModelFileError};
pub use infer::{Prediction, SingleUserPredictor, UserPredictor};
pub use lstm_baseline::{LstmBaseline, LstmBaselineConfig};
pub use model::{OdeLstm, OdeLstmConfig};
pub use native::NativeModel;
pub use ode::{OdeFunc, OdeFuncConfig, OdeSolver};
pub use predictor::{BeamPredictor, PredictorConfig};
pub use rng::SeedRng;
pub use train::{
    evaluate, init_seeded, BatchProgress, EarlyStopConfig, EarlyStopState, EpochStats, EvalStats,
    GradClip, OnEpoch, PlateauConfig, PlateauState, TrainConfig, TrainError, TrainObserver,
    TrainState, Trainer,
};

/// Re-export of the burn crate this library is built on (pinned to 0.22.1).
pub use burn;

/// The CPU device: burn's pure-Rust `flex` backend.
pub fn cpu_device() -> burn::tensor::Device {
    burn::tensor::Device::flex()
}

/// The training device called `name`: `cpu` (burn's flex backend) or `wgpu` (burn's wgpu
/// backend, only in builds with the `wgpu` cargo feature; the error says how to get one).
pub fn device_named(name: &str) -> Result<burn::tensor::Device, String> {
    match name {
        "cpu" | "flex" => Ok(cpu_device()),
        #[cfg(feature = "wgpu")]
        "wgpu" => Ok(wgpu_device()),
        #[cfg(not(feature = "wgpu"))]
        "wgpu" => Err("this build has no wgpu backend: rebuild with \
             `cargo build --release -p aoba-cli --features wgpu` \
             (or `cargo run --release -p aoba-cli --features wgpu -- ...`)"
            .into()),
        other => Err(format!(
            "unknown device `{other}` (expected `cpu` or `wgpu`)"
        )),
    }
}

/// burn's wgpu device (default adapter). Only with the `wgpu` cargo feature.
#[cfg(feature = "wgpu")]
pub fn wgpu_device() -> burn::tensor::Device {
    burn::tensor::Device::wgpu(burn::tensor::DeviceKind::DefaultDevice)
}

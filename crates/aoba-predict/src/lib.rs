//! `aoba-predict`: the continuous-time beam predictor of AOBA (arXiv 2311.01752) — an
//! ODE-LSTM — and its one-step LSTM baseline, with their training core, single-user
//! inference and model files, on burn 0.22.
//!
//! Data layout used throughout:
//! - pilots `[batch, C, P, beams]`: `C` channels per probed beam (2 for the authors' real
//!   and imaginary part of the received pilot, 3 or 5 for the [`bridge::PilotEncoding`]s that
//!   feed power and physics), for `P` periods (one pilot at the start of each period);
//! - query offsets `[batch, P, K]`: instants inside each period as fractions of the period
//!   `T`, in `(0, 1)`, increasing along `K`;
//! - labels `[batch, P, K]`: index of the best beam within the probed set
//!   ([`candidate_label`]);
//! - logits `[batch, P, K, beams]`.
//!
//! Devices: [`cpu_device`] (burn's pure-Rust `flex` backend) is the default; with the cargo
//! feature `wgpu`, `wgpu_device()` gives burn's wgpu backend. Training wraps whichever
//! device it is given with autodiff.

#![warn(missing_docs)]

mod act;
mod batch;
mod beam_model;
pub mod bench;
pub mod bridge;
mod bump;
mod cell;
mod device;
mod dropout;
mod error;
mod extractor;
mod files;
mod infer;
mod labels;
mod loss;
mod lstm_baseline;
mod model;
mod native;
mod network;
mod ode;
mod prediction;
mod rng;
mod spec;
mod train;

// The models and their shared interface.
pub use beam_model::{BeamModel, BeamModelConfig};
pub use cell::{LstmCell, LstmCellConfig, LstmState};
pub use extractor::FeatureExtractor;
pub use lstm_baseline::LstmBaseline;
pub use model::OdeLstm;
pub use ode::{chained_intervals, integrate_queries, FnField, OdeFunc, OdeFuncConfig, VectorField};
pub use spec::{
    ExtractorConfig, LstmBaselineConfig, ModelSpec, OdeLstmConfig, OdeSolver, Pooling,
    INITIAL_LOG_TAU0,
};

// Data, labels and loss.
pub use batch::{BatchError, BatchSource, HostBatch, InMemorySource};
pub use labels::{candidate_label, candidate_to_global, label_is_exact, period_labels};
pub use loss::query_cross_entropy;
pub use rng::{with_backend_seed, SeedRng, BACKEND_RNG_LOCK};

// Training.
pub use device::Device;
pub use train::{
    check_checkpoint_file, evaluate, evaluate_network, init_seeded, BatchProgress, CheckpointError,
    EarlyStopConfig, EarlyStopState, EpochStats, EvalStats, GradClip, OnEpoch, PlateauConfig,
    PlateauState, TrainConfig, TrainEngine, TrainError, TrainObserver, TrainState, Trainable,
    Trainer,
};
// The native training engine's view of a model.
pub use native::{init_native, NativeTrainable, NetConfig};

// Model files.
pub use files::{
    config_diff, load_model, load_model_any, load_network, load_network_any, read_model_config,
    save_model, save_network, FieldDiff, FileSum, ModelFileError, CONFIG_FILE,
    MODEL_FORMAT_VERSION, WEIGHTS_FILE,
};
pub use network::Network;

// Single-user inference, with burn or natively.
pub use infer::SingleUserPredictor;
pub use native::{detect_simd, NativeModel, Simd, ToNative};
pub use prediction::{check_request, Prediction, UserPredictor};

// Errors outside training and model files.
pub use error::{BatchShapeError, BenchError, ConfigError, DeviceError, NativeError, PredictError};

/// Re-export of the burn crate this library is built on (pinned to 0.22.1).
pub use burn;

/// The CPU device: burn's pure-Rust `flex` backend.
pub fn cpu_device() -> burn::tensor::Device {
    burn::tensor::Device::flex()
}

/// The training device called `name` ([`Device::named`]).
pub fn device_named(name: &str) -> Result<Device, DeviceError> {
    Device::named(name)
}

/// burn's wgpu device (default adapter). Only with the `wgpu` cargo feature.
#[cfg(feature = "wgpu")]
pub fn wgpu_device() -> burn::tensor::Device {
    Device::Wgpu.burn()
}

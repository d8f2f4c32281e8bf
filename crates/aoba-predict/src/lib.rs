//! `aoba-predict`: the continuous-time beam predictor of AOBA (arXiv 2311.01752) — an
//! ODE-LSTM — and its one-step LSTM baseline, with their training core, single-user
//! inference and model files.
//!
//! A model is a [`Network`]: its configuration ([`ModelSpec`]: [`OdeLstmConfig`],
//! [`LstmBaselineConfig`]) and its weights as plain arrays. The native engine trains it
//! ([`Trainer`]), freezes it for one user at a time ([`NativeModel`]) and saves it as a
//! model folder in burn's burnpack format ([`save_network`]), all without burn.
//!
//! The cargo feature `burn` adds burn 0.22: the same two models as burn modules
//! (`OdeLstm`, `LstmBaseline`), training on burn's autodiff (`TrainEngine::Burn`, the
//! reference the native engine is tested against; the crate's tests always build with
//! it), burn's single-user inference and model files of burn modules. The feature `wgpu`
//! adds burn's GPU backend ([`Device`]`::Wgpu`).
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

#![warn(missing_docs)]

#[cfg(feature = "burn")]
mod act;
mod batch;
#[cfg(feature = "burn")]
mod beam_model;
pub mod bench;
pub mod bridge;
#[cfg(feature = "burn")]
mod bump;
#[cfg(feature = "burn")]
mod burn_files;
#[cfg(feature = "burn")]
mod cell;
mod device;
mod dropout;
mod error;
#[cfg(feature = "burn")]
mod extractor;
mod files;
#[cfg(feature = "burn")]
mod infer;
mod labels;
#[cfg(feature = "burn")]
mod loss;
#[cfg(feature = "burn")]
mod lstm_baseline;
#[cfg(feature = "burn")]
mod model;
mod native;
mod network;
#[cfg(feature = "burn")]
mod ode;
mod prediction;
mod rng;
mod spec;
mod train;

// What a model is, and the model as plain arrays.
pub use network::Network;
pub use spec::{
    ExtractorConfig, LstmBaselineConfig, ModelSpec, OdeLstmConfig, OdeSolver, Pooling,
    INITIAL_LOG_TAU0,
};

// Data and labels.
pub use batch::{BatchError, BatchSource, HostBatch, InMemorySource};
pub use labels::{candidate_label, candidate_to_global, label_is_exact, period_labels};
pub use rng::SeedRng;

// Training.
pub use device::Device;
pub use train::{
    check_checkpoint_file, evaluate_network, BatchProgress, CheckpointError, EarlyStopConfig,
    EarlyStopState, EpochStats, EvalStats, GradClip, OnEpoch, PlateauConfig, PlateauState,
    TrainConfig, TrainEngine, TrainError, TrainObserver, TrainState, Trainable, Trainer,
};
// The native engine's view of a configuration.
pub use native::{init_native, NetConfig};

// Model files.
pub use files::{
    config_diff, read_model_config, FieldDiff, FileSum, ModelFileError, CONFIG_FILE,
    MODEL_FORMAT_VERSION, WEIGHTS_FILE,
};
pub use network::{load_network, load_network_any, save_network};

// Single-user inference.
pub use native::{detect_simd, NativeModel, Simd};
pub use prediction::{check_request, Prediction, UserPredictor};

// Errors outside training and model files.
pub use error::{
    BatchShapeError, BenchError, ConfigError, DeviceError, NativeError, NoBurn, PredictError,
};

/// Whether this build has burn (the `burn` cargo feature): `TrainEngine::Burn`, burn's
/// inference and the burn modules.
pub const HAS_BURN: bool = cfg!(feature = "burn");

/// The training device called `name` ([`Device::named`]).
pub fn device_named(name: &str) -> Result<Device, DeviceError> {
    Device::named(name)
}

// burn (the `burn` cargo feature): its modules of both models, autodiff training
// (`TrainEngine::Burn`), single-user inference and model files, the reference the
// native engine is tested against.
#[cfg(feature = "burn")]
pub use {
    beam_model::{BeamModel, BeamModelConfig},
    burn_files::{load_model, load_model_any, model_from_bytes, model_to_bytes, save_model},
    cell::{LstmCell, LstmCellConfig, LstmState},
    extractor::FeatureExtractor,
    infer::SingleUserPredictor,
    loss::query_cross_entropy,
    lstm_baseline::LstmBaseline,
    model::OdeLstm,
    native::{NativeTrainable, ToNative},
    ode::{chained_intervals, integrate_queries, FnField, OdeFunc, OdeFuncConfig, VectorField},
    rng::{with_backend_seed, BACKEND_RNG_LOCK},
    train::{evaluate, init_seeded},
};

/// Re-export of the burn crate this library is built on (pinned to 0.22.1; the `burn`
/// cargo feature).
#[cfg(feature = "burn")]
pub use burn;

/// The CPU device: burn's pure-Rust `flex` backend (the `burn` cargo feature).
#[cfg(feature = "burn")]
pub fn cpu_device() -> burn::tensor::Device {
    burn::tensor::Device::flex()
}

/// burn's wgpu device (default adapter). Only with the `wgpu` cargo feature.
#[cfg(feature = "wgpu")]
pub fn wgpu_device() -> burn::tensor::Device {
    Device::Wgpu.burn()
}

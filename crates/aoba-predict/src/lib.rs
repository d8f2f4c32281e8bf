//! `aoba-predict`: the continuous-time beam predictor of AOBA (arXiv 2311.01752) — an
//! ODE-LSTM — and its one-step LSTM baseline: the native engine that trains and runs them,
//! their model files, and the bridge to the alignment protocol.
//!
//! The crate in four parts:
//! - **What a model is** (`spec/`): [`ModelSpec`], [`OdeLstmConfig`],
//!   [`LstmBaselineConfig`].
//! - **The native engine** (`engine/`, the core, no burn): a model as plain arrays
//!   ([`Network`]), its forward and analytic backward passes and Adam
//!   ([`Trainer`] with [`TrainEngine::Native`], the default), single-user inference
//!   ([`NativeModel`]) and model folders in burn's burnpack format ([`save_network`],
//!   [`load_network`]). `trainer.rs` and `train/` train on either engine: epochs,
//!   schedules, early stopping, checkpoints.
//! - **The protocol bridge** ([`bridge`]): what the protocol shows a model (views,
//!   pilot encodings), training samples from data sets, recipes, model folders and the
//!   online predictor the aligner calls.
//! - **The burn reference** (`burn_ref/`, the cargo feature `burn`; the crate's tests
//!   always build it): the same two models as burn 0.22 modules (`OdeLstm`,
//!   `LstmBaseline`), training on burn's autodiff (`TrainEngine::Burn`), burn's
//!   single-user inference and model files of burn modules; the native engine is tested
//!   against it. The feature `wgpu` adds burn's GPU backend ([`Device`]`::Wgpu`).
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

mod batch;
pub mod bench;
pub mod bridge;
#[cfg(feature = "burn")]
mod burn_ref;
mod device;
mod engine;
mod error;
mod labels;
mod prediction;
mod rng;
mod spec;
mod train;
mod trainer;

// What a model is, and the model as plain arrays.
pub use engine::network::{NamedTensor, Network};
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
    TrainConfig, TrainEngine, TrainError, TrainObserver, TrainPrecision, TrainState,
    CHECKPOINT_FILE,
};
pub use trainer::{Trainable, Trainer};
// The native engine's view of a configuration.
pub use engine::{init_native, NetConfig};

// Model files.
pub use engine::files::{
    config_diff, read_model_config, FieldDiff, FileSum, ModelFileError, CONFIG_FILE,
    MAX_CONFIG_BYTES, MAX_WEIGHTS_BYTES, MODEL_FORMAT_VERSION, WEIGHTS_FILE,
};
pub use engine::network::{load_network, load_network_any, save_network};

// Single-user inference.
pub use engine::{detect_simd, NativeModel, Simd};
pub use prediction::{check_request, Prediction, UserPredictor, WindowRequest};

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
/// Re-export of the burn crate this library is built on (pinned to 0.22.1; the `burn`
/// cargo feature).
#[cfg(feature = "burn")]
pub use burn;
#[cfg(feature = "burn")]
pub use burn_ref::{
    beam_model::{BeamModel, BeamModelConfig},
    cell::{LstmCell, LstmCellConfig, LstmState},
    evaluate::evaluate,
    extractor::FeatureExtractor,
    files::{load_model, load_model_any, model_from_bytes, model_to_bytes, save_model},
    infer::SingleUserPredictor,
    loss::query_cross_entropy,
    lstm_baseline::LstmBaseline,
    model::OdeLstm,
    native_io::NativeTrainable,
    ode::{chained_intervals, integrate_queries, FnField, OdeFunc, OdeFuncConfig, VectorField},
    rng::{with_backend_seed, BACKEND_RNG_LOCK},
    seeded::init_seeded,
    to_native::ToNative,
};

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

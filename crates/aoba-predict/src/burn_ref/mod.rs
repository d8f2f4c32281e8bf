//! The burn reference (the `burn` cargo feature; the crate's tests always build it): the
//! ODE-LSTM and the one-step LSTM as burn modules, training on burn's autodiff
//! (`TrainEngine::Burn`, also the GPU path), burn's single-user inference, model files of
//! burn modules, and the conversions between burn modules and the native engine's arrays.
//! The native engine ([`crate::engine`]) is checked against it: gradients, loss curves,
//! probabilities and the bytes of model files (`engine_tests.rs` and `tests/`).
//!
//! - Modules: `model.rs` (ODE-LSTM), `lstm_baseline.rs`, their parts `extractor.rs`,
//!   `cell.rs`, `ode.rs`, `bump.rs`, `act.rs`, and the trait `beam_model.rs`.
//! - Training: `train.rs` (the trainer's burn engine), `loss.rs`, `evaluate.rs`,
//!   `dropout.rs`, `seeded.rs` (seeded initial weights), `rng.rs` (burn's global RNG under
//!   a lock).
//! - Inference and files: `infer.rs`, `files.rs`.
//! - Conversions: `native_io.rs` (burn module <-> engine arrays), `to_native.rs` (burn
//!   model -> `NativeModel`), `conversions.rs` (device, batch, network).

pub(crate) mod act;
pub(crate) mod beam_model;
pub(crate) mod bump;
pub(crate) mod cell;
mod conversions;
pub(crate) mod dropout;
#[cfg(test)]
mod engine_tests;
pub(crate) mod evaluate;
pub(crate) mod extractor;
pub(crate) mod files;
pub(crate) mod infer;
pub(crate) mod loss;
pub(crate) mod lstm_baseline;
pub(crate) mod model;
pub(crate) mod native_io;
pub(crate) mod ode;
pub(crate) mod rng;
pub(crate) mod seeded;
pub(crate) mod to_native;
pub(crate) mod train;

pub(crate) use beam_model::BeamModel;
pub(crate) use native_io::NativeTrainable;

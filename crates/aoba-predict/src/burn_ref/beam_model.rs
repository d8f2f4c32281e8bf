//! The interface shared by the ODE-LSTM and the one-step LSTM baseline, so that training,
//! inference and model files are written once.

use crate::spec::ModelSpec;
use burn::module::Module;
use burn::tensor::{Device, Tensor};
use std::fmt::Debug;

/// Configuration of a [`BeamModel`]: a [`ModelSpec`] that can build the burn module.
pub trait BeamModelConfig: ModelSpec {
    /// The model this configuration builds.
    type Model: BeamModel<Config = Self>;

    /// Builds the model with backend-random initial weights (not reproducible by itself;
    /// see [`crate::init_seeded`]).
    fn init(&self, device: &Device) -> Self::Model;
}

/// A beam predictor: pilots in, logits over the probed beams at every query instant out.
/// Every model can also be trained by the native engine ([`crate::NativeTrainable`]).
pub trait BeamModel: Module + Clone + Debug + Send + 'static + crate::NativeTrainable {
    /// Its configuration type.
    type Config: BeamModelConfig<Model = Self>;

    /// Name of the model kind, written into model files (its configuration's
    /// [`ModelSpec::KIND`]).
    const KIND: &'static str = <Self::Config as ModelSpec>::KIND;

    /// The configuration the model was built from.
    fn config(&self) -> &Self::Config;

    /// Number of output classes (probed beams), S or Q.
    fn num_beams(&self) -> usize;

    /// Input channels per beam (2 for real/imaginary parts, 3 for the phase-free
    /// encoding).
    fn in_channels(&self) -> usize;

    /// Logits `[batch, P, K, beams]` for pilots `[batch, 2, P, beams]` and query offsets
    /// `[batch, P, K]` (fractions of the period, each period's pilot at offset 0).
    fn forward_queries(&self, pilots: Tensor<4>, offsets: Tensor<3>) -> Tensor<4>;

    /// Logits `[batch, K, beams]` for the queries `[batch, K]` of the *last* period only
    /// (the prediction a live system makes after its latest pilot).
    fn forward_last_period(&self, pilots: Tensor<4>, offsets: Tensor<2>) -> Tensor<3>;
}

//! What a model is, without any tensor library: the configurations of the ODE-LSTM and
//! the one-step LSTM with their presets and size checks ([`ModelSpec`]), the feature
//! extractor's, the ODE solvers and the bump head's constants. The burn modules and the
//! native engine both build their networks from these.

pub(crate) mod bump;
mod extractor;
mod lstm_baseline;
mod ode_lstm;
mod solver;

pub use extractor::{ExtractorConfig, Pooling};
pub use lstm_baseline::LstmBaselineConfig;
pub use ode_lstm::{OdeLstmConfig, INITIAL_LOG_TAU0};
pub use solver::OdeSolver;

use crate::error::ConfigError;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fmt::Debug;

/// A model configuration: serialisable, comparable and checked. Implemented by
/// [`OdeLstmConfig`] and [`LstmBaselineConfig`] (which the native engine also builds a
/// network from: [`crate::NetConfig`]).
pub trait ModelSpec:
    Serialize + DeserializeOwned + Clone + PartialEq + Debug + Send + Sync + 'static
{
    /// Name of the model kind, written into model files (`"ode_lstm"`, `"lstm_baseline"`).
    const KIND: &'static str;

    /// Checks the sizes; returns a description of the first problem found.
    fn validate(&self) -> Result<(), ConfigError>;

    /// The feature extractor, which fixes the input (and output) sizes.
    fn extractor(&self) -> &ExtractorConfig;

    /// Number of output classes (probed beams), S or Q.
    fn num_beams(&self) -> usize {
        self.extractor().num_beams
    }

    /// Input channels per beam (2 for real/imaginary parts, 3 or 5 for the other
    /// encodings).
    fn in_channels(&self) -> usize {
        self.extractor().in_channels
    }
}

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

/// The default of [`ModelSpec::MAX_STORED_VALUES`].
pub(crate) const MAX_STORED_VALUES: u64 = 64 << 20;

/// `Ok` when `values` is within [`ModelSpec::MAX_STORED_VALUES`] of `C`.
pub(crate) fn check_stored_values<C: ModelSpec>(config: &C) -> Result<(), ConfigError> {
    let values = config.stored_values();
    if values > C::MAX_STORED_VALUES {
        return Err(ConfigError::TooManyWeights {
            values,
            max: C::MAX_STORED_VALUES,
        });
    }
    Ok(())
}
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

    /// Most `f32` values a model's weights file may hold (parameters and BatchNorm
    /// running statistics): 64 M, 256 MB (the scanning preset holds about 0.9 M).
    const MAX_STORED_VALUES: u64 = MAX_STORED_VALUES;

    /// Checks the sizes, each against its bound and the values the model holds against
    /// [`ModelSpec::MAX_STORED_VALUES`]; returns a description of the first problem
    /// found.
    fn validate(&self) -> Result<(), ConfigError>;

    /// Number of `f32` values the model's weights file holds (its parameters and the
    /// BatchNorm running statistics), counted from the sizes without building it
    /// (saturating). The weights file takes at least 4 bytes per value.
    fn stored_values(&self) -> u64;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_sizes_are_refused_before_anything_is_built() {
        // Regression: hidden_size 1e9 panicked with `capacity overflow`; 1e5, an ODE
        // width of 1e8, conv channels of 1e6, 1e9 beams, 1e10 pooling features and
        // a padding of 1e12 aborted on allocation.
        let c = OdeLstmConfig::tracking();
        let cases: Vec<(OdeLstmConfig, &str)> = vec![
            (
                OdeLstmConfig {
                    hidden_size: 1_000_000_000,
                    ..c.clone()
                },
                "`hidden_size` = 1000000000 is more than the largest accepted, 4096",
            ),
            (
                OdeLstmConfig {
                    ode_hidden_size: 100_000_000,
                    ..c.clone()
                },
                "`ode_hidden_size` = 100000000",
            ),
            (
                OdeLstmConfig {
                    sub_steps: usize::MAX,
                    ..c.clone()
                },
                "`sub_steps`",
            ),
            (
                {
                    let mut x = c.clone();
                    x.extractor.conv_channels = vec![1_000_000, 1_000_000];
                    x
                },
                "`conv_channels[0]` = 1000000",
            ),
            (
                {
                    let mut x = c.clone();
                    x.extractor.num_beams = 1_000_000_000;
                    x
                },
                "`num_beams` = 1000000000",
            ),
            (
                {
                    let mut x = c.clone();
                    x.extractor.pooling = Pooling::Flatten {
                        features: 10_000_000_000,
                    };
                    x
                },
                "`pooling.features` = 10000000000",
            ),
            (
                {
                    let mut x = c.clone();
                    x.extractor.padding = 1_000_000_000_000;
                    x
                },
                "`padding` = 1000000000000",
            ),
            (
                {
                    let mut x = c.clone();
                    x.extractor.padding = usize::MAX;
                    x
                },
                "`padding`",
            ),
            (
                // Each size within its bound, together 68 M weights.
                OdeLstmConfig {
                    hidden_size: 4096,
                    ..c.clone()
                },
                "more than the limit of 67108864",
            ),
            (
                // Conv maps of 64 x 4096 x 5 values per pilot.
                {
                    let mut x = c.clone();
                    x.extractor.num_beams = 4096;
                    x.extractor.stride = 1;
                    x.extractor.conv_channels = vec![64; 5];
                    x
                },
                "values of one pilot's conv maps",
            ),
        ];
        for (config, expected) in cases {
            let e = match config.validate() {
                Err(e) => e.to_string(),
                Ok(()) => panic!("accepted, expected {expected}"),
            };
            assert!(e.contains(expected), "{e} (expected {expected})");
        }
        let l = LstmBaselineConfig {
            hidden_size: 100_000,
            ..LstmBaselineConfig::tracking()
        };
        let e = l.validate().unwrap_err().to_string();
        assert!(e.contains("`hidden_size` = 100000"), "{e}");
    }
}

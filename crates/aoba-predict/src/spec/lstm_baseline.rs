//! Configuration of the one-step LSTM baseline (the burn module `LstmBaseline` and the
//! native engine build it): its presets and the checks of the sizes.

use super::ModelSpec;
use crate::error::ConfigError;
use crate::spec::ExtractorConfig;
use serde::{Deserialize, Serialize};

/// Configuration of a one-step LSTM baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LstmBaselineConfig {
    /// Feature extractor (its `num_beams` is also the number of output classes).
    pub extractor: ExtractorConfig,
    /// LSTM hidden size.
    pub hidden_size: usize,
    /// Dropout probability before the output layer.
    pub dropout: f64,
}

impl LstmBaselineConfig {
    /// Largest `hidden_size` (the presets use 64 and 256).
    pub const MAX_HIDDEN_SIZE: usize = 4096;

    /// Tracking preset: S = 11, CNN 2 -> 32 -> 64, hidden 64, dropout 0.3.
    pub fn tracking() -> Self {
        Self {
            extractor: ExtractorConfig::tracking(11),
            hidden_size: 64,
            dropout: 0.3,
        }
    }

    /// Scanning preset: Q = 64, CNN 2 -> 64 -> 256 -> 256, hidden 256, dropout 0.3.
    pub fn scanning() -> Self {
        Self {
            extractor: ExtractorConfig::scanning(64),
            hidden_size: 256,
            dropout: 0.3,
        }
    }

    /// Sets the dropout probability.
    pub fn with_dropout(mut self, dropout: f64) -> Self {
        self.dropout = dropout;
        self
    }
}

impl ModelSpec for LstmBaselineConfig {
    const KIND: &'static str = "lstm_baseline";

    fn validate(&self) -> Result<(), ConfigError> {
        self.extractor.validate()?;
        if self.hidden_size > Self::MAX_HIDDEN_SIZE {
            return Err(ConfigError::TooLarge {
                field: "hidden_size".into(),
                value: self.hidden_size as u64,
                max: Self::MAX_HIDDEN_SIZE as u64,
            });
        }
        if self.hidden_size == 0 {
            return Err(ConfigError::NoHiddenSize);
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ConfigError::Dropout(self.dropout));
        }
        super::check_stored_values(self)
    }

    fn stored_values(&self) -> u64 {
        let e = &self.extractor;
        let n = |v: usize| v as u64;
        let (h, beams) = (n(self.hidden_size), n(e.num_beams));
        let lin = |i: u64, o: u64| i.saturating_mul(o).saturating_add(o);
        e.stored_values()
            .saturating_add(lin(
                n(e.feature_size()).saturating_add(h),
                h.saturating_mul(4),
            ))
            .saturating_add(lin(h, beams))
    }

    fn extractor(&self) -> &ExtractorConfig {
        &self.extractor
    }
}

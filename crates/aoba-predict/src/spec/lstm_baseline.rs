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
        if self.hidden_size == 0 {
            return Err(ConfigError::NoHiddenSize);
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ConfigError::Dropout(self.dropout));
        }
        Ok(())
    }

    fn extractor(&self) -> &ExtractorConfig {
        &self.extractor
    }
}

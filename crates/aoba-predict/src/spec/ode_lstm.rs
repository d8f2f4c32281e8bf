//! Configuration of the ODE-LSTM (the burn module `OdeLstm` and the native engine build
//! it): its presets, the refinements and the checks of the sizes.

use super::ModelSpec;
use crate::error::ConfigError;
use crate::spec::{ExtractorConfig, OdeSolver, Pooling};
use serde::{Deserialize, Serialize};

/// Configuration of an ODE-LSTM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OdeLstmConfig {
    /// Feature extractor (its `num_beams` is also the number of output classes).
    pub extractor: ExtractorConfig,
    /// LSTM hidden size (= ODE state size).
    pub hidden_size: usize,
    /// Width of the inner layer of the ODE function `f`.
    pub ode_hidden_size: usize,
    /// Fixed-step solver.
    pub solver: OdeSolver,
    /// Solver steps per query interval.
    pub sub_steps: usize,
    /// Dropout probability before the output layer.
    pub dropout: f64,
    /// Add a dense map from each pilot's input to its period's logits (absent in
    /// older files: no skip, the authors' model).
    #[serde(default)]
    pub pilot_skip: bool,
    /// Add the bump head's physical prior (a bump around the measured peak; needs the physics input
    /// encoding, 5 channels). Absent in older files: no bump.
    #[serde(default)]
    pub bump_head: bool,
    /// Scale the learned logits by `1 - exp(-t / tau0)` (see the module doc; needs
    /// the bump head). Absent in older files: not anchored.
    #[serde(default)]
    pub anchored: bool,
}

impl OdeLstmConfig {
    /// Largest `hidden_size` (the presets use 64 and 256).
    pub const MAX_HIDDEN_SIZE: usize = 4096;
    /// Largest `ode_hidden_size` (the presets use the hidden size).
    pub const MAX_ODE_HIDDEN_SIZE: usize = 4096;
    /// Most solver `sub_steps` per query interval (the presets use 3).
    pub const MAX_SUB_STEPS: usize = 1000;

    /// Tracking preset: S = 11 candidate beams, CNN 2 -> 32 -> 64, hidden 64, Euler x 3,
    /// dropout 0.3.
    pub fn tracking() -> Self {
        Self::new(ExtractorConfig::tracking(11), 64)
    }

    /// Scanning preset: Q = 64 beams, CNN 2 -> 64 -> 256 -> 256, hidden 256, Euler x 3,
    /// dropout 0.3.
    pub fn scanning() -> Self {
        Self::new(ExtractorConfig::scanning(64), 256)
    }

    /// Refined tracking preset: the 5-channel physics input, CNN 5 -> 32 -> 64 with
    /// stride 1 (the beam axis keeps its 11 positions), flattened and projected to 64
    /// features, hidden 64, Euler x 3, dropout 0.3, the pilot skip and the bump head.
    pub fn tracking_refined() -> Self {
        let mut e = ExtractorConfig::with_channels(11, vec![32, 64]);
        e.in_channels = 5;
        e.stride = 1;
        e.pooling = Pooling::Flatten { features: 64 };
        Self {
            pilot_skip: true,
            bump_head: true,
            anchored: true,
            ..Self::new(e, 64)
        }
    }

    /// Refined scanning preset: the 5-channel physics input, CNN 5 -> 64 -> 64 with
    /// stride 2 (beam width 64 -> 32 -> 16), flattened and projected to 256 features,
    /// hidden 256, Euler x 3, dropout 0.3, the pilot skip and the bump head.
    pub fn scanning_refined() -> Self {
        let mut e = ExtractorConfig::with_channels(64, vec![64, 64]);
        e.in_channels = 5;
        e.stride = 2;
        e.pooling = Pooling::Flatten { features: 256 };
        Self {
            pilot_skip: true,
            bump_head: true,
            anchored: true,
            ..Self::new(e, 256)
        }
    }

    /// Defaults (ODE width = hidden, Euler, 3 sub-steps, dropout 0.3) around an extractor.
    pub fn new(extractor: ExtractorConfig, hidden_size: usize) -> Self {
        Self {
            extractor,
            hidden_size,
            ode_hidden_size: hidden_size,
            solver: OdeSolver::Euler,
            sub_steps: 3,
            dropout: 0.3,
            pilot_skip: false,
            bump_head: false,
            anchored: false,
        }
    }

    /// Sets the solver and the number of sub-steps per interval.
    pub fn with_solver(mut self, solver: OdeSolver, sub_steps: usize) -> Self {
        self.solver = solver;
        self.sub_steps = sub_steps;
        self
    }

    /// Sets the dropout probability.
    pub fn with_dropout(mut self, dropout: f64) -> Self {
        self.dropout = dropout;
        self
    }
}

/// Initial `ln tau0` of the anchor gate: `tau0 = 0.05` periods, so the learned logits
/// reach 18% of their size 0.01 T after the pilot and 86% after 0.1 T.
pub const INITIAL_LOG_TAU0: f32 = -2.995_732_3;

impl ModelSpec for OdeLstmConfig {
    const KIND: &'static str = "ode_lstm";

    fn validate(&self) -> Result<(), ConfigError> {
        self.extractor.validate()?;
        for (field, value, max) in [
            ("hidden_size", self.hidden_size, Self::MAX_HIDDEN_SIZE),
            (
                "ode_hidden_size",
                self.ode_hidden_size,
                Self::MAX_ODE_HIDDEN_SIZE,
            ),
            ("sub_steps", self.sub_steps, Self::MAX_SUB_STEPS),
        ] {
            if value > max {
                return Err(ConfigError::TooLarge {
                    field: field.into(),
                    value: value as u64,
                    max: max as u64,
                });
            }
        }
        if self.hidden_size == 0 || self.ode_hidden_size == 0 {
            return Err(ConfigError::NoHiddenUnits);
        }
        if self.sub_steps == 0 {
            return Err(ConfigError::NoSubSteps);
        }
        if self.bump_head && self.extractor.in_channels <= crate::spec::bump::DRIFT_CHANNEL {
            return Err(ConfigError::BumpHeadChannels(self.extractor.in_channels));
        }
        if self.anchored && !self.bump_head {
            return Err(ConfigError::AnchoredWithoutBump);
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ConfigError::Dropout(self.dropout));
        }
        super::check_stored_values(self)
    }

    fn stored_values(&self) -> u64 {
        let e = &self.extractor;
        let n = |v: usize| v as u64;
        let (h, oh, beams) = (n(self.hidden_size), n(self.ode_hidden_size), n(e.num_beams));
        let lin = |i: u64, o: u64| i.saturating_mul(o).saturating_add(o);
        let mut total = e
            .stored_values()
            .saturating_add(lin(
                n(e.feature_size()).saturating_add(h),
                h.saturating_mul(4),
            ))
            .saturating_add(lin(h, oh))
            .saturating_add(lin(oh, h))
            .saturating_add(lin(h, beams));
        if self.pilot_skip {
            total = total.saturating_add(lin(n(e.in_channels).saturating_mul(beams), beams));
        }
        if self.bump_head {
            total = total.saturating_add(lin(h, 1)).saturating_add(3);
        }
        if self.anchored {
            total = total.saturating_add(1);
        }
        total
    }

    fn extractor(&self) -> &ExtractorConfig {
        &self.extractor
    }
}

//! The ODE-LSTM beam predictor.
//!
//! Extractor -> LSTM cell stepped once per pilot from the zero state -> after each pilot, the
//! neural ODE carries the hidden state from the pilot instant (offset 0) through that
//! period's query offsets (chained intervals) -> dropout -> Linear to S (or Q) logits.
//!
//! With `pilot_skip`, a dense layer from each pilot's input channels to the logits is
//! added to every query of that pilot's period: the strongest-beam prior of the last
//! measurement (with a phase-free input it can express "hold the strongest pilot"
//! exactly), which the ODE's head then corrects as the period goes on.
//!
//! With `anchored` (needs the bump head), the learned logits (head and skip) are
//! scaled by `g(t) = 1 - exp(-t / tau0)` with a learned `tau0`: at the pilot instant the
//! measurement is the truth, so the model starts each period at its physical prior
//! (the measured peak) and the learned part only grows as the query moves away from it.
//!
//! Periods are independent in continuous time: each period's ODE restarts from the LSTM
//! hidden state after its pilot, and the ODE-evolved state is never fed back into the LSTM.
//! That makes all periods of a batch one ODE problem of `batch * P` rows, integrated together.

use crate::beam_model::{BeamModel, BeamModelConfig};
use crate::bump::{BumpHead, PilotChannels};
use crate::cell::{LstmCell, LstmCellConfig};
use crate::error::ConfigError;
use crate::extractor::{ExtractorConfig, FeatureExtractor, Pooling};
use crate::ode::{integrate_queries, OdeFunc, OdeFuncConfig, OdeSolver};
use burn::module::{Module, Param};
use burn::nn::{Dropout, DropoutConfig, Initializer, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// Configuration of an [`OdeLstm`].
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

impl BeamModelConfig for OdeLstmConfig {
    type Model = OdeLstm;

    fn init(&self, device: &Device) -> OdeLstm {
        if let Err(e) = BeamModelConfig::validate(self) {
            panic!("invalid OdeLstmConfig: {e}");
        }
        let features = self.extractor.feature_size();
        OdeLstm {
            extractor: self.extractor.init(device),
            lstm: LstmCellConfig::new(features, self.hidden_size).init(device),
            ode: OdeFuncConfig {
                state_size: self.hidden_size,
                hidden_size: self.ode_hidden_size,
            }
            .init(device),
            dropout: DropoutConfig::new(self.dropout).init(),
            // With the bump head the model starts as its physical prior: the learned
            // head's (and skip's) logits start at zero and only add what training finds.
            head: if self.bump_head {
                LinearConfig::new(self.hidden_size, self.extractor.num_beams)
                    .with_initializer(Initializer::Zeros)
                    .init(device)
            } else {
                LinearConfig::new(self.hidden_size, self.extractor.num_beams).init(device)
            },
            bump: self
                .bump_head
                .then(|| BumpHead::new(self.hidden_size, device)),
            anchor: self
                .anchored
                .then(|| Param::from_tensor(Tensor::from_floats([INITIAL_LOG_TAU0], device))),
            skip: self.pilot_skip.then(|| {
                let e = &self.extractor;
                let skip = LinearConfig::new(e.in_channels * e.num_beams, e.num_beams);
                if self.bump_head {
                    skip.with_initializer(Initializer::Zeros).init(device)
                } else {
                    skip.init(device)
                }
            }),
            config: self.clone(),
        }
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.extractor.validate()?;
        if self.hidden_size == 0 || self.ode_hidden_size == 0 {
            return Err(ConfigError::NoHiddenUnits);
        }
        if self.sub_steps == 0 {
            return Err(ConfigError::NoSubSteps);
        }
        if self.bump_head && self.extractor.in_channels <= crate::bump::DRIFT_CHANNEL {
            return Err(ConfigError::BumpHeadChannels(self.extractor.in_channels));
        }
        if self.anchored && !self.bump_head {
            return Err(ConfigError::AnchoredWithoutBump);
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(ConfigError::Dropout(self.dropout));
        }
        Ok(())
    }
}

/// ODE-LSTM: CNN features -> LSTM cell per pilot -> neural ODE to each query -> logits.
#[derive(Module, Debug)]
pub struct OdeLstm {
    /// Per-pilot feature extractor.
    pub extractor: FeatureExtractor,
    /// LSTM cell, one step per pilot.
    pub lstm: LstmCell,
    /// ODE function `f` of `ds/dt = f(s)`.
    pub ode: OdeFunc,
    /// Dropout before the head (active only in training on an autodiff device).
    pub dropout: Dropout,
    /// Output layer, hidden -> beams.
    pub head: Linear,
    /// Dense map from a pilot's input `[channels * beams]` to its period's logits.
    pub skip: Option<Linear>,
    /// The physical prior on the logits (the bump head).
    pub bump: Option<BumpHead>,
    /// `ln tau0` of the anchor gate `1 - exp(-t / tau0)` on the learned logits.
    pub anchor: Option<Param<Tensor<1>>>,
    /// The configuration it was built from.
    #[module(skip)]
    pub config: OdeLstmConfig,
}

/// Initial `ln tau0` of the anchor gate: `tau0 = 0.05` periods, so the learned logits
/// reach 18% of their size 0.01 T after the pilot and 86% after 0.1 T.
pub const INITIAL_LOG_TAU0: f32 = -2.995_732_3;

/// The anchor gate `1 - exp(-t / exp(log_tau0))` at offsets `t` (any shape).
fn anchor_gate<const D: usize>(log_tau0: &Param<Tensor<1>>, offsets: Tensor<D>) -> Tensor<D> {
    let inv = (-log_tau0.val()).exp();
    let shape = [1; D];
    let inv: Tensor<D> = inv.reshape(shape);
    let dims = offsets.dims();
    -(-(offsets * inv.expand(dims))).exp() + 1.0
}

impl OdeLstm {
    /// Logits `[batch, P, K, beams]`; see [`BeamModel::forward_queries`].
    pub fn forward(&self, pilots: Tensor<4>, offsets: Tensor<3>) -> Tensor<4> {
        let [b, _, p, _] = pilots.dims();
        let [bo, po, k] = offsets.dims();
        assert_eq!(
            (b, p),
            (bo, po),
            "OdeLstm: pilots [b,2,P,_] and offsets [b,P,K] disagree"
        );
        let h = self.config.hidden_size;
        let n = self.config.extractor.num_beams;
        let prior = self.pilot_prior(pilots.clone()); // [b, p, n]
        let bump_input = self
            .bump
            .as_ref()
            .map(|_| PilotChannels::of(pilots.clone()));
        let hidden = self.hidden_after_pilots(pilots); // [b, p, h]
        let start: Tensor<2> = hidden.reshape([b * p, h]);
        let states = integrate_queries(
            &self.ode,
            self.config.solver,
            self.config.sub_steps,
            start.clone(),
            offsets.clone().reshape([b * p, k]),
        ); // [b*p, k, h]
        let learned: Tensor<4> = self
            .head
            .forward(crate::dropout::dropout(&self.dropout, states.clone()))
            .reshape([b, p, k, n]);
        let learned = match prior {
            Some(prior) => learned + prior.unsqueeze_dim::<4>(2).expand([b, p, k, n]),
            None => learned,
        };
        let learned = match &self.anchor {
            Some(a) => {
                learned
                    * anchor_gate(a, offsets.clone())
                        .unsqueeze_dim::<4>(3)
                        .expand([b, p, k, n])
            }
            None => learned,
        };
        match (&self.bump, bump_input) {
            (Some(bump), Some(c)) => {
                let bumps: Tensor<4> = bump
                    .logits(c, offsets.reshape([b * p, k]), start, states)
                    .reshape([b, p, k, n]);
                learned + bumps
            }
            _ => learned,
        }
    }

    /// The skip's logits `[batch, P, beams]` of each pilot, if the model has one.
    fn pilot_prior(&self, pilots: Tensor<4>) -> Option<Tensor<3>> {
        let skip = self.skip.as_ref()?;
        let [b, c, p, n] = pilots.dims();
        let x: Tensor<3> = pilots.swap_dims(1, 2).reshape([b, p, c * n]);
        Some(skip.forward(x))
    }

    /// LSTM hidden state after each pilot, `[batch, P, hidden]`.
    pub fn hidden_after_pilots(&self, pilots: Tensor<4>) -> Tensor<3> {
        let feats = self.extractor.forward(pilots);
        self.lstm.forward_sequence(feats).0
    }

    /// Hidden states `[batch, K, hidden]` reached by the ODE at the query offsets
    /// `[batch, K]` of the last period (before dropout and head).
    pub fn last_period_states(&self, pilots: Tensor<4>, offsets: Tensor<2>) -> Tensor<3> {
        self.last_period_start_and_states(pilots, offsets).1
    }

    /// The hidden state `[batch, hidden]` after the last pilot and the states `[batch, K,
    /// hidden]` the ODE reaches from it at the query offsets `[batch, K]`.
    fn last_period_start_and_states(
        &self,
        pilots: Tensor<4>,
        offsets: Tensor<2>,
    ) -> (Tensor<2>, Tensor<3>) {
        let feats = self.extractor.forward(pilots);
        let (_, last) = self.lstm.forward_sequence(feats);
        let start = last.hidden.clone();
        let states = integrate_queries(
            &self.ode,
            self.config.solver,
            self.config.sub_steps,
            last.hidden,
            offsets,
        );
        (start, states)
    }
}

impl BeamModel for OdeLstm {
    type Config = OdeLstmConfig;
    const KIND: &'static str = "ode_lstm";

    fn config(&self) -> &OdeLstmConfig {
        &self.config
    }

    fn num_beams(&self) -> usize {
        self.config.extractor.num_beams
    }

    fn in_channels(&self) -> usize {
        self.config.extractor.in_channels
    }

    fn forward_queries(&self, pilots: Tensor<4>, offsets: Tensor<3>) -> Tensor<4> {
        self.forward(pilots, offsets)
    }

    fn forward_last_period(&self, pilots: Tensor<4>, offsets: Tensor<2>) -> Tensor<3> {
        let [_, _, p, _] = pilots.dims();
        let last = pilots.clone().narrow(2, p - 1, 1);
        let prior = self.pilot_prior(last.clone());
        let (start, states) = self.last_period_start_and_states(pilots, offsets.clone());
        let learned = self
            .head
            .forward(crate::dropout::dropout(&self.dropout, states.clone()));
        let learned = match prior {
            // [b, 1, n] broadcast over the K queries of [b, K, n].
            Some(prior) => {
                let dims = learned.dims();
                learned + prior.expand(dims)
            }
            None => learned,
        };
        let learned = match &self.anchor {
            Some(a) => {
                let dims = learned.dims();
                learned
                    * anchor_gate(a, offsets.clone())
                        .unsqueeze_dim::<3>(2)
                        .expand(dims)
            }
            None => learned,
        };
        match &self.bump {
            Some(bump) => learned + bump.logits(PilotChannels::of(last), offsets, start, states),
            None => learned,
        }
    }
}

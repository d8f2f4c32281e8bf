//! The ODE-LSTM beam predictor.
//!
//! Extractor -> LSTM cell stepped once per pilot from the zero state -> after each pilot, the
//! neural ODE carries the hidden state from the pilot instant (offset 0) through that
//! period's query offsets (chained intervals) -> dropout -> Linear to S (or Q) logits.
//!
//! Periods are independent in continuous time: each period's ODE restarts from the LSTM
//! hidden state after its pilot, and the ODE-evolved state is never fed back into the LSTM.
//! That makes all periods of a batch one ODE problem of `batch * P` rows, integrated together.

use crate::cell::{LstmCell, LstmCellConfig};
use crate::extractor::{ExtractorConfig, FeatureExtractor};
use crate::ode::{integrate_queries, OdeFunc, OdeFuncConfig, OdeSolver};
use crate::predictor::{BeamPredictor, PredictorConfig};
use burn::module::Module;
use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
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

    /// Defaults (ODE width = hidden, Euler, 3 sub-steps, dropout 0.3) around an extractor.
    pub fn new(extractor: ExtractorConfig, hidden_size: usize) -> Self {
        Self {
            extractor,
            hidden_size,
            ode_hidden_size: hidden_size,
            solver: OdeSolver::Euler,
            sub_steps: 3,
            dropout: 0.3,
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

impl PredictorConfig for OdeLstmConfig {
    type Model = OdeLstm;

    fn init(&self, device: &Device) -> OdeLstm {
        if let Err(e) = PredictorConfig::validate(self) {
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
            head: LinearConfig::new(self.hidden_size, self.extractor.num_beams).init(device),
            config: self.clone(),
        }
    }

    fn validate(&self) -> Result<(), String> {
        self.extractor.validate()?;
        if self.hidden_size == 0 || self.ode_hidden_size == 0 {
            return Err("hidden_size and ode_hidden_size must be > 0".into());
        }
        if self.sub_steps == 0 {
            return Err("sub_steps must be > 0".into());
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(format!("dropout must be in [0, 1), got {}", self.dropout));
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
    /// The configuration it was built from.
    #[module(skip)]
    pub config: OdeLstmConfig,
}

impl OdeLstm {
    /// Logits `[batch, P, K, beams]`; see [`BeamPredictor::forward_queries`].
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
        let hidden = self.hidden_after_pilots(pilots); // [b, p, h]
        let states = integrate_queries(
            &self.ode,
            self.config.solver,
            self.config.sub_steps,
            hidden.reshape([b * p, h]),
            offsets.reshape([b * p, k]),
        ); // [b*p, k, h]
        let logits = self
            .head
            .forward(crate::dropout::dropout(&self.dropout, states));
        logits.reshape([b, p, k, n])
    }

    /// LSTM hidden state after each pilot, `[batch, P, hidden]`.
    pub fn hidden_after_pilots(&self, pilots: Tensor<4>) -> Tensor<3> {
        let feats = self.extractor.forward(pilots);
        self.lstm.forward_sequence(feats).0
    }

    /// Hidden states `[batch, K, hidden]` reached by the ODE at the query offsets
    /// `[batch, K]` of the last period (before dropout and head).
    pub fn last_period_states(&self, pilots: Tensor<4>, offsets: Tensor<2>) -> Tensor<3> {
        let feats = self.extractor.forward(pilots);
        let (_, last) = self.lstm.forward_sequence(feats);
        integrate_queries(
            &self.ode,
            self.config.solver,
            self.config.sub_steps,
            last.hidden,
            offsets,
        )
    }
}

impl BeamPredictor for OdeLstm {
    type Config = OdeLstmConfig;
    const KIND: &'static str = "ode_lstm";

    fn config(&self) -> &OdeLstmConfig {
        &self.config
    }

    fn num_beams(&self) -> usize {
        self.config.extractor.num_beams
    }

    fn forward_queries(&self, pilots: Tensor<4>, offsets: Tensor<3>) -> Tensor<4> {
        self.forward(pilots, offsets)
    }

    fn forward_last_period(&self, pilots: Tensor<4>, offsets: Tensor<2>) -> Tensor<3> {
        let states = self.last_period_states(pilots, offsets);
        self.head
            .forward(crate::dropout::dropout(&self.dropout, states))
    }

    fn native(&self) -> Result<crate::native::NativeModel, String> {
        crate::native::NativeModel::from_ode_lstm(self)
    }
}

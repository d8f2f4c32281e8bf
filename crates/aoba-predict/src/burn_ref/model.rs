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

use crate::burn_ref::beam_model::{BeamModel, BeamModelConfig};
use crate::burn_ref::bump::{BumpHead, PilotChannels};
use crate::burn_ref::cell::{LstmCell, LstmCellConfig};
use crate::burn_ref::extractor::FeatureExtractor;
use crate::burn_ref::ode::{integrate_queries, OdeFunc, OdeFuncConfig};
use crate::spec::ModelSpec;
use crate::spec::{OdeLstmConfig, INITIAL_LOG_TAU0};
use burn::module::{Module, Param};
use burn::nn::{Dropout, DropoutConfig, Initializer, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

impl BeamModelConfig for OdeLstmConfig {
    type Model = OdeLstm;

    fn init(&self, device: &Device) -> OdeLstm {
        if let Err(e) = ModelSpec::validate(self) {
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
            .forward(crate::burn_ref::dropout::dropout(
                &self.dropout,
                states.clone(),
            ))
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
        let learned = self.head.forward(crate::burn_ref::dropout::dropout(
            &self.dropout,
            states.clone(),
        ));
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

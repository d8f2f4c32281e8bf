//! The bump head: a physical prior on the logits of the ODE-LSTM.
//!
//! The beam drifts smoothly between pilots. The head adds to the logit of each probed
//! beam `j`, at a query `t` (fraction of the period) with ODE state `s(t)`,
//!
//! `-exp(log_alpha) * ln(1 + exp(log_kappa) * (pos_j - centre(t))^2)`,
//! `centre(t) = peak + gamma * t * drift / DRIFT_GAIN + shift(s(t)) - shift(s(0))`,
//!
//! a bump on the stage's fractional power peak carried along at the drift the last
//! two stages measured (constant velocity, weight `gamma`), corrected by a displacement
//! that the ODE state learns, zero at the pilot instant (where the measured peak is
//! the beam). `pos_j`, `peak` and `drift` are channels of the pilot
//! ([`crate::bridge::PilotEncoding::Physics`], in units of `Q - 1` beams). With
//! `gamma = 0` and a zero shift it is "hold the measured peak". The bump is
//! quadratic near its centre and logarithmic far from it (a Cauchy profile), so the
//! few labels far from the prior (a beam that left the window) cost the loss a
//! logarithm, not a square, and cannot dominate training.

use burn::module::{Module, Param};
use burn::nn::{Initializer, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

pub use crate::spec::bump::*;

/// The bump head's parameters.
#[derive(Module, Debug)]
pub struct BumpHead {
    /// ODE state to displacement (units of `Q - 1` beams), zero-initialised.
    pub shift: Linear,
    /// Log of the bump's inverse squared width.
    pub log_kappa: Param<Tensor<1>>,
    /// Log of the bump's height.
    pub log_alpha: Param<Tensor<1>>,
    /// Weight of the constant-velocity term (starts at 1).
    pub gamma: Param<Tensor<1>>,
}

impl BumpHead {
    /// A head for states of `hidden` values (zero shift, sharpness
    /// [`INITIAL_LOG_KAPPA`]).
    pub fn new(hidden: usize, device: &Device) -> Self {
        Self {
            shift: LinearConfig::new(hidden, 1)
                .with_initializer(Initializer::Zeros)
                .init(device),
            log_kappa: Param::from_tensor(Tensor::from_floats([INITIAL_LOG_KAPPA], device)),
            log_alpha: Param::from_tensor(Tensor::from_floats([INITIAL_LOG_ALPHA], device)),
            gamma: Param::from_tensor(Tensor::from_floats([1.0], device)),
        }
    }

    /// Bump logits `[rows, K, n]` for the pilot channels `c` ([`PilotChannels`]), query
    /// offsets `[rows, K]`, the states `[rows, hidden]` at the pilots and `[rows, K,
    /// hidden]` at the queries.
    pub fn logits(
        &self,
        c: PilotChannels,
        offsets: Tensor<2>,
        start: Tensor<2>,
        states: Tensor<3>,
    ) -> Tensor<3> {
        let [rows, k, _] = states.dims();
        let [_, n] = c.pos.dims();
        let at_pilot = self.shift.forward(start).unsqueeze_dim::<3>(1); // [rows, 1, 1]
        let delta = self.shift.forward(states) - at_pilot.expand([rows, k, 1]); // [rows, K, 1]
        let velocity = c.drift * (self.gamma.val().reshape([1, 1]) / DRIFT_GAIN); // [rows, 1]
        let carried = offsets * velocity.expand([rows, k]); // [rows, K]
        let centre = (c.peak.expand([rows, k]) + carried).unsqueeze_dim::<3>(2) + delta;
        let pos = c.pos;
        let d = pos.unsqueeze_dim::<3>(1).expand([rows, k, n]) - centre.expand([rows, k, n]);
        let kappa = self.log_kappa.val().exp().reshape([1, 1, 1]);
        let alpha = self.log_alpha.val().exp().reshape([1, 1, 1]);
        -((d.clone() * d) * kappa.expand([rows, k, n]) + 1.0).log() * alpha.expand([rows, k, n])
    }
}

/// The channels of the pilots that the bump reads, rows ordered `(batch, pilot)`.
#[derive(Debug, Clone)]
pub struct PilotChannels {
    /// Beam positions `[rows, n]`.
    pub pos: Tensor<2>,
    /// Fractional peak `[rows, 1]`.
    pub peak: Tensor<2>,
    /// Drift `[rows, 1]`.
    pub drift: Tensor<2>,
}

impl PilotChannels {
    /// The channels of pilots `[b, C, P, n]`.
    pub fn of(pilots: Tensor<4>) -> Self {
        let [b, _, p, n] = pilots.dims();
        let one = |c: usize| -> Tensor<2> {
            pilots
                .clone()
                .narrow(1, c, 1)
                .narrow(3, 0, 1)
                .reshape([b * p, 1])
        };
        Self {
            pos: pilots
                .clone()
                .narrow(1, POSITION_CHANNEL, 1)
                .reshape([b * p, n]),
            peak: one(PEAK_CHANNEL),
            drift: one(DRIFT_CHANNEL),
        }
    }
}

//! The native training engine: forward and analytic backward passes written for the
//! ODE-LSTM and the one-step LSTM (input and conv BatchNorm in training mode, the conv
//! extractor, the LSTM cell through time, the ODE through every Euler, Heun or RK4
//! stage, dropout, the head, the pilot skip, the anchor gate, the bump head, the
//! cross-entropy summed over query instants), Adam with burn's clipping, on plain `f32`
//! arrays with the `gemm` crate's kernels (or, with [`crate::TrainPrecision::Bf16`], bf16
//! products summed in FP32: `gemm_bf16.rs`) and rayon threads over fixed chunks of the
//! batch. [`crate::Trainer`] runs it when [`crate::TrainConfig::engine`] is
//! [`crate::TrainEngine::Native`]. The network is built from its configuration with
//! burn's initial weights (`init.rs`) and saved as burn's burnpack file (`pack.rs`); with
//! the `burn` cargo feature, burn autodiff is the reference it is checked against
//! (`burn_ref/engine_tests.rs`, `tests/native_train.rs`: gradients and loss curves).

mod adam;
mod extract;
mod gemm;
mod gemm_bf16;
mod init;
pub(crate) mod net;
mod pack;
mod sequence;
mod step;

pub(crate) use adam::{Adam, AdamSettings, Clip};
pub(crate) use gemm_bf16::bf16_supported;
pub(crate) use init::dropout_seed;
pub use init::{init_native, NetConfig};
pub(crate) use net::NetState;
pub(crate) use step::{BatchView, Mode};

impl NetState {
    /// Moves each BatchNorm's running statistics towards the batch statistics `stats`
    /// (burn's update: `running * (1 - momentum) + batch * momentum`).
    pub(crate) fn update_running(&mut self, stats: &[net::Running]) {
        let bns: Vec<net::Bn> = self
            .net
            .input_bn
            .iter()
            .copied()
            .chain(self.net.convs.iter().filter_map(|c| c.bn))
            .collect();
        for bn in bns {
            let (keep, take) = ((1.0 - bn.momentum) as f32, bn.momentum as f32);
            let r = &mut self.running[bn.run];
            let s = &stats[bn.run];
            for (a, &b) in r.mean.iter_mut().zip(&s.mean) {
                *a = *a * keep + b * take;
            }
            for (a, &b) in r.var.iter_mut().zip(&s.var) {
                *a = *a * keep + b * take;
            }
        }
    }
}

impl NetState {
    /// Channels and beams of the input the network reads.
    pub(crate) fn input_shape(&self) -> (usize, usize) {
        (self.net.channels, self.net.beams)
    }

    /// The dropout mask of `batch` for the step whose seed is `seed` (`None` without
    /// dropout): the draw burn's dropout makes from the backend RNG seeded with `seed`
    /// ([`dropout_seed`]), expanded over the ODE states `[b * p][k][hidden]`, or the
    /// one-step LSTM's hidden states `[b * p][hidden]`.
    pub(crate) fn dropout_mask(&self, seed: u64, batch: &BatchView<'_>) -> Option<Vec<f32>> {
        if self.net.dropout <= 0.0 {
            return None;
        }
        let rows = batch.batch * batch.periods;
        let len = match self.net.ode {
            Some(_) => rows * batch.queries * self.net.hidden,
            None => rows * self.net.hidden,
        };
        Some(crate::engine::dropout::mask(
            dropout_seed(seed),
            len,
            self.net.dropout,
        ))
    }
}

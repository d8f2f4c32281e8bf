//! A model's initial network, built from its configuration without burn: the layers of
//! [`Net`], the parameters in [`Params`]' order and the BatchNorm running statistics
//! (mean 0, variance 1), with the initial weights burn 0.22's initializers draw from the
//! `flex` backend's RNG (rand's `StdRng` seeded with the seed, one `Uniform<f32>` draw
//! per element in each tensor's row-major order, tensors in the order the model
//! declares them), so that [`crate::init_seeded`] and [`init_net`] give the same
//! numbers for the same seed (`tests.rs` checks every preset).
//!
//! burn's defaults as this crate's models use them: a Linear and a `(1, k)` convolution
//! draw weight and bias from `U(-a, a)` with `a = sqrt(3) / sqrt(3) / sqrt(fan_in)`
//! (Kaiming uniform, gain `1 / sqrt(3)`; `fan_in` is a Linear's inputs, a
//! convolution's `cin * k`); a BatchNorm starts at `gamma = 1`, `beta = 0`; the heads
//! of a model with the bump head start at zero; the bump's and the anchor's scalars
//! start at their constants.

use super::net::{Bn, Bump, Conv, Lin, Net, NetState, Ode, Params, Running};
use crate::spec::bump::{INITIAL_LOG_ALPHA, INITIAL_LOG_KAPPA};
use crate::spec::{
    ExtractorConfig, LstmBaselineConfig, ModelSpec, OdeLstmConfig, Pooling, INITIAL_LOG_TAU0,
};
use rand::distr::{Distribution, Uniform};
use rand::rngs::StdRng;
use rand::SeedableRng;

/// burn's RNG state while a model's tensors are drawn, and the network built so far.
struct Builder {
    rng: StdRng,
    params: Params,
    running: Vec<Running>,
}

/// How a tensor starts.
#[derive(Clone, Copy)]
enum Start {
    /// Kaiming uniform with this fan-in (burn's default for Linear and Conv2d).
    Kaiming(usize),
    /// Every element this value.
    Fill(f32),
}

impl Builder {
    fn new(seed: u64) -> Self {
        Self {
            rng: StdRng::seed_from_u64(seed),
            params: Params {
                data: Vec::new(),
                slots: Vec::new(),
            },
            running: Vec::new(),
        }
    }

    fn tensor(&mut self, len: usize, start: Start) -> usize {
        let values = match start {
            Start::Fill(v) => vec![v; len],
            Start::Kaiming(fan_in) => {
                // burn: `a = sqrt(3) * gain * (1 / sqrt(fan))`, gain `1 / sqrt(3)`, in f64,
                // then `Uniform::new(-a as f32, a as f32)`.
                let gain = 1.0 / 3.0f64.sqrt();
                let a = 3.0f64.sqrt() * gain * (1.0 / (fan_in as f64).sqrt());
                let dist = Uniform::new(-a as f32, a as f32).expect("a finite, positive bound");
                (0..len).map(|_| dist.sample(&mut self.rng)).collect()
            }
        };
        self.params.push(values)
    }

    /// A Linear `[inputs][outputs]` with its bias; `zeros`: both start at zero.
    fn linear(&mut self, inputs: usize, outputs: usize, zeros: bool) -> Lin {
        let start = if zeros {
            Start::Fill(0.0)
        } else {
            Start::Kaiming(inputs)
        };
        Lin {
            w: self.tensor(inputs * outputs, start),
            b: Some(self.tensor(outputs, start)),
            inputs,
            outputs,
        }
    }

    fn bn(&mut self, channels: usize, cfg: &ExtractorConfig) -> Bn {
        self.running.push(Running {
            mean: vec![0.0; channels],
            var: vec![1.0; channels],
        });
        Bn {
            gamma: self.tensor(channels, Start::Fill(1.0)),
            beta: self.tensor(channels, Start::Fill(0.0)),
            channels,
            run: self.running.len() - 1,
            eps: cfg.bn_epsilon as f32,
            momentum: cfg.bn_momentum,
        }
    }

    /// The extractor's input norm, convolutions (each with its norm) and projection.
    fn extractor(&mut self, cfg: &ExtractorConfig) -> (Option<Bn>, Vec<Conv>, Option<Lin>) {
        let input_bn = cfg.input_norm.then(|| self.bn(cfg.in_channels, cfg));
        let widths = cfg.widths();
        let (mut cin, mut win) = (cfg.in_channels, cfg.num_beams);
        let mut convs = Vec::new();
        for (&cout, &wout) in cfg.conv_channels.iter().zip(&widths) {
            let fan_in = cin * cfg.kernel;
            let w = self.tensor(cout * fan_in, Start::Kaiming(fan_in));
            let b = Some(self.tensor(cout, Start::Kaiming(fan_in)));
            let bn = cfg.conv_norm.then(|| self.bn(cout, cfg));
            convs.push(Conv {
                w,
                b,
                cin,
                cout,
                k: cfg.kernel,
                stride: cfg.stride,
                pad: cfg.padding,
                win,
                wout,
                bn,
            });
            (cin, win) = (cout, wout);
        }
        let project = match cfg.pooling {
            Pooling::Mean => None,
            Pooling::Flatten { features } => Some(self.linear(cin * win, features, false)),
        };
        (input_bn, convs, project)
    }

    fn finish(self, net: Net) -> NetState {
        NetState {
            net,
            params: self.params,
            running: self.running,
        }
    }
}

/// A configuration the native engine can build a network from.
pub trait NetConfig: ModelSpec {
    /// The initial network of this configuration for the RNG seed `seed`: the weights
    /// burn draws when its backend RNG is seeded with `seed` (see the module doc).
    #[doc(hidden)]
    fn init_net(&self, seed: u64) -> NetState;
}

impl NetConfig for OdeLstmConfig {
    fn init_net(&self, seed: u64) -> NetState {
        let e = &self.extractor;
        let mut b = Builder::new(seed);
        let extracted = b.extractor(e);
        let (h, features) = (self.hidden_size, e.feature_size());
        let lstm = b.linear(features + h, 4 * h, false);
        let inner = b.linear(h, self.ode_hidden_size, false);
        let outer = b.linear(self.ode_hidden_size, h, false);
        let head = b.linear(h, e.num_beams, self.bump_head);
        let skip = self
            .pilot_skip
            .then(|| b.linear(e.in_channels * e.num_beams, e.num_beams, self.bump_head));
        let bump = self.bump_head.then(|| Bump {
            shift: b.linear(h, 1, true),
            log_kappa: b.tensor(1, Start::Fill(INITIAL_LOG_KAPPA)),
            log_alpha: b.tensor(1, Start::Fill(INITIAL_LOG_ALPHA)),
            gamma: b.tensor(1, Start::Fill(1.0)),
        });
        let anchor = self
            .anchored
            .then(|| b.tensor(1, Start::Fill(INITIAL_LOG_TAU0)));
        let net = Net {
            ode: Some(Ode {
                inner,
                outer,
                solver: self.solver,
                sub_steps: self.sub_steps,
            }),
            skip,
            bump,
            anchor,
            ..Net::base(e, (h, self.dropout), extracted, lstm, head)
        };
        b.finish(net)
    }
}

impl NetConfig for LstmBaselineConfig {
    fn init_net(&self, seed: u64) -> NetState {
        let e = &self.extractor;
        let mut b = Builder::new(seed);
        let extracted = b.extractor(e);
        let h = self.hidden_size;
        let lstm = b.linear(e.feature_size() + h, 4 * h, false);
        let head = b.linear(h, e.num_beams, false);
        b.finish(Net::base(e, (h, self.dropout), extracted, lstm, head))
    }
}

/// The seed of a dropout mask for the step whose seed is `seed`: the two uniform `f32`
/// draws burn's dropout makes from the backend RNG seeded with `seed`
/// ([`crate::dropout`]), without burn.
pub(crate) fn dropout_seed(seed: u64) -> u64 {
    let mut rng = StdRng::seed_from_u64(seed);
    let dist = Uniform::new(0.0f32, 1.0f32).expect("a valid range");
    let (a, b) = (dist.sample(&mut rng), dist.sample(&mut rng));
    (u64::from(a.to_bits()) << 32) | u64::from(b.to_bits())
}

/// The network `crate::init_seeded` builds for `seed`, without burn: the same initial
/// weights, bit for bit.
pub fn init_native<C: NetConfig>(config: &C, seed: u64) -> NetState {
    config.init_net(crate::rng::derive_seed(seed, &[crate::rng::INIT_SEED_PART]))
}

#[cfg(test)]
mod tests {
    use super::NetConfig;
    use crate::spec::{LstmBaselineConfig, ModelSpec, OdeLstmConfig};

    /// The values the network built from `c` really holds.
    fn built<C: NetConfig>(c: &C) -> u64 {
        let s = c.init_net(0);
        let running: usize = s.running.iter().map(|r| r.mean.len() + r.var.len()).sum();
        (s.params.data.len() + running) as u64
    }

    #[test]
    fn stored_values_count_what_the_network_holds() {
        let mut odes = vec![
            OdeLstmConfig::tracking(),
            OdeLstmConfig::scanning(),
            OdeLstmConfig::tracking_refined(),
            OdeLstmConfig::scanning_refined(),
        ];
        let mut bare = OdeLstmConfig::tracking();
        bare.extractor.input_norm = false;
        bare.extractor.conv_norm = false;
        bare.extractor.conv_channels = vec![];
        bare.ode_hidden_size = 7;
        odes.push(bare);
        for c in &odes {
            c.validate().unwrap();
            assert_eq!(c.stored_values(), built(c), "{c:?}");
        }
        for c in [
            LstmBaselineConfig::tracking(),
            LstmBaselineConfig::scanning(),
        ] {
            c.validate().unwrap();
            assert_eq!(c.stored_values(), built(&c), "{c:?}");
        }
    }
}

//! Freezing a network into a [`NativeModel`]: its parameters as they are now, each
//! BatchNorm's running statistics folded into an affine map or a convolution, the
//! flattening projection's rows reordered for the native layout. A burn model is frozen
//! through its [`NetState`] ([`ToNative`]).

use super::kernels::Dense;
use super::train::net::{Bn, Conv, Lin, NetState};
use super::{detect_simd, NativeBump, NativeConv, NativeModel, NativeOde};
use crate::error::NativeError;

impl NetState {
    fn dense(&self, l: &Lin) -> Dense {
        let bias = l.b.map(|b| self.params.get(b).to_vec());
        Dense::new(self.params.get(l.w).to_vec(), bias, l.inputs, l.outputs)
    }

    /// Per-channel `(scale, shift)` of a BatchNorm in validation mode.
    fn batch_norm(&self, bn: &Bn) -> Affine {
        let gamma = self.params.get(bn.gamma);
        let beta = self.params.get(bn.beta);
        let r = &self.running[bn.run];
        (0..bn.channels)
            .map(|c| {
                let scale = gamma[c] / (r.var[c] + bn.eps).sqrt();
                (scale, beta[c] - r.mean[c] * scale)
            })
            .collect()
    }

    fn conv(&self, c: &Conv) -> NativeConv {
        let (cout, cin, k) = (c.cout, c.cin, c.k);
        let w = self.params.get(c.w); // [cout][cin][1][k]
        let mut bias = match c.b {
            Some(b) => self.params.get(b).to_vec(),
            None => vec![0.0; cout],
        };
        let affine = match &c.bn {
            Some(bn) => self.batch_norm(bn),
            None => vec![(1.0, 0.0); cout],
        };
        // Dense over the patch [cin * k] -> [cout]: weight[(ci * k + t) * cout + o].
        let mut weight = vec![0.0f32; cin * k * cout];
        for o in 0..cout {
            let (scale, shift) = affine[o];
            for ci in 0..cin {
                for t in 0..k {
                    weight[(ci * k + t) * cout + o] = w[(o * cin + ci) * k + t] * scale;
                }
            }
            bias[o] = bias[o] * scale + shift;
        }
        NativeConv {
            dense: Dense::new(weight, Some(bias), cin * k, cout),
            in_channels: cin,
            kernel: k,
            stride: c.stride,
            padding: c.pad,
        }
    }

    /// The flattening projection with its input rows reordered from burn's
    /// `[channel][width]` to the native `[width][channel]` layout.
    fn projection(&self, l: &Lin) -> Result<Dense, NativeError> {
        let (channels, width) = self.net.map_shape();
        let d = self.dense(l);
        if d.inputs != channels * width {
            return Err(NativeError::Projection {
                inputs: d.inputs,
                channels,
                width,
            });
        }
        let cols = d.outputs;
        let mut weight = vec![0.0f32; d.inputs * cols];
        for c in 0..channels {
            for w in 0..width {
                let from = (c * width + w) * cols;
                let to = (w * channels + c) * cols;
                weight[to..to + cols].copy_from_slice(&d.weight[from..from + cols]);
            }
        }
        Ok(Dense::new(weight, Some(d.bias.clone()), d.inputs, cols))
    }

    /// The LSTM cell's fused gate projection split into its input and recurrent parts.
    fn lstm(&self) -> (Dense, Dense) {
        let gates = self.dense(&self.net.lstm);
        let (input, hidden) = (self.net.features, self.net.hidden);
        let cols = gates.outputs;
        let (wx, wh) = gates.weight.split_at(input * cols);
        (
            Dense::new(wx.to_vec(), Some(gates.bias.clone()), input, cols),
            Dense::new(wh.to_vec(), None, hidden, cols),
        )
    }

    /// The network frozen for single-user inference (validation mode).
    pub(crate) fn freeze(&self) -> Result<NativeModel, NativeError> {
        let net = &self.net;
        let scalar = |slot: usize| self.params.get(slot)[0];
        let (lstm_input, lstm_recurrent) = self.lstm();
        Ok(NativeModel {
            num_beams: net.beams,
            input_norm: net.input_bn.as_ref().map(|bn| self.batch_norm(bn)),
            convs: net.convs.iter().map(|c| self.conv(c)).collect(),
            project: match &net.project {
                Some(l) => Some(self.projection(l)?),
                None => None,
            },
            lstm_input,
            lstm_recurrent,
            ode: net.ode.as_ref().map(|o| NativeOde {
                inner: self.dense(&o.inner),
                outer: self.dense(&o.outer),
                solver: o.solver,
                sub_steps: o.sub_steps,
            }),
            head: self.dense(&net.head),
            skip: net.skip.as_ref().map(|l| self.dense(l)),
            bump: net.bump.as_ref().map(|b| NativeBump {
                shift: self.dense(&b.shift),
                kappa: scalar(b.log_kappa).exp(),
                alpha: scalar(b.log_alpha).exp(),
                gamma: scalar(b.gamma),
            }),
            anchor: net.anchor.map(|a| (-scalar(a)).exp()),
            in_channels: net.channels,
            simd: detect_simd(),
        })
    }
}

/// Per-channel `(scale, shift)` pairs of a folded BatchNorm.
type Affine = Vec<(f32, f32)>;

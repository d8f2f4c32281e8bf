//! Freezing a burn model into a [`NativeModel`]: reading its parameters back to the host
//! and folding each BatchNorm's running statistics into an affine map or a convolution.

use super::kernels::Dense;
use super::{detect_simd, NativeBump, NativeConv, NativeModel, NativeOde};
use crate::error::NativeError;
use crate::extractor::{ExtractorConfig, FeatureExtractor};
use crate::lstm_baseline::LstmBaseline;
use crate::model::OdeLstm;
use burn::nn::conv::Conv2d;
use burn::nn::{BatchNorm, Linear, PaddingConfig2d};
use burn::tensor::Tensor;

fn host<const D: usize>(t: Tensor<D>) -> Result<Vec<f32>, NativeError> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .map_err(|e| NativeError::Readback(format!("{e:?}")))
}

fn dense(l: &Linear) -> Result<Dense, NativeError> {
    let [inputs, outputs] = l.weight.val().dims();
    let bias = match &l.bias {
        Some(b) => Some(host(b.val())?),
        None => None,
    };
    Ok(Dense::new(host(l.weight.val())?, bias, inputs, outputs))
}

/// Per-channel `(scale, shift)` of a BatchNorm in validation mode.
fn batch_norm(bn: &BatchNorm) -> Result<Vec<(f32, f32)>, NativeError> {
    let gamma = host(bn.gamma.val())?;
    let beta = host(bn.beta.val())?;
    let mean = host(bn.running_mean.value())?;
    let var = host(bn.running_var.value())?;
    Ok((0..gamma.len())
        .map(|c| {
            let scale = gamma[c] / (var[c] + bn.epsilon as f32).sqrt();
            (scale, beta[c] - mean[c] * scale)
        })
        .collect())
}

fn conv(c: &Conv2d, norm: Option<&BatchNorm>) -> Result<NativeConv, NativeError> {
    let [cout, cin, kh, k] = c.weight.val().dims();
    if kh != 1 || c.groups != 1 || c.dilation != [1, 1] || c.stride[0] != 1 {
        return Err(NativeError::ConvShape);
    }
    let padding = match c.padding {
        PaddingConfig2d::Explicit(0, left, 0, right) if left == right => left,
        PaddingConfig2d::Valid => 0,
        ref p => return Err(NativeError::ConvPadding(format!("{p:?}"))),
    };
    let w = host(c.weight.val())?; // [cout][cin][1][k]
    let mut bias = match &c.bias {
        Some(b) => host(b.val())?,
        None => vec![0.0; cout],
    };
    let affine = match norm {
        Some(bn) => batch_norm(bn)?,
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
    Ok(NativeConv {
        dense: Dense::new(weight, Some(bias), cin * k, cout),
        in_channels: cin,
        kernel: k,
        stride: c.stride[1],
        padding,
    })
}

/// Per-channel `(scale, shift)` pairs of a folded BatchNorm.
type Affine = Vec<(f32, f32)>;

/// The flattening projection with its input rows reordered from burn's `[channel][width]`
/// to the native `[width][channel]` layout.
fn projection(l: &Linear, channels: usize, width: usize) -> Result<Dense, NativeError> {
    let d = dense(l)?;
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

type Extracted = (Option<Affine>, Vec<NativeConv>, Option<Dense>);

fn extractor(e: &FeatureExtractor, cfg: &ExtractorConfig) -> Result<Extracted, NativeError> {
    let input_norm = match &e.input_norm {
        Some(bn) => Some(batch_norm(bn)?),
        None => None,
    };
    let convs = e
        .convs
        .iter()
        .enumerate()
        .map(|(i, c)| conv(c, e.norms.get(i)))
        .collect::<Result<_, _>>()?;
    let (channels, width) = cfg.conv_output();
    let project = match &e.project {
        Some(l) => Some(projection(l, channels, width)?),
        None => None,
    };
    Ok((input_norm, convs, project))
}

/// The LSTM cell's fused gate projection split into its input and recurrent parts.
fn lstm(l: &crate::cell::LstmCell) -> Result<(Dense, Dense), NativeError> {
    let gates = dense(&l.gates)?;
    let (input, hidden) = (l.input_size, l.hidden_size);
    let cols = gates.outputs;
    let (wx, wh) = gates.weight.split_at(input * cols);
    Ok((
        Dense::new(wx.to_vec(), Some(gates.bias.clone()), input, cols),
        Dense::new(wh.to_vec(), None, hidden, cols),
    ))
}

impl NativeModel {
    /// Freezes an ODE-LSTM (its running statistics and weights as they are now).
    pub fn from_ode_lstm(m: &OdeLstm) -> Result<Self, NativeError> {
        let (input_norm, convs, project) = extractor(&m.extractor, &m.config.extractor)?;
        let (lstm_input, lstm_recurrent) = lstm(&m.lstm)?;
        Ok(Self {
            num_beams: m.config.extractor.num_beams,
            input_norm,
            convs,
            project,
            lstm_input,
            lstm_recurrent,
            ode: Some(NativeOde {
                inner: dense(&m.ode.inner)?,
                outer: dense(&m.ode.outer)?,
                solver: m.config.solver,
                sub_steps: m.config.sub_steps,
            }),
            head: dense(&m.head)?,
            skip: match &m.skip {
                Some(l) => Some(dense(l)?),
                None => None,
            },
            bump: match &m.bump {
                Some(b) => Some(NativeBump {
                    shift: dense(&b.shift)?,
                    kappa: host(b.log_kappa.val())?[0].exp(),
                    alpha: host(b.log_alpha.val())?[0].exp(),
                    gamma: host(b.gamma.val())?[0],
                }),
                None => None,
            },
            anchor: match &m.anchor {
                Some(a) => Some((-host(a.val())?[0]).exp()),
                None => None,
            },
            in_channels: m.config.extractor.in_channels,
            simd: detect_simd(),
        })
    }

    /// Freezes a one-step LSTM baseline.
    pub fn from_lstm_baseline(m: &LstmBaseline) -> Result<Self, NativeError> {
        let (input_norm, convs, project) = extractor(&m.extractor, &m.config.extractor)?;
        let (lstm_input, lstm_recurrent) = lstm(&m.lstm)?;
        Ok(Self {
            num_beams: m.config.extractor.num_beams,
            input_norm,
            convs,
            project,
            lstm_input,
            lstm_recurrent,
            ode: None,
            head: dense(&m.head)?,
            skip: None,
            bump: None,
            anchor: None,
            in_channels: m.config.extractor.in_channels,
            simd: detect_simd(),
        })
    }
}

/// A burn model that can be frozen into a [`NativeModel`] for fast single-user inference
/// on the CPU (validation mode: BatchNorm running statistics, no dropout).
pub trait ToNative {
    /// A frozen copy of the model's weights and running statistics as they are now.
    fn native(&self) -> Result<NativeModel, NativeError>;
}

impl ToNative for OdeLstm {
    fn native(&self) -> Result<NativeModel, NativeError> {
        NativeModel::from_ode_lstm(self)
    }
}

impl ToNative for LstmBaseline {
    fn native(&self) -> Result<NativeModel, NativeError> {
        NativeModel::from_lstm_baseline(self)
    }
}

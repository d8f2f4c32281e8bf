//! Input normalisation and the convolutional feature extractor over the beam axis.
//!
//! Input `[batch, 2, pilots, beams]` (real and imaginary part of the received pilot on each
//! probed beam). As the authors built it: `BatchNorm2d(2)` on the input, then per layer a
//! `Conv2d` with kernel `(1, k)`, stride `(1, s)`, padding `(0, p)` (default 3, 3, 1: it never
//! mixes pilots), `BatchNorm2d`, ReLU; finally the mean over the beam axis gives one feature
//! vector per pilot, `[batch, pilots, features]`.
//!
//! Tracking (S = 11 beams): channels 2 -> 32 -> 64 (beam width 11 -> 4 -> 2).
//! Scanning (Q = 64 beams): channels 2 -> 64 -> 256 -> 256 (beam width 64 -> 22 -> 8 -> 3).
//!
//! The mean over the beam axis throws away where along the axis the peak is.
//! [`Pooling::Flatten`] keeps it: the last conv layer's `[channels, width]` map is
//! flattened and projected by a dense layer with ReLU to the feature vector.
//!
//! BatchNorm in burn 0.22 uses batch statistics (and updates its running mean/variance)
//! only when the input lives on an autodiff device *and* the layer's training flag is on;
//! after `Module::valid()` (or on a plain device) it uses the running statistics.
//! Running variance is updated with the biased batch variance (PyTorch uses the unbiased
//! one); with batches of 32 x 10 x beams elements the difference is negligible.

use crate::error::ConfigError;
use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, Linear, LinearConfig, PaddingConfig2d};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// How the conv layers' output becomes one feature vector per pilot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Pooling {
    /// Mean over the beam axis (the authors'): features = last conv channels.
    #[default]
    Mean,
    /// Flatten `[channels, width]` and project: Linear -> ReLU to `features`.
    Flatten {
        /// Size of the feature vector.
        features: usize,
    },
}

/// Configuration of the [`FeatureExtractor`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExtractorConfig {
    /// Number of probed beams in the input (S in tracking, Q in scanning).
    pub num_beams: usize,
    /// Input channels (2: real and imaginary part).
    pub in_channels: usize,
    /// Output channels of each conv layer; the last one is the feature size.
    pub conv_channels: Vec<usize>,
    /// Kernel width along the beam axis.
    pub kernel: usize,
    /// Stride along the beam axis.
    pub stride: usize,
    /// Zero padding on each side of the beam axis.
    pub padding: usize,
    /// Apply `BatchNorm2d(in_channels)` to the raw input.
    pub input_norm: bool,
    /// Apply `BatchNorm2d` after each conv layer.
    pub conv_norm: bool,
    /// BatchNorm epsilon.
    pub bn_epsilon: f64,
    /// BatchNorm momentum of the running statistics.
    pub bn_momentum: f64,
    /// Pooling over the beam axis (absent in older files: the mean).
    #[serde(default)]
    pub pooling: Pooling,
}

impl ExtractorConfig {
    /// Tracking preset: `num_beams` candidate beams (11 in the paper), channels 32, 64.
    pub fn tracking(num_beams: usize) -> Self {
        Self::with_channels(num_beams, vec![32, 64])
    }

    /// Scanning preset: `num_beams` codebook beams (64 in the paper), channels 64, 256, 256.
    pub fn scanning(num_beams: usize) -> Self {
        Self::with_channels(num_beams, vec![64, 256, 256])
    }

    /// Defaults (kernel 3, stride 3, padding 1, both norms, eps 1e-5, momentum 0.1) with
    /// the given conv channels.
    pub fn with_channels(num_beams: usize, conv_channels: Vec<usize>) -> Self {
        Self {
            num_beams,
            in_channels: 2,
            conv_channels,
            kernel: 3,
            stride: 3,
            padding: 1,
            input_norm: true,
            conv_norm: true,
            bn_epsilon: 1e-5,
            bn_momentum: 0.1,
            pooling: Pooling::Mean,
        }
    }

    /// Channels and beam width of the last conv layer's output (the input's when
    /// there is no conv layer).
    pub fn conv_output(&self) -> (usize, usize) {
        (
            *self.conv_channels.last().unwrap_or(&self.in_channels),
            *self.widths().last().unwrap_or(&self.num_beams),
        )
    }

    /// Size of the per-pilot feature vector: with [`Pooling::Mean`] the last conv's
    /// channels (or the input channels when there is no conv layer); with
    /// [`Pooling::Flatten`] its `features`.
    pub fn feature_size(&self) -> usize {
        match self.pooling {
            Pooling::Mean => self.conv_output().0,
            Pooling::Flatten { features } => features,
        }
    }

    /// Beam-axis width after each conv layer.
    pub fn widths(&self) -> Vec<usize> {
        let mut w = self.num_beams;
        self.conv_channels
            .iter()
            .map(|_| {
                w = (w + 2 * self.padding).saturating_sub(self.kernel) / self.stride + 1;
                w
            })
            .collect()
    }

    /// Checks the sizes; returns a description of the first problem found.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.num_beams == 0 || self.in_channels == 0 {
            return Err(ConfigError::NoBeamsOrChannels);
        }
        if self.kernel == 0 || self.stride == 0 {
            return Err(ConfigError::NoKernelOrStride);
        }
        if self.pooling == (Pooling::Flatten { features: 0 }) {
            return Err(ConfigError::NoPoolingFeatures);
        }
        if !(self.bn_epsilon.is_finite() && self.bn_epsilon > 0.0) {
            return Err(ConfigError::BnEpsilon(self.bn_epsilon));
        }
        if !(0.0..=1.0).contains(&self.bn_momentum) {
            return Err(ConfigError::BnMomentum(self.bn_momentum));
        }
        let mut w = self.num_beams;
        for (i, &c) in self.conv_channels.iter().enumerate() {
            if c == 0 {
                return Err(ConfigError::NoConvChannels(i));
            }
            if w + 2 * self.padding < self.kernel {
                return Err(ConfigError::KernelWiderThanBeams { layer: i, width: w });
            }
            w = (w + 2 * self.padding - self.kernel) / self.stride + 1;
        }
        Ok(())
    }

    /// Builds the extractor on `device`. Panics on an invalid configuration.
    pub fn init(&self, device: &Device) -> FeatureExtractor {
        if let Err(e) = self.validate() {
            panic!("invalid ExtractorConfig: {e}");
        }
        let bn = |n: usize| {
            BatchNormConfig::new(n)
                .with_epsilon(self.bn_epsilon)
                .with_momentum(self.bn_momentum)
                .init(device)
        };
        let mut convs = Vec::new();
        let mut norms = Vec::new();
        let mut c_in = self.in_channels;
        for &c_out in &self.conv_channels {
            convs.push(
                Conv2dConfig::new([c_in, c_out], [1, self.kernel])
                    .with_stride([1, self.stride])
                    .with_padding(PaddingConfig2d::Explicit(0, self.padding, 0, self.padding))
                    .init(device),
            );
            if self.conv_norm {
                norms.push(bn(c_out));
            }
            c_in = c_out;
        }
        let (c, w) = self.conv_output();
        FeatureExtractor {
            input_norm: self.input_norm.then(|| bn(self.in_channels)),
            convs,
            norms,
            project: match self.pooling {
                Pooling::Mean => None,
                Pooling::Flatten { features } => {
                    Some(LinearConfig::new(c * w, features).init(device))
                }
            },
            num_beams: self.num_beams,
        }
    }
}

/// Input normalisation + conv layers + pooling over the beam axis.
#[derive(Module, Debug)]
pub struct FeatureExtractor {
    /// BatchNorm on the raw input, if enabled.
    pub input_norm: Option<BatchNorm>,
    /// Conv layers, in order.
    pub convs: Vec<Conv2d>,
    /// BatchNorm after each conv layer (empty when disabled).
    pub norms: Vec<BatchNorm>,
    /// Projection of the flattened `[channels, width]` map ([`Pooling::Flatten`]);
    /// `None`: mean over the beam axis.
    pub project: Option<Linear>,
    /// Expected number of beams in the input.
    pub num_beams: usize,
}

impl FeatureExtractor {
    /// `pilots` `[batch, channels, pilots, beams]` -> features `[batch, pilots, features]`.
    pub fn forward(&self, pilots: Tensor<4>) -> Tensor<3> {
        let [_, _, _, beams] = pilots.dims();
        assert_eq!(
            beams, self.num_beams,
            "FeatureExtractor: input has {beams} beams, the model expects {}",
            self.num_beams
        );
        let mut x = match &self.input_norm {
            Some(bn) => bn.forward(pilots),
            None => pilots,
        };
        for (i, conv) in self.convs.iter().enumerate() {
            x = conv.forward(x);
            if let Some(bn) = self.norms.get(i) {
                x = bn.forward(x);
            }
            x = relu(x);
        }
        match &self.project {
            // [B, C, P, W] -> mean over W -> [B, C, P] -> [B, P, C]
            None => {
                let x: Tensor<3> = x.mean_dim(3).squeeze_dim(3);
                x.swap_dims(1, 2)
            }
            // [B, C, P, W] -> [B, P, C, W] -> [B, P, C * W] -> Linear -> ReLU
            Some(project) => {
                let [b, c, p, w] = x.dims();
                let x: Tensor<3> = x.swap_dims(1, 2).reshape([b, p, c * w]);
                relu(project.forward(x))
            }
        }
    }
}

//! Configuration of the feature extractor: input normalisation, the `(1, k)` convolutions
//! along the beam axis and the pooling (the layers are the burn module `FeatureExtractor`
//! and the native engine's; see those for what each setting does), with the bound of
//! every size it takes (the `MAX_*` constants of [`ExtractorConfig`]).

use crate::error::ConfigError;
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

/// Configuration of the `FeatureExtractor`.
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
    /// Most beams a model takes (`num_beams`; the paper's models take 11 and 64).
    pub const MAX_NUM_BEAMS: usize = 4096;
    /// Most input channels per beam (`in_channels`; the encodings use 2, 3 or 5).
    pub const MAX_IN_CHANNELS: usize = 16;
    /// Most convolution layers (`conv_channels.len()`; the presets have 2 or 3).
    pub const MAX_CONV_LAYERS: usize = 16;
    /// Most output channels of one convolution layer (`conv_channels[i]`; the presets
    /// use up to 256).
    pub const MAX_CONV_CHANNELS: usize = 4096;
    /// Largest kernel width, stride and padding (`kernel`, `stride`, `padding`; the
    /// presets use 3, 1..3 and 1).
    pub const MAX_KERNEL: usize = 64;
    /// Most features of flatten pooling (`pooling.features`; the presets use 64, 256).
    pub const MAX_POOLING_FEATURES: usize = 4096;
    /// Most values of one pilot's convolution maps, all layers together (channels x
    /// beam width; the scanning preset has 64 x 22 + 256 x 8 + 256 x 3). Bounds the
    /// work and the activations of each pilot.
    pub const MAX_CONV_MAP_VALUES: u64 = 1 << 20;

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

    /// Number of `f32` values the extractor's tensors hold in a weights file (its
    /// parameters and the BatchNorm running statistics), counted from the sizes
    /// without building it (saturating: a count beyond `u64` reads as `u64::MAX`).
    pub fn stored_values(&self) -> u64 {
        let n = |v: usize| v as u64;
        let bn = |c: usize| 4 * n(c); // gamma, beta, running mean and variance
        let mut total = if self.input_norm {
            bn(self.in_channels)
        } else {
            0
        };
        let (mut cin, mut win) = (n(self.in_channels), n(self.num_beams));
        for (&cout, &wout) in self.conv_channels.iter().zip(&self.widths()) {
            let weights = n(cout).saturating_mul(cin).saturating_mul(n(self.kernel));
            total = total.saturating_add(weights).saturating_add(n(cout));
            if self.conv_norm {
                total = total.saturating_add(bn(cout));
            }
            (cin, win) = (n(cout), n(wout));
        }
        if let Pooling::Flatten { features } = self.pooling {
            let w = cin.saturating_mul(win).saturating_mul(n(features));
            total = total.saturating_add(w).saturating_add(n(features));
        }
        total
    }

    /// Checks the sizes; returns a description of the first problem found. Every
    /// size is checked against its bound (the `MAX_*` constants) before any
    /// arithmetic on it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bound = |field: String, value: usize, max: usize| {
            if value > max {
                Err(ConfigError::TooLarge {
                    field,
                    value: value as u64,
                    max: max as u64,
                })
            } else {
                Ok(())
            }
        };
        bound("num_beams".into(), self.num_beams, Self::MAX_NUM_BEAMS)?;
        bound(
            "in_channels".into(),
            self.in_channels,
            Self::MAX_IN_CHANNELS,
        )?;
        bound(
            "conv_channels (layers)".into(),
            self.conv_channels.len(),
            Self::MAX_CONV_LAYERS,
        )?;
        for (i, &c) in self.conv_channels.iter().enumerate() {
            bound(format!("conv_channels[{i}]"), c, Self::MAX_CONV_CHANNELS)?;
        }
        bound("kernel".into(), self.kernel, Self::MAX_KERNEL)?;
        bound("stride".into(), self.stride, Self::MAX_KERNEL)?;
        bound("padding".into(), self.padding, Self::MAX_KERNEL)?;
        if let Pooling::Flatten { features } = self.pooling {
            bound(
                "pooling.features".into(),
                features,
                Self::MAX_POOLING_FEATURES,
            )?;
        }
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
        let map: u64 = (self.conv_channels.iter().zip(self.widths()))
            .map(|(&c, w)| c as u64 * w as u64)
            .sum();
        if map > Self::MAX_CONV_MAP_VALUES {
            return Err(ConfigError::TooLarge {
                field: "conv_channels x beam widths (values of one pilot's conv maps)".into(),
                value: map,
                max: Self::MAX_CONV_MAP_VALUES,
            });
        }
        Ok(())
    }
}

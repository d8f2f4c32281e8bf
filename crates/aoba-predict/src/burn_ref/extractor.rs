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

use crate::spec::{ExtractorConfig, Pooling};
use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, Linear, LinearConfig, PaddingConfig2d};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};

impl ExtractorConfig {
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

//! One-step LSTM baseline: the same feature extractor, an LSTM cell over the pilots, and one
//! output per period, held for every query instant of that period.
//!
//! (The authors' few-beam baseline used the scanning-size CNN 2 -> 64 -> 256 -> 256 with
//! hidden 256 even for S = 11; [`LstmBaselineConfig::tracking`] uses the tracking-size CNN
//! like the ODE-LSTM preset. Both are configurable.)

use crate::burn_ref::beam_model::{BeamModel, BeamModelConfig};
use crate::burn_ref::cell::{LstmCell, LstmCellConfig};
use crate::burn_ref::extractor::FeatureExtractor;
use crate::spec::LstmBaselineConfig;
use crate::spec::ModelSpec;
use burn::module::Module;
use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

impl BeamModelConfig for LstmBaselineConfig {
    type Model = LstmBaseline;

    fn init(&self, device: &Device) -> LstmBaseline {
        if let Err(e) = ModelSpec::validate(self) {
            panic!("invalid LstmBaselineConfig: {e}");
        }
        LstmBaseline {
            extractor: self.extractor.init(device),
            lstm: LstmCellConfig::new(self.extractor.feature_size(), self.hidden_size).init(device),
            dropout: DropoutConfig::new(self.dropout).init(),
            head: LinearConfig::new(self.hidden_size, self.extractor.num_beams).init(device),
            config: self.clone(),
        }
    }
}

/// One-step LSTM baseline.
#[derive(Module, Debug)]
pub struct LstmBaseline {
    /// Per-pilot feature extractor.
    pub extractor: FeatureExtractor,
    /// LSTM cell, one step per pilot.
    pub lstm: LstmCell,
    /// Dropout before the head.
    pub dropout: Dropout,
    /// Output layer, hidden -> beams.
    pub head: Linear,
    /// The configuration it was built from.
    #[module(skip)]
    pub config: LstmBaselineConfig,
}

impl LstmBaseline {
    /// One logit vector per period: pilots `[batch, 2, P, beams]` -> `[batch, P, beams]`.
    pub fn forward(&self, pilots: Tensor<4>) -> Tensor<3> {
        let feats = self.extractor.forward(pilots);
        let (hidden, _) = self.lstm.forward_sequence(feats);
        self.head
            .forward(crate::burn_ref::dropout::dropout(&self.dropout, hidden))
    }
}

impl BeamModel for LstmBaseline {
    type Config = LstmBaselineConfig;
    fn config(&self) -> &LstmBaselineConfig {
        &self.config
    }

    fn num_beams(&self) -> usize {
        self.config.extractor.num_beams
    }

    fn in_channels(&self) -> usize {
        self.config.extractor.in_channels
    }

    /// The per-period logits repeated over the `K` queries of each period.
    fn forward_queries(&self, pilots: Tensor<4>, offsets: Tensor<3>) -> Tensor<4> {
        let [b, p, k] = offsets.dims();
        let n = self.num_beams();
        let logits = self.forward(pilots); // [b, p, n]
        assert_eq!(
            logits.dims()[..2],
            [b, p],
            "LstmBaseline: pilots and offsets disagree"
        );
        logits.unsqueeze_dim::<4>(2).expand([b, p, k, n])
    }

    fn forward_last_period(&self, pilots: Tensor<4>, offsets: Tensor<2>) -> Tensor<3> {
        let [b, k] = offsets.dims();
        let n = self.num_beams();
        let feats = self.extractor.forward(pilots);
        let (_, last) = self.lstm.forward_sequence(feats);
        let logits = self.head.forward(crate::burn_ref::dropout::dropout(
            &self.dropout,
            last.hidden,
        )); // [b, n]
        logits.unsqueeze_dim::<3>(1).expand([b, k, n])
    }
}

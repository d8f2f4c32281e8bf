//! Training hyper-parameters: Adam's settings, the schedule, gradient clipping, the seed
//! and early stopping.

use super::schedule::{EarlyStopConfig, PlateauConfig};
use serde::{Deserialize, Serialize};

/// Gradient clipping, applied by burn to each parameter tensor separately.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum GradClip {
    /// No clipping.
    None,
    /// Clamp every gradient component to `[-v, v]`.
    Value(f32),
    /// Rescale each parameter tensor's gradient to L2 norm at most `v` (per tensor, not global).
    PerTensorNorm(f32),
}

/// Which implementation computes the training steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrainEngine {
    /// burn's autodiff on the model's device (the reference, and the GPU path; needs
    /// the `burn` cargo feature).
    Burn,
    /// The native CPU engine: hand-written forward and backward passes on `f32`
    /// arrays, rayon threads over fixed chunks of the batch.
    #[default]
    Native,
}

impl TrainEngine {
    /// The engine of files written before the engine was recorded: burn.
    fn of_older_files() -> Self {
        Self::Burn
    }
}

impl std::fmt::Display for TrainEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Burn => "burn",
            Self::Native => "native",
        })
    }
}

impl std::str::FromStr for TrainEngine {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "burn" => Ok(Self::Burn),
            "native" => Ok(Self::Native),
            other => Err(format!(
                "unknown engine `{other}` (expected `native` or `burn`)"
            )),
        }
    }
}

/// The arithmetic of the native engine's matrix products in training steps (weights,
/// gradients and Adam's state are FP32 either way; evaluation takes FP32 products).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrainPrecision {
    /// FP32 operands and sums (the `gemm` crate's kernels).
    #[default]
    Fp32,
    /// Operands rounded to bf16 (to nearest even), products summed in FP32 by
    /// AVX512_BF16's `vdpbf16ps`: the forward and backward products of the convolutions,
    /// the projection, the LSTM, the ODE and the head. Native engine only, on a CPU with
    /// AVX512_BF16 (refused elsewhere, never emulated).
    Bf16,
}

impl std::fmt::Display for TrainPrecision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Fp32 => "fp32",
            Self::Bf16 => "bf16",
        })
    }
}

impl std::str::FromStr for TrainPrecision {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "fp32" => Ok(Self::Fp32),
            "bf16" => Ok(Self::Bf16),
            other => Err(format!(
                "unknown precision `{other}` (expected `fp32` or `bf16`)"
            )),
        }
    }
}

/// Training hyper-parameters (defaults: the authors' values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Total number of epochs of the run (a resumed run continues up to this).
    pub epochs: usize,
    /// Initial learning rate (3e-5).
    pub lr: f64,
    /// Adam beta 1 (0.9).
    pub beta1: f32,
    /// Adam beta 2 (0.999).
    pub beta2: f32,
    /// Adam epsilon (1e-8, PyTorch's default).
    pub adam_epsilon: f32,
    /// Learning-rate schedule.
    pub plateau: PlateauConfig,
    /// Gradient clipping (default: per-tensor L2 norm 1.0).
    pub grad_clip: GradClip,
    /// Seed of every random draw of the run.
    pub seed: u64,
    /// Early stopping (default: none, the authors ran a fixed number of epochs).
    #[serde(default)]
    pub early_stop: Option<EarlyStopConfig>,
    /// The engine that computes the steps (absent in older files: burn). A finished
    /// run is reused whichever engine asks for it; an unfinished one resumes only on
    /// the engine that started it.
    #[serde(default = "TrainEngine::of_older_files")]
    pub engine: TrainEngine,
    /// The native engine's products in training steps (absent in older files: FP32).
    /// Part of the run's settings: a checkpoint resumes only at its own precision.
    #[serde(default)]
    pub precision: TrainPrecision,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            epochs: 60,
            lr: 3e-5,
            beta1: 0.9,
            beta2: 0.999,
            adam_epsilon: 1e-8,
            plateau: PlateauConfig::default(),
            grad_clip: GradClip::PerTensorNorm(1.0),
            seed: 0,
            early_stop: None,
            engine: TrainEngine::Native,
            precision: TrainPrecision::Fp32,
        }
    }
}

impl TrainConfig {
    /// Checks that this build and CPU can train at [`TrainConfig::precision`]: BF16 is a
    /// native-engine option and needs AVX512_BF16.
    pub fn check_precision(&self) -> Result<(), super::TrainError> {
        if self.precision == TrainPrecision::Fp32 {
            return Ok(());
        }
        if self.engine != TrainEngine::Native {
            return Err(super::TrainError::PrecisionEngine {
                precision: self.precision,
                engine: self.engine,
            });
        }
        if !crate::engine::bf16_supported() {
            return Err(crate::error::NativeError::Bf16Unsupported.into());
        }
        Ok(())
    }

    /// The native engine's Adam with these settings and the gradient clipping.
    pub(crate) fn native_adam(&self) -> crate::engine::AdamSettings {
        use crate::engine::Clip;
        crate::engine::AdamSettings {
            beta1: self.beta1,
            beta2: self.beta2,
            eps: self.adam_epsilon,
            clip: match self.grad_clip {
                GradClip::None => Clip::None,
                GradClip::Value(v) => Clip::Value(v),
                GradClip::PerTensorNorm(v) => Clip::Norm(v),
            },
        }
    }
}

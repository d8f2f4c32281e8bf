//! Native inference: a trained network frozen into plain `f32` arrays
//! ([`NativeModel`]), predicting for one user or for a batch of users on the CPU (the
//! forward pass is `forward.rs`; a user's answer in a batch is bit for bit its own).
//!
//! burn runs every tensor op through its dispatch layer, which costs microseconds per op;
//! predicting 99 instants of one user takes about a thousand such ops, so per-op overhead,
//! not arithmetic, dominates burn's single-user predictor. [`NativeModel`] computes the
//! same function (validation mode: BatchNorm with running statistics folded into the
//! convolutions, no dropout) with no allocation per op and vectorised dense layers
//! (AVX-512 or AVX2 with FMA when the CPU has them, detected at run time). Its
//! probabilities agree with burn's within 2e-5 (`tests/native.rs` checks every preset,
//! solver and SIMD path). Build one with [`crate::Network::native`].
//!
//! A batch ([`UserPredictor::predict_batch`]) runs the users that share the number of
//! pilots and the offsets through one forward pass, whose dense products load each
//! weight once for several users (`kernels_many.rs`) instead of once per user.

use super::kernels::{Dense, AVX2, AVX512, PORTABLE};
use crate::error::PredictError;
use crate::prediction::{check_request, Prediction, UserPredictor, WindowRequest};
use crate::spec::OdeSolver;
use std::collections::HashMap;

/// A convolution along the beam axis (kernel `(1, k)`), with the BatchNorm that follows it
/// folded into its weights, as a dense layer over the flattened `[channel][tap]` patch.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NativeConv {
    /// Patch `[in_channels * kernel]` to `[out_channels]`.
    pub dense: Dense,
    /// Input channels.
    pub in_channels: usize,
    /// Kernel width.
    pub kernel: usize,
    /// Stride.
    pub stride: usize,
    /// Zero padding on each side.
    pub padding: usize,
}

/// The bump head, frozen.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NativeBump {
    /// ODE state to displacement.
    pub shift: Dense,
    /// `exp(log_kappa)`.
    pub kappa: f32,
    /// `exp(log_alpha)`.
    pub alpha: f32,
    /// Weight of the constant-velocity term.
    pub gamma: f32,
}

/// The neural ODE part: `f(s) = outer(tanh(inner(s)))`, its solver and sub-steps.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NativeOde {
    /// First layer of `f`.
    pub inner: Dense,
    /// Second layer of `f`.
    pub outer: Dense,
    /// Fixed-step solver.
    pub solver: OdeSolver,
    /// Solver steps per query interval.
    pub sub_steps: usize,
}

/// A trained model frozen into plain `f32` arrays, predicting for one user at a time on
/// the CPU: the same function as the burn model in validation mode (BatchNorm running
/// statistics folded into the convolutions, no dropout), without burn's per-op overhead
/// and with vectorised dense layers (AVX-512 or AVX2 with FMA when the CPU has them).
/// Its probabilities agree with burn's within 2e-5. Build one with
/// `ToNative::native`.
#[derive(Clone, Debug, PartialEq)]
pub struct NativeModel {
    /// Number of probed beams (input width and output classes).
    pub(crate) num_beams: usize,
    /// Per input channel `(scale, shift)` of the input BatchNorm, if any.
    pub(crate) input_norm: Option<Vec<(f32, f32)>>,
    /// Convolutions (BatchNorm folded), each followed by ReLU.
    pub(crate) convs: Vec<NativeConv>,
    /// Projection of the flattened last conv map `[width][channel]` (then ReLU);
    /// `None`: mean over the beam axis.
    pub(crate) project: Option<Dense>,
    /// Dense map from the last pilot's raw input `[channel][beam]` to the logits.
    pub(crate) skip: Option<Dense>,
    /// The bump head.
    pub(crate) bump: Option<NativeBump>,
    /// `1 / tau0` of the anchor gate `1 - exp(-t / tau0)` on the learned logits.
    pub(crate) anchor: Option<f32>,
    /// LSTM input projection `[features][4 hidden]` with the gate bias.
    pub(crate) lstm_input: Dense,
    /// LSTM recurrent projection `[hidden][4 hidden]` (zero bias).
    pub(crate) lstm_recurrent: Dense,
    /// The ODE (ODE-LSTM), or `None` (one-step LSTM: one output held over the period).
    pub(crate) ode: Option<NativeOde>,
    /// Output layer, hidden to beams.
    pub(crate) head: Dense,
    pub(super) in_channels: usize,
    pub(super) simd: Simd,
}

impl UserPredictor for NativeModel {
    fn num_beams(&self) -> usize {
        NativeModel::num_beams(self)
    }

    fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, PredictError> {
        NativeModel::predict(self, pilots, num_pilots, offsets)
    }

    fn predict_batch(
        &self,
        requests: &[WindowRequest<'_>],
    ) -> Vec<Result<Prediction, PredictError>> {
        self.predict_many(requests)
    }
}

/// Instruction set of the forward pass, chosen once from what the CPU reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Simd {
    /// Whatever the compilation target guarantees (SSE2 on x86-64), no FMA.
    Portable,
    /// AVX2 and FMA.
    Avx2,
    /// AVX-512F (with AVX2 and FMA).
    Avx512,
}

impl NativeModel {
    /// Number of probed beams the model expects.
    pub fn num_beams(&self) -> usize {
        self.num_beams
    }

    /// Input channels per beam.
    pub fn in_channels(&self) -> usize {
        self.in_channels
    }

    /// Hidden (LSTM and ODE state) size.
    pub fn hidden_size(&self) -> usize {
        self.lstm_recurrent.inputs
    }

    /// The instruction set the forward pass runs with (decided at construction).
    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// Runs the forward pass with `simd` instead, if the CPU has it (else unchanged), e.g.
    /// to compare the paths. Returns whether it switched.
    pub fn set_simd(&mut self, simd: Simd) -> bool {
        if simd <= detect_simd() {
            self.simd = simd;
            true
        } else {
            false
        }
    }

    /// The same model on the portable (no SIMD beyond the target's, no FMA) path.
    pub fn portable(mut self) -> Self {
        self.simd = Simd::Portable;
        self
    }

    /// Predicts at `offsets` (increasing, fractions of the period) after the last pilot of
    /// one user's window `pilots`, `[2, P, beams]` row-major: the same contract as
    /// `crate::SingleUserPredictor::predict`.
    pub fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, PredictError> {
        self.check(pilots, num_pilots, offsets)?;
        let probs = self.probabilities(&[pilots], num_pilots, offsets);
        self.answer(offsets, probs)
    }

    /// [`UserPredictor::predict_batch`]: each request checked as [`NativeModel::predict`]
    /// checks it, the valid ones grouped by their number of pilots and offsets (to the
    /// bit) and each group run through one forward pass, in passes of at most
    /// [`MAX_USERS_PER_PASS`] users (fewer where a user's pass is large).
    fn predict_many(
        &self,
        requests: &[WindowRequest<'_>],
    ) -> Vec<Result<Prediction, PredictError>> {
        let mut answers: Vec<Result<Prediction, PredictError>> = requests
            .iter()
            .map(|r| {
                // A valid request's placeholder, replaced by its pass's answer below.
                self.check(r.pilots, r.num_pilots, r.offsets)
                    .map(|()| Prediction::from_probabilities(&[], Vec::new(), self.num_beams))
            })
            .collect();
        // Valid requests by (number of pilots, offsets' bits), in the order of their first
        // request: offsets equal but for the sign of a zero may step the ODE to other bits.
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut group_of: HashMap<(usize, Vec<u32>), usize> = HashMap::new();
        for (i, r) in requests.iter().enumerate() {
            if answers[i].is_ok() {
                let key = (
                    r.num_pilots,
                    r.offsets.iter().map(|o| o.to_bits()).collect(),
                );
                let g = *group_of.entry(key).or_insert_with(|| {
                    groups.push(Vec::new());
                    groups.len() - 1
                });
                groups[g].push(i);
            }
        }
        for group in groups {
            let first = &requests[group[0]];
            let (num_pilots, offsets) = (first.num_pilots, first.offsets);
            let per_pass = (PASS_VALUES / self.values_per_user(num_pilots, offsets.len()).max(1))
                .clamp(1, MAX_USERS_PER_PASS);
            for pass in group.chunks(per_pass) {
                let windows: Vec<&[f32]> = pass.iter().map(|&i| requests[i].pilots).collect();
                let probs = self.probabilities(&windows, num_pilots, offsets);
                let each = offsets.len() * self.num_beams;
                for (&i, p) in pass.iter().zip(probs.chunks_exact(each)) {
                    answers[i] = self.answer(offsets, p.to_vec());
                }
            }
        }
        answers
    }

    /// The request checks of [`NativeModel::predict`].
    fn check(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<(), PredictError> {
        check_request(
            self.num_beams,
            self.in_channels(),
            pilots,
            num_pilots,
            offsets,
        )
    }

    /// One user's answer from its probabilities `[K][beams]`.
    fn answer(&self, offsets: &[f32], probs: Vec<f32>) -> Result<Prediction, PredictError> {
        if probs.iter().any(|p| !p.is_finite()) {
            return Err(PredictError::NonFiniteOutput);
        }
        Ok(Prediction::from_probabilities(
            offsets,
            probs,
            self.num_beams,
        ))
    }

    /// Probabilities `[user][K][beams]` of the users' checked `windows`.
    fn probabilities(&self, windows: &[&[f32]], num_pilots: usize, offsets: &[f32]) -> Vec<f32> {
        // SAFETY: `simd` is never above what `detect_simd` found on this CPU
        // (construction and `set_simd` check it).
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            Simd::Avx512 => return unsafe { self.forward_avx512(windows, num_pilots, offsets) },
            Simd::Avx2 => return unsafe { self.forward_avx2(windows, num_pilots, offsets) },
            Simd::Portable => {}
        }
        self.forward::<PORTABLE>(windows, num_pilots, offsets)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn forward_avx2(
        &self,
        windows: &[&[f32]],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Vec<f32> {
        self.forward::<AVX2>(windows, num_pilots, offsets)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    unsafe fn forward_avx512(
        &self,
        windows: &[&[f32]],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Vec<f32> {
        self.forward::<AVX512>(windows, num_pilots, offsets)
    }
}

/// Most users in one forward pass of [`UserPredictor::predict_batch`].
const MAX_USERS_PER_PASS: usize = 64;
/// Most values a pass of [`UserPredictor::predict_batch`] holds at its widest (about
/// `values_per_user` per user): 16 MiB of `f32`.
const PASS_VALUES: usize = 1 << 22;

/// The best instruction set of this CPU that the forward pass has a path for.
pub fn detect_simd() -> Simd {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx2") && has!("fma") {
            return if has!("avx512f") {
                Simd::Avx512
            } else {
                Simd::Avx2
            };
        }
    }
    Simd::Portable
}

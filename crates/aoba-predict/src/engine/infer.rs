//! Native single-user inference: a trained network frozen into plain `f32` arrays
//! ([`NativeModel`]), with a forward pass written for one user on the CPU.
//!
//! burn runs every tensor op through its dispatch layer, which costs microseconds per op;
//! predicting 99 instants of one user takes about a thousand such ops, so per-op overhead,
//! not arithmetic, dominates burn's single-user predictor. [`NativeModel`] computes the
//! same function (validation mode: BatchNorm with running statistics folded into the
//! convolutions, no dropout) with no allocation per op and vectorised dense layers
//! (AVX-512 or AVX2 with FMA when the CPU has them, detected at run time). Its
//! probabilities agree with burn's within 2e-5 (`tests/native.rs` checks every preset,
//! solver and SIMD path). Build one with [`crate::Network::native`].

use super::kernels::{sigmoid, softmax, tanh, tanh_all, Dense, AVX2, AVX512, PORTABLE};
use crate::error::PredictError;
use crate::prediction::{check_request, Prediction, UserPredictor};
use crate::spec::OdeSolver;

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
        check_request(
            self.num_beams,
            self.in_channels(),
            pilots,
            num_pilots,
            offsets,
        )?;
        let probs = self.probabilities(pilots, num_pilots, offsets);
        if probs.iter().any(|p| !p.is_finite()) {
            return Err(PredictError::NonFiniteOutput);
        }
        Ok(Prediction::from_probabilities(
            offsets,
            probs,
            self.num_beams,
        ))
    }

    fn probabilities(&self, pilots: &[f32], num_pilots: usize, offsets: &[f32]) -> Vec<f32> {
        // SAFETY: `simd` is never above what `detect_simd` found on this CPU
        // (construction and `set_simd` check it).
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            Simd::Avx512 => return unsafe { self.forward_avx512(pilots, num_pilots, offsets) },
            Simd::Avx2 => return unsafe { self.forward_avx2(pilots, num_pilots, offsets) },
            Simd::Portable => {}
        }
        self.forward::<PORTABLE>(pilots, num_pilots, offsets)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn forward_avx2(&self, pilots: &[f32], num_pilots: usize, offsets: &[f32]) -> Vec<f32> {
        self.forward::<AVX2>(pilots, num_pilots, offsets)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    unsafe fn forward_avx512(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Vec<f32> {
        self.forward::<AVX512>(pilots, num_pilots, offsets)
    }

    /// Probabilities `[K][beams]` at the offsets.
    #[inline(always)]
    fn forward<const ISA: u8>(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Vec<f32> {
        let n = self.num_beams;
        let h = self.hidden_size();
        let mut hidden = vec![0.0f32; h];
        let mut cell = vec![0.0f32; h];
        let mut gates = vec![0.0f32; 4 * h];
        // Layer by layer over all pilots, so that each layer's weights are read from
        // memory once and then stay in cache for the other pilots.
        let feats = self.features::<ISA>(pilots, num_pilots);
        let f = self.lstm_input.inputs;
        let mut zx = vec![0.0f32; num_pilots * 4 * h];
        for (x, z) in feats.chunks_exact(f).zip(zx.chunks_exact_mut(4 * h)) {
            self.lstm_input.forward::<ISA>(x, z);
        }
        for (p, z) in zx.chunks_exact(4 * h).enumerate() {
            gates.copy_from_slice(z);
            if p > 0 {
                self.lstm_recurrent.accumulate::<ISA>(&hidden, &mut gates);
            }
            for j in 0..h {
                let i = sigmoid(gates[j]);
                let f = sigmoid(gates[h + j]);
                let g = tanh(gates[2 * h + j]);
                let o = sigmoid(gates[3 * h + j]);
                cell[j] = f * cell[j] + i * g;
                hidden[j] = o * tanh(cell[j]);
            }
        }
        let mut out = vec![0.0f32; offsets.len() * n];
        // The skip's logits of the last pilot, added to every query's head output.
        let mut prior = vec![0.0f32; n];
        let last = num_pilots - 1;
        // Channel `c` of the last pilot, `[beams]`.
        let channel = |c: usize| &pilots[(c * num_pilots + last) * n..][..n];
        if let Some(skip) = &self.skip {
            let x: Vec<f32> = (0..self.in_channels).flat_map(channel).copied().collect();
            skip.forward::<ISA>(&x, &mut prior);
        }
        // The bump's displacement at the pilot instant, subtracted at every query.
        let at_pilot = self.bump.as_ref().map_or(0.0, |b| {
            let mut d = [0.0f32];
            b.shift.forward::<ISA>(&hidden, &mut d);
            d[0]
        });
        let head = |hidden: &[f32], t: f32, row: &mut [f32]| {
            self.head.forward::<ISA>(hidden, row);
            for (r, &b) in row.iter_mut().zip(&prior) {
                *r += b;
            }
            if let Some(inv_tau0) = self.anchor {
                let g = 1.0 - (-(t * inv_tau0)).exp();
                for r in row.iter_mut() {
                    *r *= g;
                }
            }
            if let Some(b) = &self.bump {
                use crate::spec::bump::{
                    DRIFT_CHANNEL, DRIFT_GAIN, PEAK_CHANNEL, POSITION_CHANNEL,
                };
                let mut delta = [0.0f32];
                b.shift.forward::<ISA>(hidden, &mut delta);
                let velocity = channel(DRIFT_CHANNEL)[0] * (b.gamma / DRIFT_GAIN);
                let centre = channel(PEAK_CHANNEL)[0] + t * velocity + (delta[0] - at_pilot);
                for (r, &pos) in row.iter_mut().zip(channel(POSITION_CHANNEL)) {
                    let d = pos - centre;
                    *r -= b.alpha * (1.0 + b.kappa * d * d).ln();
                }
            }
            softmax(row);
        };
        match &self.ode {
            None => {
                let (first, rest) = out.split_at_mut(n);
                head(&hidden, 0.0, first);
                for row in rest.chunks_exact_mut(n) {
                    row.copy_from_slice(first);
                }
            }
            Some(ode) => {
                let mut work = OdeWork::new(h, ode.inner.outputs);
                let mut prev = 0.0f32;
                for (&t, row) in offsets.iter().zip(out.chunks_exact_mut(n)) {
                    let dt = t - prev;
                    prev = t;
                    let step = if ode.sub_steps == 1 {
                        dt
                    } else {
                        dt / ode.sub_steps as f32
                    };
                    for _ in 0..ode.sub_steps {
                        ode.step::<ISA>(&mut hidden, step, &mut work);
                    }
                    head(&hidden, t, row);
                }
            }
        }
        out
    }

    /// The extractor's feature vectors of all pilots, `[pilot][feature]`.
    #[inline(always)]
    fn features<const ISA: u8>(&self, pilots: &[f32], num_pilots: usize) -> Vec<f32> {
        let n = self.num_beams;
        let channels = pilots.len() / (num_pilots * n);
        // Per pilot, [beam][channel], normalised.
        let mut xs: Vec<Vec<f32>> = (0..num_pilots)
            .map(|p| {
                let mut x = vec![0.0f32; n * channels];
                for c in 0..channels {
                    let row = &pilots[(c * num_pilots + p) * n..][..n];
                    let (scale, shift) = self.input_norm.as_ref().map_or((1.0, 0.0), |s| s[c]);
                    for (w, &v) in row.iter().enumerate() {
                        x[w * channels + c] = v * scale + shift;
                    }
                }
                x
            })
            .collect();
        let mut width = n;
        for conv in &self.convs {
            let mut out_width = width;
            for x in xs.iter_mut() {
                let (y, w) = conv.forward::<ISA>(x, width);
                *x = y;
                out_width = w;
            }
            width = out_width;
        }
        let f = self.lstm_input.inputs;
        let mut out = vec![0.0f32; num_pilots * f];
        if let Some(project) = &self.project {
            // Each pilot's flattened [width][channel] map through the projection, ReLU.
            for (x, o) in xs.iter().zip(out.chunks_exact_mut(f)) {
                project.forward::<ISA>(x, o);
                for v in o.iter_mut() {
                    *v = super::kernels::relu(*v);
                }
            }
            return out;
        }
        // Mean over the beam axis of each pilot's [width][features].
        for (x, o) in xs.iter().zip(out.chunks_exact_mut(f)) {
            for pos in x.chunks_exact(f) {
                for (oj, &v) in o.iter_mut().zip(pos) {
                    *oj += v;
                }
            }
            for oj in o.iter_mut() {
                *oj /= width as f32;
            }
        }
        out
    }
}

impl NativeConv {
    /// Input `[width][in_channels]`; returns `[out_width][out_channels]` after ReLU.
    #[inline(always)]
    fn forward<const ISA: u8>(&self, x: &[f32], width: usize) -> (Vec<f32>, usize) {
        let (cin, k) = (self.in_channels, self.kernel);
        let out_w = (width + 2 * self.padding - k) / self.stride + 1;
        let cout = self.dense.outputs;
        let mut patch = vec![0.0f32; cin * k];
        let mut y = vec![0.0f32; out_w * cout];
        for (j, yj) in y.chunks_exact_mut(cout).enumerate() {
            patch.fill(0.0);
            for tap in 0..k {
                let pos = (j * self.stride + tap) as isize - self.padding as isize;
                if pos < 0 || pos as usize >= width {
                    continue;
                }
                let pos = pos as usize;
                for c in 0..cin {
                    patch[c * k + tap] = x[pos * cin + c];
                }
            }
            self.dense.forward::<ISA>(&patch, yj);
            for v in yj.iter_mut() {
                *v = super::kernels::relu(*v);
            }
        }
        (y, out_w)
    }
}

/// Scratch space of the ODE solver.
struct OdeWork {
    inner: Vec<f32>,
    k: [Vec<f32>; 4],
    probe: Vec<f32>,
}

impl OdeWork {
    fn new(state: usize, inner: usize) -> Self {
        Self {
            inner: vec![0.0; inner],
            k: std::array::from_fn(|_| vec![0.0; state]),
            probe: vec![0.0; state],
        }
    }
}

impl NativeOde {
    /// `out = f(s)`.
    #[inline(always)]
    fn eval<const ISA: u8>(&self, s: &[f32], inner: &mut [f32], out: &mut [f32]) {
        self.inner.forward::<ISA>(s, inner);
        tanh_all(inner);
        self.outer.forward::<ISA>(inner, out);
    }

    /// One solver step of size `h`, in place.
    #[inline(always)]
    fn step<const ISA: u8>(&self, s: &mut [f32], h: f32, w: &mut OdeWork) {
        let [k1, k2, k3, k4] = &mut w.k;
        match self.solver {
            OdeSolver::Euler => {
                self.eval::<ISA>(s, &mut w.inner, k1);
                for (x, &d) in s.iter_mut().zip(k1.iter()) {
                    *x += d * h;
                }
            }
            OdeSolver::Heun => {
                self.eval::<ISA>(s, &mut w.inner, k1);
                for ((p, &x), &d) in w.probe.iter_mut().zip(s.iter()).zip(k1.iter()) {
                    *p = x + d * h;
                }
                self.eval::<ISA>(&w.probe, &mut w.inner, k2);
                let half = h * 0.5;
                for ((x, &a), &b) in s.iter_mut().zip(k1.iter()).zip(k2.iter()) {
                    *x += (a + b) * half;
                }
            }
            OdeSolver::Rk4 => {
                let half = h * 0.5;
                self.eval::<ISA>(s, &mut w.inner, k1);
                for ((p, &x), &d) in w.probe.iter_mut().zip(s.iter()).zip(k1.iter()) {
                    *p = x + d * half;
                }
                self.eval::<ISA>(&w.probe, &mut w.inner, k2);
                for ((p, &x), &d) in w.probe.iter_mut().zip(s.iter()).zip(k2.iter()) {
                    *p = x + d * half;
                }
                self.eval::<ISA>(&w.probe, &mut w.inner, k3);
                for ((p, &x), &d) in w.probe.iter_mut().zip(s.iter()).zip(k3.iter()) {
                    *p = x + d * h;
                }
                self.eval::<ISA>(&w.probe, &mut w.inner, k4);
                let sixth = h / 6.0;
                for (j, x) in s.iter_mut().enumerate() {
                    *x += (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) * sixth;
                }
            }
        }
    }
}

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

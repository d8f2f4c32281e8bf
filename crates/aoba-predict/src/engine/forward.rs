//! The native forward pass, one code path for one user or many: the windows of a batch
//! of users that share the number of pilots and the query offsets go through the model
//! together, every dense product taken for all of them at once
//! (`Dense::forward_many`, each row bit for bit its single-user product) and
//! everything else (convolution patches, LSTM cells, skip, bump, anchor, solver steps,
//! softmax) element by element per user. A user's probabilities therefore never depend
//! on who shares its batch: [`NativeModel::predict`] is this pass for a batch of one.

use super::kernels::{relu, sigmoid, softmax, tanh, tanh_all};
use super::{NativeConv, NativeModel, NativeOde};
use crate::spec::OdeSolver;

/// Most values of the patch matrix a convolution builds at once (its rows are taken in
/// chunks of at most this many values, at least one row).
const PATCH_VALUES: usize = 1 << 16;

/// What the head reads besides the states: the users' windows, the skip's
/// logits and the bump's displacement at the pilot, and the query count K.
struct HeadInputs<'a> {
    windows: &'a [&'a [f32]],
    num_pilots: usize,
    prior: &'a [f32],
    at_pilot: &'a [f32],
    queries: usize,
}

/// The head's work arrays: every user's logits, and the bump's displacement.
struct HeadScratch {
    logits: Vec<f32>,
    delta: Vec<f32>,
}

impl NativeModel {
    /// Probabilities `[user][K][beams]` at `offsets` for the users' `windows` (each
    /// `[channels, P, beams]`, checked by `check_request`).
    #[inline(always)]
    pub(super) fn forward<const ISA: u8>(
        &self,
        windows: &[&[f32]],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Vec<f32> {
        let users = windows.len();
        let n = self.num_beams;
        let h = self.hidden_size();
        let k = offsets.len();
        let (mut hidden, prior) = self.encode::<ISA>(windows, num_pilots);
        // The bump's displacement at the pilot instant, subtracted at every query.
        let mut at_pilot = vec![0.0f32; users];
        if let Some(b) = &self.bump {
            b.shift.forward_many::<ISA>(&hidden, &mut at_pilot);
        }
        let mut out = vec![0.0f32; users * k * n];
        let mut scratch = HeadScratch {
            logits: vec![0.0f32; users * n],
            delta: vec![0.0f32; users],
        };
        let at = HeadInputs {
            windows,
            num_pilots,
            prior: &prior,
            at_pilot: &at_pilot,
            queries: k,
        };
        // Every user's probabilities at a query come from `head_all`: a method,
        // not a closure, so that it is compiled with this function's CPU features
        // (a closure is not, and its `mul_add`s were calls to `fmaf`).
        match &self.ode {
            None => {
                // One output, held over the period.
                self.head_all::<ISA>(&at, &mut scratch, &hidden, 0.0, 0, &mut out);
                for user in out.chunks_exact_mut(k * n) {
                    let (first, rest) = user.split_at_mut(n);
                    for row in rest.chunks_exact_mut(n) {
                        row.copy_from_slice(first);
                    }
                }
            }
            Some(ode) => {
                let mut work = OdeWork::new(users, h, ode.inner.outputs);
                let mut prev = 0.0f32;
                for (q, &t) in offsets.iter().enumerate() {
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
                    self.head_all::<ISA>(&at, &mut scratch, &hidden, t, q, &mut out);
                }
            }
        }
        out
    }

    /// The probabilities of every user at query `q` (offset `t`) from the
    /// states `hidden`, into `out` `[user][K][beams]`.
    #[inline(always)]
    fn head_all<const ISA: u8>(
        &self,
        at: &HeadInputs<'_>,
        scratch: &mut HeadScratch,
        hidden: &[f32],
        t: f32,
        q: usize,
        out: &mut [f32],
    ) {
        let n = self.num_beams;
        let (k, last) = (at.queries, at.num_pilots - 1);
        // Channel `c` of user `u`'s last pilot, `[beams]`.
        let channel = |u: usize, c: usize| &at.windows[u][(c * at.num_pilots + last) * n..][..n];
        let HeadScratch { logits, delta } = scratch;
        self.head.forward_many::<ISA>(hidden, logits);
        if let Some(b) = &self.bump {
            b.shift.forward_many::<ISA>(hidden, delta);
        }
        for (u, row) in logits.chunks_exact_mut(n).enumerate() {
            for (r, &b) in row.iter_mut().zip(&at.prior[u * n..][..n]) {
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
                let velocity = channel(u, DRIFT_CHANNEL)[0] * (b.gamma / DRIFT_GAIN);
                let centre =
                    channel(u, PEAK_CHANNEL)[0] + t * velocity + (delta[u] - at.at_pilot[u]);
                for (r, &pos) in row.iter_mut().zip(channel(u, POSITION_CHANNEL)) {
                    let d = pos - centre;
                    *r -= b.alpha * (1.0 + b.kappa * d * d).ln();
                }
            }
            softmax(row);
            out[(u * k + q) * n..][..n].copy_from_slice(row);
        }
    }

    /// The LSTM's last hidden state `[user][hidden]` after all pilots, and the skip's
    /// logits of each user's last pilot `[user][beams]` (zeros without a skip).
    #[inline(always)]
    fn encode<const ISA: u8>(&self, windows: &[&[f32]], num_pilots: usize) -> (Vec<f32>, Vec<f32>) {
        let users = windows.len();
        let (n, h) = (self.num_beams, self.hidden_size());
        // Layer by layer over all pilots, so that each layer's weights are read from
        // memory once for all users and pilots.
        let feats = self.features::<ISA>(windows, num_pilots);
        // [user][pilot][4 hidden]
        let mut zx = vec![0.0f32; users * num_pilots * 4 * h];
        self.lstm_input.forward_many::<ISA>(&feats, &mut zx);
        let mut hidden = vec![0.0f32; users * h];
        let mut cell = vec![0.0f32; users * h];
        let mut gates = vec![0.0f32; users * 4 * h];
        for p in 0..num_pilots {
            for (u, g) in gates.chunks_exact_mut(4 * h).enumerate() {
                g.copy_from_slice(&zx[(u * num_pilots + p) * 4 * h..][..4 * h]);
            }
            if p > 0 {
                self.lstm_recurrent
                    .accumulate_many::<ISA>(&hidden, &mut gates);
            }
            for ((gates, cell), hidden) in gates
                .chunks_exact(4 * h)
                .zip(cell.chunks_exact_mut(h))
                .zip(hidden.chunks_exact_mut(h))
            {
                for j in 0..h {
                    let i = sigmoid(gates[j]);
                    let f = sigmoid(gates[h + j]);
                    let g = tanh(gates[2 * h + j]);
                    let o = sigmoid(gates[3 * h + j]);
                    cell[j] = f * cell[j] + i * g;
                    hidden[j] = o * tanh(cell[j]);
                }
            }
        }
        let mut prior = vec![0.0f32; users * n];
        if let Some(skip) = &self.skip {
            // Each user's last pilot, [channel][beam].
            let last = num_pilots - 1;
            let x: Vec<f32> = windows
                .iter()
                .flat_map(|w| (0..self.in_channels).map(move |c| (w, c)))
                .flat_map(|(w, c)| &w[(c * num_pilots + last) * n..][..n])
                .copied()
                .collect();
            skip.forward_many::<ISA>(&x, &mut prior);
        }
        (hidden, prior)
    }

    /// The extractor's feature vectors of all users' pilots, `[user][pilot][feature]`.
    #[inline(always)]
    fn features<const ISA: u8>(&self, windows: &[&[f32]], num_pilots: usize) -> Vec<f32> {
        let mut maps = Vec::new();
        let mut width = self.num_beams;
        for pilots in windows {
            let (map, w) = self.conv_maps::<ISA>(pilots, num_pilots);
            maps.extend_from_slice(&map);
            width = w;
        }
        let rows = windows.len() * num_pilots;
        let f = self.lstm_input.inputs;
        let mut out = vec![0.0f32; rows * f];
        if let Some(project) = &self.project {
            // Each pilot's flattened [width][channel] map through the projection, ReLU.
            project.forward_many::<ISA>(&maps, &mut out);
            for v in out.iter_mut() {
                *v = relu(*v);
            }
            return out;
        }
        // Mean over the beam axis of each pilot's [width][features].
        for (x, o) in maps.chunks_exact(width * f).zip(out.chunks_exact_mut(f)) {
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

    /// One user's last convolution map of each pilot, `[pilot][width][channel]`, and
    /// its width.
    #[inline(always)]
    fn conv_maps<const ISA: u8>(&self, pilots: &[f32], num_pilots: usize) -> (Vec<f32>, usize) {
        let n = self.num_beams;
        let channels = pilots.len() / (num_pilots * n);
        // [pilot][beam][channel], normalised.
        let mut x = vec![0.0f32; num_pilots * n * channels];
        for (p, xp) in x.chunks_exact_mut(n * channels).enumerate() {
            for c in 0..channels {
                let row = &pilots[(c * num_pilots + p) * n..][..n];
                let (scale, shift) = self.input_norm.as_ref().map_or((1.0, 0.0), |s| s[c]);
                for (w, &v) in row.iter().enumerate() {
                    xp[w * channels + c] = v * scale + shift;
                }
            }
        }
        let mut width = n;
        for conv in &self.convs {
            let (y, w) = conv.forward::<ISA>(&x, num_pilots, width);
            x = y;
            width = w;
        }
        (x, width)
    }

    /// Values a user's pass holds at its widest (its pilots' last convolution maps,
    /// features and LSTM gates, and its probabilities), to bound a batch's memory.
    pub(super) fn values_per_user(&self, num_pilots: usize, queries: usize) -> usize {
        let mut width = self.num_beams;
        let mut map = width * self.in_channels;
        for c in &self.convs {
            width = (width + 2 * c.padding - c.kernel) / c.stride + 1;
            map = width * c.dense.outputs;
        }
        let per_pilot = map + self.lstm_input.inputs + 4 * self.hidden_size();
        num_pilots
            .saturating_mul(per_pilot)
            .saturating_add(queries.saturating_mul(self.num_beams))
    }
}

impl NativeConv {
    /// Input `[pilot][width][in_channels]`; returns `[pilot][out_width][out_channels]`
    /// after ReLU, and `out_width`.
    #[inline(always)]
    fn forward<const ISA: u8>(&self, x: &[f32], pilots: usize, width: usize) -> (Vec<f32>, usize) {
        let (cin, k) = (self.in_channels, self.kernel);
        let out_w = (width + 2 * self.padding - k) / self.stride + 1;
        let cout = self.dense.outputs;
        let len = cin * k;
        let rows = pilots * out_w;
        // Patches `[row][channel * kernel]`, rows (pilot, position) in chunks.
        let chunk = (PATCH_VALUES / len.max(1)).clamp(1, rows.max(1));
        let mut patches = vec![0.0f32; chunk * len];
        let mut y = vec![0.0f32; rows * cout];
        for (c, ys) in y.chunks_mut(chunk * cout).enumerate() {
            let patches = &mut patches[..ys.len() / cout * len];
            patches.fill(0.0);
            for (r, patch) in patches.chunks_exact_mut(len).enumerate() {
                let (p, j) = ((c * chunk + r) / out_w, (c * chunk + r) % out_w);
                let xp = &x[p * width * cin..][..width * cin];
                for tap in 0..k {
                    let pos = (j * self.stride + tap) as isize - self.padding as isize;
                    if pos < 0 || pos as usize >= width {
                        continue;
                    }
                    let pos = pos as usize;
                    for ch in 0..cin {
                        patch[ch * k + tap] = xp[pos * cin + ch];
                    }
                }
            }
            self.dense.forward_many::<ISA>(patches, ys);
            for v in ys.iter_mut() {
                *v = relu(*v);
            }
        }
        (y, out_w)
    }
}

/// Scratch space of the ODE solver, for all users of a pass.
struct OdeWork {
    inner: Vec<f32>,
    k: [Vec<f32>; 4],
    probe: Vec<f32>,
}

impl OdeWork {
    fn new(users: usize, state: usize, inner: usize) -> Self {
        Self {
            inner: vec![0.0; users * inner],
            k: std::array::from_fn(|_| vec![0.0; users * state]),
            probe: vec![0.0; users * state],
        }
    }
}

impl NativeOde {
    /// `out = f(s)` for every user (`s`, `out` `[user][state]`).
    #[inline(always)]
    fn eval<const ISA: u8>(&self, s: &[f32], inner: &mut [f32], out: &mut [f32]) {
        self.inner.forward_many::<ISA>(s, inner);
        tanh_all(inner);
        self.outer.forward_many::<ISA>(inner, out);
    }

    /// One solver step of size `h` for every user (`s` `[user][state]`), in place.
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

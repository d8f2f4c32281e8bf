//! The per-chunk part of a step, where rows are independent: pooling (or the
//! flattening projection), the LSTM cell over the pilots, the neural ODE through the
//! query instants (Euler, Heun or RK4 sub-steps), dropout, the head, the pilot skip,
//! the anchor gate, the bump head and the cross-entropy; then the backward pass through
//! all of them (backpropagation through time in the LSTM, through every solver stage
//! in the ODE) down to the gradient of the last conv map. Each of these is one step
//! here: `sequence` runs pooling and the LSTM and hands the rest to `ode_part` (or the
//! one-step LSTM's `held_part`), whose forward steps leave their tapes in `OdeForward`
//! and `HeadForward` for the backward steps.

use super::gemm::{add_bias, add_col_sums, Op, Out};
use super::net::{Bump, Lin, NetState, Ode};
use super::step::{BatchView, Chunk};
use crate::engine::kernels::{sigmoid, tanh};
use crate::spec::bump::{DRIFT_CHANNEL, DRIFT_GAIN, PEAK_CHANNEL, POSITION_CHANNEL};
use crate::spec::OdeSolver;

/// `y[rows][out] = x[rows][in] W + b`.
fn lin_forward(p: &NetState, l: &Lin, x: &[f32], rows: usize) -> Vec<f32> {
    let mut y = vec![0.0f32; rows * l.outputs];
    p.mm(
        Out::Set(&mut y),
        [rows, l.outputs, l.inputs],
        Op::N(x),
        Op::N(p.params.get(l.w)),
    );
    if let Some(b) = l.b {
        add_bias(&mut y, p.params.get(b));
    }
    y
}

/// Weight and bias gradients of `y = x W + b` from `dy` into `grads`; returns `dx`
/// when `input`.
fn lin_backward(
    p: &NetState,
    l: &Lin,
    x: &[f32],
    dy: &[f32],
    rows: usize,
    grads: &mut [f32],
    input: bool,
) -> Option<Vec<f32>> {
    p.mm(
        Out::Add(p.params.of_mut(grads, l.w)),
        [l.inputs, l.outputs, rows],
        Op::T(x),
        Op::N(dy),
    );
    if let Some(b) = l.b {
        add_col_sums(p.params.of_mut(grads, b), dy);
    }
    input.then(|| {
        let mut dx = vec![0.0f32; rows * l.inputs];
        p.mm(
            Out::Set(&mut dx),
            [rows, l.inputs, l.outputs],
            Op::N(dy),
            Op::T(p.params.get(l.w)),
        );
        dx
    })
}

/// `a += v * scale[row]` for `[rows][h]` arrays.
fn axpy_rows(a: &mut [f32], v: &[f32], h: usize, scale: impl Fn(usize) -> f32) {
    for (r, (ar, vr)) in a.chunks_exact_mut(h).zip(v.chunks_exact(h)).enumerate() {
        let s = scale(r);
        for (x, &y) in ar.iter_mut().zip(vr) {
            *x += y * s;
        }
    }
}

/// `v * scale[row]` for a `[rows][h]` array.
fn scaled(v: &[f32], h: usize, scale: &dyn Fn(usize) -> f32) -> Vec<f32> {
    let mut out = vec![0.0f32; v.len()];
    axpy_rows(&mut out, v, h, scale);
    out
}

/// The ODE's stored evaluations of one chunk, and the gradients of their two layers'
/// outputs (filled by the backward pass).
struct OdeTape<'a> {
    ins: &'a [f32],
    acts: &'a [f32],
    d_outer: Vec<f32>,
    d_inner: Vec<f32>,
    rows: usize,
}

/// The sizes of one chunk after the LSTM, and its query offsets.
#[derive(Clone, Copy)]
struct Queries<'b> {
    /// Hidden size, beams, input channels.
    h: usize,
    n: usize,
    cn: usize,
    /// Queries per row, and rows (`samples * P`).
    k: usize,
    rows: usize,
    /// The chunk's offsets, `[rows][k]`.
    offsets: &'b [f32],
}

impl Queries<'_> {
    /// The offset of query `q` of row `r`.
    fn offset(&self, r: usize, q: usize) -> f32 {
        self.offsets[r * self.k + q]
    }

    /// Channel `ch` of row `r` of the raw pilots `[rows][C][N]`.
    fn channel<'r>(&self, raw: &'r [f32], r: usize, ch: usize) -> &'r [f32] {
        &raw[(r * self.cn + ch) * self.n..][..self.n]
    }
}

/// The ODE's forward pass over one chunk, as its backward pass reads it.
struct OdeForward<'b> {
    qs: Queries<'b>,
    /// Input and tanh activation of every evaluation of `f`, `[evals][rows][..]`.
    ins: Vec<f32>,
    acts: Vec<f32>,
    /// Each query's sub-step size per row, `[k][rows]`.
    steps: Vec<f32>,
    /// The state at every query instant, `[rows][k][H]`.
    states: Vec<f32>,
}

/// The forward pass after the ODE (dropout, head, skip, anchor gate, bump), as its
/// backward pass reads it; rows are query rows `[rows * k]`.
struct HeadForward {
    /// The dropped-out states, the head's input.
    dropped: Vec<f32>,
    /// Head plus skip, before the anchor gate.
    learned: Vec<f32>,
    /// `exp(-log_tau)` of the anchor gate, and the gate of each query row.
    inv_tau: Option<f32>,
    gate: Vec<f32>,
    /// The bump's centre at each query row.
    centre: Vec<f32>,
}

/// The gradients the backward pass after the ODE gathers: of each query state
/// (`[rows * k][H]`) and of each pilot's hidden state (`[rows][H]`).
struct StateGrads {
    d_states: Vec<f32>,
    d_hidden: Vec<f32>,
}

/// The LSTM's backward pass through time so far: the gate pre-activations' gradient
/// per row (`[rows][4H]`), and what flows from step `t` to step `t - 1` through the
/// hidden and the cell state (`[samples][H]`).
struct Bptt {
    dzx: Vec<f32>,
    dh_next: Vec<f32>,
    dc_next: Vec<f32>,
}

impl NetState {
    /// `out = f(input)`; stores the input and the tanh activation of evaluation `e`.
    fn ode_eval(
        &self,
        ode: &Ode,
        input: &[f32],
        rows: usize,
        ins: &mut [f32],
        act: &mut [f32],
    ) -> Vec<f32> {
        ins.copy_from_slice(input);
        let u = lin_forward(self, &ode.inner, input, rows);
        for (a, &v) in act.iter_mut().zip(&u) {
            *a = tanh(v);
        }
        lin_forward(self, &ode.outer, act, rows)
    }

    /// Backward through evaluation `e` of `f`: `gk` is the gradient of its output;
    /// returns the gradient of its input, and keeps `gk` and the gradient of the inner
    /// layer's output in `tape` for the weight gradients, which
    /// [`NetState::ode_weight_grads`] takes over all evaluations at once.
    fn ode_eval_back(&self, ode: &Ode, tape: &mut OdeTape<'_>, e: usize, gk: &[f32]) -> Vec<f32> {
        let (h, hi, rows) = (ode.inner.inputs, ode.inner.outputs, tape.rows);
        let act = &tape.acts[e * rows * hi..][..rows * hi];
        let du = &mut tape.d_inner[e * rows * hi..][..rows * hi];
        let outer_w = self.params.get(ode.outer.w);
        self.mm(Out::Set(du), [rows, hi, h], Op::N(gk), Op::T(outer_w));
        for (d, &a) in du.iter_mut().zip(act) {
            *d *= 1.0 - a * a;
        }
        tape.d_outer[e * rows * h..][..rows * h].copy_from_slice(gk);
        let mut gp = vec![0.0f32; rows * h];
        let inner_w = self.params.get(ode.inner.w);
        self.mm(Out::Set(&mut gp), [rows, h, hi], Op::N(du), Op::T(inner_w));
        gp
    }

    /// The weight and bias gradients of `f` over every evaluation of the tape: two
    /// products with `evals * rows` terms instead of two per evaluation.
    fn ode_weight_grads(&self, ode: &Ode, tape: &OdeTape<'_>, grads: &mut [f32]) {
        let n = tape.acts.len() / ode.inner.outputs;
        let (outer, inner) = (&ode.outer, &ode.inner);
        self.mm(
            Out::Add(self.params.of_mut(grads, outer.w)),
            [outer.inputs, outer.outputs, n],
            Op::T(tape.acts),
            Op::N(&tape.d_outer),
        );
        if let Some(b) = outer.b {
            add_col_sums(self.params.of_mut(grads, b), &tape.d_outer);
        }
        self.mm(
            Out::Add(self.params.of_mut(grads, inner.w)),
            [inner.inputs, inner.outputs, n],
            Op::T(tape.ins),
            Op::N(&tape.d_inner),
        );
        if let Some(b) = inner.b {
            add_col_sums(self.params.of_mut(grads, b), &tape.d_inner);
        }
    }
}

impl NetState {
    /// The per-chunk forward pass from the last map to the loss, and in training the
    /// backward pass down to the gradient of the last map (`c.d_map`).
    pub(super) fn sequence(
        &self,
        c: &mut Chunk,
        batch: &BatchView<'_>,
        train: bool,
        mask: Option<&[f32]>,
    ) {
        if train {
            c.grads = vec![0.0f32; self.params.data.len()];
        }
        let p = batch.periods;
        self.pool_forward(c);
        self.lstm_forward(c, p);
        let d_hidden = match self.net.ode {
            Some(ode) => self.ode_part(c, batch, &ode, train, mask),
            None => self.held_part(c, batch, train, mask),
        };
        let Some(d_hidden) = d_hidden else {
            return;
        };
        let dfeats = self.lstm_backward(c, p, &d_hidden);
        self.pool_backward(c, dfeats);
    }

    /// Pooling: the feature vectors `c.feats` of the last map, by the flattening
    /// projection and ReLU (keeping the flattened map in `c.flat`) or the mean over the
    /// beam axis.
    fn pool_forward(&self, c: &mut Chunk) {
        let net = &self.net;
        let rows = c.rows;
        let (mc, mw) = net.map_shape();
        let map = &c.maps[net.convs.len()];
        c.feats = match &net.project {
            Some(pr) => {
                let mut flat = vec![0.0f32; rows * mc * mw];
                for r in 0..rows {
                    for w in 0..mw {
                        for ch in 0..mc {
                            flat[r * mc * mw + ch * mw + w] = map[(r * mw + w) * mc + ch];
                        }
                    }
                }
                let mut y = lin_forward(self, pr, &flat, rows);
                for v in y.iter_mut() {
                    *v = crate::engine::kernels::relu(*v);
                }
                c.flat = flat;
                y
            }
            None => {
                let mut y = vec![0.0f32; rows * mc];
                for (yr, xr) in y.chunks_exact_mut(mc).zip(map.chunks_exact(mw * mc)) {
                    for pos in xr.chunks_exact(mc) {
                        for (a, &b) in yr.iter_mut().zip(pos) {
                            *a += b;
                        }
                    }
                    for a in yr.iter_mut() {
                        *a /= mw as f32;
                    }
                }
                y
            }
        };
    }

    /// Pooling backward from `dfeats`: the gradient of the last map into `c.d_map`.
    fn pool_backward(&self, c: &mut Chunk, mut dfeats: Vec<f32>) {
        let net = &self.net;
        let rows = c.rows;
        let (mc, mw) = net.map_shape();
        let mut d_map = vec![0.0f32; rows * mw * mc];
        match &net.project {
            Some(pr) => {
                for (d, &y) in dfeats.iter_mut().zip(&c.feats) {
                    if y <= 0.0 {
                        *d = 0.0;
                    }
                }
                let dflat = lin_backward(self, pr, &c.flat, &dfeats, rows, &mut c.grads, true)
                    .expect("input");
                for r in 0..rows {
                    for w in 0..mw {
                        for ch in 0..mc {
                            d_map[(r * mw + w) * mc + ch] = dflat[r * mc * mw + ch * mw + w];
                        }
                    }
                }
            }
            None => {
                for r in 0..rows {
                    for w in 0..mw {
                        for ch in 0..mc {
                            d_map[(r * mw + w) * mc + ch] = dfeats[r * mc + ch] / mw as f32;
                        }
                    }
                }
            }
        }
        c.d_map = d_map;
    }

    /// The LSTM over the `p` pilots of each sample, time-major inside: the input part
    /// of every gate in one product, then step by step the recurrent part and the cell.
    fn lstm_forward(&self, c: &mut Chunk, p: usize) {
        let net = &self.net;
        let (h, f) = (net.hidden, net.features);
        let (rows, samples) = (c.rows, c.samples);
        let w = self.params.get(net.lstm.w);
        let (wx, wh) = w.split_at(f * 4 * h);
        let mut zx = vec![0.0f32; rows * 4 * h];
        self.mm(
            Out::Set(&mut zx),
            [rows, 4 * h, f],
            Op::N(&c.feats),
            Op::N(wx),
        );
        if let Some(b) = net.lstm.b {
            add_bias(&mut zx, self.params.get(b));
        }
        c.gates = vec![0.0f32; p * samples * 4 * h];
        c.cell = vec![0.0f32; p * samples * h];
        c.tcell = vec![0.0f32; p * samples * h];
        c.hid = vec![0.0f32; p * samples * h];
        c.hidden = vec![0.0f32; rows * h];
        for t in 0..p {
            let mut z = vec![0.0f32; samples * 4 * h];
            for s in 0..samples {
                z[s * 4 * h..][..4 * h].copy_from_slice(&zx[(s * p + t) * 4 * h..][..4 * h]);
            }
            if t > 0 {
                let prev = &c.hid[(t - 1) * samples * h..][..samples * h];
                self.mm(
                    Out::Add(&mut z),
                    [samples, 4 * h, h],
                    Op::N(prev),
                    Op::N(wh),
                );
            }
            self.lstm_cells(c, &z, t, p);
        }
    }

    /// The gates, cell and hidden state of every sample at step `t` from the gates'
    /// pre-activations `z` (`[samples][4H]`).
    fn lstm_cells(&self, c: &mut Chunk, z: &[f32], t: usize, p: usize) {
        let (h, samples) = (self.net.hidden, c.samples);
        for s in 0..samples {
            let zs = &z[s * 4 * h..][..4 * h];
            let g = &mut c.gates[(t * samples + s) * 4 * h..][..4 * h];
            let at = (t * samples + s) * h;
            for j in 0..h {
                let (i, fg, gg, o) = (
                    sigmoid(zs[j]),
                    sigmoid(zs[h + j]),
                    tanh(zs[2 * h + j]),
                    sigmoid(zs[3 * h + j]),
                );
                g[j] = i;
                g[h + j] = fg;
                g[2 * h + j] = gg;
                g[3 * h + j] = o;
                let prev = if t > 0 {
                    c.cell[at - samples * h + j]
                } else {
                    0.0
                };
                let cell = fg * prev + i * gg;
                let tc = tanh(cell);
                c.cell[at + j] = cell;
                c.tcell[at + j] = tc;
                c.hid[at + j] = o * tc;
            }
            c.hidden[(s * p + t) * h..][..h].copy_from_slice(&c.hid[at..at + h]);
        }
    }

    /// The LSTM backward through time from `d_hidden` (`[rows][H]`): the weight and bias
    /// gradients into `c.grads`; returns the gradient of the feature vectors.
    fn lstm_backward(&self, c: &mut Chunk, p: usize, d_hidden: &[f32]) -> Vec<f32> {
        let net = &self.net;
        let (h, f) = (net.hidden, net.features);
        let (rows, samples) = (c.rows, c.samples);
        let mut bptt = Bptt {
            dzx: vec![0.0f32; rows * 4 * h],
            dh_next: vec![0.0f32; samples * h],
            dc_next: vec![0.0f32; samples * h],
        };
        let wh = &self.params.get(net.lstm.w)[f * 4 * h..];
        for t in (0..p).rev() {
            let dz = Self::lstm_cells_backward(c, h, t, p, d_hidden, &mut bptt);
            if t > 0 {
                let prev = &c.hid[(t - 1) * samples * h..][..samples * h];
                let gw_h = &mut self.params.of_mut(&mut c.grads, net.lstm.w)[f * 4 * h..];
                self.mm(Out::Add(gw_h), [h, 4 * h, samples], Op::T(prev), Op::N(&dz));
                self.mm(
                    Out::Set(&mut bptt.dh_next),
                    [samples, h, 4 * h],
                    Op::N(&dz),
                    Op::T(wh),
                );
            }
        }
        let dzx = &bptt.dzx;
        let wx = &self.params.get(net.lstm.w)[..f * 4 * h];
        let gw_x = &mut self.params.of_mut(&mut c.grads, net.lstm.w)[..f * 4 * h];
        self.mm(
            Out::Add(gw_x),
            [f, 4 * h, rows],
            Op::T(&c.feats),
            Op::N(dzx),
        );
        if let Some(b) = net.lstm.b {
            add_col_sums(self.params.of_mut(&mut c.grads, b), dzx);
        }
        let mut dfeats = vec![0.0f32; rows * f];
        self.mm(
            Out::Set(&mut dfeats),
            [rows, f, 4 * h],
            Op::N(dzx),
            Op::T(wx),
        );
        dfeats
    }

    /// Backward through the cells of step `t`: returns the gradient of the gates'
    /// pre-activations (`[samples][4H]`), which it also stores per row in `bptt.dzx`,
    /// and carries the cell state's gradient to step `t - 1`.
    fn lstm_cells_backward(
        c: &Chunk,
        h: usize,
        t: usize,
        p: usize,
        d_hidden: &[f32],
        bptt: &mut Bptt,
    ) -> Vec<f32> {
        let samples = c.samples;
        let mut dz = vec![0.0f32; samples * 4 * h];
        for s in 0..samples {
            let r = s * p + t;
            let at = (t * samples + s) * h;
            let g = &c.gates[(t * samples + s) * 4 * h..][..4 * h];
            let dzs = &mut dz[s * 4 * h..][..4 * h];
            for j in 0..h {
                let (i, fg, gg, o) = (g[j], g[h + j], g[2 * h + j], g[3 * h + j]);
                let tc = c.tcell[at + j];
                let dh = d_hidden[r * h + j] + bptt.dh_next[s * h + j];
                let dc = bptt.dc_next[s * h + j] + dh * o * (1.0 - tc * tc);
                let prev = if t > 0 {
                    c.cell[at - samples * h + j]
                } else {
                    0.0
                };
                bptt.dc_next[s * h + j] = dc * fg;
                dzs[j] = dc * gg * i * (1.0 - i);
                dzs[h + j] = dc * prev * fg * (1.0 - fg);
                dzs[2 * h + j] = dc * i * (1.0 - gg * gg);
                dzs[3 * h + j] = dh * tc * o * (1.0 - o);
            }
            bptt.dzx[r * 4 * h..][..4 * h].copy_from_slice(dzs);
        }
        dz
    }

    /// Softmax cross-entropy of `logits[qr][n]` against `label(qr)`; adds to the
    /// chunk's loss and accuracy and, in training, turns the logits into their gradient
    /// `(softmax - onehot) / B`.
    fn cross_entropy(
        c: &mut Chunk,
        n: usize,
        batch: usize,
        train: bool,
        label: impl Fn(usize) -> usize,
    ) {
        let inv_b = 1.0 / batch as f32;
        let mut loss = 0.0f64;
        let mut correct = 0;
        for (qr, z) in c.logits.chunks_exact_mut(n).enumerate() {
            let y = label(qr);
            let (mut best, mut arg) = (f32::NEG_INFINITY, 0);
            for (j, &v) in z.iter().enumerate() {
                if v > best {
                    best = v;
                    arg = j;
                }
            }
            correct += usize::from(arg == y);
            let sum: f32 = z.iter().map(|&v| (v - best).exp()).sum();
            let lse = best + sum.ln();
            loss += f64::from(lse - z[y]);
            if train {
                for v in z.iter_mut() {
                    *v = (*v - lse).exp() * inv_b;
                }
                z[y] -= inv_b;
            }
        }
        c.loss = loss;
        c.correct = correct;
    }

    /// The ODE-LSTM's part after the LSTM: ODE, head, skip, anchor, bump and loss;
    /// in training returns the gradient of the hidden state after each pilot.
    fn ode_part(
        &self,
        c: &mut Chunk,
        batch: &BatchView<'_>,
        ode: &Ode,
        train: bool,
        mask: Option<&[f32]>,
    ) -> Option<Vec<f32>> {
        let net = &self.net;
        let (p, k, rows) = (batch.periods, batch.queries, c.rows);
        let base = c.first * p * k;
        let qs = Queries {
            h: net.hidden,
            n: net.beams,
            cn: net.channels,
            k,
            rows,
            offsets: &batch.offsets[base..base + rows * k],
        };
        let fwd = self.ode_forward(ode, &c.hidden, qs);
        let mask = mask.map(|m| &m[base * qs.h..][..rows * k * qs.h]);
        let (head, logits) = self.head_forward(c, &fwd, mask);
        c.logits = logits;
        let labels = &batch.labels[base..base + rows * k];
        Self::cross_entropy(c, qs.n, batch.batch, train, |qr| labels[qr] as usize);
        if !train {
            return None;
        }
        let mut d_learned = std::mem::take(&mut c.logits);
        let mut d = StateGrads {
            d_states: vec![0.0f32; rows * k * qs.h],
            d_hidden: vec![0.0f32; rows * qs.h],
        };
        if let Some(b) = &net.bump {
            self.bump_backward(b, c, &fwd, &head, &d_learned, &mut d);
        }
        if let (Some(a), Some(inv)) = (net.anchor, head.inv_tau) {
            self.anchor_backward((a, inv), &qs, &head, &mut d_learned, &mut c.grads);
        }
        if let Some(skip) = &net.skip {
            self.skip_backward(skip, c, &qs, &d_learned);
        }
        self.head_backward(&head, &d_learned, mask, &mut c.grads, &mut d.d_states);
        let g = self.ode_backward(ode, &fwd, &d.d_states, &mut c.grads);
        for (a, b) in d.d_hidden.iter_mut().zip(g) {
            *a += b;
        }
        Some(d.d_hidden)
    }

    /// The ODE from the hidden state after each pilot through its `k` query instants,
    /// each by `sub_steps` solver steps.
    fn ode_forward<'b>(&self, ode: &Ode, hidden: &[f32], qs: Queries<'b>) -> OdeForward<'b> {
        let (h, k, rows) = (qs.h, qs.k, qs.rows);
        let hi = ode.inner.outputs;
        let stages = ode.solver.evals_per_step();
        let sub = ode.sub_steps;
        let evals = k * sub * stages;
        let mut fwd = OdeForward {
            qs,
            ins: vec![0.0f32; evals * rows * h],
            acts: vec![0.0f32; evals * rows * hi],
            steps: vec![0.0f32; k * rows],
            states: vec![0.0f32; rows * k * h],
        };
        let mut s = hidden.to_vec();
        for q in 0..k {
            for r in 0..rows {
                let dt = qs.offset(r, q) - if q == 0 { 0.0 } else { qs.offset(r, q - 1) };
                fwd.steps[q * rows + r] = if sub == 1 { dt } else { dt / sub as f32 };
            }
            let hs = &fwd.steps[q * rows..][..rows];
            for j in 0..sub {
                let e0 = (q * sub + j) * stages;
                self.solver_step(ode, &mut s, hs, e0, (&mut fwd.ins, &mut fwd.acts));
            }
            for r in 0..rows {
                fwd.states[(r * k + q) * h..][..h].copy_from_slice(&s[r * h..][..h]);
            }
        }
        fwd
    }

    /// One solver step of the state `s` (`[rows][H]`) by the step sizes `hs` (one per
    /// row), whose evaluations of `f` are `e0..`: their inputs and activations go to
    /// `tape` (`ins`, `acts`).
    fn solver_step(
        &self,
        ode: &Ode,
        s: &mut [f32],
        hs: &[f32],
        e0: usize,
        (ins, acts): (&mut [f32], &mut [f32]),
    ) {
        let (h, hi, rows) = (self.net.hidden, ode.inner.outputs, hs.len());
        let mut eval = |e: usize, input: &[f32]| {
            self.ode_eval(
                ode,
                input,
                rows,
                &mut ins[e * rows * h..][..rows * h],
                &mut acts[e * rows * hi..][..rows * hi],
            )
        };
        match ode.solver {
            OdeSolver::Euler => {
                let k1 = eval(e0, s);
                axpy_rows(s, &k1, h, |r| hs[r]);
            }
            OdeSolver::Heun => {
                let k1 = eval(e0, s);
                let mut probe = s.to_vec();
                axpy_rows(&mut probe, &k1, h, |r| hs[r]);
                let k2 = eval(e0 + 1, &probe);
                let sum: Vec<f32> = k1.iter().zip(&k2).map(|(a, b)| a + b).collect();
                axpy_rows(s, &sum, h, |r| hs[r] * 0.5);
            }
            OdeSolver::Rk4 => {
                let k1 = eval(e0, s);
                let mut probe = s.to_vec();
                axpy_rows(&mut probe, &k1, h, |r| hs[r] * 0.5);
                let k2 = eval(e0 + 1, &probe);
                probe.copy_from_slice(s);
                axpy_rows(&mut probe, &k2, h, |r| hs[r] * 0.5);
                let k3 = eval(e0 + 2, &probe);
                probe.copy_from_slice(s);
                axpy_rows(&mut probe, &k3, h, |r| hs[r]);
                let k4 = eval(e0 + 3, &probe);
                let sum: Vec<f32> = (0..k1.len())
                    .map(|i| k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i])
                    .collect();
                axpy_rows(s, &sum, h, |r| hs[r] / 6.0);
            }
        }
    }

    /// Dropout, the head, the pilot skip, the anchor gate and the bump on the query
    /// states: the tape for the backward pass, and the logits `[rows * k][N]`.
    fn head_forward(
        &self,
        c: &Chunk,
        fwd: &OdeForward<'_>,
        mask: Option<&[f32]>,
    ) -> (HeadForward, Vec<f32>) {
        let (net, qs) = (&self.net, &fwd.qs);
        let (n, k) = (qs.n, qs.k);
        let qrows = qs.rows * k;
        let dropped: Vec<f32> = match mask {
            Some(m) => fwd.states.iter().zip(m).map(|(a, b)| a * b).collect(),
            None => fwd.states.clone(),
        };
        let mut learned = lin_forward(self, &net.head, &dropped, qrows);
        if let Some(skip) = &net.skip {
            let prior = lin_forward(self, skip, &c.raw, qs.rows);
            for (qr, row) in learned.chunks_exact_mut(n).enumerate() {
                for (a, &b) in row.iter_mut().zip(&prior[(qr / k) * n..][..n]) {
                    *a += b;
                }
            }
        }
        let inv_tau = net.anchor.map(|a| (-self.params.get(a)[0]).exp());
        let mut gate = vec![1.0f32; qrows];
        let mut logits = learned.clone();
        if let Some(inv) = inv_tau {
            for (qr, row) in logits.chunks_exact_mut(n).enumerate() {
                let g = 1.0 - (-(qs.offset(qr / k, qr % k) * inv)).exp();
                gate[qr] = g;
                for v in row.iter_mut() {
                    *v *= g;
                }
            }
        }
        let mut centre = vec![0.0f32; qrows];
        if let Some(b) = &net.bump {
            self.bump_forward(b, c, fwd, &mut logits, &mut centre);
        }
        let head = HeadForward {
            dropped,
            learned,
            inv_tau,
            gate,
            centre,
        };
        (head, logits)
    }

    /// The bump head: adds `-alpha ln(1 + kappa (x - centre)^2)` over the beam positions
    /// `x` to each query row's logits, and keeps each row's centre.
    fn bump_forward(
        &self,
        b: &Bump,
        c: &Chunk,
        fwd: &OdeForward<'_>,
        logits: &mut [f32],
        centre: &mut [f32],
    ) {
        let qs = &fwd.qs;
        let (h, n, cn, k) = (qs.h, qs.n, qs.cn, qs.k);
        let sw = self.params.get(b.shift.w);
        let sb = b.shift.b.map_or(0.0, |s| self.params.get(s)[0]);
        let dot = |x: &[f32]| x.iter().zip(sw).map(|(a, b)| a * b).sum::<f32>() + sb;
        let kappa = self.params.get(b.log_kappa)[0].exp();
        let alpha = self.params.get(b.log_alpha)[0].exp();
        let gamma = self.params.get(b.gamma)[0];
        for r in 0..qs.rows {
            let at_pilot = dot(&c.hidden[r * h..][..h]);
            let pos = qs.channel(&c.raw, r, POSITION_CHANNEL);
            let peak = c.raw[(r * cn + PEAK_CHANNEL) * n];
            let velocity = c.raw[(r * cn + DRIFT_CHANNEL) * n] * (gamma / DRIFT_GAIN);
            for q in 0..k {
                let qr = r * k + q;
                let delta = dot(&fwd.states[qr * h..][..h]) - at_pilot;
                let cen = (peak + qs.offset(r, q) * velocity) + delta;
                centre[qr] = cen;
                for (z, &x) in logits[qr * n..][..n].iter_mut().zip(pos) {
                    let d = x - cen;
                    *z += -(d * d * kappa + 1.0).ln() * alpha;
                }
            }
        }
    }

    /// The bump head backward from the logits' gradient `dz`: its parameters' gradients
    /// into `c.grads`, and the gradients of the query states and the pilots' hidden
    /// states (through the shift) into `d`.
    fn bump_backward(
        &self,
        b: &Bump,
        c: &mut Chunk,
        fwd: &OdeForward<'_>,
        head: &HeadForward,
        dz: &[f32],
        d: &mut StateGrads,
    ) {
        let qs = &fwd.qs;
        let (h, n, cn, k) = (qs.h, qs.n, qs.cn, qs.k);
        let sw = self.params.get(b.shift.w).to_vec();
        let kappa = self.params.get(b.log_kappa)[0].exp();
        let alpha = self.params.get(b.log_alpha)[0].exp();
        let (mut d_lk, mut d_la, mut d_gamma, mut d_sb) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut d_sw = vec![0.0f32; h];
        for r in 0..qs.rows {
            let pos = qs.channel(&c.raw, r, POSITION_CHANNEL);
            let drift = c.raw[(r * cn + DRIFT_CHANNEL) * n];
            let mut d_at = 0.0f32;
            for q in 0..k {
                let qr = r * k + q;
                let mut dc = 0.0f32;
                for (j, &x) in pos.iter().enumerate() {
                    let dd = x - head.centre[qr];
                    let g = dz[qr * n + j];
                    let qd = 1.0 + kappa * dd * dd;
                    dc += g * 2.0 * alpha * kappa * dd / qd;
                    d_la += f64::from(g * -(qd.ln() * alpha));
                    d_lk += f64::from(g * -(alpha * kappa * dd * dd / qd));
                }
                d_gamma += f64::from(dc * qs.offset(r, q) * drift / DRIFT_GAIN);
                d_sb += f64::from(dc);
                d_at -= dc;
                let st = &fwd.states[qr * h..][..h];
                for j in 0..h {
                    d_sw[j] += dc * st[j];
                    d.d_states[qr * h + j] += dc * sw[j];
                }
            }
            d_sb += f64::from(d_at);
            let hr = &c.hidden[r * h..][..h];
            for j in 0..h {
                d_sw[j] += d_at * hr[j];
                d.d_hidden[r * h + j] += d_at * sw[j];
            }
        }
        let g = &mut c.grads;
        for (a, v) in self.params.of_mut(g, b.shift.w).iter_mut().zip(&d_sw) {
            *a += v;
        }
        if let Some(sb) = b.shift.b {
            self.params.of_mut(g, sb)[0] += d_sb as f32;
        }
        self.params.of_mut(g, b.log_kappa)[0] += d_lk as f32;
        self.params.of_mut(g, b.log_alpha)[0] += d_la as f32;
        self.params.of_mut(g, b.gamma)[0] += d_gamma as f32;
    }

    /// The anchor gate backward: the gradient of its `log_tau` (slot `a`, `inv` its
    /// `exp(-log_tau)`) into `grads`, and `d_learned` from the gated logits' gradient to
    /// that of the head plus skip.
    fn anchor_backward(
        &self,
        (a, inv): (usize, f32),
        qs: &Queries<'_>,
        head: &HeadForward,
        d_learned: &mut [f32],
        grads: &mut [f32],
    ) {
        let (n, k) = (qs.n, qs.k);
        let mut d_lt = 0.0f64;
        for (qr, row) in d_learned.chunks_exact_mut(n).enumerate() {
            let t = qs.offset(qr / k, qr % k);
            let dg: f32 = row
                .iter()
                .zip(&head.learned[qr * n..][..n])
                .map(|(a, b)| a * b)
                .sum();
            d_lt += f64::from(dg * -(t * inv * (-(t * inv)).exp()));
            for v in row.iter_mut() {
                *v *= head.gate[qr];
            }
        }
        self.params.of_mut(grads, a)[0] += d_lt as f32;
    }

    /// The pilot skip backward: its weight gradients from the gradients of the logits
    /// of every query of each row.
    fn skip_backward(&self, skip: &Lin, c: &mut Chunk, qs: &Queries<'_>, d_learned: &[f32]) {
        let (n, k) = (qs.n, qs.k);
        let mut d_prior = vec![0.0f32; qs.rows * n];
        for (qr, row) in d_learned.chunks_exact(n).enumerate() {
            for (a, &b) in d_prior[(qr / k) * n..][..n].iter_mut().zip(row) {
                *a += b;
            }
        }
        lin_backward(self, skip, &c.raw, &d_prior, qs.rows, &mut c.grads, false);
    }

    /// The head and dropout backward: the head's weight gradients into `grads`, the
    /// gradient of the query states into `d_states`.
    fn head_backward(
        &self,
        head: &HeadForward,
        d_learned: &[f32],
        mask: Option<&[f32]>,
        grads: &mut [f32],
        d_states: &mut [f32],
    ) {
        let qrows = head.gate.len();
        let d_dropped = lin_backward(
            self,
            &self.net.head,
            &head.dropped,
            d_learned,
            qrows,
            grads,
            true,
        )
        .expect("input");
        match mask {
            Some(m) => {
                for ((d, &g), &mk) in d_states.iter_mut().zip(&d_dropped).zip(m) {
                    *d += g * mk;
                }
            }
            None => {
                for (d, &g) in d_states.iter_mut().zip(&d_dropped) {
                    *d += g;
                }
            }
        }
    }

    /// The ODE backward from the query states' gradient `d_states`, query by query, step
    /// by step, stage by stage; the weight gradients of `f` into `grads`. Returns the
    /// gradient of the hidden state the ODE started from.
    fn ode_backward(
        &self,
        ode: &Ode,
        fwd: &OdeForward<'_>,
        d_states: &[f32],
        grads: &mut [f32],
    ) -> Vec<f32> {
        let (h, k, rows) = (fwd.qs.h, fwd.qs.k, fwd.qs.rows);
        let stages = ode.solver.evals_per_step();
        let sub = ode.sub_steps;
        let mut tape = OdeTape {
            ins: &fwd.ins,
            acts: &fwd.acts,
            d_outer: vec![0.0f32; fwd.ins.len()],
            d_inner: vec![0.0f32; fwd.acts.len()],
            rows,
        };
        let mut g = vec![0.0f32; rows * h];
        for q in (0..k).rev() {
            for r in 0..rows {
                for (a, &b) in g[r * h..][..h]
                    .iter_mut()
                    .zip(&d_states[(r * k + q) * h..][..h])
                {
                    *a += b;
                }
            }
            let hs = &fwd.steps[q * rows..][..rows];
            for j in (0..sub).rev() {
                let e0 = (q * sub + j) * stages;
                self.solver_step_back(ode, &mut tape, &mut g, hs, e0);
            }
        }
        self.ode_weight_grads(ode, &tape, grads);
        g
    }

    /// Backward through one solver step (evaluations `e0..`, step sizes `hs`): `g`, the
    /// gradient of the state after the step, becomes that of the state before it.
    fn solver_step_back(
        &self,
        ode: &Ode,
        tape: &mut OdeTape<'_>,
        g: &mut [f32],
        hs: &[f32],
        e0: usize,
    ) {
        let h = self.net.hidden;
        match ode.solver {
            OdeSolver::Euler => {
                let gk1 = scaled(g, h, &|r| hs[r]);
                let gp0 = self.ode_eval_back(ode, tape, e0, &gk1);
                for (a, b) in g.iter_mut().zip(gp0) {
                    *a += b;
                }
            }
            OdeSolver::Heun => {
                let w = scaled(g, h, &|r| hs[r] * 0.5);
                let gp1 = self.ode_eval_back(ode, tape, e0 + 1, &w);
                let mut gk1 = w;
                axpy_rows(&mut gk1, &gp1, h, |r| hs[r]);
                let gp0 = self.ode_eval_back(ode, tape, e0, &gk1);
                for i in 0..g.len() {
                    g[i] += gp1[i] + gp0[i];
                }
            }
            OdeSolver::Rk4 => {
                let w = scaled(g, h, &|r| hs[r] / 6.0);
                let gp3 = self.ode_eval_back(ode, tape, e0 + 3, &w);
                let mut gk3: Vec<f32> = w.iter().map(|v| v * 2.0).collect();
                axpy_rows(&mut gk3, &gp3, h, |r| hs[r]);
                let gp2 = self.ode_eval_back(ode, tape, e0 + 2, &gk3);
                let mut gk2: Vec<f32> = w.iter().map(|v| v * 2.0).collect();
                axpy_rows(&mut gk2, &gp2, h, |r| hs[r] * 0.5);
                let gp1 = self.ode_eval_back(ode, tape, e0 + 1, &gk2);
                let mut gk1 = w;
                axpy_rows(&mut gk1, &gp1, h, |r| hs[r] * 0.5);
                let gp0 = self.ode_eval_back(ode, tape, e0, &gk1);
                for i in 0..g.len() {
                    g[i] += gp3[i] + gp2[i] + gp1[i] + gp0[i];
                }
            }
        }
    }

    /// The one-step LSTM's part: dropout, head, one output per period held over its
    /// queries, and the loss; in training returns the gradient of the hidden states.
    fn held_part(
        &self,
        c: &mut Chunk,
        batch: &BatchView<'_>,
        train: bool,
        mask: Option<&[f32]>,
    ) -> Option<Vec<f32>> {
        let net = &self.net;
        let (h, n) = (net.hidden, net.beams);
        let (p, k, rows) = (batch.periods, batch.queries, c.rows);
        let mask = mask.map(|m| &m[c.first * p * h..][..rows * h]);
        let dropped: Vec<f32> = match mask {
            Some(m) => c.hidden.iter().zip(m).map(|(a, b)| a * b).collect(),
            None => c.hidden.clone(),
        };
        let z = lin_forward(self, &net.head, &dropped, rows);
        // One row of logits per query, so that the loss sees each query.
        let mut logits = Vec::with_capacity(rows * k * n);
        for row in z.chunks_exact(n) {
            for _ in 0..k {
                logits.extend_from_slice(row);
            }
        }
        c.logits = logits;
        let base = c.first * p * k;
        let labels = &batch.labels[base..base + rows * k];
        Self::cross_entropy(c, n, batch.batch, train, |qr| labels[qr] as usize);
        if !train {
            return None;
        }
        let dq = std::mem::take(&mut c.logits);
        let mut dz = vec![0.0f32; rows * n];
        for (qr, row) in dq.chunks_exact(n).enumerate() {
            for (a, &b) in dz[(qr / k) * n..][..n].iter_mut().zip(row) {
                *a += b;
            }
        }
        let d_dropped =
            lin_backward(self, &net.head, &dropped, &dz, rows, &mut c.grads, true).expect("input");
        Some(match mask {
            Some(m) => d_dropped.iter().zip(m).map(|(a, b)| a * b).collect(),
            None => d_dropped,
        })
    }
}

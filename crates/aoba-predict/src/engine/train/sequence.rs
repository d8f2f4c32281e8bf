//! The per-chunk part of a step, where rows are independent: pooling (or the
//! flattening projection), the LSTM cell over the pilots, the neural ODE through the
//! query instants (Euler, Heun or RK4 sub-steps), dropout, the head, the pilot skip,
//! the anchor gate, the bump head and the cross-entropy; then the backward pass through
//! all of them (backpropagation through time in the LSTM, through every solver stage
//! in the ODE) down to the gradient of the last conv map.

use super::gemm::{add_bias, add_col_sums, mm, Op, Out};
use super::net::{Lin, NetState, Ode};
use super::step::{BatchView, Chunk};
use crate::engine::kernels::{sigmoid, tanh};
use crate::spec::bump::{DRIFT_CHANNEL, DRIFT_GAIN, PEAK_CHANNEL, POSITION_CHANNEL};
use crate::spec::OdeSolver;

/// `y[rows][out] = x[rows][in] W + b`.
fn lin_forward(p: &NetState, l: &Lin, x: &[f32], rows: usize) -> Vec<f32> {
    let mut y = vec![0.0f32; rows * l.outputs];
    mm(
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
    mm(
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
        mm(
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

/// The ODE's stored evaluations of one chunk, and the gradients of their two layers'
/// outputs (filled by the backward pass).
struct OdeTape<'a> {
    ins: &'a [f32],
    acts: &'a [f32],
    d_outer: Vec<f32>,
    d_inner: Vec<f32>,
    rows: usize,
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
        mm(
            Out::Set(du),
            [rows, hi, h],
            Op::N(gk),
            Op::T(self.params.get(ode.outer.w)),
        );
        for (d, &a) in du.iter_mut().zip(act) {
            *d *= 1.0 - a * a;
        }
        tape.d_outer[e * rows * h..][..rows * h].copy_from_slice(gk);
        let mut gp = vec![0.0f32; rows * h];
        mm(
            Out::Set(&mut gp),
            [rows, h, hi],
            Op::N(du),
            Op::T(self.params.get(ode.inner.w)),
        );
        gp
    }

    /// The weight and bias gradients of `f` over every evaluation of the tape: two
    /// products with `evals * rows` terms instead of two per evaluation.
    fn ode_weight_grads(&self, ode: &Ode, tape: &OdeTape<'_>, grads: &mut [f32]) {
        let n = tape.acts.len() / ode.inner.outputs;
        mm(
            Out::Add(self.params.of_mut(grads, ode.outer.w)),
            [ode.outer.inputs, ode.outer.outputs, n],
            Op::T(tape.acts),
            Op::N(&tape.d_outer),
        );
        if let Some(b) = ode.outer.b {
            add_col_sums(self.params.of_mut(grads, b), &tape.d_outer);
        }
        mm(
            Out::Add(self.params.of_mut(grads, ode.inner.w)),
            [ode.inner.inputs, ode.inner.outputs, n],
            Op::T(tape.ins),
            Op::N(&tape.d_inner),
        );
        if let Some(b) = ode.inner.b {
            add_col_sums(self.params.of_mut(grads, b), &tape.d_inner);
        }
    }

    /// The per-chunk forward pass from the last map to the loss, and in training the
    /// backward pass down to the gradient of the last map (`c.d_map`).
    pub(super) fn sequence(
        &self,
        c: &mut Chunk,
        batch: &BatchView<'_>,
        train: bool,
        mask: Option<&[f32]>,
    ) {
        let net = &self.net;
        if train {
            c.grads = vec![0.0f32; self.params.data.len()];
        }
        let (h, f) = (net.hidden, net.features);
        let (p, rows, samples) = (batch.periods, c.rows, c.samples);
        let (mc, mw) = net.map_shape();
        // Pooling.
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
        // LSTM over the pilots, time-major inside.
        let w = self.params.get(net.lstm.w);
        let (wx, wh) = w.split_at(f * 4 * h);
        let mut zx = vec![0.0f32; rows * 4 * h];
        mm(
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
                mm(
                    Out::Add(&mut z),
                    [samples, 4 * h, h],
                    Op::N(prev),
                    Op::N(wh),
                );
            }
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
        let d_hidden = match net.ode {
            Some(ode) => self.ode_part(c, batch, &ode, train, mask),
            None => self.held_part(c, batch, train, mask),
        };
        let Some(d_hidden) = d_hidden else {
            return;
        };
        // LSTM backward through time.
        let mut dzx = vec![0.0f32; rows * 4 * h];
        let mut dh_next = vec![0.0f32; samples * h];
        let mut dc_next = vec![0.0f32; samples * h];
        let (gw_x, gw_h) = self
            .params
            .of_mut(&mut c.grads, net.lstm.w)
            .split_at_mut(f * 4 * h);
        for t in (0..p).rev() {
            let mut dz = vec![0.0f32; samples * 4 * h];
            for s in 0..samples {
                let r = s * p + t;
                let at = (t * samples + s) * h;
                let g = &c.gates[(t * samples + s) * 4 * h..][..4 * h];
                let dzs = &mut dz[s * 4 * h..][..4 * h];
                for j in 0..h {
                    let (i, fg, gg, o) = (g[j], g[h + j], g[2 * h + j], g[3 * h + j]);
                    let tc = c.tcell[at + j];
                    let dh = d_hidden[r * h + j] + dh_next[s * h + j];
                    let dc = dc_next[s * h + j] + dh * o * (1.0 - tc * tc);
                    let prev = if t > 0 {
                        c.cell[at - samples * h + j]
                    } else {
                        0.0
                    };
                    dc_next[s * h + j] = dc * fg;
                    dzs[j] = dc * gg * i * (1.0 - i);
                    dzs[h + j] = dc * prev * fg * (1.0 - fg);
                    dzs[2 * h + j] = dc * i * (1.0 - gg * gg);
                    dzs[3 * h + j] = dh * tc * o * (1.0 - o);
                }
                dzx[r * 4 * h..][..4 * h].copy_from_slice(dzs);
            }
            if t > 0 {
                let prev = &c.hid[(t - 1) * samples * h..][..samples * h];
                mm(Out::Add(gw_h), [h, 4 * h, samples], Op::T(prev), Op::N(&dz));
                mm(
                    Out::Set(&mut dh_next),
                    [samples, h, 4 * h],
                    Op::N(&dz),
                    Op::T(wh),
                );
            }
        }
        mm(
            Out::Add(gw_x),
            [f, 4 * h, rows],
            Op::T(&c.feats),
            Op::N(&dzx),
        );
        if let Some(b) = net.lstm.b {
            add_col_sums(self.params.of_mut(&mut c.grads, b), &dzx);
        }
        let mut dfeats = vec![0.0f32; rows * f];
        mm(
            Out::Set(&mut dfeats),
            [rows, f, 4 * h],
            Op::N(&dzx),
            Op::T(wx),
        );
        // Pooling backward.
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
        let (h, n, cn) = (net.hidden, net.beams, net.channels);
        let (p, k, rows) = (batch.periods, batch.queries, c.rows);
        let hi = ode.inner.outputs;
        let stages = ode.solver.evals_per_step();
        let sub = ode.sub_steps;
        let evals = k * sub * stages;
        let base = c.first * p * k;
        let offset = |r: usize, q: usize| batch.offsets[base + r * k + q];
        let mut ins = vec![0.0f32; evals * rows * h];
        let mut acts = vec![0.0f32; evals * rows * hi];
        let mut steps = vec![0.0f32; k * rows];
        let mut s = c.hidden.clone();
        let mut states = vec![0.0f32; rows * k * h];
        for q in 0..k {
            for r in 0..rows {
                let dt = offset(r, q) - if q == 0 { 0.0 } else { offset(r, q - 1) };
                steps[q * rows + r] = if sub == 1 { dt } else { dt / sub as f32 };
            }
            let hs = &steps[q * rows..][..rows];
            for j in 0..sub {
                let e0 = (q * sub + j) * stages;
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
                        let k1 = eval(e0, &s);
                        axpy_rows(&mut s, &k1, h, |r| hs[r]);
                    }
                    OdeSolver::Heun => {
                        let k1 = eval(e0, &s);
                        let mut probe = s.clone();
                        axpy_rows(&mut probe, &k1, h, |r| hs[r]);
                        let k2 = eval(e0 + 1, &probe);
                        let sum: Vec<f32> = k1.iter().zip(&k2).map(|(a, b)| a + b).collect();
                        axpy_rows(&mut s, &sum, h, |r| hs[r] * 0.5);
                    }
                    OdeSolver::Rk4 => {
                        let k1 = eval(e0, &s);
                        let mut probe = s.clone();
                        axpy_rows(&mut probe, &k1, h, |r| hs[r] * 0.5);
                        let k2 = eval(e0 + 1, &probe);
                        probe.copy_from_slice(&s);
                        axpy_rows(&mut probe, &k2, h, |r| hs[r] * 0.5);
                        let k3 = eval(e0 + 2, &probe);
                        probe.copy_from_slice(&s);
                        axpy_rows(&mut probe, &k3, h, |r| hs[r]);
                        let k4 = eval(e0 + 3, &probe);
                        let sum: Vec<f32> = (0..k1.len())
                            .map(|i| k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i])
                            .collect();
                        axpy_rows(&mut s, &sum, h, |r| hs[r] / 6.0);
                    }
                }
            }
            for r in 0..rows {
                states[(r * k + q) * h..][..h].copy_from_slice(&s[r * h..][..h]);
            }
        }
        // Head.
        let qrows = rows * k;
        let mask = mask.map(|m| &m[base * h..][..qrows * h]);
        let dropped: Vec<f32> = match mask {
            Some(m) => states.iter().zip(m).map(|(a, b)| a * b).collect(),
            None => states.clone(),
        };
        let mut learned = lin_forward(self, &net.head, &dropped, qrows);
        if let Some(skip) = &net.skip {
            let prior = lin_forward(self, skip, &c.raw, rows);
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
                let g = 1.0 - (-(offset(qr / k, qr % k) * inv)).exp();
                gate[qr] = g;
                for v in row.iter_mut() {
                    *v *= g;
                }
            }
        }
        let channel = |raw: &[f32], r: usize, ch: usize| -> Vec<f32> {
            raw[(r * cn + ch) * n..][..n].to_vec()
        };
        let mut centre = vec![0.0f32; qrows];
        if let Some(b) = &net.bump {
            let sw = self.params.get(b.shift.w);
            let sb = b.shift.b.map_or(0.0, |s| self.params.get(s)[0]);
            let dot = |x: &[f32]| x.iter().zip(sw).map(|(a, b)| a * b).sum::<f32>() + sb;
            let kappa = self.params.get(b.log_kappa)[0].exp();
            let alpha = self.params.get(b.log_alpha)[0].exp();
            let gamma = self.params.get(b.gamma)[0];
            for r in 0..rows {
                let at_pilot = dot(&c.hidden[r * h..][..h]);
                let pos = channel(&c.raw, r, POSITION_CHANNEL);
                let peak = c.raw[(r * cn + PEAK_CHANNEL) * n];
                let velocity = c.raw[(r * cn + DRIFT_CHANNEL) * n] * (gamma / DRIFT_GAIN);
                for q in 0..k {
                    let qr = r * k + q;
                    let delta = dot(&states[qr * h..][..h]) - at_pilot;
                    let cen = (peak + offset(r, q) * velocity) + delta;
                    centre[qr] = cen;
                    for (z, &x) in logits[qr * n..][..n].iter_mut().zip(&pos) {
                        let d = x - cen;
                        *z += -(d * d * kappa + 1.0).ln() * alpha;
                    }
                }
            }
        }
        c.logits = logits;
        let labels = &batch.labels[base..base + qrows];
        Self::cross_entropy(c, n, batch.batch, train, |qr| labels[qr] as usize);
        if !train {
            return None;
        }
        // Backward: bump, anchor, skip, head.
        let dz = std::mem::take(&mut c.logits);
        let mut d_states = vec![0.0f32; qrows * h];
        let mut d_hidden = vec![0.0f32; rows * h];
        if let Some(b) = &net.bump {
            let sw = self.params.get(b.shift.w).to_vec();
            let kappa = self.params.get(b.log_kappa)[0].exp();
            let alpha = self.params.get(b.log_alpha)[0].exp();
            let (mut d_lk, mut d_la, mut d_gamma, mut d_sb) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            let mut d_sw = vec![0.0f32; h];
            for r in 0..rows {
                let pos = channel(&c.raw, r, POSITION_CHANNEL);
                let drift = c.raw[(r * cn + DRIFT_CHANNEL) * n];
                let mut d_at = 0.0f32;
                for q in 0..k {
                    let qr = r * k + q;
                    let mut dc = 0.0f32;
                    for (j, &x) in pos.iter().enumerate() {
                        let d = x - centre[qr];
                        let g = dz[qr * n + j];
                        let qd = 1.0 + kappa * d * d;
                        dc += g * 2.0 * alpha * kappa * d / qd;
                        d_la += f64::from(g * -(qd.ln() * alpha));
                        d_lk += f64::from(g * -(alpha * kappa * d * d / qd));
                    }
                    d_gamma += f64::from(dc * offset(r, q) * drift / DRIFT_GAIN);
                    d_sb += f64::from(dc);
                    d_at -= dc;
                    let st = &states[qr * h..][..h];
                    for j in 0..h {
                        d_sw[j] += dc * st[j];
                        d_states[qr * h + j] += dc * sw[j];
                    }
                }
                d_sb += f64::from(d_at);
                let hr = &c.hidden[r * h..][..h];
                for j in 0..h {
                    d_sw[j] += d_at * hr[j];
                    d_hidden[r * h + j] += d_at * sw[j];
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
        let mut d_learned = dz;
        if let (Some(a), Some(inv)) = (net.anchor, inv_tau) {
            let mut d_lt = 0.0f64;
            for (qr, row) in d_learned.chunks_exact_mut(n).enumerate() {
                let t = offset(qr / k, qr % k);
                let dg: f32 = row
                    .iter()
                    .zip(&learned[qr * n..][..n])
                    .map(|(a, b)| a * b)
                    .sum();
                d_lt += f64::from(dg * -(t * inv * (-(t * inv)).exp()));
                for v in row.iter_mut() {
                    *v *= gate[qr];
                }
            }
            self.params.of_mut(&mut c.grads, a)[0] += d_lt as f32;
        }
        if let Some(skip) = &net.skip {
            let mut d_prior = vec![0.0f32; rows * n];
            for (qr, row) in d_learned.chunks_exact(n).enumerate() {
                for (a, &b) in d_prior[(qr / k) * n..][..n].iter_mut().zip(row) {
                    *a += b;
                }
            }
            lin_backward(self, skip, &c.raw, &d_prior, rows, &mut c.grads, false);
        }
        let d_dropped = lin_backward(
            self,
            &net.head,
            &dropped,
            &d_learned,
            qrows,
            &mut c.grads,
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
        // ODE backward, query by query, step by step, stage by stage.
        let mut tape = OdeTape {
            ins: &ins,
            acts: &acts,
            d_outer: vec![0.0f32; ins.len()],
            d_inner: vec![0.0f32; acts.len()],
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
            let hs = &steps[q * rows..][..rows];
            for j in (0..sub).rev() {
                let e0 = (q * sub + j) * stages;
                let scaled = |v: &[f32], f: &dyn Fn(usize) -> f32| -> Vec<f32> {
                    let mut out = vec![0.0f32; v.len()];
                    axpy_rows(&mut out, v, h, f);
                    out
                };
                match ode.solver {
                    OdeSolver::Euler => {
                        let gk1 = scaled(&g, &|r| hs[r]);
                        let gp0 = self.ode_eval_back(ode, &mut tape, e0, &gk1);
                        for (a, b) in g.iter_mut().zip(gp0) {
                            *a += b;
                        }
                    }
                    OdeSolver::Heun => {
                        let w = scaled(&g, &|r| hs[r] * 0.5);
                        let gp1 = self.ode_eval_back(ode, &mut tape, e0 + 1, &w);
                        let mut gk1 = w;
                        axpy_rows(&mut gk1, &gp1, h, |r| hs[r]);
                        let gp0 = self.ode_eval_back(ode, &mut tape, e0, &gk1);
                        for i in 0..g.len() {
                            g[i] += gp1[i] + gp0[i];
                        }
                    }
                    OdeSolver::Rk4 => {
                        let w = scaled(&g, &|r| hs[r] / 6.0);
                        let gp3 = self.ode_eval_back(ode, &mut tape, e0 + 3, &w);
                        let mut gk3: Vec<f32> = w.iter().map(|v| v * 2.0).collect();
                        axpy_rows(&mut gk3, &gp3, h, |r| hs[r]);
                        let gp2 = self.ode_eval_back(ode, &mut tape, e0 + 2, &gk3);
                        let mut gk2: Vec<f32> = w.iter().map(|v| v * 2.0).collect();
                        axpy_rows(&mut gk2, &gp2, h, |r| hs[r] * 0.5);
                        let gp1 = self.ode_eval_back(ode, &mut tape, e0 + 1, &gk2);
                        let mut gk1 = w;
                        axpy_rows(&mut gk1, &gp1, h, |r| hs[r] * 0.5);
                        let gp0 = self.ode_eval_back(ode, &mut tape, e0, &gk1);
                        for i in 0..g.len() {
                            g[i] += gp3[i] + gp2[i] + gp1[i] + gp0[i];
                        }
                    }
                }
            }
        }
        self.ode_weight_grads(ode, &tape, &mut c.grads);
        for (a, b) in d_hidden.iter_mut().zip(g) {
            *a += b;
        }
        Some(d_hidden)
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

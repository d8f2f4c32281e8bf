//! The feature extractor on chunks: input BatchNorm, `(1, k)` convolutions as patch
//! products, BatchNorm in training mode (statistics of the whole batch, summed chunk by
//! chunk in order) or with running statistics, ReLU, and the backward pass through them.

use super::gemm::{add_bias, add_col_sums, Op, Out};
use super::net::{Bn, Conv, NetState, Running};
use super::step::{BatchView, Chunk};
use rayon::prelude::*;

/// Per-channel sums of `f(chunk)` over all chunks, in chunk order.
fn channel_sums(
    chunks: &mut [Chunk],
    channels: usize,
    f: impl Fn(&Chunk) -> Vec<f64> + Sync + Send,
) -> Vec<f64> {
    let parts: Vec<Vec<f64>> = chunks.par_iter().map(f).collect();
    let mut total = vec![0.0f64; channels];
    for p in parts {
        for (t, v) in total.iter_mut().zip(p) {
            *t += v;
        }
    }
    total
}

/// `x[m][c]`: per channel, `sum_m g(x, y)` in f64.
fn per_channel(x: &[f32], y: &[f32], c: usize, g: impl Fn(f32, f32) -> f64) -> Vec<f64> {
    let mut s = vec![0.0f64; c];
    for (xr, yr) in x.chunks_exact(c).zip(y.chunks_exact(c)) {
        for j in 0..c {
            s[j] += g(xr[j], yr[j]);
        }
    }
    s
}

impl NetState {
    /// Normalises `chunk.norm_in[bn.run]` into `norm_hat` and returns `gamma * hat +
    /// beta` (with ReLU when `relu`), using `stats` (mean, variance).
    fn bn_apply(&self, c: &mut Chunk, bn: &Bn, mean: &[f32], var: &[f32], relu: bool) -> Vec<f32> {
        let gamma = self.params.get(bn.gamma);
        let beta = self.params.get(bn.beta);
        let inv: Vec<f32> = var.iter().map(|v| 1.0 / (v + bn.eps).sqrt()).collect();
        let x = &c.norm_in[bn.run];
        let mut hat = vec![0.0f32; x.len()];
        let mut y = vec![0.0f32; x.len()];
        let ch = bn.channels;
        for ((xr, hr), yr) in x
            .chunks_exact(ch)
            .zip(hat.chunks_exact_mut(ch))
            .zip(y.chunks_exact_mut(ch))
        {
            for j in 0..ch {
                let h = (xr[j] - mean[j]) * inv[j];
                hr[j] = h;
                let v = gamma[j] * h + beta[j];
                yr[j] = if relu {
                    crate::engine::kernels::relu(v)
                } else {
                    v
                };
            }
        }
        c.norm_hat[bn.run] = hat;
        y
    }

    /// BatchNorm over the chunks' `norm_in[bn.run]`: batch statistics in training
    /// (returned), running statistics otherwise; writes each chunk's output map `out`.
    fn bn_layer(
        &self,
        chunks: &mut [Chunk],
        bn: &Bn,
        out: usize,
        relu: bool,
        train: bool,
    ) -> Option<Running> {
        let ch = bn.channels;
        let (mean, var) = if train {
            let count: usize = chunks.iter().map(|c| c.norm_in[bn.run].len() / ch).sum();
            let sum = channel_sums(chunks, ch, |c| {
                let x = &c.norm_in[bn.run];
                per_channel(x, x, ch, |a, _| f64::from(a))
            });
            let mean: Vec<f32> = sum.iter().map(|s| (s / count as f64) as f32).collect();
            let sq = channel_sums(chunks, ch, |c| {
                let x = &c.norm_in[bn.run];
                let mut s = vec![0.0f64; ch];
                for xr in x.chunks_exact(ch) {
                    for j in 0..ch {
                        let d = f64::from(xr[j] - mean[j]);
                        s[j] += d * d;
                    }
                }
                s
            });
            let var: Vec<f32> = sq.iter().map(|s| (s / count as f64) as f32).collect();
            (mean, var)
        } else {
            let r = &self.running[bn.run];
            (r.mean.clone(), r.var.clone())
        };
        chunks.par_iter_mut().for_each(|c| {
            let y = self.bn_apply(c, bn, &mean, &var, relu);
            c.maps[out] = y;
        });
        train.then_some(Running { mean, var })
    }

    /// Forward pass of the extractor up to the last map; returns the batch statistics
    /// of every BatchNorm (training), by running index.
    pub(super) fn extract_forward(
        &self,
        chunks: &mut [Chunk],
        batch: &BatchView<'_>,
        train: bool,
    ) -> Vec<Running> {
        let net = &self.net;
        let (cn, n, p) = (net.channels, net.beams, batch.periods);
        let nbn = self.running.len();
        chunks.par_iter_mut().for_each(|c| {
            c.norm_in = vec![Vec::new(); nbn];
            c.norm_hat = vec![Vec::new(); nbn];
            c.maps = vec![Vec::new(); net.convs.len() + 1];
            c.patches = vec![Vec::new(); net.convs.len()];
            let mut raw = vec![0.0f32; c.rows * cn * n];
            let mut x = vec![0.0f32; c.rows * n * cn];
            for s in 0..c.samples {
                for pi in 0..p {
                    let r = s * p + pi;
                    for ch in 0..cn {
                        let from = (((c.first + s) * cn + ch) * p + pi) * n;
                        let src = &batch.pilots[from..from + n];
                        raw[(r * cn + ch) * n..][..n].copy_from_slice(src);
                        for (w, &v) in src.iter().enumerate() {
                            x[(r * n + w) * cn + ch] = v;
                        }
                    }
                }
            }
            c.raw = raw;
            match net.input_bn {
                Some(bn) => c.norm_in[bn.run] = x,
                None => c.maps[0] = x,
            }
        });
        let mut stats: Vec<Option<Running>> = vec![None; nbn];
        if let Some(bn) = net.input_bn {
            stats[bn.run] = self.bn_layer(chunks, &bn, 0, false, train);
        }
        for (l, conv) in net.convs.iter().enumerate() {
            chunks.par_iter_mut().for_each(|c| {
                let pre = self.conv_forward(c, conv, l);
                match conv.bn {
                    Some(bn) => c.norm_in[bn.run] = pre,
                    None => {
                        c.maps[l + 1] = pre.into_iter().map(crate::engine::kernels::relu).collect();
                    }
                }
            });
            if let Some(bn) = conv.bn {
                stats[bn.run] = self.bn_layer(chunks, &bn, l + 1, true, train);
            }
        }
        stats.into_iter().flatten().collect()
    }

    /// Patches of conv `l` from `maps[l]` and the conv's output before BatchNorm,
    /// `[rows * wout][cout]`.
    fn conv_forward(&self, c: &mut Chunk, conv: &Conv, l: usize) -> Vec<f32> {
        let (cin, k, wout) = (conv.cin, conv.k, conv.wout);
        let x = &c.maps[l];
        let cols = cin * k;
        let mut patches = vec![0.0f32; c.rows * wout * cols];
        for r in 0..c.rows {
            let xr = &x[r * conv.win * cin..][..conv.win * cin];
            for j in 0..wout {
                let pr = &mut patches[(r * wout + j) * cols..][..cols];
                for t in 0..k {
                    let pos = (j * conv.stride + t) as isize - conv.pad as isize;
                    if pos < 0 || pos as usize >= conv.win {
                        continue;
                    }
                    let xp = &xr[pos as usize * cin..][..cin];
                    for ci in 0..cin {
                        pr[ci * k + t] = xp[ci];
                    }
                }
            }
        }
        let m = c.rows * wout;
        let mut out = vec![0.0f32; m * conv.cout];
        self.mm(
            Out::Set(&mut out),
            [m, conv.cout, cols],
            Op::N(&patches),
            Op::T(self.params.get(conv.w)),
        );
        if let Some(b) = conv.b {
            add_bias(&mut out, self.params.get(b));
        }
        c.patches[l] = patches;
        out
    }

    /// BatchNorm backward: `dy` (by chunk) is the gradient of the BatchNorm's output;
    /// writes gamma's and beta's gradients to `grads` and returns, by chunk, the
    /// gradient of its input.
    fn bn_backward(
        &self,
        chunks: &mut [Chunk],
        bn: &Bn,
        dys: Vec<Vec<f32>>,
        stats: &Running,
        grads: &mut [f32],
    ) -> Vec<Vec<f32>> {
        let ch = bn.channels;
        let count: usize = chunks.iter().map(|c| c.norm_hat[bn.run].len() / ch).sum();
        let parts: Vec<(Vec<f64>, Vec<f64>)> = chunks
            .par_iter()
            .zip(&dys)
            .map(|(c, dy)| {
                let hat = &c.norm_hat[bn.run];
                (
                    per_channel(dy, dy, ch, |a, _| f64::from(a)),
                    per_channel(dy, hat, ch, |a, h| f64::from(a) * f64::from(h)),
                )
            })
            .collect();
        let mut sum_dy = vec![0.0f64; ch];
        let mut sum_dyh = vec![0.0f64; ch];
        for (a, b) in parts {
            for j in 0..ch {
                sum_dy[j] += a[j];
                sum_dyh[j] += b[j];
            }
        }
        for (g, s) in self.params.of_mut(grads, bn.gamma).iter_mut().zip(&sum_dyh) {
            *g += *s as f32;
        }
        for (g, s) in self.params.of_mut(grads, bn.beta).iter_mut().zip(&sum_dy) {
            *g += *s as f32;
        }
        let gamma = self.params.get(bn.gamma);
        let scale: Vec<f32> = (0..ch)
            .map(|j| gamma[j] / (stats.var[j] + bn.eps).sqrt())
            .collect();
        let mean_dy: Vec<f32> = sum_dy.iter().map(|s| (s / count as f64) as f32).collect();
        let mean_dyh: Vec<f32> = sum_dyh.iter().map(|s| (s / count as f64) as f32).collect();
        chunks
            .par_iter()
            .zip(dys)
            .map(|(c, mut dy)| {
                let hat = &c.norm_hat[bn.run];
                for (dr, hr) in dy.chunks_exact_mut(ch).zip(hat.chunks_exact(ch)) {
                    for j in 0..ch {
                        dr[j] = scale[j] * (dr[j] - mean_dy[j] - hr[j] * mean_dyh[j]);
                    }
                }
                dy
            })
            .collect()
    }

    /// Backward pass of the extractor from each chunk's `d_map` (the gradient of the
    /// last map), with the batch statistics the forward pass used; parameter gradients
    /// go to the chunks' `grads` (convolutions) and to `grads` (BatchNorm, whose sums
    /// span the batch).
    pub(super) fn extract_backward(
        &self,
        chunks: &mut [Chunk],
        stats: &[Running],
        grads: &mut [f32],
    ) {
        let net = &self.net;
        for (l, conv) in net.convs.iter().enumerate().rev() {
            // Through the ReLU.
            let dys: Vec<Vec<f32>> = chunks
                .par_iter_mut()
                .map(|c| {
                    let mut d = std::mem::take(&mut c.d_map);
                    for (g, &a) in d.iter_mut().zip(&c.maps[l + 1]) {
                        if a <= 0.0 {
                            *g = 0.0;
                        }
                    }
                    d
                })
                .collect();
            let dus = match conv.bn {
                Some(bn) => self.bn_backward(chunks, &bn, dys, &stats[bn.run], grads),
                None => dys,
            };
            let need_input = l > 0 || net.input_bn.is_some();
            chunks.par_iter_mut().zip(dus).for_each(|(c, du)| {
                self.conv_backward(c, conv, l, &du, need_input);
            });
        }
        if let Some(bn) = net.input_bn {
            let dys: Vec<Vec<f32>> = chunks
                .iter_mut()
                .map(|c| std::mem::take(&mut c.d_map))
                .collect();
            self.bn_backward(chunks, &bn, dys, &stats[bn.run], grads);
        }
    }

    /// Conv `l` backward from `du` (gradient of its pre-BatchNorm output): weight and
    /// bias gradients into the chunk's `grads`, and (if `need_input`) the gradient of
    /// `maps[l]` into `d_map`.
    fn conv_backward(&self, c: &mut Chunk, conv: &Conv, l: usize, du: &[f32], need_input: bool) {
        let (cin, k, wout) = (conv.cin, conv.k, conv.wout);
        let cols = cin * k;
        let m = c.rows * wout;
        let patches = &c.patches[l];
        self.mm(
            Out::Add(self.params.of_mut(&mut c.grads, conv.w)),
            [conv.cout, cols, m],
            Op::T(du),
            Op::N(patches),
        );
        if let Some(b) = conv.b {
            add_col_sums(self.params.of_mut(&mut c.grads, b), du);
        }
        if !need_input {
            return;
        }
        let mut dp = vec![0.0f32; m * cols];
        self.mm(
            Out::Set(&mut dp),
            [m, cols, conv.cout],
            Op::N(du),
            Op::N(self.params.get(conv.w)),
        );
        let mut dx = vec![0.0f32; c.rows * conv.win * cin];
        for r in 0..c.rows {
            let dxr = &mut dx[r * conv.win * cin..][..conv.win * cin];
            for j in 0..wout {
                let pr = &dp[(r * wout + j) * cols..][..cols];
                for t in 0..k {
                    let pos = (j * conv.stride + t) as isize - conv.pad as isize;
                    if pos < 0 || pos as usize >= conv.win {
                        continue;
                    }
                    let xp = &mut dxr[pos as usize * cin..][..cin];
                    for ci in 0..cin {
                        xp[ci] += pr[ci * k + t];
                    }
                }
            }
        }
        c.d_map = dx;
    }
}

//! The arithmetic of the native forward pass: dense layers on plain `f32` slices, a
//! rational `tanh` and the sigmoid built from it. Every function here is
//! `#[inline(always)]` so that it is compiled into, and vectorised with the CPU features
//! of, the caller in [`super::NativeModel`] (AVX2 + FMA when the CPU has them).

/// A dense layer `y = x W + b` with `W` row-major `[inputs][outputs]` (burn's `Linear`
/// layout), so that the product is a sequence of contiguous `axpy`s over the outputs.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Dense {
    /// Weights, `inputs * outputs` values, row `i` multiplies input `i` (64-byte aligned,
    /// so that rows of a multiple of 16 outputs start on a cache line).
    pub weight: Aligned,
    /// Bias, `outputs` values (zeros for a layer without bias).
    pub bias: Vec<f32>,
    /// Number of inputs.
    pub inputs: usize,
    /// Number of outputs.
    pub outputs: usize,
}

impl Dense {
    /// A layer from its weights `[inputs][outputs]` and optional bias.
    pub fn new(weight: Vec<f32>, bias: Option<Vec<f32>>, inputs: usize, outputs: usize) -> Self {
        assert_eq!(weight.len(), inputs * outputs, "Dense: weight size");
        let bias = bias.unwrap_or_else(|| vec![0.0; outputs]);
        assert_eq!(bias.len(), outputs, "Dense: bias size");
        Self {
            weight: Aligned::from_slice(&weight),
            bias,
            inputs,
            outputs,
        }
    }

    /// `y = x W + b` on instruction set `ISA` (see [`Dense::accumulate`]): one user's
    /// `Dense::forward_many`, the reference the tests check that against.
    #[cfg(test)]
    #[inline(always)]
    pub(crate) fn forward<const ISA: u8>(&self, x: &[f32], y: &mut [f32]) {
        y.copy_from_slice(&self.bias);
        self.accumulate::<ISA>(x, y);
    }

    /// `y += x W` (no bias) on instruction set `ISA`.
    ///
    /// With AVX-512 (AVX2), outputs are taken 32 (16) at a time and accumulated over
    /// all inputs in four independent pairs of vector registers (inputs `i mod 4`), which
    /// hides the FMA latency and touches `y` once. Leftover columns, and the portable
    /// path, take four weight rows per pass over `y`.
    ///
    /// Crate-private: `ISA` must not exceed what the CPU has, which only
    /// [`super::NativeModel`]'s dispatch guarantees.
    #[inline(always)]
    pub(crate) fn accumulate<const ISA: u8>(&self, x: &[f32], y: &mut [f32]) {
        debug_assert_eq!(x.len(), self.inputs);
        debug_assert_eq!(y.len(), self.outputs);
        let n = self.outputs;
        // SAFETY: ISA is AVX512 or AVX2 only inside the forward pass compiled for, and
        // dispatched to only on, a CPU with those features; the slices' lengths are checked
        // by `Dense::new` and the debug assertions above.
        let done = match ISA {
            #[cfg(target_arch = "x86_64")]
            AVX512 => unsafe { x86::accumulate_avx512(&self.weight, n, x, y) },
            #[cfg(target_arch = "x86_64")]
            AVX2 => unsafe { x86::accumulate_avx2(&self.weight, n, x, y) },
            _ => 0,
        };
        if done < n {
            accumulate_rows::<ISA>(&self.weight, n, done, x, &mut y[done..]);
        }
    }
}

/// Instruction set: what the target guarantees, no FMA.
pub(crate) const PORTABLE: u8 = 0;
/// Instruction set: AVX2 and FMA.
pub(crate) const AVX2: u8 = 1;
/// Instruction set: AVX-512F (with AVX2 and FMA).
pub(crate) const AVX512: u8 = 2;

/// `y += x W[:, from..]` for a row-major `W` with `n` columns, four rows per pass.
#[inline(always)]
pub(super) fn accumulate_rows<const ISA: u8>(
    w: &[f32],
    n: usize,
    from: usize,
    x: &[f32],
    y: &mut [f32],
) {
    let fma = ISA > PORTABLE;
    let mut blocks = w.chunks_exact(4 * n);
    let mut xs = x.chunks_exact(4);
    for (wb, x4) in (&mut blocks).zip(&mut xs) {
        let w0 = &wb[from..n];
        let w1 = &wb[n + from..2 * n];
        let w2 = &wb[2 * n + from..3 * n];
        let w3 = &wb[3 * n + from..4 * n];
        let (a, b, c, d) = (x4[0], x4[1], x4[2], x4[3]);
        for ((((yj, &p), &q), &r), &t) in y.iter_mut().zip(w0).zip(w1).zip(w2).zip(w3) {
            *yj = if fma {
                t.mul_add(d, r.mul_add(c, q.mul_add(b, p.mul_add(a, *yj))))
            } else {
                *yj + p * a + q * b + r * c + t * d
            };
        }
    }
    for (&xi, row) in xs
        .remainder()
        .iter()
        .zip(blocks.remainder().chunks_exact(n))
    {
        axpy(fma, xi, &row[from..], y);
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! Column-blocked `y += x W` with explicit AVX-512 and AVX2 intrinsics.
    use std::arch::x86_64::*;

    /// Columns `0..n / 32 * 32` of `y += x W`; returns how many columns it did.
    ///
    /// # Safety
    /// The CPU must have AVX-512F; `w.len() == x.len() * n`, `y.len() == n`.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn accumulate_avx512(w: &[f32], n: usize, x: &[f32], y: &mut [f32]) -> usize {
        let m = x.len();
        let blocked = n / 32 * 32;
        let wp = w.as_ptr();
        for j0 in (0..blocked).step_by(32) {
            let mut a = [_mm512_setzero_ps(); 8];
            let mut i = 0;
            while i + 4 <= m {
                for r in 0..4 {
                    let xv = _mm512_set1_ps(*x.get_unchecked(i + r));
                    let row = wp.add((i + r) * n + j0);
                    a[2 * r] = _mm512_fmadd_ps(xv, _mm512_loadu_ps(row), a[2 * r]);
                    a[2 * r + 1] = _mm512_fmadd_ps(xv, _mm512_loadu_ps(row.add(16)), a[2 * r + 1]);
                }
                i += 4;
            }
            while i < m {
                let xv = _mm512_set1_ps(*x.get_unchecked(i));
                let row = wp.add(i * n + j0);
                a[0] = _mm512_fmadd_ps(xv, _mm512_loadu_ps(row), a[0]);
                a[1] = _mm512_fmadd_ps(xv, _mm512_loadu_ps(row.add(16)), a[1]);
                i += 1;
            }
            let lo = _mm512_add_ps(_mm512_add_ps(a[0], a[2]), _mm512_add_ps(a[4], a[6]));
            let hi = _mm512_add_ps(_mm512_add_ps(a[1], a[3]), _mm512_add_ps(a[5], a[7]));
            let yp = y.as_mut_ptr().add(j0);
            _mm512_storeu_ps(yp, _mm512_add_ps(_mm512_loadu_ps(yp), lo));
            _mm512_storeu_ps(yp.add(16), _mm512_add_ps(_mm512_loadu_ps(yp.add(16)), hi));
        }
        blocked
    }

    /// Columns `0..n / 16 * 16` of `y += x W`; returns how many columns it did.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA; `w.len() == x.len() * n`, `y.len() == n`.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn accumulate_avx2(w: &[f32], n: usize, x: &[f32], y: &mut [f32]) -> usize {
        let m = x.len();
        let blocked = n / 16 * 16;
        let wp = w.as_ptr();
        for j0 in (0..blocked).step_by(16) {
            let mut a = [_mm256_setzero_ps(); 8];
            let mut i = 0;
            while i + 4 <= m {
                for r in 0..4 {
                    let xv = _mm256_set1_ps(*x.get_unchecked(i + r));
                    let row = wp.add((i + r) * n + j0);
                    a[2 * r] = _mm256_fmadd_ps(xv, _mm256_loadu_ps(row), a[2 * r]);
                    a[2 * r + 1] = _mm256_fmadd_ps(xv, _mm256_loadu_ps(row.add(8)), a[2 * r + 1]);
                }
                i += 4;
            }
            while i < m {
                let xv = _mm256_set1_ps(*x.get_unchecked(i));
                let row = wp.add(i * n + j0);
                a[0] = _mm256_fmadd_ps(xv, _mm256_loadu_ps(row), a[0]);
                a[1] = _mm256_fmadd_ps(xv, _mm256_loadu_ps(row.add(8)), a[1]);
                i += 1;
            }
            let lo = _mm256_add_ps(_mm256_add_ps(a[0], a[2]), _mm256_add_ps(a[4], a[6]));
            let hi = _mm256_add_ps(_mm256_add_ps(a[1], a[3]), _mm256_add_ps(a[5], a[7]));
            let yp = y.as_mut_ptr().add(j0);
            _mm256_storeu_ps(yp, _mm256_add_ps(_mm256_loadu_ps(yp), lo));
            _mm256_storeu_ps(yp.add(8), _mm256_add_ps(_mm256_loadu_ps(yp.add(8)), hi));
        }
        blocked
    }
}

/// `f32` values in 64-byte aligned storage (a vector register of AVX-512, a cache line):
/// unaligned rows would make many vector loads straddle two cache lines.
#[derive(Clone, Debug, PartialEq)]
pub struct Aligned {
    blocks: Vec<Line>,
    len: usize,
}

#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
struct Line([f32; 16]);

impl Aligned {
    /// A copy of `values`.
    pub fn from_slice(values: &[f32]) -> Self {
        let mut blocks = vec![Line([0.0; 16]); values.len().div_ceil(16)];
        for (b, chunk) in blocks.iter_mut().zip(values.chunks(16)) {
            b.0[..chunk.len()].copy_from_slice(chunk);
        }
        Self {
            blocks,
            len: values.len(),
        }
    }
}

impl std::ops::Deref for Aligned {
    type Target = [f32];

    fn deref(&self) -> &[f32] {
        // SAFETY: `Line` is `repr(C)` over `[f32; 16]` with no padding (64 bytes), so the
        // blocks are `16 * blocks.len() >= len` contiguous, initialised `f32`s.
        unsafe { std::slice::from_raw_parts(self.blocks.as_ptr().cast::<f32>(), self.len) }
    }
}

/// `y += a x` (fused multiply-adds when `fma`).
#[inline(always)]
pub fn axpy(fma: bool, a: f32, x: &[f32], y: &mut [f32]) {
    for (yj, &xj) in y.iter_mut().zip(x) {
        *yj = if fma {
            a.mul_add(xj, *yj)
        } else {
            *yj + a * xj
        };
    }
}

/// `max(x, 0)` that keeps a NaN (`f32::max` would turn it into 0 and hide it, where
/// burn's ReLU propagates it to the loss or the probabilities, which then fail).
#[inline(always)]
pub fn relu(x: f32) -> f32 {
    if x.is_nan() {
        x
    } else {
        x.max(0.0)
    }
}

/// `tanh` as the (13, 6) rational approximation used by Eigen for `float`: within a few
/// ulp of the correctly rounded value on all of `f32` (saturates beyond |x| = 7.9).
#[inline(always)]
pub fn tanh(x: f32) -> f32 {
    const A1: f32 = 4.893_524_6e-3;
    const A3: f32 = 6.372_619_3e-4;
    const A5: f32 = 1.485_722_4e-5;
    const A7: f32 = 5.122_297e-8;
    const A9: f32 = -8.604_671e-11;
    const A11: f32 = 2.000_188e-13;
    const A13: f32 = -2.760_768_5e-16;
    const B0: f32 = 4.893_525e-3;
    const B2: f32 = 2.268_434_6e-3;
    const B4: f32 = 1.185_347_1e-4;
    const B6: f32 = 1.198_258_4e-6;
    let x = x.clamp(-7.905_311, 7.905_311);
    let x2 = x * x;
    let p = (((((A13 * x2 + A11) * x2 + A9) * x2 + A7) * x2 + A5) * x2 + A3) * x2 + A1;
    let q = ((B6 * x2 + B4) * x2 + B2) * x2 + B0;
    x * p / q
}

/// The logistic sigmoid, `(1 + tanh(x / 2)) / 2`.
#[inline(always)]
pub fn sigmoid(x: f32) -> f32 {
    0.5 + 0.5 * tanh(0.5 * x)
}

/// `tanh` on every element.
#[inline(always)]
pub fn tanh_all(v: &mut [f32]) {
    for x in v {
        *x = tanh(*x);
    }
}

/// Softmax of `v` in place (max-shifted).
#[inline(always)]
pub fn softmax(v: &mut [f32]) {
    let m = v.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    for x in v.iter_mut() {
        *x = (*x - m).exp();
        sum += *x;
    }
    for x in v.iter_mut() {
        *x /= sum;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rational_tanh_is_within_a_few_ulp_of_std() {
        let mut worst = 0.0f32;
        for i in -200_000..=200_000 {
            let x = i as f32 * 1e-4;
            let (a, b) = (tanh(x), x.tanh());
            worst = worst.max((a - b).abs());
        }
        for x in [-1e30f32, -50.0, 50.0, 1e30, 1e-30, -1e-30] {
            assert!((tanh(x) - x.tanh()).abs() < 1e-6, "tanh({x})");
        }
        assert!(worst < 1e-6, "worst |tanh - std| = {worst}");
        assert!(tanh(f32::NAN).is_nan());
        assert!((sigmoid(0.3) - 1.0 / (1.0 + (-0.3f32).exp())).abs() < 1e-7);
    }

    #[test]
    fn aligned_storage_keeps_values_and_alignment() {
        let v: Vec<f32> = (0..37).map(|i| i as f32).collect();
        let a = Aligned::from_slice(&v);
        assert_eq!(&a[..], &v[..]);
        assert_eq!(a.as_ptr() as usize % 64, 0);
        assert!(Aligned::from_slice(&[]).is_empty());
    }

    #[test]
    fn dense_matches_the_definition_with_and_without_fma() {
        // Sizes around the column blocks (16, 32) and the four row accumulators.
        for (n_in, n_out) in [(7, 9), (8, 16), (13, 21), (1, 3), (5, 8), (6, 40), (9, 64)] {
            let w: Vec<f32> = (0..n_in * n_out).map(|i| (i as f32 * 0.37).sin()).collect();
            let b: Vec<f32> = (0..n_out).map(|j| j as f32 * 0.1).collect();
            let d = Dense::new(w.clone(), Some(b.clone()), n_in, n_out);
            let x: Vec<f32> = (0..n_in).map(|i| i as f32 - 2.0).collect();
            let (mut y1, mut y2) = (vec![0.0; n_out], vec![0.0; n_out]);
            d.forward::<PORTABLE>(&x, &mut y1);
            match super::super::detect_simd() {
                super::super::Simd::Avx512 => d.forward::<AVX512>(&x, &mut y2),
                super::super::Simd::Avx2 => d.forward::<AVX2>(&x, &mut y2),
                super::super::Simd::Portable => d.forward::<PORTABLE>(&x, &mut y2),
            }
            for j in 0..n_out {
                let want: f32 = b[j] + (0..n_in).map(|i| x[i] * w[i * n_out + j]).sum::<f32>();
                assert!(
                    (y1[j] - want).abs() < 1e-5 && (y2[j] - want).abs() < 1e-5,
                    "{n_in}x{n_out}, output {j}: {} {} vs {want}",
                    y1[j],
                    y2[j]
                );
            }
        }
    }
}

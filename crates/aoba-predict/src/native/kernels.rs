//! The arithmetic of the native forward pass: dense layers on plain `f32` slices, a
//! rational `tanh` and the sigmoid built from it. Every function here is
//! `#[inline(always)]` so that it is compiled into, and vectorised with the CPU features
//! of, the caller in [`super::NativeModel`] (AVX2 + FMA when the CPU has them).

/// A dense layer `y = x W + b` with `W` row-major `[inputs][outputs]` (burn's `Linear`
/// layout), so that the product is a sequence of contiguous `axpy`s over the outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Dense {
    /// Weights, `inputs * outputs` values, row `i` multiplies input `i`.
    pub weight: Vec<f32>,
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
            weight,
            bias,
            inputs,
            outputs,
        }
    }

    /// `y = x W + b`.
    #[inline(always)]
    pub fn forward<const FMA: bool>(&self, x: &[f32], y: &mut [f32]) {
        y.copy_from_slice(&self.bias);
        self.accumulate::<FMA>(x, y);
    }

    /// `y += x W` (no bias). Four weight rows per pass over `y`, so that `y` is loaded
    /// and stored a quarter as often as with one `axpy` per row.
    #[inline(always)]
    pub fn accumulate<const FMA: bool>(&self, x: &[f32], y: &mut [f32]) {
        debug_assert_eq!(x.len(), self.inputs);
        debug_assert_eq!(y.len(), self.outputs);
        let n = self.outputs;
        let mut blocks = self.weight.chunks_exact(4 * n);
        let mut xs = x.chunks_exact(4);
        for (w, x4) in (&mut blocks).zip(&mut xs) {
            let (w0, rest) = w.split_at(n);
            let (w1, rest) = rest.split_at(n);
            let (w2, w3) = rest.split_at(n);
            let (a, b, c, d) = (x4[0], x4[1], x4[2], x4[3]);
            for ((((yj, &p), &q), &r), &t) in y.iter_mut().zip(w0).zip(w1).zip(w2).zip(w3) {
                *yj = if FMA {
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
            axpy::<FMA>(xi, row, y);
        }
    }
}

/// `y += a x`.
#[inline(always)]
pub fn axpy<const FMA: bool>(a: f32, x: &[f32], y: &mut [f32]) {
    for (yj, &xj) in y.iter_mut().zip(x) {
        *yj = if FMA {
            a.mul_add(xj, *yj)
        } else {
            *yj + a * xj
        };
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
    fn dense_matches_the_definition_with_and_without_fma() {
        let (n_in, n_out) = (7, 9);
        let w: Vec<f32> = (0..n_in * n_out).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..n_out).map(|j| j as f32 * 0.1).collect();
        let d = Dense::new(w.clone(), Some(b.clone()), n_in, n_out);
        let x: Vec<f32> = (0..n_in).map(|i| i as f32 - 2.0).collect();
        let (mut y1, mut y2) = (vec![0.0; n_out], vec![0.0; n_out]);
        d.forward::<true>(&x, &mut y1);
        d.forward::<false>(&x, &mut y2);
        for j in 0..n_out {
            let want: f32 = b[j] + (0..n_in).map(|i| x[i] * w[i * n_out + j]).sum::<f32>();
            assert!((y1[j] - want).abs() < 1e-5 && (y2[j] - want).abs() < 1e-5);
        }
    }
}

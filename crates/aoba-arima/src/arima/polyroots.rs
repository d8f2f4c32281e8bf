//! Moduli of polynomial roots, used for the stationarity / invertibility
//! checks (statsmodels' `is_invertible`) and pmdarima's near-unit-root test
//! on the fitted AR and MA polynomials.

#[derive(Clone, Copy, Debug, PartialEq)]
struct C64 {
    re: f64,
    im: f64,
}

impl C64 {
    fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn div(self, o: Self) -> Self {
        // Smith's algorithm.
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let d = o.re + o.im * r;
            Self::new((self.re + self.im * r) / d, (self.im - self.re * r) / d)
        } else {
            let r = o.re / o.im;
            let d = o.re * r + o.im;
            Self::new((self.re * r + self.im) / d, (self.im * r - self.re) / d)
        }
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// Largest root modulus of the monic polynomial
/// `z^n + c[0] z^(n-1) + ... + c[n-1]`.
///
/// This is the spectral radius of the companion matrix of `c`, i.e. the
/// largest modulus of the *inverse* roots of the lag polynomial
/// `1 + c[0] L + ... + c[n-1] L^n`. Returns 0 for an empty `c`, and
/// infinity when a coefficient is not finite.
pub fn max_root_modulus(c: &[f64]) -> f64 {
    if c.iter().any(|v| !v.is_finite()) {
        return f64::INFINITY;
    }
    // Trailing zero coefficients are roots at zero.
    let mut n = c.len();
    while n > 0 && c[n - 1] == 0.0 {
        n -= 1;
    }
    let c = &c[..n];
    match n {
        0 => 0.0,
        1 => c[0].abs(),
        2 => {
            let (b, cc) = (c[0], c[1]);
            let disc = b * b - 4.0 * cc;
            if disc >= 0.0 {
                let s = disc.sqrt();
                let q = -0.5 * (b + b.signum() * s);
                let q = if q == 0.0 { -0.5 * s } else { q };
                let r1 = q.abs();
                let r2 = if q != 0.0 { (cc / q).abs() } else { 0.0 };
                r1.max(r2)
            } else {
                cc.abs().sqrt()
            }
        }
        _ => aberth_max_modulus(c),
    }
}

/// Evaluates `p(z)` and `p'(z)` for the monic polynomial given by `c`.
fn eval(c: &[f64], z: C64) -> (C64, C64) {
    let mut p = C64::new(1.0, 0.0);
    let mut dp = C64::new(0.0, 0.0);
    for &ck in c {
        dp = dp.mul(z).add(p);
        p = p.mul(z).add(C64::new(ck, 0.0));
    }
    (p, dp)
}

/// Aberth–Ehrlich simultaneous iteration for all roots.
fn aberth_max_modulus(c: &[f64]) -> f64 {
    let n = c.len();
    // Cauchy bound on the root moduli, for the initial circle.
    let bound = 1.0 + c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let radius = {
        // geometric-mean based guess, kept inside the bound
        let r = c[n - 1].abs().powf(1.0 / n as f64);
        if r > 0.0 && r.is_finite() {
            r.min(bound)
        } else {
            0.5 * bound
        }
    };
    let mut z: Vec<C64> = (0..n)
        .map(|k| {
            let ang = 2.0 * std::f64::consts::PI * (k as f64) / (n as f64) + 0.4;
            C64::new(radius * ang.cos(), radius * ang.sin())
        })
        .collect();
    for _ in 0..500 {
        let mut max_step = 0.0f64;
        for i in 0..n {
            let (p, dp) = eval(c, z[i]);
            if p.abs() == 0.0 {
                continue;
            }
            let ratio = p.div(dp);
            let mut sum = C64::new(0.0, 0.0);
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    let diff = z[i].sub(*zj);
                    if diff.abs() > 0.0 {
                        sum = sum.add(C64::new(1.0, 0.0).div(diff));
                    }
                }
            }
            let denom = C64::new(1.0, 0.0).sub(ratio.mul(sum));
            let w = if denom.abs() > 0.0 {
                ratio.div(denom)
            } else {
                ratio
            };
            if !(w.re.is_finite() && w.im.is_finite()) {
                continue;
            }
            z[i] = z[i].sub(w);
            max_step = max_step.max(w.abs() / z[i].abs().max(1e-300));
        }
        if max_step < 1e-15 {
            break;
        }
    }
    z.iter().fold(0.0f64, |m, r| m.max(r.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_roots() {
        // (z - 0.5)(z + 0.25) = z^2 - 0.25 z - 0.125
        assert!((max_root_modulus(&[-0.25, -0.125]) - 0.5).abs() < 1e-14);
        // z^3 - 0.9^3 has three roots of modulus 0.9
        let r = max_root_modulus(&[0.0, 0.0, -0.729]);
        assert!((r - 0.9).abs() < 1e-12, "{r}");
        // (z - 0.99)(z^2 + 0.04)(z - 0.1)(z + 0.3)
        let c = poly_from_roots(&[0.99, -0.1, 0.3]);
        let c = mul_poly(&c, &[1.0, 0.0, 0.04]);
        let r = max_root_modulus(&c[1..]);
        assert!((r - 0.99).abs() < 1e-12, "{r}");
        assert_eq!(max_root_modulus(&[]), 0.0);
        assert_eq!(max_root_modulus(&[0.0, 0.0]), 0.0);
        // double root at 0.95
        let c = poly_from_roots(&[0.95, 0.95, 0.2, -0.4]);
        let r = max_root_modulus(&c[1..]);
        assert!((r - 0.95).abs() < 1e-7, "{r}");
    }

    fn poly_from_roots(r: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &x in r {
            c = mul_poly(&c, &[1.0, -x]);
        }
        c
    }

    fn mul_poly(a: &[f64], b: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        out
    }
}

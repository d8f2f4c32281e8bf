//! Parameter transformations between the unconstrained space searched by the
//! optimizer and the constrained (stationary / invertible / positive
//! variance) space of the likelihood, as statsmodels' SARIMAX does them
//! (Monahan 1984 via partial autocorrelations, variance = square).

/// Maps unconstrained values to the coefficients of a stationary lag
/// polynomial (statsmodels' `constrain_stationary_univariate`).
pub fn constrain_stationary(unconstrained: &[f64]) -> Vec<f64> {
    let n = unconstrained.len();
    let mut y = vec![0.0; n * n];
    for k in 0..n {
        let x = unconstrained[k];
        let r = x / (1.0 + x * x).sqrt();
        for i in 0..k {
            y[k * n + i] = y[(k - 1) * n + i] + r * y[(k - 1) * n + (k - i - 1)];
        }
        y[k * n + k] = r;
    }
    if n == 0 {
        return Vec::new();
    }
    (0..n).map(|i| -y[(n - 1) * n + i]).collect()
}

/// Inverse of [`constrain_stationary`] (statsmodels'
/// `unconstrain_stationary_univariate`).
pub fn unconstrain_stationary(constrained: &[f64]) -> Vec<f64> {
    let n = constrained.len();
    if n == 0 {
        return Vec::new();
    }
    let mut y = vec![0.0; n * n];
    for i in 0..n {
        y[(n - 1) * n + i] = -constrained[i];
    }
    for k in (1..n).rev() {
        let ykk = y[k * n + k];
        for i in 0..k {
            y[(k - 1) * n + i] = (y[k * n + i] - ykk * y[k * n + (k - i - 1)]) / (1.0 - ykk * ykk);
        }
    }
    (0..n)
        .map(|i| {
            let r = y[i * n + i];
            r / (1.0 - r * r).sqrt()
        })
        .collect()
}

/// Layout of a non-seasonal SARIMAX parameter vector:
/// `[intercept?, ar_1..ar_p, ma_1..ma_q, sigma2]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamLayout {
    /// Number of AR coefficients.
    pub p: usize,
    /// Number of MA coefficients.
    pub q: usize,
    /// Whether the first parameter is the state intercept.
    pub intercept: bool,
}

impl ParamLayout {
    fn offsets(&self) -> (usize, usize, usize) {
        let ar = usize::from(self.intercept);
        let ma = ar + self.p;
        let var = ma + self.q;
        (ar, ma, var)
    }

    /// Unconstrained -> constrained (statsmodels' `transform_params`).
    pub fn transform(&self, x: &[f64]) -> Vec<f64> {
        let (ar, ma, var) = self.offsets();
        let mut out = x.to_vec();
        if self.p > 0 {
            out[ar..ma].copy_from_slice(&constrain_stationary(&x[ar..ma]));
        }
        if self.q > 0 {
            let c = constrain_stationary(&x[ma..var]);
            for (o, v) in out[ma..var].iter_mut().zip(c) {
                *o = -v;
            }
        }
        out[var] = x[var] * x[var];
        out
    }

    /// Constrained -> unconstrained (statsmodels' `untransform_params`).
    pub fn untransform(&self, c: &[f64]) -> Vec<f64> {
        let (ar, ma, var) = self.offsets();
        let mut out = c.to_vec();
        if self.p > 0 {
            out[ar..ma].copy_from_slice(&unconstrain_stationary(&c[ar..ma]));
        }
        if self.q > 0 {
            let neg: Vec<f64> = c[ma..var].iter().map(|v| -v).collect();
            out[ma..var].copy_from_slice(&unconstrain_stationary(&neg));
        }
        out[var] = c[var].sqrt();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let x = [0.3, -1.2, 2.0, 0.1];
        let c = constrain_stationary(&x);
        let back = unconstrain_stationary(&c);
        for (a, b) in x.iter().zip(back) {
            assert!((a - b).abs() < 1e-12);
        }
        // AR(1): phi = -x / sqrt(1 + x^2) (statsmodels' sign convention)
        let c = constrain_stationary(&[1.0]);
        assert!((c[0] + 1.0 / 2f64.sqrt()).abs() < 1e-15);
        let lay = ParamLayout {
            p: 2,
            q: 1,
            intercept: true,
        };
        let x = [0.5, 0.2, -0.7, 0.4, 1.3];
        let back = lay.untransform(&lay.transform(&x));
        for (a, b) in x.iter().zip(back) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}

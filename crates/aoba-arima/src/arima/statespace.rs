//! State-space form of a non-seasonal ARIMA(p, d, q) model exactly as
//! statsmodels' `SARIMAX` builds it (Harvey representation, differencing
//! kept in the state vector, trend `'c'` as the intercept of the first ARMA
//! state), and the Kalman filter that evaluates its exact Gaussian
//! log-likelihood and produces point forecasts.
//!
//! Initialisation follows SARIMAX's default: approximate diffuse (variance
//! `1e6`) for the `d` integration states, whose log-likelihood contributions
//! are burned, and the stationary distribution (discrete Lyapunov equation)
//! for the ARMA block.

use super::linalg::{lu_solve, solve_discrete_lyapunov};

/// Variance of the approximate diffuse prior of the integration states.
const APPROX_DIFFUSE_VARIANCE: f64 = 1e6;
/// statsmodels' steady-state convergence tolerance (squared Frobenius norm).
const CONVERGENCE_TOLERANCE: f64 = 1e-19;
/// Below this forecast variance statsmodels' univariate fallback skips the
/// observation (`tolerance_diffuse`).
const SINGULAR_F_TOLERANCE: f64 = 1e-12;
const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// An ARIMA model order together with the intercept choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ArimaSpec {
    /// Autoregressive order.
    pub p: usize,
    /// Differencing order.
    pub d: usize,
    /// Moving-average order.
    pub q: usize,
    /// Whether a constant (statsmodels' `trend='c'`) is included.
    pub intercept: bool,
}

impl ArimaSpec {
    /// Number of ARMA states, `max(p, q + 1)`.
    pub fn k_order(&self) -> usize {
        self.p.max(self.q + 1)
    }

    /// Total number of states, `d + max(p, q + 1)`.
    pub fn k_states(&self) -> usize {
        self.d + self.k_order()
    }

    /// Number of estimated parameters, `intercept + p + q + 1` (the variance).
    pub fn n_params(&self) -> usize {
        usize::from(self.intercept) + self.p + self.q + 1
    }
}

/// System matrices of the state-space model for one parameter vector.
#[derive(Debug, Clone)]
pub struct StateSpace {
    k: usize,
    d: usize,
    ko: usize,
    /// Transition matrix, `k x k`, row-major.
    t: Vec<f64>,
    /// Non-zero entries `(column, value)` of each row of `t`.
    t_rows: Vec<Vec<(usize, f64)>>,
    /// Selection vector (the single shock loads on the ARMA block).
    r: Vec<f64>,
    /// Design vector.
    z: Vec<f64>,
    sigma2: f64,
    /// Intercept of the first ARMA state.
    c: f64,
    time_invariant: bool,
}

/// Result of running the Kalman filter over a sample.
#[derive(Debug, Clone)]
pub struct FilterOutput {
    /// Log-likelihood, excluding the first `d` (burned) observations.
    pub llf: f64,
    /// Predicted state for the first out-of-sample period.
    pub state: Vec<f64>,
}

impl StateSpace {
    /// Builds the system for constrained parameters laid out as
    /// `[intercept?, ar_1..ar_p, ma_1..ma_q, sigma2]`.
    pub fn new(spec: &ArimaSpec, params: &[f64]) -> Self {
        debug_assert_eq!(params.len(), spec.n_params());
        let d = spec.d;
        let ko = spec.k_order();
        let k = d + ko;
        let off = usize::from(spec.intercept);
        let ar = &params[off..off + spec.p];
        let ma = &params[off + spec.p..off + spec.p + spec.q];
        let sigma2 = params[off + spec.p + spec.q];
        let c = if spec.intercept { params[0] } else { 0.0 };

        let mut t = vec![0.0; k * k];
        // integration block: upper triangle of ones, plus the ARMA state
        for i in 0..d {
            for j in i..d {
                t[i * k + j] = 1.0;
            }
            t[i * k + d] = 1.0;
        }
        // ARMA companion block
        for i in 0..ko {
            if i < spec.p {
                t[(d + i) * k + d] = ar[i];
            }
            if i + 1 < ko {
                t[(d + i) * k + d + i + 1] = 1.0;
            }
        }
        let t_rows = (0..k)
            .map(|i| {
                (0..k)
                    .filter(|&j| t[i * k + j] != 0.0)
                    .map(|j| (j, t[i * k + j]))
                    .collect()
            })
            .collect();
        let mut r = vec![0.0; k];
        r[d] = 1.0;
        for (j, &m) in ma.iter().enumerate() {
            r[d + 1 + j] = m;
        }
        let mut z = vec![0.0; k];
        for zi in z.iter_mut().take(d + 1) {
            *zi = 1.0;
        }
        Self {
            k,
            d,
            ko,
            t,
            t_rows,
            r,
            z,
            sigma2,
            c,
            time_invariant: !spec.intercept,
        }
    }

    /// Initial predicted state mean and covariance. `None` when the
    /// stationary covariance cannot be computed.
    fn initial_state(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let (k, d, ko) = (self.k, self.d, self.ko);
        let mut a = vec![0.0; k];
        let mut p = vec![0.0; k * k];
        for i in 0..d {
            p[i * k + i] = APPROX_DIFFUSE_VARIANCE;
        }
        let mut tb = vec![0.0; ko * ko];
        for i in 0..ko {
            for j in 0..ko {
                tb[i * ko + j] = self.t[(d + i) * k + d + j];
            }
        }
        if self.c.abs() > 1e-9 {
            // unconditional mean: (I - T) a = c
            let mut m = vec![0.0; ko * ko];
            for i in 0..ko {
                for j in 0..ko {
                    m[i * ko + j] = -tb[i * ko + j];
                }
                m[i * ko + i] += 1.0;
            }
            let mut rhs = vec![0.0; ko];
            rhs[0] = self.c;
            if !lu_solve(&mut m, ko, &mut rhs) {
                return None;
            }
            a[d..].copy_from_slice(&rhs);
        }
        let mut q = vec![0.0; ko * ko];
        for i in 0..ko {
            for j in 0..ko {
                q[i * ko + j] = self.r[d + i] * self.r[d + j] * self.sigma2;
            }
        }
        let pb = solve_discrete_lyapunov(&tb, &q, ko)?;
        for i in 0..ko {
            for j in 0..ko {
                p[(d + i) * k + d + j] = pb[i * ko + j];
            }
        }
        Some((a, p))
    }

    /// `out = c + T a`.
    fn predict_mean(&self, a: &[f64], out: &mut [f64]) {
        // c + T a, accumulated from the intercept as BLAS dgemv does
        for (i, (o, row)) in out.iter_mut().zip(&self.t_rows).enumerate() {
            let init = if i == self.d { self.c } else { 0.0 };
            *o = row.iter().fold(init, |acc, &(j, v)| acc + v * a[j]);
        }
    }

    /// `out = T P T' + sigma2 R R'`, symmetrised as statsmodels does.
    fn predict_cov(&self, p: &[f64], tmp: &mut [f64], out: &mut [f64]) {
        let k = self.k;
        // tmp = T P
        for (i, row) in self.t_rows.iter().enumerate() {
            for j in 0..k {
                tmp[i * k + j] = row.iter().map(|&(l, v)| v * p[l * k + j]).sum();
            }
        }
        // out = tmp T' + sigma2 R R'
        for i in 0..k {
            for (j, row) in self.t_rows.iter().enumerate() {
                let s: f64 = row.iter().map(|&(l, v)| tmp[i * k + l] * v).sum();
                out[i * k + j] = s + self.sigma2 * self.r[i] * self.r[j];
            }
        }
        for i in 0..k {
            for j in i + 1..k {
                let v = 0.5 * (out[i * k + j] + out[j * k + i]);
                out[i * k + j] = v;
                out[j * k + i] = v;
            }
        }
    }

    /// Runs the Kalman filter over `y`. Returns `None` when the initial
    /// state covariance cannot be computed.
    pub fn filter(&self, y: &[f64]) -> Option<FilterOutput> {
        let k = self.k;
        let nz = self.d + 1; // the design vector is ones on states 0..=d
        let (a0, p0) = self.initial_state()?;
        // One zeroed buffer for the filter's ten work arrays: the likelihood is
        // evaluated many times per fit on short series, where separate allocations
        // were a large share of the time.
        let mut work = vec![0.0; 6 * k * k + 4 * k];
        let mut rest: &mut [f64] = &mut work;
        let (mut p, mut p_next) = (take(&mut rest, k * k), take(&mut rest, k * k));
        let (tmp, p_filt) = (take(&mut rest, k * k), take(&mut rest, k * k));
        let (conv_p, conv_pf) = (take(&mut rest, k * k), take(&mut rest, k * k));
        let (mut a, mut a_next) = (take(&mut rest, k), take(&mut rest, k));
        let (pz, a_filt) = (take(&mut rest, k), take(&mut rest, k));
        a.copy_from_slice(&a0);
        p.copy_from_slice(&p0);
        let mut llf = 0.0;
        let mut converged = false;
        let mut conv_f = 0.0;
        // whether the previous step used statsmodels' univariate fallback
        let mut univariate_prev = false;
        for (t, &yt) in y.iter().enumerate() {
            // statsmodels resets steady-state convergence whenever the filter
            // switches between its conventional and univariate variants
            if converged && univariate_prev {
                converged = false;
            }
            // forecast
            let yhat: f64 = a[..nz].iter().sum();
            let v = yt - yhat;
            for (i, pzi) in pz.iter_mut().enumerate() {
                *pzi = p[i * k..i * k + nz].iter().sum();
            }
            let mut f = if converged {
                conv_f
            } else {
                pz[..nz].iter().sum()
            };
            a_filt.copy_from_slice(a);
            let univariate = f < SINGULAR_F_TOLERANCE;
            if !univariate {
                // conventional update
                let finv = 1.0 / f;
                let w = finv * v;
                for (af, pzi) in a_filt.iter_mut().zip(pz.iter()) {
                    *af += pzi * w;
                }
                if converged {
                    p_filt.copy_from_slice(conv_pf);
                } else {
                    // statsmodels' operation order: (P (Z / F)) (P Z)'
                    for i in 0..k {
                        let pzi: f64 = p[i * k..i * k + nz].iter().map(|v| v * finv).sum();
                        for j in 0..k {
                            p_filt[i * k + j] = p[i * k + j] - pzi * pz[j];
                        }
                    }
                }
                if t >= self.d {
                    llf += -0.5 * (LN_2PI + f.ln()) - 0.5 * (v * w);
                }
            } else {
                // The conventional filter raises on a (numerically) singular
                // forecast variance and statsmodels redoes the step with its
                // univariate filter, which skips such an observation.
                if converged && !univariate_prev {
                    converged = false;
                    f = pz[..nz].iter().sum();
                }
                if f < 0.0 {
                    f = 0.0;
                }
                if converged {
                    p_filt.copy_from_slice(conv_pf);
                } else {
                    p_filt.copy_from_slice(p);
                }
            }
            univariate_prev = univariate;
            // prediction
            self.predict_mean(a_filt, a_next);
            if converged {
                p_next.copy_from_slice(conv_p);
            } else {
                self.predict_cov(p_filt, tmp, p_next);
            }
            if self.time_invariant && !converged && t >= 1 {
                let diff: f64 = p
                    .iter()
                    .zip(p_next.iter())
                    .map(|(x, y)| (x - y) * (x - y))
                    .sum();
                if diff < CONVERGENCE_TOLERANCE {
                    converged = true;
                    conv_f = f;
                    conv_p.copy_from_slice(p);
                    conv_pf.copy_from_slice(p_filt);
                }
            }
            std::mem::swap(&mut a, &mut a_next);
            std::mem::swap(&mut p, &mut p_next);
        }
        Some(FilterOutput {
            llf,
            state: a.to_vec(),
        })
    }

    /// Point forecasts for `steps` periods after the sample, starting from
    /// the predicted state returned by [`StateSpace::filter`].
    pub fn forecast(&self, state: &[f64], steps: usize) -> Vec<f64> {
        let mut a = state.to_vec();
        let mut out = Vec::with_capacity(steps);
        let mut next = vec![0.0; self.k];
        for _ in 0..steps {
            let yhat: f64 = self.z.iter().zip(a.iter()).map(|(z, x)| z * x).sum();
            out.push(yhat);
            self.predict_mean(&a, &mut next);
            std::mem::swap(&mut a, &mut next);
        }
        out
    }
}

/// The first `n` values of `buf`, which keeps the rest.
fn take<'a>(buf: &mut &'a mut [f64], n: usize) -> &'a mut [f64] {
    let (head, tail) = std::mem::take(buf).split_at_mut(n);
    *buf = tail;
    head
}

/// Exact log-likelihood of `y` under `spec` with constrained `params`
/// (statsmodels' `SARIMAX.loglike`); NaN when it cannot be evaluated.
pub fn loglike(spec: &ArimaSpec, params: &[f64], y: &[f64]) -> f64 {
    StateSpace::new(spec, params)
        .filter(y)
        .map_or(f64::NAN, |o| o.llf)
}

#[cfg(test)]
mod tests {
    use super::*;

    const Y: [f64; 8] = [1.2, 0.4, -0.3, 0.9, 1.7, 1.1, 0.2, -0.5];

    /// Gaussian log-density of `y - mu` with covariance `cov` (dense
    /// Cholesky), the closed form the filter must reproduce.
    fn gaussian_llf(y: &[f64], mu: f64, cov: &[f64]) -> f64 {
        let n = y.len();
        let mut l = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                let mut s = cov[i * n + j];
                for k in 0..j {
                    s -= l[i * n + k] * l[j * n + k];
                }
                if i == j {
                    l[i * n + i] = s.sqrt();
                } else {
                    l[i * n + j] = s / l[j * n + j];
                }
            }
        }
        let mut z = vec![0.0; n];
        for i in 0..n {
            let mut s = y[i] - mu;
            for k in 0..i {
                s -= l[i * n + k] * z[k];
            }
            z[i] = s / l[i * n + i];
        }
        let logdet: f64 = (0..n).map(|i| 2.0 * l[i * n + i].ln()).sum();
        let quad: f64 = z.iter().map(|v| v * v).sum();
        -0.5 * (n as f64 * LN_2PI + logdet + quad)
    }

    #[test]
    fn ar1_with_intercept_matches_closed_form() {
        let (c, phi, s2) = (0.3, 0.6, 0.8);
        let spec = ArimaSpec {
            p: 1,
            d: 0,
            q: 0,
            intercept: true,
        };
        let llf = loglike(&spec, &[c, phi, s2], &Y);
        let mu = c / (1.0 - phi);
        let mut exact = -0.5 * (LN_2PI + (s2 / (1.0 - phi * phi)).ln())
            - 0.5 * (1.0 - phi * phi) * (Y[0] - mu).powi(2) / s2;
        for t in 1..Y.len() {
            let e = Y[t] - mu - phi * (Y[t - 1] - mu);
            exact += -0.5 * (LN_2PI + s2.ln()) - 0.5 * e * e / s2;
        }
        assert!((llf - exact).abs() < 1e-12, "{llf} vs {exact}");
    }

    #[test]
    fn ma1_matches_closed_form() {
        let (theta, s2) = (0.45, 1.3);
        let spec = ArimaSpec {
            p: 0,
            d: 0,
            q: 1,
            intercept: false,
        };
        let llf = loglike(&spec, &[theta, s2], &Y);
        let n = Y.len();
        let mut cov = vec![0.0; n * n];
        for i in 0..n {
            cov[i * n + i] = s2 * (1.0 + theta * theta);
            if i + 1 < n {
                cov[i * n + i + 1] = s2 * theta;
                cov[(i + 1) * n + i] = s2 * theta;
            }
        }
        let exact = gaussian_llf(&Y, 0.0, &cov);
        assert!((llf - exact).abs() < 1e-10, "{llf} vs {exact}");
    }

    #[test]
    fn random_walk_burns_the_diffuse_observation() {
        // ARIMA(0,1,0): after the burned first observation the likelihood is
        // that of the first differences as white noise.
        let s2 = 0.7;
        let spec = ArimaSpec {
            p: 0,
            d: 1,
            q: 0,
            intercept: false,
        };
        let llf = loglike(&spec, &[s2], &Y);
        let exact: f64 = Y
            .windows(2)
            .map(|w| -0.5 * (LN_2PI + s2.ln()) - 0.5 * (w[1] - w[0]).powi(2) / s2)
            .sum();
        assert!((llf - exact).abs() < 1e-6, "{llf} vs {exact}");
    }

    #[test]
    fn forecast_of_ar1_decays_to_the_mean() {
        let spec = ArimaSpec {
            p: 1,
            d: 0,
            q: 0,
            intercept: true,
        };
        let ss = StateSpace::new(&spec, &[1.0, 0.5, 1.0]);
        let out = ss.filter(&Y).unwrap();
        let f = ss.forecast(&out.state, 3);
        let last = Y[Y.len() - 1];
        assert!((f[0] - (1.0 + 0.5 * last)).abs() < 1e-12);
        assert!((f[1] - (1.0 + 0.5 * f[0])).abs() < 1e-12);
    }
}

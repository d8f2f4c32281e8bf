//! Starting values for the likelihood optimisation, computed as
//! statsmodels' `SARIMAX.start_params` does: a conditional least-squares
//! (Hannan–Rissanen style) regression on the differenced series, with
//! non-stationary AR or non-invertible MA starting values replaced by zeros.

use super::linalg::pinv_solve;
use super::numeric::{diff, np_mean, np_var};
use super::polyroots::max_root_modulus;
use super::statespace::ArimaSpec;

/// statsmodels' `is_invertible` threshold on the companion eigenvalues.
const INVERTIBLE_THRESHOLD: f64 = 1.0 - 1e-10;

/// Lagged copies of `x`: row `t` holds `x[t-1], ..., x[t-maxlag]` (zeros
/// before the sample), for rows `start..x.len()`; statsmodels' `lagmat`
/// (`trim='forward'` when `start == 0`, `'both'` when `start == maxlag`).
/// `None` when `maxlag >= x.len()` (statsmodels raises `ValueError`).
fn lagmat(x: &[f64], maxlag: usize, start: usize) -> Option<Vec<Vec<f64>>> {
    if maxlag >= x.len() {
        return None;
    }
    Some(
        (start..x.len())
            .map(|t| {
                (1..=maxlag)
                    .map(|l| if t >= l { x[t - l] } else { 0.0 })
                    .collect()
            })
            .collect(),
    )
}

/// Output of the conditional least-squares regression.
struct Css {
    trend: Vec<f64>,
    ar: Vec<f64>,
    ma: Vec<f64>,
    variance: Option<f64>,
}

fn conditional_sum_squares(endog: &[f64], p: usize, q: usize, k_trend: usize) -> Css {
    let n = endog.len();
    let k = 2 * q;
    let r = (k + q).max(p);
    let mut params: Vec<f64>;
    let mut residuals: Option<Vec<f64>> = None;
    if p + q + k_trend > 0 {
        let attempt = || -> Option<(Vec<f64>, Vec<f64>)> {
            let mut first_resid = Vec::new();
            if q > 0 {
                let y: Vec<f64> = endog[k.min(n)..].to_vec();
                let x = lagmat(endog, k, k)?;
                let flat: Vec<f64> = x.iter().flatten().cloned().collect();
                let b = pinv_solve(&flat, x.len(), k, &y);
                first_resid = y
                    .iter()
                    .zip(x.iter())
                    .map(|(yi, row)| yi - row.iter().zip(b.iter()).map(|(a, c)| a * c).sum::<f64>())
                    .collect();
            }
            let y: Vec<f64> = if r < n {
                endog[r..].to_vec()
            } else {
                Vec::new()
            };
            let rows = y.len();
            let ncol = k_trend + p + q;
            let mut x = vec![vec![0.0; ncol]; rows];
            if k_trend > 0 {
                for row in x.iter_mut() {
                    row[0] = 1.0;
                }
            }
            if p > 0 {
                let lags = lagmat(endog, p, 0)?;
                for (i, row) in x.iter_mut().enumerate() {
                    row[k_trend..k_trend + p].copy_from_slice(&lags[r + i]);
                }
            }
            if q > 0 {
                let lags = lagmat(&first_resid, q, 0)?;
                for (i, row) in x.iter_mut().enumerate() {
                    row[k_trend + p..].copy_from_slice(&lags[r - k + i]);
                }
            }
            let flat: Vec<f64> = x.iter().flatten().cloned().collect();
            let b = pinv_solve(&flat, rows, ncol, &y);
            let resid: Vec<f64> = y
                .iter()
                .zip(x.iter())
                .map(|(yi, row)| yi - row.iter().zip(b.iter()).map(|(a, c)| a * c).sum::<f64>())
                .collect();
            Some((b, resid))
        };
        match attempt() {
            Some((b, resid)) => {
                params = b;
                residuals = Some(resid);
            }
            None => {
                // "Too few observations to estimate starting parameters"
                params = vec![0.0; k_trend + p + q];
                let mean = np_mean(endog);
                let mut res = vec![0.0; 2 * q];
                res.extend(endog.iter().map(|v| v - mean));
                residuals = Some(res);
            }
        }
    } else {
        params = Vec::new();
    }
    let ma = params.split_off(k_trend + p);
    let ar = params.split_off(k_trend);
    let trend = params;
    let variance = residuals.map(|res| {
        if res.len() > q.max(1) {
            let sq: Vec<f64> = res[q..].iter().map(|v| v * v).collect();
            np_mean(&sq)
        } else {
            np_var(endog)
        }
    });
    Css {
        trend,
        ar,
        ma,
        variance,
    }
}

/// Whether the lag polynomial `1 + c_1 L + ... + c_n L^n` is invertible in
/// statsmodels' sense (all companion eigenvalues below `1 - 1e-10`).
pub fn is_invertible(c: &[f64]) -> bool {
    max_root_modulus(c) < INVERTIBLE_THRESHOLD
}

/// Constrained starting parameters `[intercept?, ar.., ma.., sigma2]` for
/// fitting `spec` to the (undifferenced) series `y`.
pub fn start_params(spec: &ArimaSpec, y: &[f64]) -> Vec<f64> {
    let endog = diff(y, spec.d);
    let k_trend = usize::from(spec.intercept);
    let css = conditional_sum_squares(&endog, spec.p, spec.q, k_trend);
    let mut ar = css.ar;
    let mut ma = css.ma;
    if spec.p > 0 {
        let neg: Vec<f64> = ar.iter().map(|v| -v).collect();
        if !is_invertible(&neg) {
            ar.iter_mut().for_each(|v| *v *= 0.0);
        }
    }
    if spec.q > 0 && !is_invertible(&ma) {
        ma.iter_mut().for_each(|v| *v *= 0.0);
    }
    let variance = css.variance.unwrap_or_else(|| {
        // no regression at all: inner(endog, endog) / nobs (full length)
        endog.iter().map(|v| v * v).sum::<f64>() / y.len() as f64
    });
    let mut out = css.trend;
    out.extend(ar);
    out.extend(ma);
    out.push(variance.max(1e-10));
    out
}

//! KPSS level-stationarity test and the `ndiffs` differencing-order choice,
//! as pmdarima implements them (`KPSSTest(null='level', lshort=True)`, a port
//! of R tseries' `kpss.test`, and `pmdarima.arima.ndiffs(test='kpss')`).

use super::numeric::{diff, is_constant, np_mean, np_sum};

/// Critical values of the level KPSS statistic (ascending) ...
const KPSS_TABLE: [f64; 4] = [0.347, 0.463, 0.574, 0.739];
/// ... and the p-values they correspond to.
const KPSS_PVALUES: [f64; 4] = [0.10, 0.05, 0.025, 0.01];

/// Number of Newey–West lags pmdarima uses: `trunc(4 (n / 100)^(1/4))`.
pub fn kpss_lags(n: usize) -> usize {
    (4.0 * (n as f64 / 100.0).powf(0.25)).trunc() as usize
}

/// KPSS statistic for level stationarity with `lags` Bartlett-weighted
/// autocovariances in the long-run variance (equal to statsmodels'
/// `kpss(x, regression='c', nlags=lags)[0]`).
pub fn kpss_statistic(x: &[f64], lags: usize) -> f64 {
    let n = x.len();
    let nf = n as f64;
    let mean = np_mean(x);
    let e: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let mut cs = 0.0;
    let s2sum: Vec<f64> = e
        .iter()
        .map(|v| {
            cs += v;
            cs * cs
        })
        .collect();
    let eta = np_sum(&s2sum) / (nf * nf);
    let ee: Vec<f64> = e.iter().map(|v| v * v).collect();
    let mut s2 = np_sum(&ee) / nf;
    // R tseries' C routine `tseries_pp_sum`
    let mut tmp1 = 0.0;
    for i in 1..=lags {
        let mut tmp2 = 0.0;
        for j in i..n {
            tmp2 += e[j] * e[j - i];
        }
        tmp2 *= 1.0 - (i as f64) / ((lags as f64) + 1.0);
        tmp1 += tmp2;
    }
    tmp1 /= nf;
    tmp1 *= 2.0;
    s2 += tmp1;
    eta / s2
}

/// Interpolated p-value of a level KPSS statistic (R's `approx(..., rule=2)`
/// on the Kwiatkowski et al. table, clamped to `[0.01, 0.10]`).
pub fn kpss_pvalue(stat: f64) -> f64 {
    let (x, y) = (&KPSS_TABLE, &KPSS_PVALUES);
    let last = x.len() - 1;
    if stat.is_nan() {
        return f64::NAN;
    }
    if stat < x[0] {
        return y[0];
    }
    if stat > x[last] {
        return y[last];
    }
    let (mut i, mut j) = (0usize, last);
    while i < j - 1 {
        let ij = (i + j) / 2;
        if stat < x[ij] {
            j = ij;
        } else {
            i = ij;
        }
    }
    if stat == x[j] {
        return y[j];
    }
    if stat == x[i] {
        return y[i];
    }
    y[i] + (y[j] - y[i]) * ((stat - x[i]) / (x[j] - x[i]))
}

/// Result of one KPSS test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KpssResult {
    /// The test statistic.
    pub statistic: f64,
    /// The interpolated p-value (NaN for an empty series).
    pub p_value: f64,
    /// Whether the null of stationarity is rejected at the given level,
    /// i.e. whether the series should be differenced.
    pub should_diff: bool,
}

/// pmdarima's `KPSSTest(alpha).should_diff(x)`.
pub fn kpss_test(x: &[f64], alpha: f64) -> KpssResult {
    if x.is_empty() {
        return KpssResult {
            statistic: f64::NAN,
            p_value: f64::NAN,
            should_diff: false,
        };
    }
    let statistic = kpss_statistic(x, kpss_lags(x.len()));
    let p_value = kpss_pvalue(statistic);
    KpssResult {
        statistic,
        p_value,
        should_diff: p_value < alpha,
    }
}

/// Number of differences needed for stationarity according to repeated
/// KPSS tests (pmdarima's `ndiffs(x, alpha, test='kpss', max_d)`): the
/// smallest `d <= max_d` at which the differenced series is not judged
/// non-stationary (or becomes constant).
pub fn kpss_ndiffs(series: &[f64], alpha: f64, max_d: usize) -> usize {
    let mut d = 0;
    if series.is_empty() || is_constant(series) {
        return d;
    }
    let mut x = series.to_vec();
    let res = kpss_test(&x, alpha);
    if res.p_value.is_nan() {
        return 0;
    }
    let mut dodiff = res.should_diff;
    while dodiff && d < max_d {
        d += 1;
        x = diff(&x, 1);
        if is_constant(&x) {
            return d;
        }
        let res = kpss_test(&x, alpha);
        if res.p_value.is_nan() {
            return d - 1;
        }
        dodiff = res.should_diff;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistic_matches_statsmodels() {
        // statsmodels 0.15: kpss(x, regression='c', nlags=2)[0]
        let x = [
            3., 3., 4., 4., 5., 5., 5., 6., 7., 7., 8., 8., 8., 9., 10., 10., 11., 11., 12., 13.,
        ];
        assert_eq!(kpss_lags(x.len()), 2);
        let s = kpss_statistic(&x, 2);
        assert!((s - 0.771_519_409_989_447_9).abs() < 1e-13, "{s}");
        let r = kpss_test(&x, 0.05);
        assert_eq!(r.p_value, 0.01);
        assert!(r.should_diff);
        let x2 = [30., 30., 31., 30., 30., 30., 31., 30., 29., 29.];
        let s2 = kpss_statistic(&x2, 2);
        assert!((s2 - 0.278_571_428_571_428_6).abs() < 1e-13, "{s2}");
        assert_eq!(kpss_test(&x2, 0.05).p_value, 0.10);
        assert_eq!(kpss_ndiffs(&x, 0.05, 2), 1);
        assert_eq!(kpss_ndiffs(&x2, 0.05, 2), 0);
    }

    #[test]
    fn pvalue_interpolates_the_table() {
        assert_eq!(kpss_pvalue(0.463), 0.05);
        let p = kpss_pvalue(0.5);
        assert!((p - (0.05 - 0.025 * (0.037 / 0.111))).abs() < 1e-15);
        assert_eq!(kpss_pvalue(0.1), 0.10);
        assert_eq!(kpss_pvalue(3.0), 0.01);
    }

    #[test]
    fn constant_and_linear_series() {
        assert_eq!(kpss_ndiffs(&[4.0; 10], 0.05, 2), 0);
        let ramp: Vec<f64> = (0..40).map(f64::from).collect();
        assert_eq!(kpss_ndiffs(&ramp, 0.05, 2), 1);
    }
}

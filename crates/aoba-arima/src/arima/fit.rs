//! Fitting one candidate ARIMA model by exact maximum likelihood, as
//! pmdarima's `ARIMA.fit` does through statsmodels' `SARIMAX.fit(method=
//! 'lbfgs', maxiter=50)`, and pmdarima's near-unit-root test on the result.

use super::optimize::{minimize, LbfgsbOptions};
use super::polyroots::max_root_modulus;
use super::start_params::start_params;
use super::statespace::{ArimaSpec, StateSpace};
use super::transform::ParamLayout;

/// A fitted candidate model.
#[derive(Debug, Clone)]
pub struct FittedModel {
    /// Order and intercept.
    pub spec: ArimaSpec,
    /// Constrained parameters `[intercept?, ar.., ma.., sigma2]`.
    pub params: Vec<f64>,
    /// Log-likelihood at `params`.
    pub llf: f64,
    /// `-2 llf + 2 k` with `k` the number of parameters (variance included).
    pub aic: f64,
    /// Number of optimizer iterations.
    pub iterations: usize,
    /// Whether the optimizer reported convergence.
    pub converged: bool,
}

impl FittedModel {
    /// Largest modulus of the inverse AR roots (0 without AR terms).
    pub fn max_inverse_ar_root(&self) -> f64 {
        let off = usize::from(self.spec.intercept);
        let c: Vec<f64> = self.params[off..off + self.spec.p]
            .iter()
            .map(|v| -v)
            .collect();
        max_root_modulus(&c)
    }

    /// Largest modulus of the inverse MA roots (0 without MA terms).
    pub fn max_inverse_ma_root(&self) -> f64 {
        let off = usize::from(self.spec.intercept) + self.spec.p;
        max_root_modulus(&self.params[off..off + self.spec.q])
    }

    /// The information criterion pmdarima uses to rank this model: the AIC,
    /// or infinity when it is not finite or when pmdarima's `_root_test`
    /// flags an inverse root within 0.01 of the unit circle. As in pmdarima,
    /// when the model has MA terms only the MA roots are checked.
    pub fn ranked_ic(&self) -> f64 {
        let mut ic = self.aic;
        if !ic.is_finite() {
            return f64::INFINITY;
        }
        let mut max_invroot = 0.0;
        if self.spec.p > 0 {
            max_invroot = self.max_inverse_ar_root().max(0.0);
        }
        if self.spec.q > 0 && ic.is_finite() {
            max_invroot = self.max_inverse_ma_root().max(0.0);
        }
        if max_invroot > 1.0 - 1e-2 || max_invroot.is_nan() {
            ic = f64::INFINITY;
        }
        ic
    }

    /// Point forecasts `steps` periods past the end of `y` (the series the
    /// model was fitted to).
    pub fn forecast(&self, y: &[f64], steps: usize) -> Vec<f64> {
        let ss = StateSpace::new(&self.spec, &self.params);
        match ss.filter(y) {
            Some(out) => ss.forecast(&out.state, steps),
            None => vec![f64::NAN; steps],
        }
    }
}

/// Fits `spec` to `y`. Returns `None` when statsmodels would raise during
/// the fit (pmdarima then skips the model).
pub fn fit_model(y: &[f64], spec: ArimaSpec, maxiter: usize) -> Option<FittedModel> {
    let layout = ParamLayout {
        p: spec.p,
        q: spec.q,
        intercept: spec.intercept,
    };
    let start = start_params(&spec, y);
    let x0 = layout.untransform(&start);
    let nobs = y.len() as f64;
    let mut failed = false;
    let objective = |x: &[f64]| -> f64 {
        let params = layout.transform(x);
        match StateSpace::new(&spec, &params).filter(y) {
            Some(out) => -out.llf / nobs,
            None => {
                failed = true;
                f64::NAN
            }
        }
    };
    let opts = LbfgsbOptions {
        maxiter,
        ..LbfgsbOptions::default()
    };
    let res = minimize(objective, &x0, &opts);
    if failed {
        return None;
    }
    let params = layout.transform(&res.x);
    let llf = StateSpace::new(&spec, &params).filter(y)?.llf;
    let aic = -2.0 * llf + 2.0 * spec.n_params() as f64;
    Some(FittedModel {
        spec,
        params,
        llf,
        aic,
        iterations: res.nit,
        converged: res.converged(),
    })
}

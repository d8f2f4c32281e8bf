//! `AutoArima`: pmdarima's `auto_arima` pipeline for a non-seasonal series
//! (constant-series shortcut, KPSS `ndiffs`, order limits, the
//! polynomial-series shortcut, intercept rule and the stepwise search).

use super::error::ArimaError;
use super::fit::{fit_model, FittedModel};
use super::kpss::kpss_ndiffs;
use super::numeric::{diff, is_constant};
use super::statespace::ArimaSpec;
use super::stepwise::{select_best, stepwise_search, Candidate, StepwiseSettings};

/// Configuration of the automatic order selection; the defaults reproduce
/// `pmdarima.auto_arima(y, max_p=5, max_q=5, seasonal=False)` (pmdarima's
/// own defaults otherwise).
#[derive(Debug, Clone, PartialEq)]
pub struct AutoArima {
    /// Starting AR order of the stepwise search (pmdarima: 2).
    pub start_p: usize,
    /// Starting MA order of the stepwise search (pmdarima: 2).
    pub start_q: usize,
    /// Largest AR order (pmdarima: 5); further capped at `n / 3`.
    pub max_p: usize,
    /// Largest MA order (pmdarima: 5); further capped at `n / 3`.
    pub max_q: usize,
    /// Fixed differencing order; `None` chooses it by KPSS tests.
    pub d: Option<usize>,
    /// Largest differencing order the KPSS tests may choose (pmdarima: 2).
    pub max_d: usize,
    /// Level of the KPSS tests (pmdarima: 0.05).
    pub alpha: f64,
    /// Mirrors pmdarima's `seasonal` flag for a period of 1. It changes one
    /// thing only, the automatic intercept rule: with `seasonal=False`
    /// pmdarima starts the search with an intercept iff `d` is 1 or 2 (it
    /// computes `d + D` with `D = -1`), with its default `seasonal=True` and
    /// `m=1` iff `d` is 0 or 1. Default: `false`.
    pub seasonal: bool,
    /// Intercept choice; `None` is pmdarima's `with_intercept='auto'`.
    pub with_intercept: Option<bool>,
    /// Iteration limit of each likelihood optimisation (pmdarima: 50).
    pub maxiter: usize,
    /// Largest number of models the stepwise search fits (pmdarima: 100).
    pub max_steps: usize,
}

impl Default for AutoArima {
    fn default() -> Self {
        Self {
            start_p: 2,
            start_q: 2,
            max_p: 5,
            max_q: 5,
            d: None,
            max_d: 2,
            alpha: 0.05,
            seasonal: false,
            with_intercept: None,
            maxiter: 50,
            max_steps: 100,
        }
    }
}

/// A model selected (and fitted) by [`AutoArima::fit`].
#[derive(Debug, Clone)]
pub struct ArimaFit {
    pub(crate) y: Vec<f64>,
    pub(crate) model: FittedModel,
    pub(crate) candidates: Vec<Candidate>,
}

impl ArimaFit {
    /// The selected order `(p, d, q)`.
    pub fn order(&self) -> (usize, usize, usize) {
        let s = self.model.spec;
        (s.p, s.d, s.q)
    }

    /// Whether the selected model has an intercept.
    pub fn with_intercept(&self) -> bool {
        self.model.spec.intercept
    }

    /// AIC of the selected model, as statsmodels reports it.
    pub fn aic(&self) -> f64 {
        self.model.aic
    }

    /// Log-likelihood of the selected model.
    pub fn log_likelihood(&self) -> f64 {
        self.model.llf
    }

    /// Fitted parameters in statsmodels' order:
    /// `[intercept?, ar_1..ar_p, ma_1..ma_q, sigma2]`.
    pub fn params(&self) -> &[f64] {
        &self.model.params
    }

    /// The fitted model with its diagnostics.
    pub fn model(&self) -> &FittedModel {
        &self.model
    }

    /// Every model the search fitted, in the order it fitted them.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }

    /// The series the model was fitted to.
    pub fn series(&self) -> &[f64] {
        &self.y
    }
}

impl AutoArima {
    /// Chooses `d` by KPSS tests, searches `(p, q)` and the intercept
    /// stepwise by AIC, and returns the best model.
    pub fn fit(&self, series: &[f64]) -> Result<ArimaFit, ArimaError> {
        if series.is_empty() {
            return Err(ArimaError::EmptySeries);
        }
        if series.iter().any(|v| !v.is_finite()) {
            return Err(ArimaError::NonFiniteInput);
        }
        let y = series;
        let n = y.len();
        if is_constant(y) {
            // pmdarima: "Input time-series is completely constant; returning
            // a (0, 0, 0) ARMA" -- without intercept under 'auto'.
            let spec = ArimaSpec {
                p: 0,
                d: 0,
                q: 0,
                intercept: self.with_intercept.unwrap_or(false),
            };
            return self.single(y, spec);
        }
        let max_p = self.max_p.min(n / 3);
        let max_q = self.max_q.min(n / 3);
        let mut start_p = self.start_p.min(max_p);
        let mut start_q = self.start_q.min(max_q);
        let d = self
            .d
            .unwrap_or_else(|| kpss_ndiffs(y, self.alpha, self.max_d));
        if is_constant(&diff(y, d)) {
            // the series is a polynomial of degree d: ARIMA(0, d, 0) with a
            // constant ('auto' leaves it truthy for every d here)
            let spec = ArimaSpec {
                p: 0,
                d,
                q: 0,
                intercept: self.with_intercept.unwrap_or(true),
            };
            return self.single(y, spec);
        }
        let with_intercept = self.with_intercept.unwrap_or(if self.seasonal {
            d <= 1
        } else {
            d == 1 || d == 2
        });
        if n < 10 {
            start_p = start_p.min(1);
            start_q = start_q.min(1);
        }
        let settings = StepwiseSettings {
            p: start_p.min(max_p),
            d,
            q: start_q.min(max_q),
            max_p,
            max_q,
            with_intercept,
            max_steps: self.max_steps,
            maxiter: self.maxiter,
        };
        let candidates = stepwise_search(y, &settings);
        let best = select_best(&candidates).ok_or(ArimaError::NoViableModel)?;
        let model = candidates[best]
            .fit
            .clone()
            .ok_or(ArimaError::NoViableModel)?;
        Ok(ArimaFit {
            y: y.to_vec(),
            model,
            candidates,
        })
    }

    fn single(&self, y: &[f64], spec: ArimaSpec) -> Result<ArimaFit, ArimaError> {
        if spec.p + spec.q + usize::from(spec.intercept) > 0 && y.len() == spec.d + 1 {
            return Err(ArimaError::TooShort);
        }
        let fit = fit_model(y, spec, self.maxiter);
        let ic = fit.as_ref().map_or(f64::INFINITY, FittedModel::ranked_ic);
        let candidates = vec![Candidate {
            spec,
            fit: fit.clone(),
            ic,
        }];
        match fit {
            Some(model) if ic.is_finite() => Ok(ArimaFit {
                y: y.to_vec(),
                model,
                candidates,
            }),
            _ => Err(ArimaError::NoViableModel),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiny_series_follow_pmdarima() {
        let auto = AutoArima::default();
        // pmdarima 2.1.1: a single value is a constant series
        let f = auto.fit(&[5.0]).unwrap();
        assert_eq!((f.order(), f.with_intercept()), ((0, 0, 0), false));
        assert!((f.aic() - 8.056_752_891_277_545).abs() < 1e-9);
        // two distinct values: pmdarima raises (IndexError in statsmodels)
        assert_eq!(auto.fit(&[5.0, 6.0]).unwrap_err(), ArimaError::TooShort);
        let f = auto.fit(&[5.0, 6.0, 5.0]).unwrap();
        assert_eq!((f.order(), f.with_intercept()), ((1, 0, 0), false));
        assert!((f.aic() - 15.716_808_495_898_967).abs() < 1e-9);
        let f = auto.fit(&[1.0, 2.0, 4.0]).unwrap();
        assert_eq!((f.order(), f.with_intercept()), ((0, 0, 0), true));
        assert!((f.forecast(1)[0] - 7.0 / 3.0).abs() < 1e-9);
    }

    #[test]
    fn bad_input_is_an_error() {
        let auto = AutoArima::default();
        assert_eq!(auto.fit(&[]).unwrap_err(), ArimaError::EmptySeries);
        assert_eq!(
            auto.fit(&[1.0, f64::NAN, 2.0]).unwrap_err(),
            ArimaError::NonFiniteInput
        );
    }

    #[test]
    fn constant_series_forecast_zero_like_pmdarima() {
        // pmdarima fits ARIMA(0,0,0) *without* intercept to a constant
        // series, so its forecast is 0 whatever the constant.
        let f = AutoArima::default().fit(&[17.0; 10]).unwrap();
        assert_eq!(f.order(), (0, 0, 0));
        assert!(!f.with_intercept());
        assert!(f.forecast(3).iter().all(|&v| v == 0.0));
    }
}

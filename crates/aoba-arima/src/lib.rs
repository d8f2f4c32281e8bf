//! `aoba-arima`: the ARIMA beam-tracking baseline of aoba, a Rust
//! reimplementation of pmdarima's `auto_arima` (non-seasonal stepwise search,
//! KPSS differencing test, exact Gaussian likelihood of the state-space form
//! maximised with L-BFGS-B as statsmodels does).
//!
//! All the code lives in the private `arima` module tree so that it can be
//! moved verbatim into another crate. The API is re-exported here: the
//! automatic fit and its forecasts ([`AutoArima`], [`ArimaFit`],
//! [`forecast_beams`]), and the building blocks the fit is made of (the KPSS
//! test, the state-space likelihood, the L-BFGS-B optimiser, start
//! parameters, the stepwise candidates), public so that each can be checked
//! against statsmodels and pmdarima on its own (`tests/golden.rs`,
//! `examples/compare.rs`).
//!
//! ```
//! use aoba_arima::{forecast_beams, AutoArima};
//!
//! let beams = [3.0, 3.0, 4.0, 4.0, 5.0, 5.0, 5.0, 6.0, 7.0, 7.0];
//! let fit = AutoArima::default().fit(&beams).unwrap();
//! assert_eq!(fit.order(), (1, 0, 0));
//! assert_eq!(fit.forecast(99).len(), 99);
//! let next = forecast_beams(&[3, 3, 4, 4, 5, 5, 5, 6, 7, 7], 99, 64);
//! assert!(next.iter().all(|&b| b < 64));
//! ```
#![deny(missing_docs)]

mod arima;

// The automatic fit and its forecasts.
pub use arima::{forecast_beams, forecasts_to_beams, ArimaError, ArimaFit, AutoArima};
// The building blocks of the fit, each checked against statsmodels and pmdarima.
pub use arima::{
    fit_model, kpss_lags, kpss_ndiffs, kpss_pvalue, kpss_statistic, kpss_test, loglike, minimize,
    start_params, ArimaSpec, Candidate, FilterOutput, FittedModel, KpssResult, LbfgsbOptions,
    LbfgsbResult, ParamLayout, StateSpace, StopReason,
};

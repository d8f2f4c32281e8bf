//! ARIMA baseline: a Rust reimplementation of pmdarima's `auto_arima` as the
//! paper's authors ran it on the series of best-beam indices (non-seasonal,
//! stepwise search with `max_p = max_q = 5`, `d` from KPSS tests, each
//! candidate fitted by exact state-space maximum likelihood like statsmodels'
//! SARIMAX with L-BFGS-B), followed by point forecasts.
//!
//! Entry points: [`AutoArima::fit`] (order selection and fit),
//! [`ArimaFit::forecast`] and the beam-index helper [`forecast_beams`].

mod auto;
mod error;
mod fit;
mod forecast;
mod kpss;
mod linalg;
mod numeric;
mod optimize;
mod polyroots;
mod start_params;
mod statespace;
mod stepwise;
mod transform;

pub use auto::{ArimaFit, AutoArima};
pub use error::ArimaError;
pub use fit::{fit_model, FittedModel};
pub use forecast::{forecast_beams, forecasts_to_beams};
pub use kpss::{kpss_lags, kpss_ndiffs, kpss_pvalue, kpss_statistic, kpss_test, KpssResult};
pub use optimize::{minimize, LbfgsbOptions, LbfgsbResult, StopReason};
pub use start_params::start_params;
pub use statespace::{loglike, ArimaSpec, FilterOutput, StateSpace};
pub use stepwise::Candidate;
pub use transform::ParamLayout;

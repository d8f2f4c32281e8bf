//! `aoba-arima`: the ARIMA beam-tracking baseline of aoba, a Rust
//! reimplementation of pmdarima's `auto_arima` (non-seasonal stepwise search,
//! KPSS differencing test, exact Gaussian likelihood of the state-space form
//! maximised with L-BFGS-B as statsmodels does).
//!
//! All the code lives in the [`arima`] module tree so that it can be moved
//! verbatim into another crate; its public items are re-exported here.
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

pub mod arima;

pub use arima::*;

//! Baseline predictors run through the same protocol: hold-last-beam (also
//! "scan every period, no prediction" when paired with always-scan), the
//! oracle, the EKF tracker and ARIMA.

pub mod arima;
pub mod ekf;
pub mod hold;
pub mod oracle;

pub use arima::ArimaPredictor;
pub use ekf::EkfPredictor;
pub use hold::HoldLastBeam;
pub use oracle::Oracle;

//! Baseline predictors run through the same protocol: hold-last-beam (also
//! "scan every period, no prediction" when paired with always-scan), the
//! oracle (and the window oracle, the ceiling of a tracking design), the EKF
//! tracker, the constant-velocity drift tracker and ARIMA.

mod arima;
mod drift;
mod ekf;
mod hold;
mod oracle;

pub use arima::ArimaPredictor;
pub use drift::DriftTracker;
pub use ekf::{EkfConfig, EkfPredictor};
pub use hold::HoldLastBeam;
pub use oracle::{Oracle, WindowOracle};

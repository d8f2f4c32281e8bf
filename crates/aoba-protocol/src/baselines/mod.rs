//! Baseline predictors run through the same protocol: hold-last-beam (also
//! "scan every period, no prediction" when paired with always-scan), the
//! oracle, and the EKF tracker.

pub mod ekf;
pub mod hold;
pub mod oracle;

pub use ekf::EkfPredictor;
pub use hold::HoldLastBeam;
pub use oracle::Oracle;

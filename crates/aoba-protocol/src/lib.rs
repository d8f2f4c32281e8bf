//! # aoba-protocol
//!
//! The AOBA alignment protocol: candidate sets (even, uneven, interleaved),
//! alignment stages (scan / track), mode switching (none, periodic,
//! adaptive with a measured or genie gain), the predictor interface and the
//! baselines that run through it (hold-last-beam, drift, EKF, ARIMA, the oracle
//! and the window oracle), the online
//! `BeamAligner`, training-overhead accounting and the metrics.
//!
//! The modules are private and the API is the list re-exported here.

#![deny(missing_docs)]

mod aligner;
mod baselines;
mod candidates;
mod env;
mod kpi;
mod metrics;
mod ranking;
mod rsrp;
mod stage;
mod switching;

// The online aligner, its settings and what a run leaves.
pub use aligner::{
    AlignError, AlignerConfig, BeamAligner, CentreRule, PeriodRecord, RunRecord, KEEP_PATHS_DB,
    KEEP_PATHS_MAX_DB,
};
// Candidate sets of the tracking mode.
pub use candidates::{
    candidate_set, CandidateStrategy, Direction, PAPER_STRATEGY, PAPER_TRACKING_BEAMS,
};
// Stages, and what a system observes (the environment) or may not (the genie).
pub use stage::{Environment, Genie, Mode, Stage};
// A data-set trajectory as an environment and a genie.
pub use env::{SampleEnvironment, SampleGenie, POWER_AVERAGING_SYMBOLS};
// The predictor interface and its rankings.
pub use aligner::{BeamPredictor, PredictionContext};
// Many trajectories at once: the lockstep aligner and its predictors.
pub use aligner::{lockstep_predictor, LockstepAligner, LockstepPredictor, PerUser, UserContext};
pub use ranking::{Ranking, TOP_K};
// What the base station receives per probed beam.
pub use rsrp::{
    rsrp_code, rsrp_dbm, rsrp_of_code, PilotReport, RSRP_BITS, RSRP_MAX_DBM, RSRP_MIN_DBM,
    RSRP_STEP_DB, SUBCARRIER_SPACING_HZ,
};
// The baseline predictors.
pub use baselines::{
    ArimaPredictor, DriftTracker, EkfConfig, EkfPredictor, HoldLastBeam, Oracle, WindowOracle,
};
// Mode switching.
pub use switching::{
    GainSource, PeriodObservation, Switcher, SwitchingRule, PAPER_SCAN_EVERY, TRIGGERED_DROP_MAX_DB,
};
// Metrics of runs.
pub use kpi::{
    dba_distance, power_difference_db, top_k_hit, within_margin, BpdHistogram, BPD_BIN_DB,
    BPD_CAP_DB, BPD_RANGE_DB, DBA_DELTA, DBA_TOP, MARGIN_DB,
};
pub use metrics::{InstantKpis, Metrics};

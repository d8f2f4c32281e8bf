//! # aoba-protocol
//!
//! The AOBA alignment protocol: candidate sets (even, uneven, interleaved),
//! alignment stages (scan / track), mode switching (none, periodic,
//! adaptive with a measured or genie gain), the predictor interface and the
//! baselines that run through it (hold-last-beam, EKF, oracle), the online
//! `BeamAligner`, training-overhead accounting and the metrics.

#![deny(missing_docs)]

pub mod aligner;
pub mod baselines;
pub mod candidates;
pub mod env;
pub mod kpi;
pub mod metrics;
pub mod predictor;
pub mod ranking;
pub mod rsrp;
pub mod stage;
pub mod switching;

pub use aligner::{AlignError, AlignerConfig, BeamAligner, CentreRule, PeriodRecord, RunRecord};
pub use candidates::{candidate_set, CandidateStrategy, Direction};
pub use env::{SampleEnvironment, SampleGenie};
pub use kpi::BpdHistogram;
pub use metrics::{InstantKpis, Metrics};
pub use predictor::{BeamPredictor, PredictionContext};
pub use ranking::{Ranking, TOP_K};
pub use rsrp::PilotReport;
pub use stage::{Environment, Genie, Mode, Stage};
pub use switching::{GainSource, PeriodObservation, Switcher, SwitchingRule};

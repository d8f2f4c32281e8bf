//! The learned predictors `reproduce` compares, as the caller provides them
//! ([`LearnedModels`]), or none ([`NoModels`]).

use crate::methods::Factory;
use aoba_protocol::CandidateStrategy;

/// Learned predictors, trained or loaded by the caller.
pub trait LearnedModels: Sync {
    /// ODE-LSTM on S tracking beams trained for `strategy`.
    fn tracking(&self, strategy: CandidateStrategy) -> Option<Factory>;
    /// ODE-LSTM on all Q beams (full scanning every period).
    fn scanning(&self) -> Option<Factory>;
    /// One-step LSTM baseline (full scanning).
    fn lstm(&self) -> Option<Factory>;
    /// One-step LSTM on the S tracking beams (uneven), the same-overhead baseline.
    fn lstm_tracking(&self) -> Option<Factory> {
        None
    }
    /// The authors' ODE-LSTM design (`paper` preset) on the S tracking beams
    /// (uneven), beside the default design.
    fn paper_tracking(&self) -> Option<Factory> {
        None
    }
    /// One line per model: what it is and how it was trained.
    fn describe(&self) -> Vec<String>;
}

/// No learned models: only the classical baselines run.
pub struct NoModels;

impl LearnedModels for NoModels {
    fn tracking(&self, _: CandidateStrategy) -> Option<Factory> {
        None
    }
    fn scanning(&self) -> Option<Factory> {
        None
    }
    fn lstm(&self) -> Option<Factory> {
        None
    }
    fn describe(&self) -> Vec<String> {
        vec!["no learned models".into()]
    }
}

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
    /// An ODE-LSTM on the S tracking beams (uneven) trained on other data
    /// (another suite's sets), with a label for where: evaluated beside the
    /// one trained here, to show whether a model generalises. None by default.
    fn transfer_tracking(&self) -> Option<(String, Factory)> {
        None
    }
    /// The tracking beams S the tracking models were trained on; `None` when the
    /// provider does not say (then its models must check the windows themselves).
    /// `reproduce` refuses to evaluate models of another S than its own.
    fn tracking_beams(&self) -> Option<usize> {
        None
    }
    /// One line per model: what it is and how it was trained.
    fn describe(&self) -> Vec<String>;
    /// How many training seeds the models come in: `reproduce` evaluates every
    /// learned row once per seed and reports the mean and the spread. 1 unless
    /// the provider trained several.
    fn seeds(&self) -> usize {
        1
    }
    /// The models of training seed `k`, for `1 <= k < seeds()`, offering the same
    /// models as `self` (seed 0); `None` otherwise.
    fn seed(&self, k: usize) -> Option<&dyn LearnedModels> {
        let _ = k;
        None
    }
    /// What tells these models apart from other trainings of them (checksums
    /// of every seed's weights), for resuming an interrupted run's
    /// evaluations; `None` (the default): learned rows are evaluated afresh.
    fn fingerprint(&self) -> Option<String> {
        None
    }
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

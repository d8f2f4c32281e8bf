//! The interface every beam predictor implements (ODE-LSTM, LSTM, ARIMA,
//! EKF, hold-last-beam, oracle): from the alignment stages so far, the beam
//! to use at each query instant of the current period, or the beams ranked
//! best first.

use super::{AlignerConfig, LockstepPredictor};
use crate::ranking::Ranking;
use crate::stage::{Genie, Stage};

/// What a predictor gets for one period.
pub struct PredictionContext<'a> {
    /// All stages so far; the last one is the current period's.
    pub stages: &'a [Stage],
    /// Query instants of the current period (fractions of T).
    pub taus: &'a [f64],
    /// Codebook size Q.
    pub beams: usize,
}

/// A beam predictor.
pub trait BeamPredictor {
    /// Name for tables and plots.
    fn name(&self) -> String;
    /// Forget everything (a new trajectory starts).
    fn reset(&mut self) {}
    /// True for predictors that read ground truth (the oracle); the aligner
    /// then requires a genie and the result is labelled as such.
    fn needs_genie(&self) -> bool {
        false
    }
    /// Global beam index for each query instant of the current period.
    /// `genie` is `Some` only when [`BeamPredictor::needs_genie`] is true.
    fn predict(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<usize>;
    /// The beams ranked best first at each query instant of the current period; the
    /// aligner calls this and uses each ranking's first beam. The default ranks every
    /// beam by its distance to [`BeamPredictor::predict`]'s beam (what a predictor that
    /// names one beam implies); predictors with scores (a softmax, an array gain)
    /// override it, keeping their `predict` beam first.
    fn rank(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<Ranking> {
        self.predict(ctx, genie)
            .into_iter()
            .map(|b| Ranking::around(b, ctx.beams))
            .collect()
    }
    /// Why the last [`BeamPredictor::predict`] gave no real prediction, if it did not
    /// (a learned model that failed or returned non-finite output). The aligner then
    /// stops the run with [`crate::AlignError::PredictorFailed`]: a broken predictor
    /// must never pass for a weak one. `None` by default.
    fn failure(&self) -> Option<String> {
        None
    }
    /// Why this predictor cannot run under `config` on a codebook of `beams`
    /// beams at all (a model trained for another candidate count, for scans only
    /// under tracking periods, or for a larger codebook), in the user's words
    /// with what would work; `None` when it can. The aligner checks it before
    /// the first period ([`crate::AlignError::Unfit`]), so a predictor never
    /// silently falls back to something else. `None` by default.
    fn unfit(&self, config: &AlignerConfig, beams: usize) -> Option<String> {
        let _ = (config, beams);
        None
    }
    /// The same predictor for many trajectories at once, when it has a
    /// batched form (a learned model whose engine runs its users as one batch),
    /// fresh as after [`BeamPredictor::reset`]; it must answer each user
    /// exactly as this predictor would alone. `None` by default: the lockstep
    /// aligner then runs one instance per trajectory ([`crate::PerUser`]).
    fn lockstep(&self) -> Option<Box<dyn LockstepPredictor>> {
        None
    }
}

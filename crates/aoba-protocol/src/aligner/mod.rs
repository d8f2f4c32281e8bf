//! The online protocol: `BeamAligner` runs one trajectory period by period.
//! Each alignment stage probes all Q beams (scan) or a candidate set of S
//! beams (track), receives the noisy pilots, asks the predictor for the beam
//! of every query instant of the period, and reports beams used and probed.
//! It uses only what a base station and user know (measured pilots, the
//! power received on the data beam); the authors' genie choices (candidate
//! centre and direction from true labels, switching on the true gain) are a
//! labelled ablation that needs a [`Genie`].
//!
//! [`BeamAligner::run`] goes through the steps of each period; the candidate
//! window of a tracking stage (`choice`), the direction it leans towards
//! (`direction`) and what the switching rule learns of a period (`gain`) have
//! their own files.

mod choice;
mod config;
mod direction;
mod error;
mod gain;
mod lockstep;
mod predictor;
mod record;
mod run;

pub use config::{AlignerConfig, CentreRule, KEEP_PATHS_DB, KEEP_PATHS_MAX_DB};
pub use error::AlignError;
pub use lockstep::{lockstep_predictor, LockstepAligner, LockstepPredictor, PerUser, UserContext};
pub use predictor::{BeamPredictor, PredictionContext};
pub use record::{PeriodRecord, RunRecord};

use crate::ranking::{Ranking, TOP_K};
use crate::stage::{Environment, Genie, Stage};
use direction::DirectionTracker;
use run::UserRun;

/// Runs trajectories through the protocol with one predictor.
pub struct BeamAligner<'a> {
    config: AlignerConfig,
    predictor: &'a mut dyn BeamPredictor,
}

impl<'a> BeamAligner<'a> {
    /// An aligner with `predictor`.
    pub fn new(config: AlignerConfig, predictor: &'a mut dyn BeamPredictor) -> Self {
        Self { config, predictor }
    }

    /// Run one trajectory. `genie` must be `Some` exactly when the
    /// configuration or the predictor reads ground truth; otherwise it is
    /// never consulted.
    pub fn run(
        &mut self,
        env: &mut dyn Environment,
        genie: Option<&dyn Genie>,
    ) -> Result<RunRecord, AlignError> {
        let cfg = &self.config;
        let needs = cfg.needs_genie() || self.predictor.needs_genie();
        if needs && genie.is_none() {
            let who = if self.predictor.needs_genie() {
                format!("predictor `{}`", self.predictor.name())
            } else {
                "this aligner configuration".to_string()
            };
            return Err(AlignError::GenieRequired(who));
        }
        if let Some(message) = self.predictor.unfit(cfg, env.beams()) {
            return Err(AlignError::Unfit {
                name: self.predictor.name(),
                message,
            });
        }
        let genie = if needs { genie } else { None };
        self.predictor.reset();
        let q = env.beams();
        let mut run = UserRun::new(q);
        for n in 0..env.periods() {
            run.open(cfg, n, env, genie);
            // 4. The predictor's beams for the query instants.
            let predictor_genie = genie.filter(|_| self.predictor.needs_genie());
            let predicted = predict_period(
                self.predictor,
                run.stages(),
                run.taus(),
                q,
                predictor_genie,
                n,
            )?;
            run.close(cfg, n, env, genie, predicted);
        }
        Ok(run.finish(genie.is_some()))
    }
}

/// The predictor's beam at each of `taus` after `stages` (period `n`) and its
/// top [`TOP_K`] beams, checked: a failed predictor, a missing instant or a
/// beam outside the `q` of the codebook is an error.
fn predict_period(
    predictor: &mut dyn BeamPredictor,
    stages: &[Stage],
    taus: &[f64],
    q: usize,
    genie: Option<&dyn Genie>,
    n: usize,
) -> Result<(Vec<usize>, Vec<Vec<usize>>), AlignError> {
    let rankings = predictor.rank(
        &PredictionContext {
            stages,
            taus,
            beams: q,
        },
        genie,
    );
    checked(
        rankings,
        predictor.failure(),
        || predictor.name(),
        taus.len(),
        q,
        n,
    )
}

/// `rankings` of period `n` checked, as the beam at each of `want` instants and
/// the top [`TOP_K`] beams: a `failure` of the predictor (named by `name`), a
/// missing instant or a beam outside the `q` of the codebook is an error.
fn checked(
    rankings: Vec<Ranking>,
    failure: Option<String>,
    name: impl Fn() -> String,
    want: usize,
    q: usize,
    n: usize,
) -> Result<(Vec<usize>, Vec<Vec<usize>>), AlignError> {
    if let Some(message) = failure {
        return Err(AlignError::PredictorFailed {
            name: name(),
            period: n,
            message,
        });
    }
    let beams: Vec<usize> = rankings.iter().filter_map(Ranking::best).collect();
    if beams.len() != want
        || rankings.len() != want
        || rankings.iter().any(|r| r.beams().iter().any(|&b| b >= q))
    {
        return Err(AlignError::BadPrediction {
            name: name(),
            got: beams.len(),
            want,
            q,
        });
    }
    let ranked = rankings.iter().map(|r| r.top(TOP_K).to_vec()).collect();
    Ok((beams, ranked))
}

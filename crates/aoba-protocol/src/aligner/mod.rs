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
mod predictor;
mod record;

pub use config::{AlignerConfig, CentreRule, KEEP_PATHS_DB, KEEP_PATHS_MAX_DB};
pub use error::AlignError;
pub use predictor::{BeamPredictor, PredictionContext};
pub use record::{PeriodRecord, RunRecord};

use crate::ranking::{Ranking, TOP_K};
use crate::stage::{Environment, Genie, Mode, Stage};
use crate::switching::{Switcher, SwitchingRule};
use direction::DirectionTracker;
use gain::{observation, switching_gain, LastInstant};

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
        let mut switcher = Switcher::new();
        let mut stages: Vec<Stage> = Vec::new();
        let mut periods = Vec::new();
        let mut direction = DirectionTracker::default();
        for n in 0..env.periods() {
            // 1. The mode of the stage and the beams it probes.
            let mode = switcher.decide(&cfg.switching, n);
            let probed: Vec<usize> = match mode {
                Mode::Scan => (0..q).collect(),
                Mode::Track => cfg.tracking_candidates(
                    n,
                    genie.filter(|_| cfg.genie_candidates),
                    &stages,
                    &periods,
                    direction,
                    q,
                ),
            };
            // 2. The pilots of the stage.
            let pilots = cfg.report.apply(env.pilots(n, &probed));
            let stage = Stage {
                period: n,
                mode,
                probed,
                pilots,
                noise_variance: env.noise_variance(n),
            };
            // Reference of the measured gain: the strongest pilot of this stage
            // (the best beam when tracking keeps it inside the candidate set).
            let stage_power = stage.strongest_power();
            // 3. The direction of motion from measured beams...
            if let Some(prev) = stages.last() {
                direction.measured(prev.strongest_beam(), stage.strongest_beam());
            }
            stages.push(stage);
            // 4. The predictor's beams for the query instants.
            let taus = env.query_taus(n);
            let predictor_genie = genie.filter(|_| self.predictor.needs_genie());
            let (beams, ranked) =
                predict_period(self.predictor, &stages, &taus, q, predictor_genie, n)?;
            // ...and, failing that, from the predictions.
            if let (Some(first), Some(last)) = (beams.first(), beams.last()) {
                direction.predicted(*first, *last);
            }
            // 5. What the switching rule learns at the last instant.
            let at = LastInstant {
                n,
                beams: &beams,
                stage_power,
            };
            let switching_gain = switching_gain(&cfg.switching, genie, env, at);
            switcher.record(switching_gain);
            let stage = stages.last().expect("pushed");
            if let SwitchingRule::Triggered { .. } = cfg.switching {
                switcher.observe(observation(mode, stage, env, at));
            }
            periods.push(PeriodRecord {
                mode,
                probed: stage.probed.clone(),
                taus,
                beams,
                ranked,
                switching_gain,
            });
        }
        Ok(RunRecord {
            codebook_beams: q,
            used_genie: genie.is_some(),
            periods,
        })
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
    if let Some(message) = predictor.failure() {
        return Err(AlignError::PredictorFailed {
            name: predictor.name(),
            period: n,
            message,
        });
    }
    let beams: Vec<usize> = rankings.iter().filter_map(Ranking::best).collect();
    if beams.len() != taus.len()
        || rankings.len() != taus.len()
        || rankings.iter().any(|r| r.beams().iter().any(|&b| b >= q))
    {
        return Err(AlignError::BadPrediction {
            name: predictor.name(),
            got: beams.len(),
            want: taus.len(),
            q,
        });
    }
    let ranked = rankings.iter().map(|r| r.top(TOP_K).to_vec()).collect();
    Ok((beams, ranked))
}

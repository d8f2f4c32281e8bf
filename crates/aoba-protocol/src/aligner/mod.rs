//! The online protocol: `BeamAligner` runs one trajectory period by period.
//! Each alignment stage probes all Q beams (scan) or a candidate set of S
//! beams (track), receives the noisy pilots, asks the predictor for the beam
//! of every query instant of the period, and reports beams used and probed.
//! It uses only what a base station and user know (measured pilots, the
//! power received on the data beam); the authors' genie choices (candidate
//! centre and direction from true labels, switching on the true gain) are a
//! labelled ablation that needs a [`Genie`].

use crate::candidates::{candidate_set, CandidateStrategy, Direction};
use crate::predictor::{BeamPredictor, PredictionContext};
use crate::ranking::{Ranking, TOP_K};
use crate::rsrp::PilotReport;
use crate::stage::{Environment, Genie, Mode, Stage};
use crate::switching::{GainSource, PeriodObservation, Switcher, SwitchingRule};
use serde::{Deserialize, Serialize};

/// Where the candidate centre comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CentreRule {
    /// The strongest measured beam of the last stage.
    MeasuredStrongest,
    /// The beam predicted for the last instant of the previous period.
    LastPredicted,
}

/// Settings of the aligner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignerConfig {
    /// Candidate strategy in tracking mode.
    pub strategy: CandidateStrategy,
    /// Candidate beams S.
    pub tracking_beams: usize,
    /// Mode switching rule.
    pub switching: SwitchingRule,
    /// Candidate centre.
    pub centre: CentreRule,
    /// Ablation: centre and direction from the true best beams (the authors' code).
    pub genie_candidates: bool,
    /// What the base station receives per probed beam: the complex pilot (default)
    /// or a quantised RSRP report.
    #[serde(default)]
    pub report: PilotReport,
}

impl Default for AlignerConfig {
    fn default() -> Self {
        Self {
            strategy: CandidateStrategy::Uneven { j0: 2 },
            tracking_beams: 11,
            switching: SwitchingRule::Periodic { every: 4 },
            centre: CentreRule::MeasuredStrongest,
            genie_candidates: false,
            report: PilotReport::Complex,
        }
    }
}

impl AlignerConfig {
    /// Checks every setting: `tracking_beams` >= 1, `strategy`'s J0 in
    /// `1..tracking_beams`, a periodic rule's `every` >= 1, a triggered rule's
    /// `drop_db` finite and >= 0. The error names the field, value and range.
    pub fn validate(&self) -> Result<(), AlignError> {
        let bad = |field: &str, value: String, allowed: String| {
            Err(AlignError::InvalidConfig {
                field: field.into(),
                value,
                allowed,
            })
        };
        if self.tracking_beams == 0 {
            return bad("tracking_beams", "0".into(), ">= 1".into());
        }
        if let CandidateStrategy::Uneven { j0 } = self.strategy {
            if j0 == 0 || j0 >= self.tracking_beams {
                return bad(
                    "strategy.j0",
                    j0.to_string(),
                    format!("1..={} (below tracking_beams)", self.tracking_beams - 1),
                );
            }
        }
        if let PilotReport::Rsrp {
            tx_power_dbm,
            resource_elements,
        } = self.report
        {
            if !(tx_power_dbm.is_finite() && (-200.0..=200.0).contains(&tx_power_dbm)) {
                return bad(
                    "report.tx_power_dbm",
                    tx_power_dbm.to_string(),
                    "finite, -200..=200 dBm".into(),
                );
            }
            if !(resource_elements.is_finite() && (1.0..=1e9).contains(&resource_elements)) {
                return bad(
                    "report.resource_elements",
                    resource_elements.to_string(),
                    "1..=1e9".into(),
                );
            }
        }
        match self.switching {
            SwitchingRule::Periodic { every: 0 } => bad(
                "switching.every",
                "0".into(),
                ">= 1 (1: a scan every period)".into(),
            ),
            SwitchingRule::Triggered { drop_db, .. }
                if !(drop_db.is_finite() && drop_db >= 0.0) =>
            {
                bad(
                    "switching.drop_db",
                    drop_db.to_string(),
                    "finite, >= 0 dB".into(),
                )
            }
            _ => Ok(()),
        }
    }

    /// True when running this configuration reads ground truth.
    pub fn needs_genie(&self) -> bool {
        self.genie_candidates
            || matches!(
                self.switching,
                SwitchingRule::Adaptive {
                    gain: GainSource::Genie
                }
            )
    }
}

/// What happened in one period.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodRecord {
    /// Mode of its alignment stage.
    pub mode: Mode,
    /// Probed beams.
    pub probed: Vec<usize>,
    /// Query instants (fractions of T).
    pub taus: Vec<f64>,
    /// Beam used at each query instant.
    pub beams: Vec<usize>,
    /// The predictor's top [`TOP_K`] beams at each query instant, best first (the
    /// first is `beams[k]`).
    pub ranked: Vec<Vec<usize>>,
    /// The gain fed to the switching rule at the end of the period.
    pub switching_gain: f64,
}

/// A whole trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// Codebook size Q.
    pub codebook_beams: usize,
    /// Whether ground truth was read (genie ablation or oracle).
    pub used_genie: bool,
    /// Periods in order.
    pub periods: Vec<PeriodRecord>,
}

impl RunRecord {
    /// Training overhead: beams probed over `Q x periods` (full scan every T = 1).
    pub fn overhead(&self) -> f64 {
        let probed: usize = self.periods.iter().map(|p| p.probed.len()).sum();
        probed as f64 / (self.codebook_beams * self.periods.len()).max(1) as f64
    }
    /// Overhead without the first stage (the initial acquisition scan that
    /// every run needs): `S / Q` for a run that only tracks.
    pub fn overhead_after_acquisition(&self) -> f64 {
        let probed: usize = self.periods.iter().skip(1).map(|p| p.probed.len()).sum();
        probed as f64 / (self.codebook_beams * self.periods.len().saturating_sub(1)).max(1) as f64
    }
    /// Number of scan stages.
    pub fn scans(&self) -> usize {
        self.periods.iter().filter(|p| p.mode == Mode::Scan).count()
    }
}

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum AlignError {
    /// The configuration or predictor reads ground truth but no genie was given.
    #[error("{0} reads ground truth (a genie ablation): pass a genie to run it")]
    GenieRequired(String),
    /// The predictor returned the wrong number of beams or a beam outside the codebook.
    #[error("predictor `{name}` returned {got} beams for {want} instants (or a beam >= {q})")]
    BadPrediction {
        /// Predictor name.
        name: String,
        /// Beams returned.
        got: usize,
        /// Instants asked.
        want: usize,
        /// Codebook size.
        q: usize,
    },
    /// The predictor could not predict (see [`BeamPredictor::failure`]).
    #[error("predictor `{name}` failed at period {period}: {message}")]
    PredictorFailed {
        /// Predictor name.
        name: String,
        /// Period (0-based).
        period: usize,
        /// What went wrong.
        message: String,
    },
    /// A setting of the aligner is out of its range.
    #[error("aligner setting `{field}` = {value}: allowed {allowed}")]
    InvalidConfig {
        /// The setting, e.g. `switching.every`.
        field: String,
        /// Its value.
        value: String,
        /// The allowed values.
        allowed: String,
    },
}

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
        let genie = if needs { genie } else { None };
        self.predictor.reset();
        let q = env.beams();
        let s = cfg.tracking_beams.min(q);
        let mut switcher = Switcher::new();
        let mut stages: Vec<Stage> = Vec::new();
        let mut periods = Vec::new();
        let mut direction = Direction::Unknown;
        for n in 0..env.periods() {
            let mode = switcher.decide(&cfg.switching, n);
            let probed: Vec<usize> = match mode {
                Mode::Scan => (0..q).collect(),
                Mode::Track => {
                    let (centre, dir) = match genie.filter(|_| cfg.genie_candidates) {
                        Some(g) => {
                            let c = g.best_beam(n - 1, None);
                            let prev = if n >= 2 { g.best_beam(n - 2, None) } else { c };
                            let d = Direction::of_change(prev, c);
                            (
                                c,
                                if d == Direction::Unknown {
                                    direction
                                } else {
                                    d
                                },
                            )
                        }
                        None => {
                            let last = stages.last().expect("stage 0 is a scan");
                            let c = match cfg.centre {
                                CentreRule::MeasuredStrongest => last.strongest_beam(),
                                CentreRule::LastPredicted => *periods
                                    .last()
                                    .and_then(|p: &PeriodRecord| p.beams.last())
                                    .unwrap_or(&last.strongest_beam()),
                            };
                            (c, direction)
                        }
                    };
                    candidate_set(cfg.strategy, centre, dir, s, q)
                }
            };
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
            // Direction of motion from measured beams (and, failing that, the predictions).
            if let Some(prev) = stages.last() {
                let d = Direction::of_change(prev.strongest_beam(), stage.strongest_beam());
                if d != Direction::Unknown {
                    direction = d;
                }
            }
            stages.push(stage);
            let taus = env.query_taus(n);
            let rankings = self.predictor.rank(
                &PredictionContext {
                    stages: &stages,
                    taus: &taus,
                    beams: q,
                },
                genie.filter(|_| self.predictor.needs_genie()),
            );
            if let Some(message) = self.predictor.failure() {
                return Err(AlignError::PredictorFailed {
                    name: self.predictor.name(),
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
                    name: self.predictor.name(),
                    got: beams.len(),
                    want: taus.len(),
                    q,
                });
            }
            let ranked: Vec<Vec<usize>> = rankings.iter().map(|r| r.top(TOP_K).to_vec()).collect();
            if let (Some(first), Some(last)) = (beams.first(), beams.last()) {
                let d = Direction::of_change(*first, *last);
                if d != Direction::Unknown && direction == Direction::Unknown {
                    direction = d;
                }
            }
            // Gain at the last instant, for the adaptive rule.
            let k = taus.len().saturating_sub(1);
            let switching_gain = match (&cfg.switching, genie) {
                (
                    SwitchingRule::Adaptive {
                        gain: GainSource::Genie,
                    },
                    Some(g),
                ) => g.normalized_gain(n, k, beams[k]),
                (
                    SwitchingRule::Adaptive {
                        gain: GainSource::Measured,
                    },
                    _,
                ) => {
                    let p = env.data_power(n, k, beams[k]);
                    p / stage_power.max(1e-300)
                }
                _ => f64::NAN,
            };
            switcher.record(switching_gain);
            if let SwitchingRule::Triggered { .. } = cfg.switching {
                let st = stages.last().expect("pushed");
                let i = st.strongest_index();
                let p = env.data_power(n, k, beams[k]);
                switcher.observe(PeriodObservation {
                    mode,
                    power_ratio: p / stage_power.max(1e-300),
                    on_edge: i == 0 || i + 1 == st.probed.len(),
                });
            }
            periods.push(PeriodRecord {
                mode,
                probed: stages.last().expect("pushed").probed.clone(),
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

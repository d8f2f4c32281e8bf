//! `aoba predict`'s table: one predictor run through the protocol on chosen
//! trajectories of a data set, with per period and query instant the
//! predicted beam, its probability, the true best beam and the normalised
//! gain (CSV), and the metrics of the runs.

use anyhow::{Context, Result};
use aoba_dataset::Dataset;
use aoba_predict::bridge::ProtocolPredictor;
use aoba_predict::UserPredictor;
use aoba_protocol::{AlignerConfig, BeamAligner, BeamPredictor, Genie, Metrics, Mode};
use aoba_protocol::{SampleEnvironment, SampleGenie};
use std::path::Path;

/// The header of the predictions CSV.
pub const PREDICTIONS_HEADER: &str =
    "trajectory,period,mode,tau,predicted_beam,probability,best_beam,normalized_gain\n";

/// What runs through the protocol: a model (with its probabilities) or a
/// baseline. One predictor serves every trajectory.
pub enum Runner {
    /// A trained model.
    Model(ProtocolPredictor<Box<dyn UserPredictor>>),
    /// A classical baseline.
    Baseline(Box<dyn BeamPredictor>),
}

impl Runner {
    fn predictor(&mut self) -> &mut dyn BeamPredictor {
        match self {
            Self::Model(p) => p,
            Self::Baseline(b) => b.as_mut(),
        }
    }
    fn probabilities(&self) -> Vec<Vec<f32>> {
        match self {
            Self::Model(p) => p.chosen_probabilities(),
            Self::Baseline(_) => Vec::new(),
        }
    }
}

/// One row of the predictions table: a query instant of a period.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictionRow {
    /// Trajectory index in the data set.
    pub trajectory: usize,
    /// Period index.
    pub period: usize,
    /// Mode of the period's stage.
    pub mode: Mode,
    /// Query instant (fraction of T).
    pub tau: f64,
    /// The beam the predictor chose.
    pub predicted_beam: usize,
    /// The model's probability of that beam (0 for baselines).
    pub probability: f32,
    /// The truly best beam.
    pub best_beam: usize,
    /// Normalised gain of the chosen beam.
    pub normalized_gain: f64,
}

/// The predictions of a run over trajectories.
pub struct Predictions {
    /// The CSV table, header included.
    pub csv: String,
    /// The same rows, as values.
    pub rows: Vec<PredictionRow>,
    /// The metrics of all runs.
    pub metrics: Metrics,
}

/// Run `runner` under `aligner` on the trajectories `indices` of `set` (the
/// data set at `dataset`, named in errors), in order; measurement noise seed 0.
pub fn predict(
    runner: &mut Runner,
    aligner: &AlignerConfig,
    set: &Dataset,
    indices: &[usize],
    dataset: &Path,
) -> Result<Predictions> {
    let mut metrics = Metrics::default();
    let mut csv = String::from(PREDICTIONS_HEADER);
    let mut rows = Vec::new();
    for &i in indices {
        let s = &set.samples[i];
        let mut env = SampleEnvironment::new(s, 0);
        let genie = SampleGenie(s);
        let needs = aligner.needs_genie() || runner.predictor().needs_genie();
        let g: Option<&dyn Genie> = if needs { Some(&genie) } else { None };
        let run = BeamAligner::new(aligner.clone(), runner.predictor())
            .run(&mut env, g)
            .with_context(|| format!("trajectory {i} of {}", dataset.display()))?;
        metrics.add(&run, &genie);
        let probs = runner.probabilities();
        for (n, p) in run.periods.iter().enumerate() {
            for (k, (&b, &tau)) in p.beams.iter().zip(&p.taus).enumerate() {
                let row = PredictionRow {
                    trajectory: i,
                    period: n,
                    mode: p.mode,
                    tau,
                    predicted_beam: b,
                    probability: probs.get(n).and_then(|r| r.get(k)).copied().unwrap_or(0.0),
                    best_beam: genie.best_beam(n, Some(k)),
                    normalized_gain: genie.normalized_gain(n, k, b),
                };
                csv += &format!(
                    "{i},{n},{:?},{tau:.4},{b},{:.4},{},{:.5}\n",
                    row.mode, row.probability, row.best_beam, row.normalized_gain
                );
                rows.push(row);
            }
        }
    }
    Ok(Predictions { csv, rows, metrics })
}

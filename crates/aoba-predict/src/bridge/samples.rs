//! Training samples made by running the alignment protocol over a data set:
//! the stages a real system would have probed (candidate centres from the
//! measured pilots, never from labels), seen through the model's view, with
//! candidate-relative labels at every query instant. [`WindowSamples`] holds
//! all of it (what Python's `aoba.samples` returns); [`protocol_samples`] is
//! its trainer's part, as a batch source, so the two cannot drift.

use super::error::SamplesError;
use super::view::PilotView;
use crate::batch::{try_vec, InMemorySource};
use crate::labels::candidate_label;
use aoba_dataset::{Dataset, TrajectorySample};
use aoba_protocol::{
    AlignerConfig, BeamAligner, BeamPredictor, Genie, PredictionContext, SampleEnvironment, Stage,
    SwitchingRule, PAPER_SCAN_EVERY,
};
use rayon::prelude::*;

/// Holds the strongest beam and keeps the stages it was shown.
struct Recorder(Vec<Stage>);

impl BeamPredictor for Recorder {
    fn name(&self) -> String {
        "recorder".into()
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        self.0 = ctx.stages.to_vec();
        vec![ctx.stages.last().expect("a stage").strongest_beam(); ctx.taus.len()]
    }
}

/// The switching rule trajectory `s` is sampled under: every period scans for a
/// scanning view; for a tracking view, trajectories of odd index only track (after
/// the first period) and the others keep `aligner`'s rule (a periodic one; an
/// adaptive rule or a scan every period becomes a scan every [`PAPER_SCAN_EVERY`]),
/// so the model sees scans at varied places.
pub fn sample_switching(
    view: PilotView,
    aligner: &AlignerConfig,
    s: &TrajectorySample,
) -> SwitchingRule {
    match view {
        PilotView::Scanning { .. } => SwitchingRule::AlwaysScan,
        PilotView::Tracking { .. } if s.index % 2 == 1 => SwitchingRule::None,
        PilotView::Tracking { .. } => match aligner.switching {
            SwitchingRule::Adaptive { .. } | SwitchingRule::AlwaysScan => SwitchingRule::Periodic {
                every: PAPER_SCAN_EVERY,
            },
            r => r,
        },
    }
}

/// The training samples of a data set: one per trajectory, its `P` periods as the
/// protocol ran them, seen through a [`PilotView`] of `S` beams and `C` channels,
/// with `K` query instants per period. All arrays are row-major, trajectory first.
///
/// The model's window at period `p` of trajectory `n` (what the protocol shows it
/// at evaluation, up to the last [`super::WINDOW`] stages) is columns `..=p` of the
/// trajectory's `pilots` and `window_beams`: each stage's view depends only on the
/// stages up to it.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowSamples {
    /// Model input, `[n, C, P, S]` (the view's channels of every stage).
    pub pilots: Vec<f32>,
    /// Codebook beam of each column of each stage's view, `[n, P, S]`.
    pub window_beams: Vec<usize>,
    /// Query instants of each period as fractions of the period, `[n, P, K]`.
    pub taus: Vec<f32>,
    /// Position in the stage's view of the best beam at each instant (or of the
    /// view beam nearest to it, [`candidate_label`]), `[n, P, K]`.
    pub labels: Vec<i64>,
    /// The truly best codebook beam at each instant, `[n, P, K]`.
    pub best_beams: Vec<usize>,
    /// True normalised gain (1 = the best of all beams) of each view beam at each
    /// instant, `[n, P, K, S]`.
    pub gains: Vec<f32>,
    /// The data set's index of each trajectory, `[n]`.
    pub trajectories: Vec<usize>,
    /// The switching rule each trajectory ran under ([`sample_switching`]), `[n]`.
    pub switching: Vec<SwitchingRule>,
    /// `[n, C, P, S]`.
    pub shape: [usize; 4],
    /// Query instants per period, `K`.
    pub queries: usize,
}

/// One trajectory's share of [`WindowSamples`].
struct Row {
    pilots: Vec<f32>,
    window_beams: Vec<usize>,
    taus: Vec<f32>,
    labels: Vec<i64>,
    best_beams: Vec<usize>,
    gains: Vec<f32>,
    switching: SwitchingRule,
}

impl WindowSamples {
    /// The samples of every trajectory of `set`, the stages chosen by `aligner`
    /// under [`sample_switching`] (never from labels: no genie candidates). The
    /// pilots are the data set's; `seed` draws the data-power measurements
    /// ([`SampleEnvironment`]), which only an adaptive rule reads.
    pub fn of(
        set: &Dataset,
        view: PilotView,
        aligner: &AlignerConfig,
        seed: u64,
    ) -> Result<Self, SamplesError> {
        let q = set.spec.beams;
        let periods = set.spec.periods;
        let k = set.spec.queries.count();
        let n = view.beams();
        let needed = aoba_dataset::training_samples_estimate(&set.spec, view.channels(), n);
        aoba_dataset::check_memory(
            &format!(
                "the training samples of {} trajectories x {q} beams seen through {n} beams",
                set.samples.len()
            ),
            needed,
            "train on fewer trajectories (--trajectories) or periods, or free memory",
        )?;
        let rows: Vec<Row> = set
            .samples
            .par_iter()
            .map(|s| -> Result<_, SamplesError> {
                let mut cfg = aligner.clone();
                cfg.genie_candidates = false;
                cfg.switching = sample_switching(view, aligner, s);
                let switching = cfg.switching;
                let mut rec = Recorder(Vec::new());
                let mut env = SampleEnvironment::new(s, seed);
                BeamAligner::new(cfg, &mut rec).run(&mut env, None)?;
                let (pilots, window_beams) =
                    view.window(&rec.0, None, q).ok_or(SamplesError::NoView)?;
                let mut taus = Vec::with_capacity(periods * k);
                let mut labels = Vec::with_capacity(periods * k);
                let mut best_beams = Vec::with_capacity(periods * k);
                let mut gains = Vec::with_capacity(periods * k * n);
                for p in 0..rec.0.len() {
                    let beams = &window_beams[p * n..(p + 1) * n];
                    for i in 1..=k {
                        taus.push(s.tau[s.at(p, i)] as f32);
                        let best = s.best_beam[s.at(p, i)] as usize;
                        labels.push(candidate_label(beams, best).expect("non-empty set") as i64);
                        best_beams.push(best);
                        gains.extend(beams.iter().map(|&b| s.normalized_gain(p, i, b) as f32));
                    }
                }
                Ok(Row {
                    pilots,
                    window_beams,
                    taus,
                    labels,
                    best_beams,
                    gains,
                    switching,
                })
            })
            .collect::<Result<_, _>>()?;
        let count = rows.len();
        let c = view.channels();
        let mut trajectories = try_vec("trajectory indices", count)?;
        trajectories.extend(set.samples.iter().map(|s| s.index));
        let mut out = Self {
            pilots: try_vec("pilots", count * c * periods * n)?,
            window_beams: try_vec("window beams", count * periods * n)?,
            taus: try_vec("query offsets", count * periods * k)?,
            labels: try_vec("labels", count * periods * k)?,
            best_beams: try_vec("best beams", count * periods * k)?,
            gains: try_vec("true gains", count * periods * k * n)?,
            trajectories,
            switching: try_vec("switching rules", count)?,
            shape: [count, c, periods, n],
            queries: k,
        };
        for r in rows {
            out.pilots.extend(r.pilots);
            out.window_beams.extend(r.window_beams);
            out.taus.extend(r.taus);
            out.labels.extend(r.labels);
            out.best_beams.extend(r.best_beams);
            out.gains.extend(r.gains);
            out.switching.push(r.switching);
        }
        Ok(out)
    }

    /// Number of samples (trajectories).
    pub fn len(&self) -> usize {
        self.shape[0]
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// What the trainer trains on: pilots, query instants and labels in batches of
    /// `batch_size` (reshuffled every epoch unless the source is told otherwise).
    pub fn into_source(self, batch_size: usize) -> Result<InMemorySource, SamplesError> {
        Ok(InMemorySource::new(
            self.pilots,
            self.shape,
            self.taus,
            self.labels,
            self.queries,
            batch_size,
        )?)
    }
}

/// Samples `[n, channels, P, beams]` pilots, `[n, P, K]` offsets and labels of every
/// trajectory of `set` ([`WindowSamples::of`]: the stages chosen by `aligner` under
/// [`sample_switching`]) as the trainer's batch source. `batch_size` sets the
/// source's batches.
pub fn protocol_samples(
    set: &Dataset,
    view: PilotView,
    aligner: &AlignerConfig,
    batch_size: usize,
    seed: u64,
) -> Result<InMemorySource, SamplesError> {
    WindowSamples::of(set, view, aligner, seed)?.into_source(batch_size)
}

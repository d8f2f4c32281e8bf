//! Training samples made by running the alignment protocol over a data set:
//! the stages a real system would have probed (candidate centres from the
//! measured pilots, never from labels), seen through the model's view, with
//! candidate-relative labels at every query instant.

use super::error::SamplesError;
use super::view::PilotView;
use crate::batch::InMemorySource;
use crate::labels::candidate_label;
use aoba_dataset::Dataset;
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

/// Samples `[n, channels, P, beams]` pilots, `[n, P, K]` offsets and labels of every
/// trajectory of `set`, the stages chosen by `aligner` (for a tracking view,
/// trajectories alternate between its rule and tracking only, so the model
/// sees scans at varied places). `batch_size` sets the source's batches.
pub fn protocol_samples(
    set: &Dataset,
    view: PilotView,
    aligner: &AlignerConfig,
    batch_size: usize,
    seed: u64,
) -> Result<InMemorySource, SamplesError> {
    let q = set.spec.beams;
    let periods = set.spec.periods;
    let k = set.spec.queries.count();
    let n = view.beams();
    let rows: Vec<(Vec<f32>, Vec<f32>, Vec<i64>)> = set
        .samples
        .par_iter()
        .map(|s| -> Result<_, SamplesError> {
            let mut cfg = aligner.clone();
            cfg.genie_candidates = false;
            cfg.switching = match view {
                PilotView::Scanning { .. } => SwitchingRule::AlwaysScan,
                PilotView::Tracking { .. } if s.index % 2 == 1 => SwitchingRule::None,
                PilotView::Tracking { .. } => match cfg.switching {
                    SwitchingRule::Adaptive { .. } | SwitchingRule::AlwaysScan => {
                        SwitchingRule::Periodic {
                            every: PAPER_SCAN_EVERY,
                        }
                    }
                    r => r,
                },
            };
            let mut rec = Recorder(Vec::new());
            let mut env = SampleEnvironment::new(s, seed);
            BeamAligner::new(cfg, &mut rec).run(&mut env, None)?;
            let (pilots, _) = view.window(&rec.0, None, q).ok_or(SamplesError::NoView)?;
            let mut offsets = Vec::with_capacity(periods * k);
            let mut labels = Vec::with_capacity(periods * k);
            for (p, st) in rec.0.iter().enumerate() {
                let prev = if p == 0 { None } else { Some(&rec.0[p - 1]) };
                let (beams, _) = view.of(st, prev, q).expect("checked by window");
                for i in 1..=k {
                    offsets.push(s.tau[s.at(p, i)] as f32);
                    let best = s.best_beam[s.at(p, i)] as usize;
                    labels.push(candidate_label(&beams, best).expect("non-empty set") as i64);
                }
            }
            Ok((pilots, offsets, labels))
        })
        .collect::<Result<_, _>>()?;
    let count = rows.len();
    let c = view.channels();
    let mut pilots = Vec::with_capacity(count * c * periods * n);
    let mut offsets = Vec::with_capacity(count * periods * k);
    let mut labels = Vec::with_capacity(count * periods * k);
    for (p, o, l) in rows {
        pilots.extend(p);
        offsets.extend(o);
        labels.extend(l);
    }
    Ok(InMemorySource::new(
        pilots,
        [count, c, periods, n],
        offsets,
        labels,
        k,
        batch_size,
    )?)
}

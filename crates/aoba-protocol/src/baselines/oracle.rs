//! The oracle: the true best beam at every instant (gain 1 by definition);
//! it reads ground truth and is labelled so.

use crate::aligner::{BeamPredictor, PredictionContext};
use crate::ranking::Ranking;
use crate::stage::Genie;

/// The oracle.
#[derive(Debug, Clone, Default)]
pub struct Oracle;

impl BeamPredictor for Oracle {
    fn name(&self) -> String {
        "oracle (genie)".into()
    }
    fn needs_genie(&self) -> bool {
        true
    }
    fn predict(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<usize> {
        let g = genie.expect("the aligner hands the oracle its genie");
        let n = ctx.stages.last().expect("a stage").period;
        (0..ctx.taus.len())
            .map(|k| g.best_beam(n, Some(k)))
            .collect()
    }
    /// Every beam by its true gain, led by the true best beam.
    fn rank(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<Ranking> {
        let g = genie.expect("the aligner hands the oracle its genie");
        let n = ctx.stages.last().expect("a stage").period;
        (0..ctx.taus.len())
            .map(|k| true_ranking(g, n, k, ctx.beams).led_by(g.best_beam(n, Some(k))))
            .collect()
    }
}

/// All `q` beams by their true normalised gain at instant `k` of period `n`.
fn true_ranking(g: &dyn Genie, n: usize, k: usize, q: usize) -> Ranking {
    let gains: Vec<f32> = (0..q).map(|b| g.normalized_gain(n, k, b) as f32).collect();
    Ranking::from_scores(&gains)
}

/// The window oracle: at every instant, the truly best of the beams the last
/// stage probed (with genie candidates, a window centred on the true best beam
/// of each period start). It shows the ceiling of a tracking design: how much
/// gain its candidate window holds, whatever the predictor.
#[derive(Debug, Clone, Default)]
pub struct WindowOracle;

impl BeamPredictor for WindowOracle {
    fn name(&self) -> String {
        "window oracle (genie)".into()
    }
    fn needs_genie(&self) -> bool {
        true
    }
    fn predict(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<usize> {
        let g = genie.expect("the aligner hands the window oracle its genie");
        let st = ctx.stages.last().expect("a stage");
        (0..ctx.taus.len())
            .map(|k| {
                let mut best = (f64::NEG_INFINITY, st.strongest_beam());
                for &b in &st.probed {
                    let gain = g.normalized_gain(st.period, k, b);
                    if gain > best.0 {
                        best = (gain, b);
                    }
                }
                best.1
            })
            .collect()
    }
    /// The probed beams by their true gain (led by the best of them), then the
    /// others by their true gain (a probed beam's score is its gain plus 2).
    fn rank(&mut self, ctx: &PredictionContext, genie: Option<&dyn Genie>) -> Vec<Ranking> {
        let best = self.predict(ctx, genie);
        let g = genie.expect("the aligner hands the window oracle its genie");
        let st = ctx.stages.last().expect("a stage");
        (0..ctx.taus.len())
            .map(|k| {
                let gains: Vec<f32> = (0..ctx.beams)
                    .map(|b| {
                        let gain = g.normalized_gain(st.period, k, b) as f32;
                        if st.probed.contains(&b) {
                            gain + 2.0
                        } else {
                            gain
                        }
                    })
                    .collect();
                Ranking::from_scores(&gains).led_by(best[k])
            })
            .collect()
    }
}

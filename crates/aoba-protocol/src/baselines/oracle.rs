//! The oracle: the true best beam at every instant (gain 1 by definition);
//! it reads ground truth and is labelled so.

use crate::predictor::{BeamPredictor, PredictionContext};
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
}

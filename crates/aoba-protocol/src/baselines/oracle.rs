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

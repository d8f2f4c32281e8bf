//! Hold the strongest measured beam of the latest stage for the whole period.

use crate::aligner::{BeamPredictor, PredictionContext};
use crate::stage::Genie;

/// Hold-last-beam.
#[derive(Debug, Clone, Default)]
pub struct HoldLastBeam;

impl BeamPredictor for HoldLastBeam {
    fn name(&self) -> String {
        "hold-last-beam".into()
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        let b = ctx
            .stages
            .last()
            .expect("at least one stage")
            .strongest_beam();
        vec![b; ctx.taus.len()]
    }
}

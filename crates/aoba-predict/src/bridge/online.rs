//! A trained model as a predictor of the alignment protocol: the window of
//! the last stages through the model, the beam at each query instant, mapped
//! back to the global codebook through the last stage's view. Any
//! [`UserPredictor`] engine runs it (burn or the native copy).

use super::view::PilotView;
use crate::infer::UserPredictor;
use aoba_protocol::{Genie, PredictionContext};

/// A model inside the protocol.
pub struct ProtocolPredictor<P: UserPredictor> {
    inner: P,
    view: PilotView,
    window: usize,
    name: String,
    /// Probabilities over the view's beams at every instant, per period run so far.
    history: Vec<Vec<Vec<f32>>>,
}

impl<P: UserPredictor> ProtocolPredictor<P> {
    /// Wrap `inner`; it sees the last `window` stages through `view`.
    pub fn new(inner: P, view: PilotView, window: usize, name: impl Into<String>) -> Self {
        Self {
            inner,
            view,
            window,
            name: name.into(),
            history: Vec::new(),
        }
    }

    /// Probability of the chosen beam at every query instant of every
    /// period since the last reset (0 where the model could not run).
    pub fn chosen_probabilities(&self) -> Vec<Vec<f32>> {
        self.history
            .iter()
            .map(|p| {
                p.iter()
                    .map(|row| row.iter().cloned().fold(0.0, f32::max))
                    .collect()
            })
            .collect()
    }

    /// Full probability rows per period and instant since the last reset.
    pub fn probabilities(&self) -> &[Vec<Vec<f32>>] {
        &self.history
    }
}

impl<P: UserPredictor> aoba_protocol::BeamPredictor for ProtocolPredictor<P> {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn reset(&mut self) {
        self.history.clear();
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        let last = ctx.stages.last().expect("a stage");
        // Stages the view cannot use (a tracking stage for a scanning model)
        // end the window; with no usable stage, hold the strongest beam.
        let mut start = ctx.stages.len().saturating_sub(self.window);
        let prev = |i: usize| {
            if i == 0 {
                None
            } else {
                Some(&ctx.stages[i - 1])
            }
        };
        while start < ctx.stages.len()
            && self
                .view
                .of(&ctx.stages[start], prev(start), ctx.beams)
                .is_none()
        {
            start += 1;
        }
        let hold = vec![last.strongest_beam(); ctx.taus.len()];
        let Some((pilots, beams)) = self
            .view
            .window(&ctx.stages[start..], prev(start), ctx.beams)
        else {
            self.history.push(vec![Vec::new(); ctx.taus.len()]);
            return hold;
        };
        let taus: Vec<f32> = ctx.taus.iter().map(|&t| t as f32).collect();
        match self.inner.predict(&pilots, ctx.stages.len() - start, &taus) {
            Ok(p) => {
                let out = p.global_beams(&beams).unwrap_or(hold);
                self.history.push(p.probabilities);
                out
            }
            Err(_) => {
                self.history.push(vec![Vec::new(); ctx.taus.len()]);
                hold
            }
        }
    }
}

//! A trained model as a predictor of the alignment protocol: the window of
//! the last stages through the model, the beam at each query instant, mapped
//! back to the global codebook through the last stage's view. Any
//! [`UserPredictor`] engine runs it (burn or the native copy).
//!
//! A model that fails (an engine error, non-finite probabilities, a beam
//! outside its view) is reported through
//! [`aoba_protocol::BeamPredictor::failure`], which stops the run: a broken
//! model never passes for a weak one. A protocol the model was not trained
//! for (another count of tracking beams, tracking periods for an all-beam
//! model) is refused before the first period
//! ([`aoba_protocol::BeamPredictor::unfit`]): a model runs as trained or not at all.

use super::harness::{Harness, UserState};
use super::view::PilotView;
use crate::prediction::UserPredictor;
use aoba_protocol::{AlignerConfig, Genie, PredictionContext, Ranking};

/// A model inside the protocol.
pub struct ProtocolPredictor<P: UserPredictor> {
    inner: P,
    harness: Harness,
    user: UserState,
    /// How to copy the engine for the lockstep twin, when it can be copied.
    copy: Option<fn(&P) -> P>,
}

impl<P: UserPredictor> ProtocolPredictor<P> {
    /// Wrap `inner`; it sees the last `window` stages through `view`.
    pub fn new(inner: P, view: PilotView, window: usize, name: impl Into<String>) -> Self {
        Self {
            inner,
            harness: Harness {
                view,
                window,
                name: name.into(),
                origin: None,
            },
            user: UserState::default(),
            copy: None,
        }
    }

    /// The same predictor, naming `folder` (the model's) in its failures.
    pub fn from_folder(mut self, folder: &std::path::Path) -> Self {
        self.harness.origin = Some(folder.display().to_string());
        self
    }

    /// Probability of the chosen beam at every query instant of every
    /// period since the last reset (0 where the model could not run).
    pub fn chosen_probabilities(&self) -> Vec<Vec<f32>> {
        self.user
            .history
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
        &self.user.history
    }
}

impl<P: UserPredictor + Clone + 'static> ProtocolPredictor<P> {
    /// The same predictor with a lockstep twin
    /// ([`aoba_protocol::BeamPredictor::lockstep`]) that hands the engine the
    /// windows of all users of a period as one batch
    /// ([`UserPredictor::predict_batch`]).
    pub fn batched(mut self) -> Self {
        self.copy = Some(P::clone);
        self
    }
}

impl<P: UserPredictor + 'static> aoba_protocol::BeamPredictor for ProtocolPredictor<P> {
    fn name(&self) -> String {
        self.harness.name.clone()
    }
    fn reset(&mut self) {
        self.user = UserState::default();
        self.inner.reset();
    }
    fn failure(&self) -> Option<String> {
        self.user.failure.clone()
    }
    fn unfit(&self, config: &AlignerConfig, q: usize) -> Option<String> {
        self.harness.unfit(config, q)
    }
    fn rank(&mut self, ctx: &PredictionContext, g: Option<&dyn Genie>) -> Vec<Ranking> {
        let predicted = self.predict(ctx, g);
        self.user.rankings(&predicted, ctx.beams)
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        match self.harness.ask(ctx) {
            Ok(ask) => {
                let answer =
                    self.inner
                        .predict_in_view(&ask.pilots, ask.num_pilots, &ask.taus, &ask.seen);
                self.user.accept(&self.harness, ctx, &ask, answer)
            }
            Err(why) => self.user.refuse(&self.harness, ctx, why),
        }
    }
    fn lockstep(&self) -> Option<Box<dyn aoba_protocol::LockstepPredictor>> {
        let copy = self.copy?;
        Some(Box::new(super::lockstep::LockstepModel::new(
            copy(&self.inner),
            self.harness.clone(),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PredictError, Prediction};
    use aoba_protocol::{AlignError, BeamAligner, CandidateStrategy, Environment, SwitchingRule};
    use num_complex::Complex32;

    /// Eight periods of pilots peaking at beam 20 of 64, one query instant each.
    struct Peak;

    impl Environment for Peak {
        fn periods(&self) -> usize {
            8
        }
        fn beams(&self) -> usize {
            64
        }
        fn query_taus(&self, _: usize) -> Vec<f64> {
            vec![0.5]
        }
        fn pilots(&mut self, _: usize, probed: &[usize]) -> Vec<Complex32> {
            probed
                .iter()
                .map(|&b| Complex32::new(if b == 20 { 1.0 } else { 0.1 }, 0.0))
                .collect()
        }
        fn noise_variance(&self, _: usize) -> f64 {
            1e-3
        }
        fn data_power(&mut self, _: usize, _: usize, _: usize) -> f64 {
            1.0
        }
    }

    /// An engine that always picks the first beam of its view.
    struct First(usize);

    impl UserPredictor for First {
        fn num_beams(&self) -> usize {
            self.0
        }
        fn predict(
            &self,
            _: &[f32],
            _: usize,
            offsets: &[f32],
        ) -> Result<Prediction, PredictError> {
            let mut p = vec![0.0; offsets.len() * self.0];
            for row in p.chunks_mut(self.0) {
                row[0] = 1.0;
            }
            Ok(Prediction::from_probabilities(offsets, p, self.0))
        }
    }

    fn run(view: PilotView, cfg: AlignerConfig) -> Result<(), AlignError> {
        let mut p = ProtocolPredictor::new(First(view.beams()), view, 10, "m")
            .from_folder(std::path::Path::new("models/m"));
        BeamAligner::new(cfg, &mut p)
            .run(&mut Peak, None)
            .map(|_| ())
    }

    #[test]
    fn a_tracking_model_under_another_tracking_count_is_refused_before_period_zero() {
        let view = PilotView::tracking(11, CandidateStrategy::Uneven { j0: 2 });
        let cfg = AlignerConfig {
            tracking_beams: 12,
            ..AlignerConfig::default()
        };
        let err = run(view, cfg).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, AlignError::Unfit { .. }), "{text}");
        assert!(
            text.contains("models/m was trained for 11 tracking beams")
                && text.contains("--tracking-beams 11"),
            "{text}"
        );
        // As trained, it runs.
        run(view, AlignerConfig::default()).unwrap();
    }

    #[test]
    fn a_tracking_model_under_another_strategy_is_refused_before_period_zero() {
        // Regression: a model trained on uneven windows ran under interleaved ones
        // (gain 0.817 instead of 0.918, under the model's name), and under
        // `--strategy even` gave the uneven numbers while kpis.json said even.
        let view = PilotView::tracking(11, CandidateStrategy::Uneven { j0: 2 });
        for other in [CandidateStrategy::Interleaved, CandidateStrategy::Even] {
            let cfg = AlignerConfig {
                strategy: other,
                ..AlignerConfig::default()
            };
            let err = run(view, cfg).unwrap_err();
            let text = err.to_string();
            assert!(matches!(err, AlignError::Unfit { .. }), "{text}");
            assert!(
                text.contains("models/m was trained on uneven(J0=2) candidate windows")
                    && text.contains("--strategy uneven"),
                "{text}"
            );
        }
    }

    #[test]
    fn a_scanning_model_under_tracking_periods_is_refused_before_period_zero() {
        let view = PilotView::scanning(64);
        let err = run(view, AlignerConfig::default()).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, AlignError::Unfit { .. }), "{text}");
        assert!(text.contains("--switching scan-every-t"), "{text}");
        let scans = AlignerConfig {
            switching: SwitchingRule::AlwaysScan,
            ..AlignerConfig::default()
        };
        run(view, scans).unwrap();
    }
}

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

use super::view::PilotView;
use crate::prediction::UserPredictor;
use aoba_protocol::{
    AlignerConfig, CandidateStrategy, Genie, PredictionContext, Ranking, SwitchingRule,
};

/// A model inside the protocol.
pub struct ProtocolPredictor<P: UserPredictor> {
    inner: P,
    harness: Harness,
    user: UserState,
    /// How to copy the engine for the lockstep twin, when it can be copied.
    copy: Option<fn(&P) -> P>,
}

/// How a model sits in the protocol, whoever it predicts for: its view, its
/// window of stages, its name and folder.
#[derive(Clone)]
pub(super) struct Harness {
    pub view: PilotView,
    pub window: usize,
    pub name: String,
    /// Where the model came from (its folder), for failure messages.
    pub origin: Option<String>,
}

/// What the model has said to one user since the user's trajectory began.
#[derive(Default)]
pub(super) struct UserState {
    /// Probabilities over the view's beams at every instant, per period run so far.
    pub history: Vec<Vec<Vec<f32>>>,
    /// Global beam of each view position of the last period the model ran on.
    pub last_view_beams: Vec<usize>,
    /// Why the last prediction failed, if it did.
    pub failure: Option<String>,
}

/// A period's request to the engine for one user, and the beam held if it fails.
pub(super) struct Ask {
    /// The window `[channels, P, beams]`.
    pub pilots: Vec<f32>,
    /// P.
    pub num_pilots: usize,
    /// Query instants as the engine takes them.
    pub taus: Vec<f32>,
    /// Global beam of every column of the window.
    pub seen: Vec<usize>,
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

impl Harness {
    /// Why a codebook of `q` beams cannot give this model its view, if it cannot.
    pub fn codebook_misfit(&self, q: usize) -> Option<String> {
        let need = self.view.beams();
        let fits = match self.view {
            PilotView::Scanning { .. } => q == need,
            PilotView::Tracking { .. } => q >= need,
        };
        (!fits).then(|| {
            format!(
                "it takes {need} beams per stage, which a codebook of Q = {q} beams cannot give"
            )
        })
    }

    /// `message` with the model's folder in front.
    pub fn failure(&self, message: String) -> String {
        match &self.origin {
            Some(dir) => format!("the model in {dir}: {message}"),
            None => message,
        }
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

impl Harness {
    pub fn unfit(&self, config: &AlignerConfig, q: usize) -> Option<String> {
        let who = match &self.origin {
            Some(dir) => format!("the model in {dir}"),
            None => "the model".to_string(),
        };
        if let Some(why) = self.codebook_misfit(q) {
            return Some(format!("{who}: {why}"));
        }
        let tracks = config.switching != SwitchingRule::AlwaysScan;
        match self.view {
            PilotView::Scanning { beams, .. } if tracks => Some(format!(
                "{who} was trained on full scans of all {beams} beams, and switching rule {} \
                 has tracking periods it cannot see; run it with --switching scan-every-t \
                 (Python: switching=\"scan-every-t\") or leave the switching rule to the model",
                config.switching
            )),
            PilotView::Tracking {
                beams, strategy, ..
            } if tracks && config.tracking_beams != beams => Some(format!(
                "{who} was trained for {beams} tracking beams ({strategy}), not {}; run it \
                 with --tracking-beams {beams} (Python: tracking_beams={beams}) or omit the flag",
                config.tracking_beams
            )),
            PilotView::Tracking { strategy, .. } if tracks && config.strategy != strategy => {
                Some(format!(
                    "{who} was trained on {strategy} candidate windows, not {}: its inputs \
                     are the pilots of those windows; run it with --strategy {} (Python: \
                     strategy=\"{}\") or omit the flag",
                    config.strategy,
                    strategy_flag(strategy),
                    strategy_flag(strategy)
                ))
            }
            _ => None,
        }
    }

    /// What the engine gets for the period of `ctx`: the usable stages of the
    /// window through the view; or why the model cannot run.
    pub fn ask(&self, ctx: &PredictionContext) -> Result<Ask, String> {
        let last = ctx.stages.last().expect("a stage");
        let need = self.view.beams();
        if let Some(why) = self.codebook_misfit(ctx.beams) {
            return Err(why);
        }
        // Stages the view cannot use (a tracking stage for a scanning model)
        // end the window; with no usable stage the model cannot run, which
        // `unfit` refuses before the run: reaching it is a failure, never a hold.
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
        let Some((pilots, seen)) = self
            .view
            .window(&ctx.stages[start..], prev(start), ctx.beams)
        else {
            return Err(format!(
                "no stage of this period gives the model its view ({need} beams per \
                 stage, the last stage probed {})",
                last.probed.len()
            ));
        };
        Ok(Ask {
            pilots,
            num_pilots: ctx.stages.len() - start,
            taus: ctx.taus.iter().map(|&t| t as f32).collect(),
            seen,
        })
    }
}

impl UserState {
    /// The beams of the period the engine answered `answer` for `ask`: its
    /// probabilities recorded; a failed or non-finite answer, or a beam outside
    /// the view, is recorded as the failure and the last stage's strongest
    /// beam is held (the aligner then stops the run).
    pub fn accept(
        &mut self,
        harness: &Harness,
        ctx: &PredictionContext,
        ask: &Ask,
        answer: Result<crate::Prediction, crate::PredictError>,
    ) -> Vec<usize> {
        let need = harness.view.beams();
        let beams = &ask.seen[ask.seen.len() - need..];
        self.last_view_beams = beams.to_vec();
        let result = answer.map_err(|e| e.to_string()).and_then(|p| {
            if p.probabilities.iter().flatten().any(|v| !v.is_finite()) {
                return Err("the model produced non-finite probabilities".into());
            }
            let out = p.global_beams(beams).ok_or_else(|| {
                format!(
                    "a predicted beam lies outside the {} beams seen",
                    beams.len()
                )
            })?;
            Ok((out, p.probabilities))
        });
        match result {
            Ok((out, probabilities)) => {
                self.history.push(probabilities);
                out
            }
            Err(e) => self.refuse(harness, ctx, e),
        }
    }

    /// Records `why` the model gave no prediction this period, and holds the
    /// last stage's strongest beam.
    pub fn refuse(
        &mut self,
        harness: &Harness,
        ctx: &PredictionContext,
        why: String,
    ) -> Vec<usize> {
        self.failure = Some(harness.failure(why));
        self.history.push(vec![Vec::new(); ctx.taus.len()]);
        let last = ctx.stages.last().expect("a stage");
        vec![last.strongest_beam(); ctx.taus.len()]
    }
    /// The ranking at each instant of the period `predict` just ran: the view's beams by
    /// the model's probability, then the unprobed beams by their distance to the top beam;
    /// led by the predicted beam. Where the model did not run, the distance ranking
    /// around the beam held.
    pub fn rankings(&self, predicted: &[usize], q: usize) -> Vec<Ranking> {
        let rows = self.history.last().map_or(&[][..], Vec::as_slice);
        predicted
            .iter()
            .enumerate()
            .map(|(k, &top)| match rows.get(k) {
                Some(row) if row.len() == self.last_view_beams.len() && !row.is_empty() => {
                    let mut scores: Vec<f32> = (0..q)
                        .map(|b| -1.0 - (b as f32 - top as f32).abs())
                        .collect();
                    for (&b, &p) in self.last_view_beams.iter().zip(row) {
                        if b < q {
                            scores[b] = p;
                        }
                    }
                    Ranking::from_scores(&scores).led_by(top)
                }
                _ => Ranking::around(top, q),
            })
            .collect()
    }
}

/// `strategy` as `--strategy` (and the Python keyword) names it.
fn strategy_flag(strategy: CandidateStrategy) -> &'static str {
    match strategy {
        CandidateStrategy::Even => "even",
        CandidateStrategy::Uneven { .. } => "uneven",
        CandidateStrategy::Interleaved => "interleaved",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PredictError, Prediction};
    use aoba_protocol::{AlignError, BeamAligner, CandidateStrategy, Environment};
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

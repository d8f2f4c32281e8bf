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
    view: PilotView,
    window: usize,
    name: String,
    /// Probabilities over the view's beams at every instant, per period run so far.
    history: Vec<Vec<Vec<f32>>>,
    /// Global beam of each view position of the last period the model ran on.
    last_view_beams: Vec<usize>,
    /// Where the model came from (its folder), for failure messages.
    origin: Option<String>,
    /// Why the last prediction failed, if it did.
    failure: Option<String>,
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
            last_view_beams: Vec::new(),
            origin: None,
            failure: None,
        }
    }

    /// The same predictor, naming `folder` (the model's) in its failures.
    pub fn from_folder(mut self, folder: &std::path::Path) -> Self {
        self.origin = Some(folder.display().to_string());
        self
    }

    /// Why a codebook of `q` beams cannot give this model its view, if it cannot.
    fn codebook_misfit(&self, q: usize) -> Option<String> {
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

    fn fail(&mut self, message: String) {
        self.failure = Some(match &self.origin {
            Some(dir) => format!("the model in {dir}: {message}"),
            None => message,
        });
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
        self.failure = None;
        self.inner.reset();
    }
    fn failure(&self) -> Option<String> {
        self.failure.clone()
    }
    fn unfit(&self, config: &AlignerConfig, q: usize) -> Option<String> {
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
    fn rank(&mut self, ctx: &PredictionContext, g: Option<&dyn Genie>) -> Vec<Ranking> {
        let predicted = self.predict(ctx, g);
        self.rankings(&predicted, ctx.beams)
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        let last = ctx.stages.last().expect("a stage");
        let hold = vec![last.strongest_beam(); ctx.taus.len()];
        let need = self.view.beams();
        if let Some(why) = self.codebook_misfit(ctx.beams) {
            self.fail(why);
            self.history.push(vec![Vec::new(); ctx.taus.len()]);
            return hold;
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
            self.fail(format!(
                "no stage of this period gives the model its view ({need} beams per \
                 stage, the last stage probed {})",
                last.probed.len()
            ));
            self.history.push(vec![Vec::new(); ctx.taus.len()]);
            return hold;
        };
        let taus: Vec<f32> = ctx.taus.iter().map(|&t| t as f32).collect();
        let beams = &seen[seen.len() - need..];
        self.last_view_beams = beams.to_vec();
        let result = self
            .inner
            .predict_in_view(&pilots, ctx.stages.len() - start, &taus, &seen)
            .map_err(|e| e.to_string())
            .and_then(|p| {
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
            Err(e) => {
                self.fail(e);
                self.history.push(vec![Vec::new(); ctx.taus.len()]);
                hold
            }
        }
    }
}

impl<P: UserPredictor> ProtocolPredictor<P> {
    /// The ranking at each instant of the period `predict` just ran: the view's beams by
    /// the model's probability, then the unprobed beams by their distance to the top beam;
    /// led by the predicted beam. Where the model did not run, the distance ranking
    /// around the beam held.
    fn rankings(&self, predicted: &[usize], q: usize) -> Vec<Ranking> {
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

//! How a trained model sits in the protocol, whoever it predicts for
//! ([`Harness`]: its view, window, name and folder; the window it is asked
//! about, [`Ask`]), and what it has said to one user ([`UserState`]): the steps
//! both the per-user [`super::ProtocolPredictor`] and its lockstep twin
//! (`lockstep.rs`) go through, so that they cannot drift apart.

use super::view::PilotView;
use aoba_protocol::{AlignerConfig, CandidateStrategy, PredictionContext, Ranking, SwitchingRule};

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

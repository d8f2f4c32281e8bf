//! A trained model as a lockstep predictor ([`LockstepModel`]): in each period
//! the windows of all users go to the engine as one batch
//! ([`UserPredictor::predict_batch`]), and each user's answer is read back
//! through the same steps as [`super::ProtocolPredictor`]'s (its `Harness` and
//! `UserState`), so that a user's beams are the ones it gets alone.

use super::harness::{Harness, UserState};
use crate::prediction::{UserPredictor, WindowRequest};
use aoba_protocol::{AlignerConfig, LockstepPredictor, Ranking, UserContext};

/// A model predicting for many users at once.
pub(super) struct LockstepModel<P: UserPredictor> {
    inner: P,
    harness: Harness,
    users: Vec<UserState>,
}

impl<P: UserPredictor> LockstepModel<P> {
    /// `inner` in `harness`, before any user.
    pub fn new(inner: P, harness: Harness) -> Self {
        Self {
            inner,
            harness,
            users: Vec::new(),
        }
    }
}

impl<P: UserPredictor> LockstepPredictor for LockstepModel<P> {
    fn name(&self) -> String {
        self.harness.name.clone()
    }
    fn unfit(&self, config: &AlignerConfig, beams: usize) -> Option<String> {
        self.harness.unfit(config, beams)
    }
    fn reset(&mut self, users: usize) {
        self.users = (0..users).map(|_| UserState::default()).collect();
        self.inner.reset();
    }
    fn rank_all(&mut self, asks: &[UserContext<'_>]) -> Vec<Vec<Ranking>> {
        let windows: Vec<_> = asks.iter().map(|a| self.harness.ask(&a.context)).collect();
        let requests: Vec<WindowRequest<'_>> = windows
            .iter()
            .filter_map(|w| w.as_ref().ok())
            .map(|w| WindowRequest {
                pilots: &w.pilots,
                num_pilots: w.num_pilots,
                offsets: &w.taus,
                view_beams: &w.seen,
            })
            .collect();
        let asked = requests.len();
        let answers = self.inner.predict_batch(&requests);
        let answered = answers.len();
        let mut answers = answers.into_iter();
        let mut out = Vec::with_capacity(asks.len());
        for (a, window) in asks.iter().zip(windows) {
            let user = &mut self.users[a.user];
            let beams = match window {
                Ok(w) => match answers.next() {
                    Some(answer) => user.accept(&self.harness, &a.context, &w, answer),
                    None => {
                        let why = format!(
                            "the engine answered {answered} of the {asked} windows of a batch"
                        );
                        user.refuse(&self.harness, &a.context, why)
                    }
                },
                Err(why) => user.refuse(&self.harness, &a.context, why),
            };
            out.push(user.rankings(&beams, a.context.beams));
        }
        out
    }
    fn failure(&self, user: usize) -> Option<String> {
        self.users[user].failure.clone()
    }
}

//! Many trajectories through the protocol in lockstep: [`LockstepAligner`]
//! advances every trajectory of a batch period by period, and hands the
//! predictor the contexts of all of them at once
//! ([`LockstepPredictor::rank_all`]), so that a learned model can run its
//! users as one batch. Each trajectory goes through the same steps as under
//! [`super::BeamAligner`] (`run.rs`), and a lockstep predictor must answer for
//! each user exactly what its per-user twin answers alone, so the records are
//! the per-user ones whoever shares the batch. [`PerUser`] runs any
//! [`BeamPredictor`] this way, one instance per trajectory.

use super::run::UserRun;
use super::{checked, AlignError, AlignerConfig, BeamPredictor, PredictionContext, RunRecord};
use crate::ranking::Ranking;
use crate::stage::{Environment, Genie};

/// One trajectory's question to a [`LockstepPredictor`] in a period.
pub struct UserContext<'a> {
    /// The trajectory's index in the batch (`0..users` of the last reset).
    pub user: usize,
    /// What a per-user predictor would get.
    pub context: PredictionContext<'a>,
    /// The trajectory's genie, `Some` only for a predictor that
    /// [`LockstepPredictor::needs_genie`].
    pub genie: Option<&'a dyn Genie>,
}

/// A predictor for many trajectories at once. For every user it must give
/// what its per-user form ([`BeamPredictor`]) gives for that trajectory alone.
pub trait LockstepPredictor {
    /// Name for tables and plots.
    fn name(&self) -> String;
    /// True for predictors that read ground truth.
    fn needs_genie(&self) -> bool {
        false
    }
    /// As [`BeamPredictor::unfit`].
    fn unfit(&self, config: &AlignerConfig, beams: usize) -> Option<String> {
        let _ = (config, beams);
        None
    }
    /// `users` new trajectories start (indices `0..users`).
    fn reset(&mut self, users: usize);
    /// The rankings at each query instant of the current period, for each of
    /// `asks` in order (as [`BeamPredictor::rank`] for that user).
    fn rank_all(&mut self, asks: &[UserContext<'_>]) -> Vec<Vec<Ranking>>;
    /// Why the last [`LockstepPredictor::rank_all`] gave `user` no real
    /// prediction, if it did not (as [`BeamPredictor::failure`]).
    fn failure(&self, user: usize) -> Option<String>;
}

/// Any [`BeamPredictor`] as a [`LockstepPredictor`]: one fresh instance per
/// trajectory, each asked alone.
pub struct PerUser<F: Fn() -> Box<dyn BeamPredictor>> {
    make: F,
    probe: Box<dyn BeamPredictor>,
    users: Vec<Box<dyn BeamPredictor>>,
}

impl<F: Fn() -> Box<dyn BeamPredictor>> PerUser<F> {
    /// Instances made by `make`.
    pub fn new(make: F) -> Self {
        let probe = make();
        Self {
            make,
            probe,
            users: Vec::new(),
        }
    }
}

impl<F: Fn() -> Box<dyn BeamPredictor>> LockstepPredictor for PerUser<F> {
    fn name(&self) -> String {
        self.probe.name()
    }
    fn needs_genie(&self) -> bool {
        self.probe.needs_genie()
    }
    fn unfit(&self, config: &AlignerConfig, beams: usize) -> Option<String> {
        self.probe.unfit(config, beams)
    }
    fn reset(&mut self, users: usize) {
        self.users = (0..users)
            .map(|_| {
                let mut p = (self.make)();
                p.reset();
                p
            })
            .collect();
    }
    fn rank_all(&mut self, asks: &[UserContext<'_>]) -> Vec<Vec<Ranking>> {
        asks.iter()
            .map(|a| self.users[a.user].rank(&a.context, a.genie))
            .collect()
    }
    fn failure(&self, user: usize) -> Option<String> {
        self.users[user].failure()
    }
}

/// The lockstep form of the predictors `make` makes: their batched form
/// ([`BeamPredictor::lockstep`]) where they have one, else one instance per
/// trajectory ([`PerUser`]).
pub fn lockstep_predictor<F>(make: F) -> Box<dyn LockstepPredictor>
where
    F: Fn() -> Box<dyn BeamPredictor> + 'static,
{
    match make().lockstep() {
        Some(batched) => batched,
        None => Box::new(PerUser::new(make)),
    }
}

/// Runs a batch of trajectories through the protocol in lockstep.
pub struct LockstepAligner<'a> {
    config: AlignerConfig,
    predictor: &'a mut dyn LockstepPredictor,
}

impl<'a> LockstepAligner<'a> {
    /// An aligner with `predictor`.
    pub fn new(config: AlignerConfig, predictor: &'a mut dyn LockstepPredictor) -> Self {
        Self { config, predictor }
    }

    /// Run every trajectory of `envs`; `genies` holds one genie per trajectory
    /// when the configuration or the predictor reads ground truth, and may be
    /// empty otherwise (never consulted then). The records come in the order
    /// of `envs`, each what [`super::BeamAligner::run`] gives for it; the first
    /// error of any trajectory (in period, then trajectory order) stops the
    /// batch.
    pub fn run<E: Environment>(
        &mut self,
        envs: &mut [E],
        genies: &[&dyn Genie],
    ) -> Result<Vec<RunRecord>, AlignError> {
        let cfg = &self.config;
        let needs = cfg.needs_genie() || self.predictor.needs_genie();
        if needs && genies.len() != envs.len() {
            let who = if self.predictor.needs_genie() {
                format!("predictor `{}`", self.predictor.name())
            } else {
                "this aligner configuration".to_string()
            };
            return Err(AlignError::GenieRequired(who));
        }
        let Some(q0) = envs.first().map(|e| e.beams()) else {
            return Ok(Vec::new());
        };
        if let Some(message) = envs
            .iter()
            .find_map(|e| self.predictor.unfit(cfg, e.beams()))
        {
            return Err(AlignError::Unfit {
                name: self.predictor.name(),
                message,
            });
        }
        let genie = |u: usize| -> Option<&dyn Genie> {
            if needs {
                Some(genies[u])
            } else {
                None
            }
        };
        let predictor_reads = self.predictor.needs_genie();
        self.predictor.reset(envs.len());
        let mut runs: Vec<UserRun> = envs.iter().map(|e| UserRun::new(e.beams())).collect();
        let longest = envs.iter().map(|e| e.periods()).max().unwrap_or(0);
        for n in 0..longest {
            let active: Vec<usize> = (0..envs.len()).filter(|&u| n < envs[u].periods()).collect();
            for &u in &active {
                runs[u].open(cfg, n, &mut envs[u], genie(u));
            }
            let asks: Vec<UserContext<'_>> = active
                .iter()
                .map(|&u| UserContext {
                    user: u,
                    context: PredictionContext {
                        stages: runs[u].stages(),
                        taus: runs[u].taus(),
                        beams: envs[u].beams(),
                    },
                    genie: genie(u).filter(|_| predictor_reads),
                })
                .collect();
            let rankings = self.predictor.rank_all(&asks);
            drop(asks);
            if rankings.len() != active.len() {
                return Err(AlignError::BadPrediction {
                    name: self.predictor.name(),
                    got: rankings.len(),
                    want: active.len(),
                    q: q0,
                });
            }
            for (&u, ranking) in active.iter().zip(rankings) {
                let q = envs[u].beams();
                let predicted = checked(
                    ranking,
                    self.predictor.failure(u),
                    || self.predictor.name(),
                    runs[u].taus().len(),
                    q,
                    n,
                )?;
                runs[u].close(cfg, n, &mut envs[u], genie(u), predicted);
            }
        }
        Ok(runs.into_iter().map(|r| r.finish(needs)).collect())
    }
}

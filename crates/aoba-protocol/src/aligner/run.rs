//! One trajectory's state between periods ([`UserRun`]): the switcher, the
//! stages so far, the records and the direction tracker, and the steps of a
//! period before the predictor ([`UserRun::open`]) and after it
//! ([`UserRun::close`]). [`super::BeamAligner`] drives one, the lockstep
//! aligner many; both go through these steps, so they cannot drift apart.

use super::direction::DirectionTracker;
use super::gain::{observation, switching_gain, LastInstant};
use super::{AlignerConfig, PeriodRecord, RunRecord};
use crate::stage::{Environment, Genie, Mode, Stage};
use crate::switching::{Switcher, SwitchingRule};

/// A trajectory in the middle of its run.
pub(super) struct UserRun {
    q: usize,
    switcher: Switcher,
    stages: Vec<Stage>,
    periods: Vec<PeriodRecord>,
    direction: DirectionTracker,
    /// The open period: its mode, the strongest pilot power of its stage and
    /// its query instants.
    open: Option<(Mode, f64, Vec<f64>)>,
}

impl UserRun {
    /// A run on a codebook of `q` beams, before period 0.
    pub fn new(q: usize) -> Self {
        Self {
            q,
            switcher: Switcher::new(),
            stages: Vec::new(),
            periods: Vec::new(),
            direction: DirectionTracker::default(),
            open: None,
        }
    }

    /// Steps 1-3 of period `n`: the mode and the beams the stage probes, its
    /// pilots, and the direction of motion from the measured beams. `genie` is
    /// the run's (`Some` only when the configuration or predictor reads it).
    pub fn open(
        &mut self,
        cfg: &AlignerConfig,
        n: usize,
        env: &mut dyn Environment,
        genie: Option<&dyn Genie>,
    ) {
        let q = self.q;
        // 1. The mode of the stage and the beams it probes.
        let mode = self.switcher.decide(&cfg.switching, n);
        let probed: Vec<usize> = match mode {
            Mode::Scan => (0..q).collect(),
            Mode::Track => cfg.tracking_candidates(
                n,
                genie.filter(|_| cfg.genie_candidates),
                &self.stages,
                &self.periods,
                self.direction,
                q,
            ),
        };
        // 2. The pilots of the stage.
        let pilots = cfg.report.apply(env.pilots(n, &probed));
        let stage = Stage {
            period: n,
            mode,
            probed,
            pilots,
            noise_variance: env.noise_variance(n),
        };
        // Reference of the measured gain: the strongest pilot of this stage
        // (the best beam when tracking keeps it inside the candidate set).
        let stage_power = stage.strongest_power();
        // 3. The direction of motion from measured beams...
        if let Some(prev) = self.stages.last() {
            self.direction
                .measured(prev.strongest_beam(), stage.strongest_beam());
        }
        self.stages.push(stage);
        self.open = Some((mode, stage_power, env.query_taus(n)));
    }

    /// The stages so far (the last is the open period's).
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// The query instants of the open period.
    pub fn taus(&self) -> &[f64] {
        self.open.as_ref().map_or(&[], |(_, _, taus)| taus)
    }

    /// Steps 4-5 of the open period `n`, given the predictor's `beams` and
    /// top beams `ranked` at its instants: the direction from the predictions
    /// (where the measured beams gave none) and what the switching rule learns
    /// at the last instant; the period is recorded.
    pub fn close(
        &mut self,
        cfg: &AlignerConfig,
        n: usize,
        env: &mut dyn Environment,
        genie: Option<&dyn Genie>,
        (beams, ranked): (Vec<usize>, Vec<Vec<usize>>),
    ) {
        let (mode, stage_power, taus) = self.open.take().expect("an open period");
        // ...and, failing that, from the predictions.
        if let (Some(first), Some(last)) = (beams.first(), beams.last()) {
            self.direction.predicted(*first, *last);
        }
        // 5. What the switching rule learns at the last instant.
        let at = LastInstant {
            n,
            beams: &beams,
            stage_power,
        };
        let switching_gain = switching_gain(&cfg.switching, genie, env, at);
        self.switcher.record(switching_gain);
        let stage = self.stages.last().expect("opened");
        if let SwitchingRule::Triggered { .. } = cfg.switching {
            self.switcher.observe(observation(mode, stage, env, at));
        }
        self.periods.push(PeriodRecord {
            mode,
            probed: stage.probed.clone(),
            taus,
            beams,
            ranked,
            switching_gain,
        });
    }

    /// The finished run.
    pub fn finish(self, used_genie: bool) -> RunRecord {
        RunRecord {
            codebook_beams: self.q,
            used_genie,
            periods: self.periods,
        }
    }
}

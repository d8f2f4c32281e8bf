//! The members of a data set checked against each other and against its spec,
//! as the generator makes them: one trajectory per `spec.trajectories`, speeds
//! from `spec.speeds_mps`, a pilot at `tau = 0` then the spec's query instants
//! (the same offsets every period, or strictly increasing ones in (0, 1)),
//! `times_s = (period + tau) x period_s`, gains that are all zero exactly where
//! an instant has no path, noise variances that the spec's noise model gives,
//! and, in a noiseless set, pilots whose power is the pilot instant's gains.
//! A file whose members were edited apart fails here, naming the members, the
//! trajectory, period and instant, rather than scoring a method on a set that
//! no generator could have made.

use crate::error::{DatasetError, Result};
use crate::sample::{Dataset, TrajectorySample};
use crate::spec::{DatasetSpec, QueryInstants};
use crate::values::compact;
use aoba_channel::NoiseModel;

/// What a set's members say at one place, for the error.
struct At<'a> {
    s: &'a TrajectorySample,
    p: usize,
    i: usize,
}

impl At<'_> {
    fn fail(&self, members: &str, detail: String) -> DatasetError {
        DatasetError::Inconsistent {
            members: members.into(),
            trajectory: self.s.index,
            period: self.p,
            instant: self.i,
            detail,
        }
    }
}

/// `a` and `b` equal within `rel` of the larger (or exactly, for zeros).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

fn check_taus(spec: &DatasetSpec, s: &TrajectorySample, p: usize) -> Result<()> {
    let taus = &s.tau[s.at(p, 0)..s.at(p, 0) + s.instants];
    let at = |i| At { s, p, i };
    if taus[0] != 0.0 {
        return Err(at(0).fail(
            "tau",
            format!(
                "the pilot (instant 0) has tau = {}, but every period starts with its pilot at tau = 0",
                compact(taus[0])
            ),
        ));
    }
    let queries = &taus[1..];
    match &spec.queries {
        QueryInstants::Fixed { taus: want } => {
            if let Some(k) = (0..want.len()).find(|&k| !close(queries[k], want[k], 1e-12)) {
                return Err(at(k + 1).fail(
                    "tau and spec.queries",
                    format!(
                        "tau is {}, but the spec's query instants put instant {} at tau = {}",
                        compact(queries[k]),
                        k + 1,
                        compact(want[k])
                    ),
                ));
            }
        }
        QueryInstants::RandomSorted { .. } => {
            if let Some(k) = (0..queries.len()).find(|&k| {
                !(queries[k] > 0.0 && queries[k] < 1.0) || (k > 0 && queries[k] <= queries[k - 1])
            }) {
                return Err(at(k + 1).fail(
                    "tau and spec.queries",
                    format!(
                        "tau is {}{}, but the spec's random query instants are strictly \
                         increasing offsets in (0, 1) within each period",
                        compact(queries[k]),
                        if k > 0 {
                            format!(" after {}", compact(queries[k - 1]))
                        } else {
                            String::new()
                        }
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn check_instant(spec: &DatasetSpec, s: &TrajectorySample, p: usize, i: usize) -> Result<()> {
    let at = At { s, p, i };
    let j = s.at(p, i);
    let tau = s.tau[j];
    let want = (p as f64 + tau) * spec.period_s;
    if !close(s.times_s[j], want, 1e-9) {
        return Err(at.fail(
            "times_s and spec.period_s",
            format!(
                "times_s is {} s, but (period + tau) x period_s = ({p} + {}) x {} s = {} s",
                compact(s.times_s[j]),
                compact(tau),
                compact(spec.period_s),
                compact(want)
            ),
        ));
    }
    let gains = s.gains(p, i);
    let none = gains.iter().all(|&g| g == 0.0);
    if none && s.num_paths[j] > 0 {
        return Err(at.fail(
            "beam_gains and num_paths",
            format!(
                "every beam gain is 0, but the instant has {} path(s): a path gives some beam a gain",
                s.num_paths[j]
            ),
        ));
    }
    if s.num_paths[j] == 0 && (!none || s.los[j]) {
        return Err(at.fail(
            "num_paths, beam_gains and los",
            "the instant has no path, yet some beam gain is above 0 or it is marked line of sight"
                .into(),
        ));
    }
    if s.los_blocked[j] && !s.los[j] {
        return Err(at.fail(
            "los_blocked and los",
            "the line of sight is marked blocked, but the instant has none".into(),
        ));
    }
    Ok(())
}

fn check_pilots(spec: &DatasetSpec, s: &TrajectorySample, p: usize) -> Result<()> {
    let at = At { s, p, i: 0 };
    let gains: Vec<f64> = s.gains(p, 0).iter().map(|&g| g as f64).collect();
    let want = spec.noise.variance(&gains);
    let var = s.noise_variance[p];
    // The generator draws the variance from the f64 gains; the file keeps f32.
    if !close(var, want, 1e-5) {
        return Err(at.fail(
            "noise_variance and spec.noise",
            format!(
                "noise_variance is {}, but the spec's noise model ({}) gives {} for this pilot",
                compact(var),
                serde_json::to_string(&spec.noise).unwrap_or_default(),
                compact(want)
            ),
        ));
    }
    if matches!(spec.noise, NoiseModel::Noiseless) {
        let (re, im) = s.pilots(p);
        let max = gains.iter().copied().fold(0.0, f64::max);
        let off = (0..s.beams).find(|&q| {
            let power = (re[q] as f64).powi(2) + (im[q] as f64).powi(2);
            (power - gains[q]).abs() > 1e-4 * max
        });
        if let Some(q) = off {
            return Err(at.fail(
                "pilots_re/pilots_im and beam_gains",
                format!(
                    "the set is noiseless, so the pilot of beam {q} must carry that beam's gain {}, \
                     but its power is {}",
                    compact(gains[q]),
                    compact((re[q] as f64).powi(2) + (im[q] as f64).powi(2))
                ),
            ));
        }
    }
    Ok(())
}

fn check_sample(spec: &DatasetSpec, s: &TrajectorySample) -> Result<()> {
    let want = spec.speeds_mps[s.index % spec.speeds_mps.len()];
    if s.speed_mps != want {
        return Err(DatasetError::config(
            &format!("speed_mps[{}]", s.index),
            compact(s.speed_mps),
            format!(
                "the spec's speeds_mps give trajectory {} the speed {} m/s (speeds_mps[{} mod {}])",
                s.index,
                compact(want),
                s.index,
                spec.speeds_mps.len()
            ),
        ));
    }
    for p in 0..s.periods {
        check_taus(spec, s, p)?;
        for i in 0..s.instants {
            check_instant(spec, s, p, i)?;
        }
        check_pilots(spec, s, p)?;
    }
    Ok(())
}

impl Dataset {
    /// Checks that the members of the set agree with each other and with its
    /// spec (see the module documentation): what [`crate::read_npz`] asks of a
    /// file after [`Dataset::check_values`]. A set made by
    /// [`crate::DatasetGenerator`] always passes.
    pub fn check_consistency(&self) -> Result<()> {
        let spec = &self.spec;
        if self.samples.len() != spec.trajectories {
            return Err(DatasetError::config(
                "trajectories",
                spec.trajectories,
                format!(
                    "the spec says {} trajectories, but the arrays hold {}",
                    spec.trajectories,
                    self.samples.len()
                ),
            ));
        }
        let (p, i, q) = (spec.periods, spec.instants_per_period(), spec.beams);
        for s in &self.samples {
            if (s.periods, s.instants, s.beams) != (p, i, q) {
                return Err(DatasetError::Shape {
                    array: "beam_gains".into(),
                    message: format!(
                        "trajectory {} has {} periods x {} instants x {} beams, but the spec says \
                         {p} x {i} x {q}",
                        s.index, s.periods, s.instants, s.beams
                    ),
                });
            }
            check_sample(spec, s)?;
        }
        self.check_signal()
    }

    /// Checks that some instant of the set has a path, so some beam a gain: a
    /// set without any signal (every gain and every path count zero, which the
    /// per-instant checks let through as "no path anywhere") would score every
    /// method at gain 0 beside a meaningless Top-1. [`Dataset::check_consistency`]
    /// asks it of a file, and the generator of what it made.
    pub fn check_signal(&self) -> Result<()> {
        let any = self
            .samples
            .iter()
            .any(|s| s.num_paths.iter().any(|&n| n > 0));
        if any || self.samples.is_empty() {
            return Ok(());
        }
        Err(DatasetError::Inconsistent {
            members: "beam_gains and num_paths".into(),
            trajectory: 0,
            period: 0,
            instant: 0,
            detail: format!(
                "no instant of the {} trajectories has a path, so every beam gain is 0 and \
                 no method can be scored on the set (the users are out of the base station's \
                 coverage, or the gains were zeroed)",
                self.samples.len()
            ),
        })
    }
}

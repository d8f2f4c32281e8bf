//! The data-set generator: trajectory `i` of a set is a pure function of the
//! spec, the channel source and `i` (its own random stream of the seed), so
//! sets are deterministic, generated in parallel, and batches can be drawn
//! on the fly without writing the set to disk.

use crate::blockers::{blocker_rng, blockers_at, draw_blockers, BlockerTrack};
use crate::error::{DatasetError, Result};
use crate::mobility::Trajectory;
use crate::routes::FreeSpace;
use crate::sample::{Dataset, TrajectorySample};
use crate::spec::{DatasetSpec, QueryInstants};
use crate::users::Users;
use aoba_channel::{
    apply_blockage, narrowband_channel, noisy_pilots, BeamSnapshot, Codebook, PathSource, Ula,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Generates the trajectories of one data set.
pub struct DatasetGenerator {
    spec: DatasetSpec,
    source: Arc<dyn PathSource>,
    users: Users,
    ula: Ula,
    codebook: Codebook,
    /// The carrier, when the set has blockers (their loss depends on it).
    frequency_hz: Option<f64>,
}

/// Random stream of trajectory `i` of a set with seed `seed`.
pub fn trajectory_rng(seed: u64, i: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(i as u64);
    rng
}

impl DatasetGenerator {
    /// A generator over `source` for users moving where `users` says (a
    /// [`UserGrid`](aoba_channel::UserGrid) or a [`UserArea`](crate::UserArea)).
    /// In an area, the spec records it (`DatasetSpec::area`): filled in when
    /// the spec has none, else it must be this area's record.
    pub fn new(
        mut spec: DatasetSpec,
        source: Arc<dyn PathSource>,
        users: impl Into<Users>,
    ) -> Result<Self> {
        let users = users.into();
        spec.validate()?;
        match (users.area(), &spec.area) {
            (Some(a), None) => spec.area = Some(a.record().clone()),
            (Some(a), Some(r)) if r != a.record() => {
                return Err(DatasetError::config(
                    "area",
                    &r.scene,
                    "the spec records another user area than the generator's",
                ))
            }
            (None, Some(r)) => {
                return Err(DatasetError::config(
                    "area",
                    &r.scene,
                    "the spec records a user area, but the generator moves users on a grid",
                ))
            }
            _ => {}
        }
        spec.mobility.validate_for(&users)?;
        let ula = Ula {
            elements: spec.elements,
            spacing_wavelengths: spec.spacing_wavelengths,
        };
        let codebook = Codebook::dft(spec.codebook, spec.beams, spec.elements)?;
        let frequency_hz = match &spec.blockers {
            None => None,
            Some(_) => Some(source.frequency_hz().ok_or_else(|| {
                DatasetError::config(
                    "blockers",
                    source.describe(),
                    "blockers need a ray-traced source that knows its carrier and the paths' geometry (a box or mesh scene), not this one",
                )
            })?),
        };
        Ok(Self {
            frequency_hz,
            spec,
            source,
            users,
            ula,
            codebook,
        })
    }

    /// The spec.
    pub fn spec(&self) -> &DatasetSpec {
        &self.spec
    }
    /// The codebook used for gains and pilots.
    pub fn codebook(&self) -> &Codebook {
        &self.codebook
    }
    /// The array.
    pub fn ula(&self) -> &Ula {
        &self.ula
    }
    /// Where the users move.
    pub fn users(&self) -> &Users {
        &self.users
    }

    /// The blockers of trajectory `i` (none without
    /// [`DatasetSpec::blockers`]), as the set's instants see them.
    pub fn blocker_tracks(&self, i: usize) -> Result<Vec<BlockerTrack>> {
        let (_, traj) = self.draw(i, &mut trajectory_rng(self.spec.seed, i))?;
        Ok(self.tracks(i, &traj))
    }

    /// The speed and trajectory of user `i`, the first draws of its stream.
    fn draw(&self, i: usize, rng: &mut ChaCha8Rng) -> Result<(f64, Trajectory)> {
        let s = &self.spec;
        let speed = s.speeds_mps[i % s.speeds_mps.len()];
        let traj = s
            .mobility
            .draw_in(&self.users, speed, s.duration_s(), rng)?;
        Ok((speed, traj))
    }

    /// Blockers come from a stream of their own: the user's route, pilots
    /// and queries are those of the same set without blockers.
    fn tracks(&self, i: usize, traj: &Trajectory) -> Vec<BlockerTrack> {
        let s = &self.spec;
        match &s.blockers {
            None => Vec::new(),
            Some(b) => {
                let free = FreeSpace::of(&self.users, s.mobility.bound_rows);
                let p0 = traj.exact_position(0.0);
                draw_blockers(
                    b,
                    &free,
                    (p0.x, p0.y),
                    s.duration_s(),
                    &mut blocker_rng(s.seed, i),
                )
            }
        }
    }

    /// Trajectory `i` of the set.
    pub fn trajectory(&self, i: usize) -> Result<TrajectorySample> {
        let s = &self.spec;
        let mut rng = trajectory_rng(s.seed, i);
        let (speed, traj) = self.draw(i, &mut rng)?;
        let (np, ni, nq) = (s.periods, s.instants_per_period(), s.beams);
        let tracks = self.tracks(i, &traj);
        let mut boxes = Vec::with_capacity(tracks.len());
        // The largest array, sized by the spec: reserved fallibly, so a trajectory
        // too big for the memory there is is an error, not an abort.
        let cells = np * ni * nq;
        let mut beam_gains = Vec::new();
        beam_gains.try_reserve_exact(cells).map_err(|e| {
            DatasetError::config(
                "periods x instants x beams",
                cells,
                format!("the beam gains of one trajectory do not fit in memory ({e})"),
            )
        })?;
        let mut out = TrajectorySample {
            index: i,
            speed_mps: speed,
            accel_mps2: traj.accel_mps2,
            heading_rad: traj.heading_rad,
            periods: np,
            instants: ni,
            beams: nq,
            times_s: Vec::with_capacity(np * ni),
            tau: Vec::with_capacity(np * ni),
            positions: Vec::with_capacity(np * ni),
            beam_gains,
            best_beam: Vec::with_capacity(np * ni),
            num_paths: Vec::with_capacity(np * ni),
            los: Vec::with_capacity(np * ni),
            los_blocked: Vec::with_capacity(np * ni),
            pilots_re: Vec::with_capacity(np * nq),
            pilots_im: Vec::with_capacity(np * nq),
            noise_variance: Vec::with_capacity(np),
        };
        let mut taus = Vec::with_capacity(ni);
        for p in 0..np {
            taus.clear();
            taus.push(0.0);
            match &s.queries {
                QueryInstants::Fixed { taus: t } => taus.extend_from_slice(t),
                QueryInstants::RandomSorted { count } => {
                    let start = taus.len();
                    for _ in 0..*count {
                        // Open interval (0, 1).
                        taus.push(rng.random_range(f64::EPSILON..1.0));
                    }
                    taus[start..].sort_by(f64::total_cmp);
                }
            }
            for (k, &tau) in taus.iter().enumerate() {
                let t = (p as f64 + tau) * s.period_s;
                let pos = traj.position(t);
                let (paths, los_blocked) = match self.frequency_hz {
                    None => (self.source.paths_at(pos)?, false),
                    Some(f) => {
                        let traced = self.source.traced_paths_at(pos)?.ok_or_else(|| {
                            DatasetError::config(
                                "blockers",
                                self.source.describe(),
                                "this source gives no path geometry to test blockers against",
                            )
                        })?;
                        blockers_at(&tracks, t, pos, &mut boxes);
                        let b = apply_blockage(&traced, &boxes, f)?;
                        (b.gains, b.los_blocked)
                    }
                };
                let h = narrowband_channel(&paths, &self.ula);
                let snap = BeamSnapshot::new(&h, &self.codebook);
                if snap.gains.iter().any(|g| !g.is_finite()) {
                    return Err(DatasetError::NonFinite {
                        what: format!("beam gains at t = {t} s, position {:?}", pos.to_array()),
                        trajectory: i,
                    });
                }
                out.times_s.push(t);
                out.tau.push(tau);
                out.positions.push(pos.to_array());
                out.beam_gains.extend(snap.gains.iter().map(|&g| g as f32));
                out.best_beam.push(snap.best_beam as u16);
                out.num_paths.push(paths.len().min(255) as u8);
                out.los.push(paths.iter().any(|p| p.los));
                out.los_blocked.push(los_blocked);
                if k == 0 {
                    let var = s.noise.variance(&snap.gains);
                    let y = noisy_pilots(&snap.responses, var, &mut rng);
                    out.pilots_re.extend(y.iter().map(|c| c.re as f32));
                    out.pilots_im.extend(y.iter().map(|c| c.im as f32));
                    out.noise_variance.push(var);
                }
            }
        }
        Ok(out)
    }

    /// Trajectories `range`, generated in parallel, in index order.
    pub fn batch(&self, range: std::ops::Range<usize>) -> Result<Vec<TrajectorySample>> {
        range.into_par_iter().map(|i| self.trajectory(i)).collect()
    }

    /// The whole set; `progress(done)` is called as trajectories finish. A set
    /// whose memory estimate ([`crate::dataset_memory_estimate`]) exceeds the
    /// memory available is refused before any trajectory is drawn
    /// ([`DatasetError::Memory`]).
    pub fn generate(&self, progress: &(dyn Fn(usize) + Sync)) -> Result<Dataset> {
        self.generate_with(progress, &AtomicBool::new(false))
    }

    /// [`DatasetGenerator::generate`], stopping once `cancel` is set: each
    /// trajectory looks at it before it is drawn, so the call returns
    /// [`DatasetError::Cancelled`] within about one trajectory's time per
    /// thread of the flag being set.
    pub fn generate_with(
        &self,
        progress: &(dyn Fn(usize) + Sync),
        cancel: &AtomicBool,
    ) -> Result<Dataset> {
        crate::memory::check_dataset_memory(&self.spec)?;
        let n = self.spec.trajectories;
        let chunk = 64;
        let mut samples = Vec::new();
        samples.try_reserve_exact(n).map_err(|e| {
            DatasetError::config(
                "trajectories",
                n,
                format!("the list of trajectories does not fit in memory ({e})"),
            )
        })?;
        let mut start = 0;
        while start < n {
            let end = (start + chunk * rayon::current_num_threads()).min(n);
            let cancelled = || DatasetError::Cancelled {
                done: start,
                total: n,
            };
            let batch: Result<Vec<_>> = (start..end)
                .into_par_iter()
                .map(|i| {
                    if cancel.load(Ordering::Relaxed) {
                        Err(cancelled())
                    } else {
                        self.trajectory(i)
                    }
                })
                .collect();
            samples.extend(batch?);
            if cancel.load(Ordering::Relaxed) {
                return Err(cancelled());
            }
            progress(end);
            start = end;
        }
        let set = Dataset {
            spec: self.spec.clone(),
            source: self.source.describe(),
            samples,
        };
        // A set without any signal is refused here as `read_npz` would refuse it.
        set.check_signal()?;
        Ok(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aoba_channel::{Scene, TraceConfig, Tracer};

    #[test]
    fn a_set_cancelled_before_it_starts_draws_nothing_and_says_so() {
        let scene = Arc::new(Scene::preset("o1").unwrap());
        let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
        let mut spec = DatasetSpec::new(crate::DatasetKind::Test, 20.0, 1);
        spec.trajectories = 3;
        let g = DatasetGenerator::new(spec, tracer, scene.user_grid.clone().unwrap()).unwrap();
        let progressed = std::sync::atomic::AtomicUsize::new(0);
        let e = g
            .generate_with(
                &|d| progressed.store(d, Ordering::Relaxed),
                &AtomicBool::new(true),
            )
            .unwrap_err();
        assert!(
            matches!(e, DatasetError::Cancelled { done: 0, total: 3 }),
            "{e}"
        );
        assert_eq!(progressed.load(Ordering::Relaxed), 0);
        // Not cancelled: the whole set.
        let set = g.generate_with(&|_| {}, &AtomicBool::new(false)).unwrap();
        assert_eq!(set.samples.len(), 3);
    }
}

//! The percentile bootstrap over trajectories: resample the trajectories of a
//! set with replacement, recompute each ratio metric as the ratio of the
//! resampled sums, and take the 2.5% and 97.5% quantiles of the replicates.
//! Resample `b` draws its indices from ChaCha8 seeded with the bootstrap's seed
//! on stream `b`, so the intervals are the same bits for a seed whatever the
//! thread count, and two rows on the same trajectories see the same resamples
//! (the paired difference resamples the indices once and applies them to both).

use super::ratio::RatioSamples;
use anyhow::{ensure, Context, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Resamples of [`Bootstrap::new`].
pub const DEFAULT_RESAMPLES: usize = 2000;

/// A confidence interval; written to JSON as `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(into = "[f64; 2]", from = "[f64; 2]")]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl From<Interval> for [f64; 2] {
    fn from(i: Interval) -> Self {
        [i.lo, i.hi]
    }
}

impl From<[f64; 2]> for Interval {
    fn from([lo, hi]: [f64; 2]) -> Self {
        Self { lo, hi }
    }
}

impl Interval {
    /// What a difference interval (a − b) says: better when it lies above zero,
    /// worse when below, otherwise no significant difference.
    pub fn verdict(&self) -> Verdict {
        if self.lo > 0.0 {
            Verdict::Better
        } else if self.hi < 0.0 {
            Verdict::Worse
        } else {
            Verdict::NoSignificantDifference
        }
    }
}

/// What a paired difference interval says of a − b.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The whole interval lies above zero.
    Better,
    /// The whole interval lies below zero.
    Worse,
    /// The interval holds zero.
    NoSignificantDifference,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Better => "better",
            Self::Worse => "worse",
            Self::NoSignificantDifference => "no significant difference",
        })
    }
}

/// A percentile bootstrap: how many resamples, the coverage, and the seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bootstrap {
    /// Resamples of the trajectories.
    pub resamples: usize,
    /// Coverage of the interval (0.95).
    pub level: f64,
    /// Seed of the resampling.
    pub seed: u64,
}

impl Bootstrap {
    /// 2,000 resamples ([`DEFAULT_RESAMPLES`]) for a 95% interval.
    pub fn new(seed: u64) -> Self {
        Self {
            resamples: DEFAULT_RESAMPLES,
            level: 0.95,
            seed,
        }
    }

    /// The interval of the ratio metric of `s`.
    pub fn interval(&self, s: &RatioSamples) -> Result<Interval> {
        Ok(self.intervals(&[s])?[0])
    }

    /// The intervals of several ratio metrics of the same trajectories, each
    /// resample drawn once for all.
    pub fn intervals(&self, metrics: &[&RatioSamples]) -> Result<Vec<Interval>> {
        let n = units(metrics)?;
        let reps = self.replicates(n, metrics.len(), |idx, out| {
            for (o, s) in out.iter_mut().zip(metrics) {
                *o = ratio(s, idx);
            }
        });
        (0..metrics.len())
            .map(|j| self.percentiles(reps.iter().map(|r| r[j]).collect()))
            .collect()
    }

    /// The paired interval of `a − b`, two ratio metrics of the same
    /// trajectories (in the same order): each resample's indices applied to both.
    pub fn paired_difference(&self, a: &RatioSamples, b: &RatioSamples) -> Result<Interval> {
        let n = units(&[a, b])?;
        let reps = self.replicates(n, 1, |idx, out| out[0] = ratio(a, idx) - ratio(b, idx));
        self.percentiles(reps.into_iter().map(|r| r[0]).collect())
    }

    /// The interval of `(a − b) − (c − d)`: `a` and `b` on the trajectories of one set
    /// (paired), `c` and `d` on those of another (paired), the two sets resampled
    /// independently (set 1 on the streams of [`Bootstrap::paired_difference`], set 2
    /// on the streams after them). Used where a claim compares the change of a metric between two speeds (two test
    /// sets) of two methods; [`Bootstrap::unpaired_difference`] is the one-method case.
    pub fn difference_in_differences(
        &self,
        (a, b): (&RatioSamples, &RatioSamples),
        (c, d): (&RatioSamples, &RatioSamples),
    ) -> Result<Interval> {
        let n1 = units(&[a, b])?;
        let n2 = units(&[c, d])?;
        let reps: Vec<f64> = (0..self.resamples)
            .into_par_iter()
            .map(|k| {
                let i1 = self.draw(k as u64, n1);
                let i2 = self.draw((self.resamples + k) as u64, n2);
                (ratio(a, &i1) - ratio(b, &i1)) - (ratio(c, &i2) - ratio(d, &i2))
            })
            .collect();
        self.percentiles(reps)
    }

    /// The interval of `a − c`, `a` and `c` on the trajectories of two sets resampled
    /// independently (the same draws as [`Bootstrap::difference_in_differences`]).
    pub fn unpaired_difference(&self, a: &RatioSamples, c: &RatioSamples) -> Result<Interval> {
        let zero = |s: &RatioSamples| RatioSamples {
            num: vec![0.0; s.len()],
            den: vec![1.0; s.len()],
        };
        self.difference_in_differences((a, &zero(a)), (c, &zero(c)))
    }

    /// The `n` indices (of `n` units, with replacement) of the resample on `stream`.
    fn draw(&self, stream: u64, n: usize) -> Vec<usize> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(stream);
        (0..n).map(|_| rng.random_range(0..n)).collect()
    }

    /// `stat` of every resample of `n` units (in resample order), `width` values each.
    fn replicates(
        &self,
        n: usize,
        width: usize,
        stat: impl Fn(&[usize], &mut [f64]) + Sync,
    ) -> Vec<Vec<f64>> {
        (0..self.resamples)
            .into_par_iter()
            .map(|b| {
                let idx = self.draw(b as u64, n);
                let mut out = vec![0.0; width];
                stat(&idx, &mut out);
                out
            })
            .collect()
    }

    /// The `(1 − level) / 2` and `(1 + level) / 2` quantiles of the replicates
    /// (linear between order statistics); an error if one is not finite.
    fn percentiles(&self, mut reps: Vec<f64>) -> Result<Interval> {
        ensure!(!reps.is_empty(), "a bootstrap of no resamples");
        ensure!(
            self.level > 0.0 && self.level < 1.0,
            "interval level {} outside (0, 1)",
            self.level
        );
        if let Some(x) = reps.iter().find(|x| !x.is_finite()) {
            anyhow::bail!("a bootstrap replicate is {x}");
        }
        reps.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let h = p * (reps.len() - 1) as f64;
            let (i, f) = (h.floor() as usize, h - h.floor());
            let j = (i + 1).min(reps.len() - 1);
            reps[i] + f * (reps[j] - reps[i])
        };
        let a = (1.0 - self.level) / 2.0;
        Ok(Interval {
            lo: q(a),
            hi: q(1.0 - a),
        })
    }
}

/// The number of trajectories all `metrics` share (checked, at least one).
fn units(metrics: &[&RatioSamples]) -> Result<usize> {
    let n = metrics.first().map_or(0, |s| s.len());
    for (j, s) in metrics.iter().enumerate() {
        s.check().with_context(|| format!("bootstrap metric {j}"))?;
        ensure!(
            s.len() == n,
            "bootstrap metric {j} has {} trajectories, metric 0 {n}",
            s.len()
        );
    }
    Ok(n)
}

/// The ratio of the sums over the resampled indices.
fn ratio(s: &RatioSamples, idx: &[usize]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for &i in idx {
        num += s.num[i];
        den += s.den[i];
    }
    num / den
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bernoulli(n: usize, p: f64, seed: u64) -> RatioSamples {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut s = RatioSamples::default();
        for _ in 0..n {
            s.push(f64::from(u8::from(rng.random_bool(p))), 1.0);
        }
        s
    }

    #[test]
    fn a_bernoulli_mean_gets_the_normal_interval() {
        let n = 2000;
        let s = bernoulli(n, 0.3, 1);
        let p = s.value().unwrap();
        let half = 1.96 * (p * (1.0 - p) / n as f64).sqrt();
        let i = Bootstrap::new(9).interval(&s).unwrap();
        // 2,000 resamples put each end within about 10% of the half width.
        assert!(
            (i.lo - (p - half)).abs() < 0.15 * half,
            "{i:?} vs {p} ± {half}"
        );
        assert!(
            (i.hi - (p + half)).abs() < 0.15 * half,
            "{i:?} vs {p} ± {half}"
        );
    }

    #[test]
    fn resampling_trajectories_weights_them_by_their_instants() {
        // Two kinds of trajectory: 1 instant all hits, 9 instants no hit. The ratio
        // of sums is 0.1; a mean of per-trajectory ratios would be 0.5.
        let mut s = RatioSamples::default();
        for _ in 0..500 {
            s.push(1.0, 1.0);
            s.push(0.0, 9.0);
        }
        let i = Bootstrap::new(3).interval(&s).unwrap();
        assert!(i.lo < 0.1 && 0.1 < i.hi && i.hi < 0.12, "{i:?}");
    }

    #[test]
    fn a_constant_metric_has_a_zero_width_interval() {
        let s = RatioSamples {
            num: vec![0.75; 40],
            den: vec![1.0; 40],
        };
        let i = Bootstrap::new(1).interval(&s).unwrap();
        assert_eq!((i.lo, i.hi), (0.75, 0.75));
    }

    #[test]
    fn the_same_seed_gives_the_same_bits_on_any_thread_count() {
        let s = bernoulli(300, 0.6, 2);
        let t = bernoulli(300, 0.5, 3);
        let b = Bootstrap::new(5);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let three = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let run = || {
            (
                b.intervals(&[&s, &t]).unwrap(),
                b.paired_difference(&s, &t).unwrap(),
            )
        };
        let (a, c) = (one.install(run), three.install(run));
        let bits = |(v, d): (Vec<Interval>, Interval)| {
            let mut x: Vec<u64> = v
                .iter()
                .flat_map(|i| [i.lo.to_bits(), i.hi.to_bits()])
                .collect();
            x.extend([d.lo.to_bits(), d.hi.to_bits()]);
            x
        };
        assert_eq!(bits(a), bits(c));
        // Several metrics at once are each the interval of that metric alone.
        assert_eq!(b.intervals(&[&s, &t]).unwrap()[1], b.interval(&t).unwrap());
        assert_ne!(
            Bootstrap::new(6).interval(&s).unwrap(),
            b.interval(&s).unwrap()
        );
    }

    #[test]
    fn the_paired_difference_of_a_row_with_itself_is_zero() {
        let s = bernoulli(200, 0.4, 4);
        let d = Bootstrap::new(1).paired_difference(&s, &s).unwrap();
        assert_eq!((d.lo, d.hi), (0.0, 0.0));
        assert_eq!(d.verdict(), Verdict::NoSignificantDifference);
    }

    #[test]
    fn pairing_removes_what_both_rows_share() {
        // b = a less 0.01 on every trajectory: unpaired intervals overlap, the paired
        // difference is 0.01 exactly on every resample.
        let a = bernoulli(200, 0.5, 5);
        let b = RatioSamples {
            num: a.num.iter().map(|x| x - 0.01).collect(),
            den: a.den.clone(),
        };
        let boot = Bootstrap::new(2);
        let (ia, ib) = (boot.interval(&a).unwrap(), boot.interval(&b).unwrap());
        assert!(ia.lo < ib.hi, "{ia:?} {ib:?}");
        let d = boot.paired_difference(&a, &b).unwrap();
        assert!(
            (d.lo - 0.01).abs() < 1e-12 && (d.hi - 0.01).abs() < 1e-12,
            "{d:?}"
        );
        assert_eq!(d.verdict(), Verdict::Better);
        assert_eq!(
            boot.paired_difference(&b, &a).unwrap().verdict(),
            Verdict::Worse
        );
    }

    #[test]
    fn nan_mismatched_lengths_and_json() {
        let boot = Bootstrap::new(1);
        let mut s = bernoulli(10, 0.5, 1);
        assert!(boot.paired_difference(&s, &bernoulli(11, 0.5, 1)).is_err());
        s.num[3] = f64::NAN;
        assert!(boot.interval(&s).is_err());
        let i = Interval { lo: 0.5, hi: 0.75 };
        assert_eq!(serde_json::to_string(&i).unwrap(), "[0.5,0.75]");
        assert_eq!(serde_json::from_str::<Interval>("[0.5,0.75]").unwrap(), i);
    }

    #[test]
    fn differences_across_two_sets_resample_them_independently() {
        let n = 2000;
        let (a, c) = (bernoulli(n, 0.6, 11), bernoulli(n, 0.4, 12));
        let boot = Bootstrap::new(5);
        // Two independent sets: the interval of the difference of the means has the
        // normal width 2 x 1.96 x sqrt(p q / n + p q / n).
        let i = boot.unpaired_difference(&a, &c).unwrap();
        let d = a.value().unwrap() - c.value().unwrap();
        assert!(i.lo < d && d < i.hi, "{i:?} {d}");
        let normal = 2.0 * 1.96 * (2.0 * 0.24 / n as f64).sqrt();
        let width = i.hi - i.lo;
        assert!((width / normal - 1.0).abs() < 0.15, "{width} vs {normal}");
        // Paired within a set, a row against itself adds nothing: (a - a) - (c - 0) is
        // minus the interval of c alone.
        let zero = RatioSamples {
            num: vec![0.0; n],
            den: vec![1.0; n],
        };
        let j = boot
            .difference_in_differences((&a, &a), (&c, &zero))
            .unwrap();
        let alone = boot.interval(&c).unwrap();
        assert!(
            (j.lo + alone.hi).abs() < 0.01 && (j.hi + alone.lo).abs() < 0.01,
            "{j:?} {alone:?}"
        );
        // The same seed, the same bits; sets of unequal length are taken as they are.
        assert_eq!(boot.unpaired_difference(&a, &c).unwrap(), i);
        let short = bernoulli(100, 0.4, 13);
        assert!(boot.unpaired_difference(&a, &short).is_ok());
        // A pair of unequal length within one set is refused.
        assert!(boot
            .difference_in_differences((&a, &short), (&c, &c))
            .is_err());
    }
}

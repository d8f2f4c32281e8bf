//! The per-trajectory values of a result row ([`TrajectoryValues`]): mean
//! gain, Top-1 accuracy, Top-K and overhead of each trajectory as ratio
//! samples, from one [`Metrics`] per trajectory, averaged over training seeds,
//! and their bootstrap intervals ([`RowIntervals`]).

use super::bootstrap::{Bootstrap, Interval};
use super::ratio::RatioSamples;
use anyhow::{Context, Result};
use aoba_protocol::{Metrics, TOP_K};

/// The metrics of a row, trajectory by trajectory, in the test set's order: what
/// the bootstrap resamples and what pairs two rows on the same trajectories.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryValues {
    /// Normalised gain summed over the instants, over the instants.
    pub mean_gain: RatioSamples,
    /// Correct top-1 predictions over the instants.
    pub accuracy: RatioSamples,
    /// Top-K hits over the instants, for K = 1..=5.
    pub top_k: [RatioSamples; TOP_K],
    /// Beams probed over Q x periods.
    pub overhead: RatioSamples,
}

impl TrajectoryValues {
    /// The values of `runs`, one [`Metrics`] per trajectory.
    pub fn of(runs: &[Metrics]) -> Self {
        let mut v = Self::default();
        for m in runs {
            let total = m.total as f64;
            v.mean_gain
                .push(m.gain_sum_per_instant.iter().sum::<f64>(), total);
            v.accuracy.push(m.correct as f64, total);
            let k = m.kpis();
            for (j, s) in v.top_k.iter_mut().enumerate() {
                s.push(k.top_k[j] as f64, k.count as f64);
            }
            v.overhead.push(m.probed as f64, m.full_scan_beams as f64);
        }
        v
    }

    /// The mean over training seeds of the values of the same trajectories
    /// ([`RatioSamples::mean_over_seeds`] of each metric).
    pub fn mean_over_seeds(seeds: &[TrajectoryValues]) -> Result<Self> {
        let mean = |f: &dyn Fn(&TrajectoryValues) -> &RatioSamples, what: &str| {
            RatioSamples::mean_over_seeds(&seeds.iter().map(f).collect::<Vec<_>>())
                .with_context(|| format!("averaging the {what} over seeds"))
        };
        let mut top_k: [RatioSamples; TOP_K] = Default::default();
        for (j, t) in top_k.iter_mut().enumerate() {
            *t = mean(&|v| &v.top_k[j], "Top-K accuracy")?;
        }
        Ok(Self {
            mean_gain: mean(&|v| &v.mean_gain, "mean gain")?,
            accuracy: mean(&|v| &v.accuracy, "accuracy")?,
            top_k,
            overhead: mean(&|v| &v.overhead, "overhead")?,
        })
    }

    /// Trajectories held.
    pub fn len(&self) -> usize {
        self.mean_gain.len()
    }

    /// True when no trajectory is held.
    pub fn is_empty(&self) -> bool {
        self.mean_gain.is_empty()
    }

    /// The interval of every metric, each resample drawn once for all.
    pub fn intervals(&self, boot: &Bootstrap) -> Result<RowIntervals> {
        let mut metrics = vec![&self.mean_gain, &self.accuracy, &self.overhead];
        metrics.extend(self.top_k.iter());
        let i = boot.intervals(&metrics)?;
        Ok(RowIntervals {
            mean_gain: i[0],
            accuracy: i[1],
            overhead: i[2],
            top_k: std::array::from_fn(|j| i[3 + j]),
        })
    }
}

/// The 95% intervals of a row's metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowIntervals {
    /// Of the mean gain.
    pub mean_gain: Interval,
    /// Of the Top-1 accuracy.
    pub accuracy: Interval,
    /// Of the overhead.
    pub overhead: Interval,
    /// Of the Top-K accuracy, K = 1..=5.
    pub top_k: [Interval; TOP_K],
}

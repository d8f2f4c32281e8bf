//! The rows of `results.json` ([`ResultRow`]) and the [`Recorder`] that
//! evaluates a line-up row on a set (once, or once per training seed for a
//! learned row), logs the line and keeps the row with its 95% intervals and
//! its per-trajectory values.

use super::config::ReproduceConfig;
use super::lineup::Row;
use crate::evaluate::{evaluate_in_order, evaluate_with_periods_in_order, merge_all, RunOrder};
use crate::kpis::KpiSummary;
use crate::stats::{Interval, TrajectoryValues};
use anyhow::{ensure, Context, Result};
use aoba_dataset::Dataset;
use aoba_protocol::{Metrics, TOP_K};
use serde::Serialize;

/// One row of `results.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ResultRow {
    /// Experiment (`1s`, `4s`).
    pub experiment: String,
    /// Method name.
    pub method: String,
    /// Speed (m/s).
    pub speed_mps: f64,
    /// Mean normalised gain (of a learned row, the mean over its seeds).
    pub mean_gain: f64,
    /// 95% percentile-bootstrap interval of `mean_gain` over trajectories.
    pub mean_gain_ci: Interval,
    /// Top-1 accuracy.
    pub accuracy: f64,
    /// 95% interval of `accuracy`.
    pub accuracy_ci: Interval,
    /// Training overhead (1 = full scan every T).
    pub overhead: f64,
    /// 95% interval of `overhead`.
    pub overhead_ci: Interval,
    /// Spectral efficiency (bit/s/Hz).
    pub spectral_efficiency: f64,
    /// Reads ground truth (oracle or genie ablation).
    pub genie: bool,
    /// The industry KPIs (Top-K, Top-1 within 1 dB, beam-power difference, DBA, RS
    /// overhead reduction).
    #[serde(flatten)]
    pub kpis: KpiSummary,
    /// 95% interval of each Top-K accuracy, K = 1..=5.
    pub top_k_accuracy_ci: [Interval; TOP_K],
    /// Whether the predictor is learned (trained once per seed).
    pub learned: bool,
    /// Training seeds averaged (1 for a classical row).
    pub seeds: usize,
    /// The mean gain of each seed.
    pub seed_values: Vec<f64>,
    /// Sample standard deviation of `seed_values` (0 with one seed).
    pub seed_std: f64,
    /// The per-trajectory values (seed-averaged), in the test set's order: rows of
    /// one experiment and speed are on the same trajectories and pair. Not written.
    #[serde(skip)]
    pub trajectories: TrajectoryValues,
}

/// What evaluating a row measured: the metrics pooled over seeds (of equal
/// weight, so every ratio is the mean over seeds), the seed-averaged values per
/// trajectory, and the mean gain of each seed.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub(super) struct Measured {
    pub(super) metrics: Metrics,
    pub(super) trajectories: TrajectoryValues,
    pub(super) seed_gains: Vec<f64>,
    /// The mean gain of each period, averaged over the seeds (when asked for).
    pub(super) period_gains: Option<Vec<f64>>,
}

/// Evaluates methods and keeps a [`ResultRow`] of each, in evaluation order;
/// evaluations finished by an earlier, interrupted run come from `cache`.
pub(super) struct Recorder<'a> {
    pub(super) cfg: &'a ReproduceConfig,
    pub(super) results: Vec<ResultRow>,
    pub(super) log: &'a (dyn Fn(&str) + Sync),
    pub(super) setting: &'a crate::setting::Setting,
    pub(super) cache: Option<super::eval_cache::EvalCache>,
    /// Evaluations taken from `cache` (an interrupted run's).
    pub(super) resumed: usize,
}

impl Recorder<'_> {
    /// Evaluate `row` (each seed's method) on `set` (at `speed`) for experiment
    /// `exp`, log and record it.
    pub(super) fn eval(
        &mut self,
        exp: &str,
        row: &Row,
        set: &Dataset,
        speed: f64,
    ) -> Result<Measured> {
        self.eval_as(exp, row, set, speed, false)
    }

    /// [`Recorder::eval`], with the mean gain of each period as well when
    /// `periods` (from the same runs).
    pub(super) fn eval_as(
        &mut self,
        exp: &str,
        row: &Row,
        set: &Dataset,
        speed: f64,
        periods: bool,
    ) -> Result<Measured> {
        let seed = self.cfg.seed;
        let slot = self
            .cache
            .as_ref()
            .and_then(|c| c.slot(self.setting, exp, row, set, speed, seed, periods));
        let measured = match slot.as_ref().and_then(|s| s.load(self.log)) {
            Some(m) => {
                self.resumed += 1;
                m
            }
            None => {
                let m = measure(row, set, seed, self.cfg.run_order, periods)?;
                if let Some(s) = &slot {
                    s.store(&m)?;
                }
                m
            }
        };
        self.record(exp, row, speed, &measured)?;
        Ok(measured)
    }

    /// Logs and records the row of `row` under `exp` from what was already measured
    /// (the same predictors and protocol on the same set, so the same numbers).
    pub(super) fn record(
        &mut self,
        exp: &str,
        row: &Row,
        speed: f64,
        measured: &Measured,
    ) -> Result<()> {
        let m = row.method();
        let metrics = &measured.metrics;
        let ci = measured
            .trajectories
            .intervals(&self.cfg.bootstrap())
            .with_context(|| format!("intervals of {} at {speed} m/s", m.name))?;
        let seeds = measured.seed_gains.len();
        let seed_std = std_dev(&measured.seed_gains);
        (self.log)(&format!(
            "  {exp} {speed:>4} m/s  {:<34} gain {:.3} [{:.3}, {:.3}]  acc {:.3}  overhead {:.3}{}",
            m.name,
            metrics.mean_gain(),
            ci.mean_gain.lo,
            ci.mean_gain.hi,
            metrics.accuracy(),
            metrics.overhead(),
            if row.learned {
                format!("  ± {seed_std:.3} ({seeds} seeds)")
            } else {
                String::new()
            }
        ));
        let kpis = KpiSummary::of(metrics);
        for (what, v) in [
            ("mean gain", metrics.mean_gain()),
            ("accuracy", metrics.accuracy()),
            ("overhead", metrics.overhead()),
            ("spectral efficiency", metrics.spectral_efficiency()),
        ] {
            ensure!(v.is_finite(), "{} at {speed} m/s: {what} is {v}", m.name);
        }
        self.results.push(ResultRow {
            experiment: exp.into(),
            method: m.name.clone(),
            speed_mps: speed,
            mean_gain: metrics.mean_gain(),
            mean_gain_ci: ci.mean_gain,
            accuracy: metrics.accuracy(),
            accuracy_ci: ci.accuracy,
            overhead: metrics.overhead(),
            overhead_ci: ci.overhead,
            spectral_efficiency: metrics.spectral_efficiency(),
            genie: m.uses_genie(),
            kpis,
            top_k_accuracy_ci: ci.top_k,
            learned: row.learned,
            seeds,
            seed_values: measured.seed_gains.clone(),
            seed_std,
            trajectories: measured.trajectories.clone(),
        });
        Ok(())
    }

    /// True when a recorded row of method `name` reads ground truth.
    pub(super) fn is_genie(&self, name: &str) -> bool {
        self.results.iter().any(|r| r.method == name && r.genie)
    }
}

/// Evaluate each seed's method of `row` on `set` (`seed` drives the measurement
/// noise, the same for every seed) and pool them; with `periods`, also the mean
/// gain of each period, averaged over the seeds.
pub(super) fn measure(
    row: &Row,
    set: &Dataset,
    seed: u64,
    order: RunOrder,
    periods: bool,
) -> Result<Measured> {
    let mut per_seed = Vec::with_capacity(row.seeds.len());
    let mut seed_gains = Vec::with_capacity(row.seeds.len());
    let mut metrics = Metrics::default();
    let mut period_sums = vec![0.0; set.spec.periods];
    for (k, m) in row.seeds.iter().enumerate() {
        let runs = if periods {
            evaluate_with_periods_in_order(m, set, seed, order).map(|(runs, gains)| {
                for (a, g) in period_sums.iter_mut().zip(gains) {
                    *a += g;
                }
                runs
            })
        } else {
            evaluate_in_order(m, set, seed, order)
        }
        .with_context(|| format!("{} (training seed {k})", m.name))?;
        let total = merge_all(&runs);
        seed_gains.push(total.mean_gain());
        metrics.merge(&total);
        per_seed.push(TrajectoryValues::of(&runs));
    }
    let trajectories = match per_seed.len() {
        1 => per_seed.pop().unwrap_or_default(),
        _ => TrajectoryValues::mean_over_seeds(&per_seed)
            .with_context(|| row.method().name.clone())?,
    };
    let n = row.seeds.len() as f64;
    Ok(Measured {
        metrics,
        trajectories,
        seed_gains,
        period_gains: periods.then(|| period_sums.into_iter().map(|a| a / n).collect()),
    })
}

/// The sample standard deviation (n − 1); 0 for fewer than two values.
fn std_dev(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seed_spread_is_the_sample_standard_deviation() {
        assert_eq!(std_dev(&[0.9]), 0.0);
        assert!((std_dev(&[1.0, 2.0, 3.0]) - 1.0).abs() < 1e-15);
    }
}

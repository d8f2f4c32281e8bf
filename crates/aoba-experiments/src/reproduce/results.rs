//! The rows of `results.json` ([`ResultRow`]) and the [`Recorder`] that
//! evaluates a method on a set, logs the line and keeps the row.

use super::config::ReproduceConfig;
use crate::evaluate::evaluate;
use crate::kpis::KpiSummary;
use crate::methods::Method;
use anyhow::{Context, Result};
use aoba_dataset::Dataset;
use aoba_protocol::Metrics;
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
    /// Mean normalised gain.
    pub mean_gain: f64,
    /// Top-1 accuracy.
    pub accuracy: f64,
    /// Training overhead (1 = full scan every T).
    pub overhead: f64,
    /// Spectral efficiency (bit/s/Hz).
    pub spectral_efficiency: f64,
    /// Reads ground truth (oracle or genie ablation).
    pub genie: bool,
    /// The industry KPIs (Top-K, Top-1 within 1 dB, beam-power difference, DBA, RS
    /// overhead reduction).
    #[serde(flatten)]
    pub kpis: KpiSummary,
}

/// Evaluates methods and keeps a [`ResultRow`] of each, in evaluation order.
pub(super) struct Recorder<'a> {
    pub(super) cfg: &'a ReproduceConfig,
    pub(super) results: Vec<ResultRow>,
    pub(super) log: &'a (dyn Fn(&str) + Sync),
}

impl Recorder<'_> {
    /// Evaluate `m` on `set` (at `speed`) for experiment `exp`, log and record it.
    pub(super) fn eval(
        &mut self,
        exp: &str,
        m: &Method,
        set: &Dataset,
        speed: f64,
    ) -> Result<Metrics> {
        let metrics = evaluate(m, set, self.cfg.seed)
            .with_context(|| format!("{} at {speed} m/s", m.name))?;
        self.record(exp, m, speed, &metrics);
        Ok(metrics)
    }

    /// Logs and records the row of `m` under `exp` from `metrics` already measured
    /// (the same predictor and protocol on the same set, so the same numbers).
    pub(super) fn record(&mut self, exp: &str, m: &Method, speed: f64, metrics: &Metrics) {
        (self.log)(&format!(
            "  {exp} {speed:>4} m/s  {:<34} gain {:.3}  acc {:.3}  overhead {:.3}",
            m.name,
            metrics.mean_gain(),
            metrics.accuracy(),
            metrics.overhead()
        ));
        self.results.push(ResultRow {
            experiment: exp.into(),
            method: m.name.clone(),
            speed_mps: speed,
            mean_gain: metrics.mean_gain(),
            accuracy: metrics.accuracy(),
            overhead: metrics.overhead(),
            spectral_efficiency: metrics.spectral_efficiency(),
            genie: m.uses_genie(),
            kpis: KpiSummary::of(metrics),
        });
    }

    /// True when a recorded row of method `name` reads ground truth.
    pub(super) fn is_genie(&self, name: &str) -> bool {
        self.results.iter().any(|r| r.method == name && r.genie)
    }
}

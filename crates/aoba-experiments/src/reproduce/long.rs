//! The 4 s experiment with mode switching: every switching rule on the long
//! set of each speed, collected into the series of Fig. 6 (gain over tau within
//! a period and per speed), the figures beyond the paper (gain per period, gain
//! against overhead) and Table II (overhead).

use super::lineup::Lineup;
use super::one_second::gain_vs_tau;
use super::results::Recorder;
use super::sets::test_set;
use crate::setting::Setting;
use anyhow::Result;
use aoba_dataset::{DatasetKind, DatasetSpec};
use std::collections::BTreeMap;
use std::path::Path;

/// The series the 4 s experiment collects; each map is keyed by method name.
#[derive(Default)]
pub(super) struct Long {
    /// Fig. 6a: (tau, mean gain) per query instant at the focus speed, the mean
    /// over every period of every trajectory.
    pub(super) per_tau: BTreeMap<String, Vec<(f64, f64)>>,
    /// (start of the period in s, mean gain) at the focus speed.
    pub(super) per_period: BTreeMap<String, Vec<(f64, f64)>>,
    /// Fig. 6b: (speed, mean gain).
    pub(super) by_speed: BTreeMap<String, Vec<(f64, f64)>>,
    /// Table II: (speed, training overhead).
    pub(super) overhead: BTreeMap<String, Vec<(f64, f64)>>,
}

/// Run the 4 s experiment over the speeds of the run; every evaluation is
/// recorded in `rec`.
pub(super) fn run(
    rec: &mut Recorder,
    setting: &Setting,
    lineup: &Lineup,
    cache: &Path,
) -> Result<Long> {
    let cfg = rec.cfg;
    let rules = lineup.long();
    let mut out = Long::default();
    for &v in &cfg.speeds_mps {
        (rec.log)(&format!("4 s set at {v} m/s"));
        let set = test_set(setting, cfg, DatasetKind::Long, v, cache)?;
        for row in &rules {
            let m = row.method();
            let focus = v == cfg.focus_speed_mps;
            let measured = rec.eval_as("4s", row, &set, v, focus)?;
            let metrics = measured.metrics;
            out.by_speed
                .entry(m.name.clone())
                .or_default()
                .push((v, metrics.mean_gain()));
            out.overhead
                .entry(m.name.clone())
                .or_default()
                .push((v, metrics.overhead()));
            if focus {
                out.per_tau.insert(
                    m.name.clone(),
                    gain_vs_tau(&set.spec, &metrics.gain_per_instant()),
                );
            }
            if let Some(gains) = measured.period_gains {
                out.per_period
                    .insert(m.name.clone(), gain_vs_time(&set.spec, &gains));
            }
        }
    }
    Ok(out)
}

/// The mean gain of each period against the time its pilot is sent, `n T`.
fn gain_vs_time(spec: &DatasetSpec, gains: &[f64]) -> Vec<(f64, f64)> {
    gains
        .iter()
        .enumerate()
        .map(|(n, g)| (n as f64 * spec.period_s, *g))
        .collect()
}

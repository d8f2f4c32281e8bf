//! The 1 s experiment: every method of the 1 s line-up and the candidate
//! strategies on the test set of each speed, collected into the series of
//! Fig. 4 (accuracy of the strategies), Fig. 5 (gain per query instant and per
//! speed) and Fig. 7 (the beam-power-difference CDF).

use super::lineup::{Lineup, UNEVEN};
use super::results::Recorder;
use super::sets::test_set;
use crate::kpis::bpd_cdf;
use crate::plot::Series;
use crate::setting::Setting;
use anyhow::Result;
use aoba_dataset::{DatasetKind, DatasetSpec, QueryInstants};
use aoba_protocol::CandidateStrategy;
use std::collections::BTreeMap;
use std::path::Path;

/// The series the 1 s experiment collects; each map is keyed by method name.
#[derive(Default)]
pub(super) struct OneSecond {
    /// Fig. 5a: (tau, mean gain) per query instant at the focus speed.
    pub(super) per_tau: BTreeMap<String, Vec<(f64, f64)>>,
    /// Fig. 5b: (speed, mean gain).
    pub(super) by_speed: BTreeMap<String, Vec<(f64, f64)>>,
    /// Fig. 4: (speed, top-1 accuracy) per candidate strategy.
    pub(super) candidates: BTreeMap<String, Vec<(f64, f64)>>,
    /// Fig. 7: the beam-power-difference CDF of each method at the focus speed.
    pub(super) cdfs: Vec<Series>,
}

/// The query instant `i` (0-based) of a test set as a fraction tau of the
/// period: `(i + 1) / (n + 1)` on the uniform grid of `n` instants
/// ([`QueryInstants::grid`]), the form the Fig. 5a CSV has always been written in.
fn grid_tau(queries: &QueryInstants, i: usize) -> f64 {
    (i + 1) as f64 / (queries.count() + 1) as f64
}

/// Run the 1 s experiment over the speeds of the run; every evaluation is
/// recorded in `rec`.
pub(super) fn run(
    rec: &mut Recorder,
    setting: &Setting,
    lineup: &Lineup,
    cache: &Path,
) -> Result<OneSecond> {
    let cfg = rec.cfg;
    let one_s = lineup.one_second();
    let mut out = OneSecond::default();
    for &v in &cfg.speeds_mps {
        (rec.log)(&format!("1 s test set at {v} m/s"));
        let set = test_set(setting, cfg, DatasetKind::Test, v, cache)?;
        for m in &one_s {
            let metrics = rec.eval("1s", m, &set, v)?;
            out.by_speed
                .entry(m.name.clone())
                .or_default()
                .push((v, metrics.mean_gain()));
            if v == cfg.focus_speed_mps {
                out.per_tau.insert(
                    m.name.clone(),
                    gain_vs_tau(&set.spec, &metrics.gain_per_instant()),
                );
                out.cdfs.push(Series {
                    label: m.name.clone(),
                    points: bpd_cdf(&metrics, 0.1, 20.0),
                });
            }
        }
        for st in [
            CandidateStrategy::Even,
            UNEVEN,
            CandidateStrategy::Interleaved,
        ] {
            if let Some(m) = lineup.candidates(st) {
                let metrics = rec.eval("fig4", &m, &set, v)?;
                out.candidates
                    .entry(format!("{st}"))
                    .or_default()
                    .push((v, metrics.accuracy()));
            }
        }
    }
    Ok(out)
}

/// The mean gain of each query instant against its tau.
fn gain_vs_tau(spec: &DatasetSpec, gains: &[f64]) -> Vec<(f64, f64)> {
    gains
        .iter()
        .enumerate()
        .map(|(i, g)| (grid_tau(&spec.queries, i), *g))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_tau_is_the_test_sets_query_instant() {
        let spec = DatasetSpec::new(DatasetKind::Test, 10.0, 0);
        let QueryInstants::Fixed { taus } = &spec.queries else {
            panic!("test sets have fixed query instants");
        };
        assert_eq!(taus.len(), 99);
        for (i, &t) in taus.iter().enumerate() {
            // The same instant as the spec's (to the last bit or two) ...
            assert!((grid_tau(&spec.queries, i) - t).abs() < 1e-15, "{i}");
            // ... in the form the figure has always used.
            assert_eq!(
                grid_tau(&spec.queries, i).to_bits(),
                ((i + 1) as f64 / 100.0).to_bits()
            );
        }
    }
}

//! The 1 s experiment: every method of the 1 s line-up and the candidate
//! strategies on the test set of each speed, collected into the series of
//! Fig. 4 (accuracy of the strategies), Fig. 5 (gain per query instant and per
//! speed) and Fig. 7 (the beam-power-difference CDF).

use super::lineup::{Lineup, Row, UNEVEN};
use super::results::{Measured, Recorder};
use super::sets::test_set;
use crate::kpis::bpd_cdf;
use crate::methods::Method;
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
    // Fig. 4's candidate strategies; one of them (uneven) is usually the main
    // tracker of the 1 s lineup, whose numbers it takes instead of a second run.
    let fig4: Vec<(CandidateStrategy, Row)> = [
        CandidateStrategy::Even,
        UNEVEN,
        CandidateStrategy::Interleaved,
    ]
    .into_iter()
    .filter_map(|st| lineup.candidates(st).map(|m| (st, m)))
    .collect();
    // How often each strategy's window holds the true best beam (the report's reason
    // where one strategy beats another); the uneven one is the 1 s tracking ceiling.
    let ceilings: Vec<Row> = fig4.iter().map(|(st, _)| lineup.ceiling(*st)).collect();
    // The rows of Fig. 4's experiment, each taken from the 1 s line-up where it is there.
    let extra: Vec<&Row> = fig4.iter().map(|(_, r)| r).chain(&ceilings).collect();
    for &v in &cfg.speeds_mps {
        (rec.log)(&format!("1 s test set at {v} m/s"));
        let set = test_set(setting, cfg, DatasetKind::Test, v, cache)?;
        let mut measured: Vec<Option<Measured>> = vec![None; extra.len()];
        for row in &one_s {
            let m = row.method();
            let done = rec.eval("1s", row, &set, v)?;
            let metrics = &done.metrics;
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
                    points: bpd_cdf(metrics, 0.1, 20.0),
                });
            }
            for (slot, c) in measured.iter_mut().zip(&extra) {
                if slot.is_none() && same_row(row, c) {
                    *slot = Some(done.clone());
                }
            }
        }
        for (k, (row, slot)) in extra.iter().zip(measured).enumerate() {
            let done = match slot {
                Some(done) => {
                    rec.record("fig4", row, v, &done)?;
                    done
                }
                None => rec.eval("fig4", row, &set, v)?,
            };
            if let Some((st, _)) = fig4.get(k) {
                out.candidates
                    .entry(format!("{st}"))
                    .or_default()
                    .push((v, done.metrics.accuracy()));
            }
        }
    }
    Ok(out)
}

/// Whether the rows `a` and `b` are, seed by seed, the same run ([`same_run`]).
fn same_row(a: &Row, b: &Row) -> bool {
    a.seeds.len() == b.seeds.len() && a.seeds.iter().zip(&b.seeds).all(|(x, y)| same_run(x, y))
}

/// Whether `a` and `b` are the same predictor (one factory) under the same protocol,
/// so that evaluating both on one set gives the same numbers.
fn same_run(a: &Method, b: &Method) -> bool {
    std::sync::Arc::ptr_eq(&a.factory, &b.factory) && a.aligner == b.aligner
}

/// The mean gain of each query instant against its tau (over every period
/// of every trajectory: `gains` is [`aoba_protocol::Metrics::gain_per_instant`]).
pub(super) fn gain_vs_tau(spec: &DatasetSpec, gains: &[f64]) -> Vec<(f64, f64)> {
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
    fn the_uneven_ceiling_of_fig_4_is_the_1_s_tracking_ceiling_and_taken_from_it() {
        let cfg = crate::reproduce::ReproduceConfig::quick();
        let lineup = Lineup::new(&cfg, &crate::reproduce::NoModels).unwrap();
        let one_s = lineup.one_second();
        let ceiling = one_s
            .iter()
            .find(|r| r.method().name == super::super::lineup::TRACKING_CEILING)
            .unwrap();
        assert!(same_row(ceiling, &lineup.ceiling(UNEVEN)));
        assert!(!same_row(ceiling, &lineup.ceiling(CandidateStrategy::Even)));
    }

    #[test]
    fn a_run_is_the_same_only_with_one_factory_and_one_protocol() {
        let oracle = crate::methods::oracle();
        let copy = Method::new(
            "another name",
            oracle.factory.clone(),
            oracle.aligner.clone(),
        );
        assert!(same_run(&oracle, &copy));
        // Another factory, even one that makes the same predictor.
        let other = crate::methods::oracle();
        assert!(!same_run(&oracle, &other));
        // Another protocol.
        let mut aligner = oracle.aligner.clone();
        aligner.strategy = match aligner.strategy {
            CandidateStrategy::Even => CandidateStrategy::Interleaved,
            _ => CandidateStrategy::Even,
        };
        assert!(!same_run(
            &oracle,
            &Method::new("x", oracle.factory.clone(), aligner)
        ));
    }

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

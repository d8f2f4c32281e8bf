//! Tests of the claims: the overhead counts, verdicts that follow the intervals,
//! claims without their rows, and the Fig. 5a instant-by-instant check.
use super::one_second::{fig5a_every_tau, strategy_names};
use super::*;
use crate::reproduce::headline::tests::row;

fn count() -> OverheadCount {
    OverheadCount {
        beams: 64,
        tracking_beams: 11,
        periods: 40,
        periodic_every: 4,
    }
}

#[test]
fn the_paper_counts_overhead_without_the_first_scan() {
    let c = count();
    // Tracking only: the first scan then 39 periods of 11 beams.
    let ours = (64.0 + 39.0 * 11.0) / (40.0 * 64.0);
    assert!((c.paper(ours) - 11.0 / 64.0).abs() < 1e-12);
    // A scan every 4 periods: 10 scans and 30 tracking periods.
    let periodic = (10.0 * 64.0 + 30.0 * 11.0) / (40.0 * 64.0);
    assert!((periodic - c.scan_every(4)).abs() < 1e-12);
    assert!((c.scan_every(2) - 75.0 / 128.0).abs() < 1e-12);
    assert!((c.scan_share(c.scan_every(2)) - 0.5).abs() < 1e-12);
}

#[test]
fn verdicts_follow_the_intervals_and_missing_rows_are_not_tested() {
    let n = 200;
    let noisy = |i: usize| ((i * 7919) % 100) as f64 / 100.0;
    let (even, uneven, inter) = strategy_names();
    let mut rows = Vec::new();
    for v in [5.0, 30.0] {
        let acc = |name: &str, shift: f64| {
            let mut r = row("fig4", name, v, n, |i| noisy(i) * 0.5 + shift);
            r.trajectories.accuracy = r.trajectories.mean_gain.clone();
            r.accuracy = r.mean_gain;
            r
        };
        // Even beats uneven at 5 m/s, they tie at 30; both beat interleaved.
        rows.push(acc(&even, if v == 5.0 { 0.3 } else { 0.2 }));
        rows.push(acc(&uneven, 0.2));
        rows.push(acc(&inter, 0.0));
    }
    let per_tau = BTreeMap::new();
    let e = Evidence {
        rows: &rows,
        per_tau: &per_tau,
        focus_mps: 5.0,
        count: count(),
        boot: Bootstrap::new(3),
    };
    let c = claims(&e).unwrap();
    assert_eq!(c[0].outcome, Outcome::Reproduced, "{:?}", c[0]);
    assert_eq!(c[1].outcome, Outcome::NotReproduced, "{:?}", c[1]);
    assert!(
        c[1].ours.contains("better at 0, worse at 1 of 2"),
        "{}",
        c[1].ours
    );
    // Without the other rows, every other claim says so rather than guessing.
    assert!(
        c[2..].iter().all(|x| x.outcome == Outcome::NotTested),
        "{c:?}"
    );
    let s = section(&c);
    assert!(
        s.contains("1 reproduced, 0 partly, 1 not reproduced, 16 not tested"),
        "{s}"
    );
    assert_eq!(
        s.matches("\n| ").count(),
        c.len() + 1,
        "a header and a line per claim"
    );
}

#[test]
fn aoba_behind_a_baseline_at_one_instant_is_partly_every_tau() {
    let n = 100;
    let mut per_tau = BTreeMap::new();
    per_tau.insert(
        AOBA.to_string(),
        vec![(0.25, 0.95), (0.5, 0.9), (0.75, 0.85)],
    );
    per_tau.insert(
        "EKF (scan every T)".to_string(),
        vec![(0.25, 0.96), (0.5, 0.8), (0.75, 0.7)],
    );
    let rows = vec![
        row("1s", AOBA, 10.0, n, |i| 0.9 + (i % 3) as f64 * 0.01),
        row("1s", "EKF (scan every T)", 10.0, n, |i| {
            0.8 + (i % 3) as f64 * 0.01
        }),
    ];
    let e = Evidence {
        rows: &rows,
        per_tau: &per_tau,
        focus_mps: 10.0,
        count: count(),
        boot: Bootstrap::new(3),
    };
    let c = fig5a_every_tau(&e).unwrap();
    assert_eq!(c.outcome, Outcome::Partly, "{c:?}");
    assert!(c.ours.contains("on top at 2 of 3 instants"), "{}", c.ours);
    assert!(
        c.why
            .contains("tau = 0.25 EKF (scan every T) is above AOBA by 0.0100"),
        "{}",
        c.why
    );
    // Above everywhere: reproduced.
    let mut above = per_tau.clone();
    above.insert(
        "EKF (scan every T)".to_string(),
        vec![(0.25, 0.9), (0.5, 0.8), (0.75, 0.7)],
    );
    let e = Evidence {
        per_tau: &above,
        ..e
    };
    assert_eq!(fig5a_every_tau(&e).unwrap().outcome, Outcome::Reproduced);
}

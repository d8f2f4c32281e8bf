//! The headline comparisons of `report.md`, each decided by the paired
//! bootstrap difference of two rows on the same trajectories: at 1 s, AOBA's
//! tracker against the best physics tracker (EKF or constant-velocity drift)
//! at the same overhead; at 4 s, each realisable switching rule against
//! tracking only and against periodic scanning.

use super::results::ResultRow;
use crate::stats::{Bootstrap, Interval, Verdict};
use anyhow::{Context, Result};

/// AOBA's tracking row of the 1 s comparison.
const AOBA_TRACK: &str = "AOBA ODE-LSTM (track, uneven)";
/// The physics trackers at AOBA's overhead.
const PHYSICS_TRACKERS: [&str; 2] = [
    "EKF (track, uneven)",
    "constant-velocity drift (track, uneven)",
];

/// One paired comparison `a − b` of a metric at one speed.
#[derive(Debug, Clone)]
pub(super) struct Comparison {
    /// Speed (m/s).
    pub(super) speed_mps: f64,
    /// The row compared.
    pub(super) a: String,
    /// The row it is compared with.
    pub(super) b: String,
    /// The metric compared.
    pub(super) metric: &'static str,
    /// `a − b` of the metric.
    pub(super) difference: f64,
    /// Its paired 95% interval.
    pub(super) interval: Interval,
}

impl Comparison {
    /// Better, worse or no significant difference (for the overhead, higher is
    /// "better" in the interval's sense: read it as more beams probed).
    pub(super) fn verdict(&self) -> Verdict {
        self.interval.verdict()
    }
}

/// The row of `name` in experiment `exp` at speed `v`.
pub(super) fn find<'a>(
    rows: &'a [ResultRow],
    exp: &str,
    name: &str,
    v: f64,
) -> Option<&'a ResultRow> {
    rows.iter()
        .find(|r| r.experiment == exp && r.method == name && r.speed_mps == v)
}

fn compare(
    boot: &Bootstrap,
    metric: &'static str,
    a: &ResultRow,
    b: &ResultRow,
) -> Result<Comparison> {
    let (sa, sb) = match metric {
        "overhead" => (&a.trajectories.overhead, &b.trajectories.overhead),
        _ => (&a.trajectories.mean_gain, &b.trajectories.mean_gain),
    };
    let interval = boot
        .paired_difference(sa, sb)
        .with_context(|| format!("{} − {} at {} m/s", a.method, b.method, a.speed_mps))?;
    let value = |r: &ResultRow| match metric {
        "overhead" => r.overhead,
        _ => r.mean_gain,
    };
    Ok(Comparison {
        speed_mps: a.speed_mps,
        a: a.method.clone(),
        b: b.method.clone(),
        metric,
        difference: value(a) - value(b),
        interval,
    })
}

/// The speeds of experiment `exp`, in the order of the rows.
pub(super) fn speeds(rows: &[ResultRow], exp: &str) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for r in rows.iter().filter(|r| r.experiment == exp) {
        if !v.contains(&r.speed_mps) {
            v.push(r.speed_mps);
        }
    }
    v
}

/// At 1 s and each speed, AOBA's tracker against the physics tracker of the higher
/// mean gain; none when the run has no learned tracker.
pub(super) fn tracking(rows: &[ResultRow], boot: &Bootstrap) -> Result<Vec<Comparison>> {
    let mut out = Vec::new();
    for v in speeds(rows, "1s") {
        let Some(a) = find(rows, "1s", AOBA_TRACK, v) else {
            continue;
        };
        let best = PHYSICS_TRACKERS
            .iter()
            .filter_map(|n| find(rows, "1s", n, v))
            .max_by(|x, y| x.mean_gain.total_cmp(&y.mean_gain));
        if let Some(b) = best {
            out.push(compare(boot, "mean gain", a, b)?);
        }
    }
    Ok(out)
}

/// At 4 s and each speed, every realisable switching rule (the triggered ones and
/// the adaptive rule on measured gain) against tracking only and periodic
/// scanning: the gain, and the overhead against periodic.
pub(super) fn switching(rows: &[ResultRow], boot: &Bootstrap) -> Result<Vec<Comparison>> {
    let mut out = Vec::new();
    for v in speeds(rows, "4s") {
        let here: Vec<&ResultRow> = rows
            .iter()
            .filter(|r| r.experiment == "4s" && r.speed_mps == v)
            .collect();
        let named = |suffix: &str| {
            here.iter()
                .copied()
                .find(|r| r.method.ends_with(suffix) && !r.method.contains(','))
        };
        let (Some(track), Some(periodic)) = (named(" track only"), named(" periodic")) else {
            continue;
        };
        let prefix = track.method.trim_end_matches(" track only");
        let rules = here.iter().copied().filter(|r| {
            !r.genie
                && r.method.starts_with(prefix)
                && (r.method.contains("triggered") || r.method.contains("adaptive"))
        });
        for r in rules {
            out.push(compare(boot, "mean gain", r, track)?);
            out.push(compare(boot, "mean gain", r, periodic)?);
            out.push(compare(boot, "overhead", r, periodic)?);
        }
    }
    Ok(out)
}

/// The comparisons as a Markdown table.
pub(super) fn table(c: &[Comparison]) -> String {
    let mut s = String::from(
        "| speed (m/s) | row | compared with | metric | difference [95% CI] | verdict |\n|---|---|---|---|---|---|\n",
    );
    for x in c {
        let verdict = match (x.metric, x.verdict()) {
            ("overhead", Verdict::Better) => "higher overhead".to_string(),
            ("overhead", Verdict::Worse) => "lower overhead".to_string(),
            (_, v) => v.to_string(),
        };
        s += &format!(
            "| {} | {} | {} | {} | {:+.3} [{:+.3}, {:+.3}] | {} |\n",
            x.speed_mps, x.a, x.b, x.metric, x.difference, x.interval.lo, x.interval.hi, verdict
        );
    }
    s
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::kpis::KpiSummary;
    use crate::stats::{RatioSamples, TrajectoryValues};

    /// A row of `n` trajectories whose gains are `gain(i)`.
    pub(crate) fn row(
        exp: &str,
        name: &str,
        v: f64,
        n: usize,
        gain: impl Fn(usize) -> f64,
    ) -> ResultRow {
        let g = RatioSamples {
            num: (0..n).map(&gain).collect(),
            den: vec![1.0; n],
        };
        let ones = RatioSamples {
            num: vec![1.0; n],
            den: vec![1.0; n],
        };
        let zero = Interval { lo: 0.0, hi: 0.0 };
        ResultRow {
            experiment: exp.into(),
            method: name.into(),
            speed_mps: v,
            mean_gain: g.value().unwrap(),
            mean_gain_ci: zero,
            accuracy: 1.0,
            accuracy_ci: zero,
            overhead: 1.0,
            overhead_ci: zero,
            spectral_efficiency: 1.0,
            genie: false,
            kpis: KpiSummary::of(&aoba_protocol::Metrics::default()),
            top_k_accuracy_ci: [zero; aoba_protocol::TOP_K],
            learned: false,
            seeds: 1,
            seed_values: vec![],
            seed_std: 0.0,
            trajectories: TrajectoryValues {
                mean_gain: g,
                accuracy: ones.clone(),
                top_k: std::array::from_fn(|_| ones.clone()),
                overhead: ones,
            },
        }
    }

    #[test]
    fn aoba_meets_the_better_physics_tracker_and_the_verdict_follows_the_interval() {
        let n = 200;
        let noisy = |i: usize| ((i * 7919) % 100) as f64 / 100.0;
        let rows = vec![
            // Better than the EKF by 0.05 on every trajectory.
            row("1s", AOBA_TRACK, 10.0, n, |i| noisy(i) * 0.5 + 0.3),
            row("1s", PHYSICS_TRACKERS[0], 10.0, n, |i| {
                noisy(i) * 0.5 + 0.25
            }),
            row("1s", PHYSICS_TRACKERS[1], 10.0, n, |i| noisy(i) * 0.5),
            // The same as the drift, which beats the EKF here.
            row("1s", AOBA_TRACK, 20.0, n, noisy),
            row("1s", PHYSICS_TRACKERS[0], 20.0, n, |_| 0.1),
            row("1s", PHYSICS_TRACKERS[1], 20.0, n, noisy),
        ];
        let c = tracking(&rows, &Bootstrap::new(1)).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].b, PHYSICS_TRACKERS[0]);
        assert_eq!(c[0].verdict(), Verdict::Better);
        assert!((c[0].difference - 0.05).abs() < 1e-12);
        assert_eq!(c[1].b, PHYSICS_TRACKERS[1]);
        assert_eq!(c[1].verdict(), Verdict::NoSignificantDifference);
        let t = table(&c);
        assert!(
            t.contains("| better |") && t.contains("| no significant difference |"),
            "{t}"
        );
    }

    #[test]
    fn switching_rules_meet_track_only_and_periodic() {
        let n = 50;
        let rows = vec![
            row("4s", "AOBA track only", 5.0, n, |i| (i % 2) as f64 * 0.5),
            row("4s", "AOBA periodic", 5.0, n, |i| {
                (i % 2) as f64 * 0.5 + 0.2
            }),
            row("4s", "AOBA periodic, paper windows", 5.0, n, |_| 0.0),
            row("4s", "AOBA triggered(drop 3 dB, edge)", 5.0, n, |i| {
                (i % 2) as f64 * 0.5 + 0.1
            }),
            row("4s", "AOBA adaptive (measured gain)", 5.0, n, |i| {
                (i % 2) as f64 * 0.5 + 0.2
            }),
        ];
        let c = switching(&rows, &Bootstrap::new(1)).unwrap();
        // Two rules, three comparisons each.
        assert_eq!(c.len(), 6);
        let v: Vec<String> = c.iter().map(|x| x.verdict().to_string()).collect();
        assert_eq!(v[0], "better");
        assert_eq!(v[1], "worse");
        assert_eq!(v[4], "no significant difference");
        assert_eq!(c[2].metric, "overhead");
        assert!(switching(&rows[2..], &Bootstrap::new(1))
            .unwrap()
            .is_empty());
    }
}

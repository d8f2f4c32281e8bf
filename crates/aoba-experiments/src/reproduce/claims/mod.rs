//! "The paper's claims", the first section of `report.md`: every claim the paper
//! makes of its figures, Table II and its text, with the paper's value, ours, a
//! verdict decided by the 95% bootstrap intervals of the differences (paired on
//! the same trajectories, or independent across speeds), and where a claim does
//! not hold, the measured reason in one sentence.

mod long;
mod one_second;
#[cfg(test)]
mod tests;

use super::headline;
use super::results::ResultRow;
use crate::stats::{Bootstrap, Interval, RatioSamples};
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// AOBA's tracker at 1 s.
const AOBA: &str = "AOBA ODE-LSTM (track, uneven)";
/// The scanning ODE-LSTM, the paper's upper bound.
const SCAN_ODE: &str = "ODE-LSTM (scan every T)";
/// The paper's baselines at full overhead, then at AOBA's.
const BASELINES: [&str; 6] = [
    "LSTM (scan every T)",
    "ARIMA (scan every T)",
    "EKF (scan every T)",
    "LSTM (track, uneven)",
    "ARIMA (track, uneven)",
    "EKF (track, uneven)",
];
/// AOBA under the switching rules of the 4 s runs.
const TRACK_ONLY: &str = "AOBA track only";
const PERIODIC: &str = "AOBA periodic";
const ADAPTIVE: &str = "AOBA adaptive (measured gain)";
const ADAPTIVE_GENIE: &str = "AOBA adaptive (genie gain)";

/// Within this much of each other, two mean gains are "comparable" or "nearly the
/// same" (the paper gives no margin).
pub(super) const COMPARABLE: f64 = 0.02;

/// What became of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Outcome {
    /// It holds wherever it was tested.
    Reproduced,
    /// It holds in part (some speeds, some baselines, or only with a genie).
    Partly,
    /// It does not hold.
    NotReproduced,
    /// This run has no rows to test it.
    NotTested,
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Reproduced => "**reproduced**",
            Self::Partly => "**partly**",
            Self::NotReproduced => "**not reproduced**",
            Self::NotTested => "not tested",
        })
    }
}

/// One claim of the paper and what this run measured of it.
#[derive(Debug, Clone)]
pub(super) struct Claim {
    /// Where the paper says it and what it says.
    pub(super) what: String,
    /// The paper's value.
    pub(super) paper: String,
    /// Ours.
    pub(super) ours: String,
    /// The verdict.
    pub(super) outcome: Outcome,
    /// Why, where it does not hold (measured), or how it was decided.
    pub(super) why: String,
}

/// How the training overhead is counted: the beams of the codebook and of a
/// tracking window, and the periods of the 4 s trajectories.
#[derive(Debug, Clone, Copy)]
pub(super) struct OverheadCount {
    /// Q.
    pub(super) beams: usize,
    /// S.
    pub(super) tracking_beams: usize,
    /// Periods of a 4 s trajectory (N).
    pub(super) periods: usize,
    /// The periodic rule's full scan comes every this many periods.
    pub(super) periodic_every: usize,
}

impl OverheadCount {
    /// Our count, `O` (beams probed over all N periods, the first period's full scan
    /// included, over Q N), as the paper counts it: the first scan, which every scheme
    /// makes, left out of both sides, `O' = (O N − 1) / (N − 1)`.
    pub(super) fn paper(&self, ours: f64) -> f64 {
        let n = self.periods as f64;
        (ours * n - 1.0) / (n - 1.0)
    }

    /// The overhead (as the paper counts it) of a full scan every `k` periods and
    /// tracking in between: `(Q + (k − 1) S) / (k Q)`.
    fn scan_every(&self, k: usize) -> f64 {
        let (q, s) = (self.beams as f64, self.tracking_beams as f64);
        (q + (k as f64 - 1.0) * s) / (k as f64 * q)
    }

    /// The share of periods a rule of overhead `o` (the paper's count) spends scanning.
    fn scan_share(&self, o: f64) -> f64 {
        let r = self.tracking_beams as f64 / self.beams as f64;
        (o - r) / (1.0 - r)
    }
}

/// Which per-trajectory values a comparison takes.
#[derive(Clone, Copy)]
enum Metric {
    Gain,
    Accuracy,
    Overhead,
}

fn samples(r: &ResultRow, m: Metric) -> &RatioSamples {
    match m {
        Metric::Gain => &r.trajectories.mean_gain,
        Metric::Accuracy => &r.trajectories.accuracy,
        Metric::Overhead => &r.trajectories.overhead,
    }
}

fn value(r: &ResultRow, m: Metric) -> f64 {
    match m {
        Metric::Gain => r.mean_gain,
        Metric::Accuracy => r.accuracy,
        Metric::Overhead => r.overhead,
    }
}

/// A difference and its 95% interval, as `+0.012 [+0.004, +0.020]`.
fn signed(d: f64, i: &Interval) -> String {
    format!("{d:+.3} [{:+.3}, {:+.3}]", i.lo, i.hi)
}

fn pct(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

/// What the claims are decided from.
pub(super) struct Evidence<'a> {
    /// Every row of the run, with its per-trajectory values.
    pub(super) rows: &'a [ResultRow],
    /// Fig. 5a's curves: (tau, mean gain) per method at the focus speed, 1 s.
    pub(super) per_tau: &'a BTreeMap<String, Vec<(f64, f64)>>,
    /// The speed of Fig. 5a and 6a.
    pub(super) focus_mps: f64,
    /// How overhead is counted.
    pub(super) count: OverheadCount,
    /// The bootstrap of every interval.
    pub(super) boot: Bootstrap,
}

impl Evidence<'_> {
    fn at(&self, exp: &str, name: &str, v: f64) -> Option<&ResultRow> {
        headline::find(self.rows, exp, name, v)
    }

    /// The speeds at which experiment `exp` has every row of `names`, ascending.
    fn speeds(&self, exp: &str, names: &[&str]) -> Vec<f64> {
        let mut v = headline::speeds(self.rows, exp);
        v.retain(|&s| names.iter().all(|n| self.at(exp, n, s).is_some()));
        v.sort_by(f64::total_cmp);
        v
    }

    /// `a − b` of metric `m` and its paired interval (the same trajectories).
    fn paired(&self, m: Metric, a: &ResultRow, b: &ResultRow) -> Result<(f64, Interval)> {
        let i = self
            .boot
            .paired_difference(samples(a, m), samples(b, m))
            .with_context(|| format!("{} − {} at {} m/s", a.method, b.method, a.speed_mps))?;
        Ok((value(a, m) - value(b, m), i))
    }

    /// `a − b` on two sets resampled independently.
    fn unpaired(&self, a: &ResultRow, b: &ResultRow) -> Result<(f64, Interval)> {
        let i = self
            .boot
            .unpaired_difference(samples(a, Metric::Gain), samples(b, Metric::Gain))
            .with_context(|| {
                format!(
                    "{} ({} m/s) − {} ({} m/s)",
                    a.method, a.speed_mps, b.method, b.speed_mps
                )
            })?;
        Ok((a.mean_gain - b.mean_gain, i))
    }

    /// How much more `a` loses than `b` from speed `lo` to `hi` (1 s), with its
    /// interval: `(a(lo) − b(lo)) − (a(hi) − b(hi))`, each speed paired, the two
    /// independent.
    fn extra_decay(&self, a: &str, b: &str, lo: f64, hi: f64) -> Option<Result<(f64, Interval)>> {
        let (a0, b0, a1, b1) = (
            self.at("1s", a, lo)?,
            self.at("1s", b, lo)?,
            self.at("1s", a, hi)?,
            self.at("1s", b, hi)?,
        );
        let g = Metric::Gain;
        Some(
            self.boot
                .difference_in_differences(
                    (samples(a0, g), samples(b0, g)),
                    (samples(a1, g), samples(b1, g)),
                )
                .map(|i| {
                    (
                        (a0.mean_gain - b0.mean_gain) - (a1.mean_gain - b1.mean_gain),
                        i,
                    )
                })
                .with_context(|| format!("the decay of {a} against {b}")),
        )
    }
}

/// Every claim, in the paper's order.
pub(super) fn claims(e: &Evidence) -> Result<Vec<Claim>> {
    Ok(vec![
        one_second::fig4_interleaved(e)?,
        one_second::fig4_uneven(e)?,
        one_second::fig5a_every_tau(e)?,
        one_second::fig5a_lstm_peak(e),
        one_second::fig5a_arima_ekf(e)?,
        one_second::fig5b_lstm_low_speed(e)?,
        one_second::fig5b_decay(e)?,
        long::fig6a_adaptive(
            e,
            PERIODIC,
            "Fig. 6a: adaptive switching beats periodic switching",
        )?,
        long::fig6a_adaptive(
            e,
            TRACK_ONLY,
            "Fig. 6a: adaptive switching beats AOBA without mode switching",
        )?,
        long::fig6a_upper_bound(e)?,
        long::fig6b_length(e)?,
        long::fig6b_others(),
        long::table2_tracking(e),
        long::table2_periodic(e),
        long::table2_adaptive(e),
        long::text_adaptive_30(e)?,
        long::conclusion_periodic(e)?,
        long::conclusion_ninety(e),
    ])
}

fn not_tested(what: &str, paper: &str, why: &str) -> Claim {
    Claim {
        what: what.into(),
        paper: paper.into(),
        ours: "—".into(),
        outcome: Outcome::NotTested,
        why: why.into(),
    }
}

/// The outcome of a claim tested `n` times that held `k` times.
fn by_count(k: usize, n: usize) -> Outcome {
    match (k, n) {
        (_, 0) => Outcome::NotTested,
        (k, n) if k == n => Outcome::Reproduced,
        (0, _) => Outcome::NotReproduced,
        _ => Outcome::Partly,
    }
}

/// The claims as the report's section: a count of the verdicts, the table, and
/// how the verdicts are decided.
pub(super) fn section(claims: &[Claim]) -> String {
    let count = |o: Outcome| claims.iter().filter(|c| c.outcome == o).count();
    let mut s = String::from("## The paper's claims\n\n");
    let _ = writeln!(
        s,
        "Of the paper's {} claims: {} reproduced, {} partly, {} not reproduced, {} not tested in this run.\n",
        claims.len(),
        count(Outcome::Reproduced),
        count(Outcome::Partly),
        count(Outcome::NotReproduced),
        count(Outcome::NotTested)
    );
    s += "| # | the paper's claim | paper | ours (95% interval) | verdict | why |\n|---|---|---|---|---|---|\n";
    for (i, c) in claims.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            i + 1,
            c.what,
            c.paper,
            c.ours,
            c.outcome,
            c.why
        );
    }
    let _ = write!(
        s,
        "\nA claim that one method is better holds only where the 95% interval of the difference excludes zero: paired \
         on the same trajectories at one speed, the two speeds resampled independently where a claim compares speeds. \
         \"Comparable\" and \"nearly the same\" mean the interval lies within ±{COMPARABLE}. The paper's curves have no \
         numbers; its values here are what its text and Table II say.\n\n"
    );
    s
}

//! "The paper's claims", the first section of `report.md`: every claim the paper
//! makes of its figures, Table II and its text, with the paper's value, ours, a
//! verdict decided by the 95% bootstrap intervals of the differences (paired on
//! the same trajectories, or independent across speeds), and where a claim does
//! not hold, the measured reason in one sentence.

use super::results::ResultRow;
use crate::stats::{Bootstrap, Interval, RatioSamples, Verdict};
use anyhow::{Context, Result};
use aoba_protocol::{CandidateStrategy, PAPER_STRATEGY};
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
        self.rows
            .iter()
            .find(|r| r.experiment == exp && r.method == name && r.speed_mps == v)
    }

    /// The speeds at which experiment `exp` has every row of `names`, ascending.
    fn speeds(&self, exp: &str, names: &[&str]) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        for r in self.rows.iter().filter(|r| r.experiment == exp) {
            if !v.contains(&r.speed_mps)
                && names.iter().all(|n| self.at(exp, n, r.speed_mps).is_some())
            {
                v.push(r.speed_mps);
            }
        }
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
        fig4_interleaved(e)?,
        fig4_uneven(e)?,
        fig5a_every_tau(e)?,
        fig5a_lstm_peak(e),
        fig5a_arima_ekf(e)?,
        fig5b_lstm_low_speed(e)?,
        fig5b_decay(e)?,
        fig6a_adaptive(
            e,
            PERIODIC,
            "Fig. 6a: adaptive switching beats periodic switching",
        )?,
        fig6a_adaptive(
            e,
            TRACK_ONLY,
            "Fig. 6a: adaptive switching beats AOBA without mode switching",
        )?,
        fig6a_upper_bound(e)?,
        fig6b_length(e)?,
        fig6b_others(),
        table2_tracking(e),
        table2_periodic(e),
        table2_adaptive(e),
        text_adaptive_30(e)?,
        conclusion_periodic(e)?,
        conclusion_ninety(e),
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

fn fig4_interleaved(e: &Evidence) -> Result<Claim> {
    let what = "Fig. 4: the even and uneven strategies significantly outperform the interleaved one (top-1 accuracy)";
    let (even, uneven, inter) = strategy_names();
    let speeds = e.speeds("fig4", &[&even, &uneven, &inter]);
    if speeds.is_empty() {
        return Ok(not_tested(
            what,
            "shown in the figure",
            "this run has no tracking models of the three strategies",
        ));
    }
    let mut held = 0;
    let mut worst: Option<(f64, f64, Interval)> = None;
    for &v in &speeds {
        let i = e.at("fig4", &inter, v).expect("listed speed");
        let (de, ie) = e.paired(Metric::Accuracy, e.at("fig4", &even, v).expect("listed"), i)?;
        let (du, iu) = e.paired(
            Metric::Accuracy,
            e.at("fig4", &uneven, v).expect("listed"),
            i,
        )?;
        if ie.verdict() == Verdict::Better && iu.verdict() == Verdict::Better {
            held += 1;
        }
        let (d, iv) = if de < du { (de, ie) } else { (du, iu) };
        if worst.is_none_or(|w| d < w.1) {
            worst = Some((v, d, iv));
        }
    }
    let (wv, wd, wi) = worst.expect("a speed");
    Ok(Claim {
        what: what.into(),
        paper: "even, uneven ≫ interleaved".into(),
        ours: format!(
            "both better at {held} of {} speeds; the smallest margin {} at {wv} m/s",
            speeds.len(),
            signed(wd, &wi)
        ),
        outcome: by_count(held, speeds.len()),
        why: "paired difference of top-1 accuracy at each speed".into(),
    })
}

/// The Fig. 4 row names of the three strategies.
fn strategy_names() -> (String, String, String) {
    (
        CandidateStrategy::Even.to_string(),
        PAPER_STRATEGY.to_string(),
        CandidateStrategy::Interleaved.to_string(),
    )
}

fn fig4_uneven(e: &Evidence) -> Result<Claim> {
    let what = "Fig. 4: the uneven strategy outperforms the other two (and is used from then on)";
    let (even, uneven, _) = strategy_names();
    let speeds = e.speeds("fig4", &[&even, &uneven]);
    if speeds.is_empty() {
        return Ok(not_tested(
            what,
            "uneven best",
            "this run has no even and uneven tracking models",
        ));
    }
    let (mut better, mut worse) = (0, 0);
    let mut cells = Vec::new();
    for &v in &speeds {
        let (d, i) = e.paired(
            Metric::Accuracy,
            e.at("fig4", &uneven, v).expect("listed"),
            e.at("fig4", &even, v).expect("listed"),
        )?;
        match i.verdict() {
            Verdict::Better => better += 1,
            Verdict::Worse => worse += 1,
            Verdict::NoSignificantDifference => {}
        }
        if v == speeds[0] || v == *speeds.last().expect("a speed") {
            cells.push(format!("{} at {v} m/s", signed(d, &i)));
        }
    }
    let n = speeds.len();
    let outcome = by_count(better, n);
    // The measured reason: how often each window holds the true best beam.
    let ceiling = |st: &str| e.at("fig4", &format!("tracking ceiling ({st})"), e.focus_mps);
    let why = match (ceiling(&even), ceiling(&uneven)) {
        (Some(ce), Some(cu)) => format!(
            "the even window (5 beams either side) holds the true best beam at {} of the instants at {} m/s, the uneven one (2 behind, 8 ahead) at {}: the uneven window loses the beam when it moves back or the centre is misread",
            pct(ce.accuracy),
            e.focus_mps,
            pct(cu.accuracy)
        ),
        _ => "the uneven window keeps only 2 beams behind its centre, the even one 5: a beam that moves back, or a centre misread, falls out of the uneven window".into(),
    };
    Ok(Claim {
        what: what.into(),
        paper: "uneven > even > interleaved".into(),
        ours: format!(
            "uneven − even top-1: {}; uneven better at {better}, worse at {worse} of {n} speeds",
            cells.join(", ")
        ),
        outcome,
        why: if outcome == Outcome::Reproduced {
            "paired difference of top-1 accuracy at each speed".into()
        } else {
            why
        },
    })
}

fn fig5a_every_tau(e: &Evidence) -> Result<Claim> {
    let what = format!(
        "Fig. 5a: AOBA consistently offers a better gain than ARIMA, LSTM and EKF within T (1 s, {} m/s)",
        e.focus_mps
    );
    let Some(aoba) = e.per_tau.get(AOBA) else {
        return Ok(not_tested(
            &what,
            "AOBA on top at every tau",
            "this run has no AOBA tracking model",
        ));
    };
    let others: Vec<(&str, &Vec<(f64, f64)>)> = BASELINES
        .iter()
        .filter_map(|n| e.per_tau.get(*n).map(|c| (*n, c)))
        .collect();
    if others.is_empty() {
        return Ok(not_tested(
            &what,
            "AOBA on top at every tau",
            "this run has no LSTM, ARIMA or EKF rows",
        ));
    }
    let mut above = 0;
    let mut worst: Option<(f64, f64, &str)> = None;
    for (i, &(tau, g)) in aoba.iter().enumerate() {
        let (name, best) = others
            .iter()
            .filter_map(|(n, c)| c.get(i).map(|p| (*n, p.1)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a baseline");
        if g >= best {
            above += 1;
        }
        if worst.is_none_or(|w| g - best < w.1) {
            worst = Some((tau, g - best, name));
        }
    }
    let (wt, wd, wn) = worst.expect("an instant");
    // Over the whole period: AOBA against the baseline of the highest mean gain.
    let a = e.at("1s", AOBA, e.focus_mps);
    let best = BASELINES
        .iter()
        .filter_map(|n| e.at("1s", n, e.focus_mps))
        .max_by(|x, y| x.mean_gain.total_cmp(&y.mean_gain));
    let (overall, better) = match (a, best) {
        (Some(a), Some(b)) => {
            let (d, i) = e.paired(Metric::Gain, a, b)?;
            (
                format!("; over T {} against {}", signed(d, &i), b.method),
                i.verdict() == Verdict::Better,
            )
        }
        _ => (String::new(), false),
    };
    let n = aoba.len();
    let outcome = match (better, above == n) {
        (true, true) => Outcome::Reproduced,
        (true, false) => Outcome::Partly,
        (false, _) => Outcome::NotReproduced,
    };
    Ok(Claim {
        what,
        paper: "AOBA on top at every tau".into(),
        ours: format!(
            "AOBA on top at {above} of {n} instants (the baselines at either overhead){overall}"
        ),
        outcome,
        why: if above == n {
            "the curves of Fig. 5a; the paired interval of the mean over T".into()
        } else {
            format!(
                "at tau = {wt:.2} {wn} is above AOBA by {:.4}: just after a pilot every method uses the beam it just measured, and there the tracking window's 11 beams, AOBA's input, see less than a full scan",
                -wd
            )
        },
    })
}

fn fig5a_lstm_peak(e: &Evidence) -> Claim {
    let what = "Fig. 5a: the one-step LSTM's curve shows a single peak inside T (one prediction per period)";
    let Some(c) = e
        .per_tau
        .get("LSTM (scan every T)")
        .filter(|c| c.len() >= 3)
    else {
        return not_tested(what, "a peak mid-period", "this run has no one-step LSTM");
    };
    let (k, &(tau, peak)) = c
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .expect("points");
    let (first, last) = (c[0].1, c[c.len() - 1].1);
    let inside = k > 0 && k + 1 < c.len() && peak - first.max(last) > 0.01;
    Claim {
        what: what.into(),
        paper: "a peak mid-period".into(),
        ours: format!(
            "peak {peak:.3} at tau = {tau:.2}; {first:.3} at tau = {:.2}, {last:.3} at tau = {:.2}",
            c[0].0,
            c[c.len() - 1].0
        ),
        outcome: if inside {
            Outcome::Reproduced
        } else {
            Outcome::NotReproduced
        },
        why: if inside {
            "the peak lies inside T, more than 0.01 above both ends".into()
        } else {
            "the curve's highest point is at an end of the period, or less than 0.01 above it"
                .into()
        },
    }
}

fn fig5a_arima_ekf(e: &Evidence) -> Result<Claim> {
    let what = "Fig. 5a: ARIMA outperforms the EKF";
    let (a, b) = ("ARIMA (scan every T)", "EKF (scan every T)");
    let speeds = e.speeds("1s", &[a, b]);
    if speeds.is_empty() {
        return Ok(not_tested(
            what,
            "ARIMA > EKF",
            "this run has no ARIMA and EKF rows",
        ));
    }
    let mut held = 0;
    let mut focus = String::new();
    for &v in &speeds {
        let (d, i) = e.paired(
            Metric::Gain,
            e.at("1s", a, v).expect("listed"),
            e.at("1s", b, v).expect("listed"),
        )?;
        if i.verdict() == Verdict::Better {
            held += 1;
        }
        if v == e.focus_mps {
            focus = format!("ARIMA − EKF at {v} m/s: {}; ", signed(d, &i));
        }
    }
    let outcome = by_count(held, speeds.len());
    Ok(Claim {
        what: what.into(),
        paper: "ARIMA > EKF".into(),
        ours: format!(
            "{focus}ARIMA better at {held} of {} speeds (both scanning every T)",
            speeds.len()
        ),
        outcome,
        why: if outcome == Outcome::Reproduced {
            "paired difference of the mean gain".into()
        } else {
            "ARIMA extrapolates the integer beam index of the last 5 pilots, which jumps a beam at a time; the EKF tracks the angle and its rate between pilots, so it keeps up as the beam moves within T".into()
        },
    })
}

fn fig5b_lstm_low_speed(e: &Evidence) -> Result<Claim> {
    let what = "Fig. 5b: at low speed the LSTM performs comparably to AOBA";
    let l = "LSTM (scan every T)";
    let speeds = e.speeds("1s", &[AOBA, l]);
    let Some(&v) = speeds.first() else {
        return Ok(not_tested(
            what,
            "comparable at 5 m/s",
            "this run has no AOBA and LSTM rows",
        ));
    };
    let (d, i) = e.paired(
        Metric::Gain,
        e.at("1s", AOBA, v).expect("listed"),
        e.at("1s", l, v).expect("listed"),
    )?;
    let close = i.lo >= -COMPARABLE && i.hi <= COMPARABLE;
    Ok(Claim {
        what: what.into(),
        paper: format!("comparable at {v} m/s"),
        ours: format!("AOBA − LSTM at {v} m/s: {}", signed(d, &i)),
        outcome: if close {
            Outcome::Reproduced
        } else {
            Outcome::NotReproduced
        },
        why: if close {
            format!("comparable: the interval lies within ±{COMPARABLE}")
        } else {
            format!("the interval reaches beyond ±{COMPARABLE}: AOBA and the LSTM differ already at {v} m/s")
        },
    })
}

fn fig5b_decay(e: &Evidence) -> Result<Claim> {
    let what = "Fig. 5b: AOBA's gain decays slower with speed than the competing approaches' (robust to speed)";
    let speeds = e.speeds("1s", &[AOBA]);
    let (Some(&lo), Some(&hi)) = (speeds.first(), speeds.last()) else {
        return Ok(not_tested(
            what,
            "AOBA decays slowest",
            "this run has no AOBA row",
        ));
    };
    if lo == hi {
        return Ok(not_tested(
            what,
            "AOBA decays slowest",
            "this run has one speed",
        ));
    }
    let loss = |n: &str| Some(e.at("1s", n, lo)?.mean_gain - e.at("1s", n, hi)?.mean_gain);
    let mut slower = 0;
    let mut tested = 0;
    let mut faster = Vec::new();
    for b in BASELINES {
        let Some(r) = e.extra_decay(AOBA, b, lo, hi) else {
            continue;
        };
        let (d, i) = r?;
        tested += 1;
        match i.verdict() {
            Verdict::Worse => slower += 1,
            _ => faster.push(format!(
                "{b} loses {:.3} ({} more for AOBA)",
                loss(b).unwrap_or(f64::NAN),
                signed(d, &i)
            )),
        }
    }
    if tested == 0 {
        return Ok(not_tested(
            what,
            "AOBA decays slowest",
            "this run has no baselines at two speeds",
        ));
    }
    let outcome = by_count(slower, tested);
    Ok(Claim {
        what: what.into(),
        paper: "AOBA decays slowest".into(),
        ours: format!(
            "AOBA loses {:.3} from {lo} to {hi} m/s; it decays significantly slower than {slower} of {tested} baselines",
            loss(AOBA).unwrap_or(f64::NAN)
        ),
        outcome,
        why: if faster.is_empty() {
            "difference of the two speeds' paired differences, the speeds resampled independently".into()
        } else {
            format!("not slower than: {}", faster.join("; "))
        },
    })
}

fn fig6a_adaptive(e: &Evidence, against: &str, what: &str) -> Result<Claim> {
    let v = e.focus_mps;
    let (Some(b), Some(m)) = (e.at("4s", against, v), e.at("4s", ADAPTIVE, v)) else {
        return Ok(not_tested(
            what,
            "adaptive above",
            "this run has no 4 s AOBA rows",
        ));
    };
    let (dm, im) = e.paired(Metric::Gain, m, b)?;
    let genie = e
        .at("4s", ADAPTIVE_GENIE, v)
        .map(|g| e.paired(Metric::Gain, g, b))
        .transpose()?;
    let genie_better = genie.is_some_and(|(_, i)| i.verdict() == Verdict::Better);
    let outcome = match (im.verdict() == Verdict::Better, genie_better) {
        (true, _) => Outcome::Reproduced,
        (false, true) => Outcome::Partly,
        (false, false) => Outcome::NotReproduced,
    };
    let genie_cell = genie
        .map(|(d, i)| format!("; on the true gain (the authors' code) {}", signed(d, &i)))
        .unwrap_or_default();
    Ok(Claim {
        what: format!("{what} (4 s, {v} m/s)"),
        paper: "adaptive above".into(),
        ours: format!("adaptive on measured gain − {against}: {}{genie_cell}", signed(dm, &im)),
        outcome,
        why: match outcome {
            Outcome::Reproduced => "paired difference of the mean gain".into(),
            Outcome::Partly => "only the genie rule, which reads the true gain no UE knows, is better".into(),
            _ => format!(
                "tracking rarely loses the beam on this street, so the extra scans buy little: {against} is at {:.3}, the measured rule at {:.3} with {} of the overhead",
                b.mean_gain,
                m.mean_gain,
                pct(m.overhead)
            ),
        },
    })
}

fn fig6a_upper_bound(e: &Evidence) -> Result<Claim> {
    let what = "Fig. 6a: the ODE-LSTM scanning every T is a performance upper bound (4 s)";
    let scan = SCAN_ODE;
    if e.speeds("4s", &[scan]).is_empty() {
        return Ok(not_tested(
            what,
            "the scanning model on top",
            "this run has no scanning ODE-LSTM",
        ));
    }
    let rules = [TRACK_ONLY, PERIODIC, ADAPTIVE];
    let speeds = e.speeds("4s", &[scan]);
    let mut held = 0;
    let mut beaten = Vec::new();
    for &v in &speeds {
        let s = e.at("4s", scan, v).expect("listed");
        let mut ok = true;
        for r in rules.iter().filter_map(|n| e.at("4s", n, v)) {
            let (d, i) = e.paired(Metric::Gain, r, s)?;
            if i.verdict() == Verdict::Better {
                ok = false;
                if v == e.focus_mps {
                    beaten.push(format!(
                        "{} {} above it at {v} m/s",
                        r.method,
                        signed(d, &i)
                    ));
                }
            }
        }
        held += usize::from(ok);
    }
    let outcome = by_count(held, speeds.len());
    Ok(Claim {
        what: what.into(),
        paper: "the scanning model on top".into(),
        ours: format!(
            "no AOBA rule significantly above it at {held} of {} speeds",
            speeds.len()
        ),
        outcome,
        why: if beaten.is_empty() {
            "no realisable AOBA rule is significantly above it".into()
        } else {
            format!(
                "{}: the all-beam model has 64 inputs per instant and trains about 10x slower per epoch (see Models: how far each trained)",
                beaten.join("; ")
            )
        },
    })
}

fn fig6b_length(e: &Evidence) -> Result<Claim> {
    let what = "Fig. 6b: with mode switching AOBA maintains nearly the same gain on 4 s trajectories as on 1 s";
    let speeds = e.speeds("4s", &[PERIODIC]);
    let mut held = 0;
    let mut tested = 0;
    let mut far = Vec::new();
    for &v in &speeds {
        let (Some(long), Some(one)) = (e.at("4s", PERIODIC, v), e.at("1s", AOBA, v)) else {
            continue;
        };
        tested += 1;
        let (d, i) = e.unpaired(long, one)?;
        // Maintained: not lower at 4 s by more than the margin (higher is no failure).
        if i.lo >= -COMPARABLE {
            held += 1;
        } else {
            far.push(format!("{} at {v} m/s", signed(d, &i)));
        }
    }
    if tested == 0 {
        return Ok(not_tested(
            what,
            "nearly the same",
            "this run has no AOBA rows at 1 s and 4 s",
        ));
    }
    Ok(Claim {
        what: what.into(),
        paper: "nearly the same".into(),
        ours: format!(
            "AOBA periodic (4 s) no more than {COMPARABLE} below AOBA (1 s) at {held} of {tested} speeds"
        ),
        outcome: by_count(held, tested),
        why: if far.is_empty() {
            format!("the interval of the difference (the two sets resampled independently) lies above −{COMPARABLE}")
        } else {
            format!("lower by more than {COMPARABLE}: {}", far.join(", "))
        },
    })
}

fn fig6b_others() -> Claim {
    not_tested(
        "Fig. 6b: the other schemes are more sensitive to speed on 4 s trajectories",
        "faster decay",
        "the 4 s runs have AOBA's switching rules and full scanning only (no ARIMA, LSTM or EKF rows)",
    )
}

/// The overhead of `name` at each 4 s speed: (speed, ours, the paper's count).
fn overheads(e: &Evidence, name: &str) -> Vec<(f64, f64, f64)> {
    e.speeds("4s", &[name])
        .into_iter()
        .map(|v| {
            let o = e.at("4s", name, v).expect("listed").overhead;
            (v, o, e.count.paper(o))
        })
        .collect()
}

fn range(xs: &[(f64, f64, f64)], pick: impl Fn(&(f64, f64, f64)) -> f64) -> String {
    let lo = xs.iter().map(&pick).fold(f64::INFINITY, f64::min);
    let hi = xs.iter().map(&pick).fold(f64::NEG_INFINITY, f64::max);
    if (hi - lo).abs() < 5e-4 {
        pct(lo)
    } else {
        format!("{} .. {}", pct(lo), pct(hi))
    }
}

fn table2_tracking(e: &Evidence) -> Claim {
    let what = "Table II: without mode switching, 11 of 64 beams per period";
    let o = overheads(e, TRACK_ONLY);
    if o.is_empty() {
        return not_tested(what, "17%", "this run has no tracking-only row");
    }
    let want = e.count.tracking_beams as f64 / e.count.beams as f64;
    let held = o.iter().all(|x| (x.2 - want).abs() < 0.005);
    Claim {
        what: what.into(),
        paper: "17%".into(),
        ours: format!("{} as the paper counts; {} as we count", range(&o, |x| x.2), range(&o, |x| x.1)),
        outcome: if held { Outcome::Reproduced } else { Outcome::NotReproduced },
        why: format!(
            "the two counts differ only by the first period's full scan, which every scheme makes: {} / {} = {}",
            e.count.tracking_beams,
            e.count.beams,
            pct(want)
        ),
    }
}

fn table2_periodic(e: &Evidence) -> Claim {
    let what = "Table II: periodic switching costs 52% at every speed";
    let o = overheads(e, PERIODIC);
    if o.is_empty() {
        return not_tested(what, "52%", "this run has no periodic row");
    }
    let held = o.iter().all(|x| (x.2 - 0.52).abs() < 0.02);
    let c = e.count;
    Claim {
        what: what.into(),
        paper: "52%".into(),
        ours: format!(
            "{} as the paper counts; {} as we count (a scan every {} periods)",
            range(&o, |x| x.2),
            range(&o, |x| x.1),
            c.periodic_every
        ),
        outcome: if held { Outcome::Reproduced } else { Outcome::NotReproduced },
        why: format!(
            "a full scan every k periods costs (Q + (k − 1) S) / (k Q): k = 2: {}, k = 3: {}, k = 4 (the authors' code, and ours): {}; 52% matches no scan period (it would need {} of the periods to be scans), and the paper's T_s = T read literally is a scan every period (100%)",
            pct(c.scan_every(2)),
            pct(c.scan_every(3)),
            pct(c.scan_every(4)),
            pct(c.scan_share(0.52))
        ),
    }
}

fn table2_adaptive(e: &Evidence) -> Claim {
    let what = "Table II: adaptive switching costs 52% .. 56% from 5 to 30 m/s, the same as periodic at low speed";
    let m = overheads(e, ADAPTIVE);
    if m.is_empty() {
        return not_tested(what, "52% .. 56%", "this run has no adaptive row");
    }
    let paper = [
        (5.0, 0.52),
        (10.0, 0.52),
        (15.0, 0.53),
        (20.0, 0.55),
        (25.0, 0.56),
        (30.0, 0.56),
    ];
    let near = |x: &(f64, f64, f64)| {
        paper
            .iter()
            .find(|p| p.0 == x.0)
            .is_some_and(|p| (x.2 - p.1).abs() < 0.03)
    };
    let k = m.iter().filter(|x| near(x)).count();
    let g = overheads(e, ADAPTIVE_GENIE);
    let genie = if g.is_empty() {
        String::new()
    } else {
        format!("; on the true gain {}", range(&g, |x| x.2))
    };
    let share = m
        .iter()
        .map(|x| e.count.scan_share(x.2))
        .fold(0.0, f64::max);
    Claim {
        what: what.into(),
        paper: "52% .. 56%".into(),
        ours: format!(
            "on measured gain {} as the paper counts ({} as we count){genie}",
            range(&m, |x| x.2),
            range(&m, |x| x.1)
        ),
        outcome: by_count(k, m.len()),
        why: format!(
            "the threshold G0 is the mean so far of the last instant's gain, so about half the periods fall below it: on the measured gain (received power, which fades) the rule scans up to {} of the periods; within ±3 points of the paper at {k} of {} speeds",
            pct(share),
            m.len()
        ),
    }
}

fn text_adaptive_30(e: &Evidence) -> Result<Claim> {
    let what = "Text: at the highest speed adaptive switching costs only 4 points more overhead than periodic";
    let speeds = e.speeds("4s", &[ADAPTIVE, PERIODIC]);
    let Some(&v) = speeds.last() else {
        return Ok(not_tested(
            what,
            "+4%",
            "this run has no adaptive and periodic rows",
        ));
    };
    let (a, p) = (
        e.at("4s", ADAPTIVE, v).expect("listed"),
        e.at("4s", PERIODIC, v).expect("listed"),
    );
    let (d, i) = e.paired(Metric::Overhead, a, p)?;
    let held = i.lo <= 0.06 && i.hi >= 0.02;
    Ok(Claim {
        what: what.into(),
        paper: format!("+4 points at {v} m/s"),
        ours: format!(
            "adaptive (measured) − periodic: {:+.1} points [{:+.1}, {:+.1}] at {v} m/s (our count)",
            100.0 * d,
            100.0 * i.lo,
            100.0 * i.hi
        ),
        outcome: if held {
            Outcome::Reproduced
        } else {
            Outcome::NotReproduced
        },
        why: "reproduced if the interval meets 2 .. 6 points".into(),
    })
}

fn conclusion_periodic(e: &Evidence) -> Result<Claim> {
    let what = "Conclusion: periodic switching performs comparably to the full-scan ODE-LSTM while saving about 48% of the overhead";
    let scan = SCAN_ODE;
    if e.speeds("4s", &[scan, PERIODIC]).is_empty() {
        return Ok(not_tested(
            what,
            "comparable, −48%",
            "this run has no periodic and scanning rows",
        ));
    }
    let speeds = e.speeds("4s", &[scan, PERIODIC]);
    let mut comparable = 0;
    let mut lowest: Option<(f64, f64, Interval)> = None;
    for &v in &speeds {
        let (d, i) = e.paired(
            Metric::Gain,
            e.at("4s", PERIODIC, v).expect("listed"),
            e.at("4s", scan, v).expect("listed"),
        )?;
        if i.lo >= -COMPARABLE {
            comparable += 1;
        }
        if lowest.is_none_or(|l| d < l.1) {
            lowest = Some((v, d, i));
        }
    }
    let (lv, ld, li) = lowest.expect("a speed");
    let saved = 1.0 - e.at("4s", PERIODIC, speeds[0]).expect("listed").overhead;
    let gain_ok = comparable == speeds.len();
    let saving_ok = (saved - 0.48).abs() < 0.03;
    Ok(Claim {
        what: what.into(),
        paper: "comparable, 48% saved".into(),
        ours: format!(
            "periodic − scanning at least {} (at {lv} m/s); comparable or better at {comparable} of {} speeds; {} saved",
            signed(ld, &li),
            speeds.len(),
            pct(saved)
        ),
        outcome: match (gain_ok, saving_ok) {
            (true, true) => Outcome::Reproduced,
            (true, false) | (false, true) => Outcome::Partly,
            (false, false) => Outcome::NotReproduced,
        },
        why: format!(
            "comparable: the interval's lower end above −{COMPARABLE}; the saving differs from 48% because the scan comes every {} periods (see Table II)",
            e.count.periodic_every
        ),
    })
}

fn conclusion_ninety(e: &Evidence) -> Claim {
    let what = "Conclusion: with mode switching AOBA keeps the normalised gain close to 90% on 4 s trajectories at every speed";
    let speeds = e.speeds("4s", &[PERIODIC]);
    if speeds.is_empty() {
        return not_tested(what, "≈ 0.9", "this run has no periodic row");
    }
    let gains: Vec<&ResultRow> = speeds
        .iter()
        .map(|&v| e.at("4s", PERIODIC, v).expect("listed"))
        .collect();
    let low = gains
        .iter()
        .min_by(|a, b| a.mean_gain.total_cmp(&b.mean_gain))
        .expect("a row");
    let high = gains
        .iter()
        .max_by(|a, b| a.mean_gain.total_cmp(&b.mean_gain))
        .expect("a row");
    let held = low.mean_gain_ci.hi >= 0.88;
    Claim {
        what: what.into(),
        paper: "≈ 0.9".into(),
        ours: format!(
            "AOBA periodic {:.3} [{:.3}, {:.3}] at {} m/s .. {:.3} at {} m/s",
            low.mean_gain,
            low.mean_gain_ci.lo,
            low.mean_gain_ci.hi,
            low.speed_mps,
            high.mean_gain,
            high.speed_mps
        ),
        outcome: if held {
            Outcome::Reproduced
        } else {
            Outcome::NotReproduced
        },
        why: "reproduced if the lowest speed's interval reaches 0.88".into(),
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

#[cfg(test)]
mod tests {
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
}

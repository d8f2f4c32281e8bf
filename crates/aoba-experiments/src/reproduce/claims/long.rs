//! The claims of the 4 s runs and of the text: Fig. 6a and 6b (mode switching),
//! Table II (overhead, both counts), the text's +4 points and the conclusion.

use super::super::lineup::TRACKING_CEILING;
use super::super::results::ResultRow;
use super::{by_count, not_tested, pct, signed, Claim, Evidence, Metric, Outcome};
use super::{ADAPTIVE, ADAPTIVE_GENIE, AOBA, COMPARABLE, PERIODIC, SCAN_ODE, TRACK_ONLY};
use crate::stats::{Interval, Verdict};
use anyhow::Result;

pub(super) fn fig6a_adaptive(e: &Evidence, against: &str, what: &str) -> Result<Claim> {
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
        ours: format!(
            "adaptive on measured gain − {against}: {}{genie_cell}",
            signed(dm, &im)
        ),
        outcome,
        why: match outcome {
            Outcome::Reproduced => "paired difference of the mean gain".into(),
            Outcome::Partly => {
                "only the genie rule, which reads the true gain no UE knows, is better".into()
            }
            _ => {
                let held = e
                    .at("1s", TRACKING_CEILING, v)
                    .map(|c| {
                        format!(
                            "the measured windows hold the best beam nearly always (the tracking ceiling is {:.3} at 1 s), so ",
                            c.mean_gain
                        )
                    })
                    .unwrap_or_default();
                format!(
                    "{held}the extra scans buy little: {against} is at {:.3}, the measured rule at {:.3} with {} of the overhead",
                    b.mean_gain,
                    m.mean_gain,
                    pct(m.overhead)
                )
            }
        },
    })
}

pub(super) fn fig6a_upper_bound(e: &Evidence) -> Result<Claim> {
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
            let one_s = match (
                e.at("1s", SCAN_ODE, e.focus_mps),
                e.at("1s", AOBA, e.focus_mps),
            ) {
                (Some(s), Some(a)) => {
                    let (d, i) = e.paired(Metric::Gain, s, a)?;
                    format!("; at 1 s it is {} against AOBA", signed(d, &i))
                }
                _ => String::new(),
            };
            format!(
                "{}{one_s}: on the same training trajectories the all-beam model, with the whole codebook as input, predicts less well than the tracker (see Models for each one's epochs and validation accuracy)",
                beaten.join("; ")
            )
        },
    })
}

pub(super) fn fig6b_length(e: &Evidence) -> Result<Claim> {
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

pub(super) fn fig6b_others() -> Claim {
    not_tested(
        "Fig. 6b: the other schemes are more sensitive to speed on 4 s trajectories",
        "faster decay",
        "the 4 s runs have AOBA's switching rules and full scanning only (no ARIMA, LSTM or EKF rows)",
    )
}

/// The overhead of `name` at each 4 s speed: (speed, ours, the paper's count).
pub(super) fn overheads(e: &Evidence, name: &str) -> Vec<(f64, f64, f64)> {
    e.speeds("4s", &[name])
        .into_iter()
        .map(|v| {
            let o = e.at("4s", name, v).expect("listed").overhead;
            (v, o, e.count.paper(o))
        })
        .collect()
}

pub(super) fn range(xs: &[(f64, f64, f64)], pick: impl Fn(&(f64, f64, f64)) -> f64) -> String {
    let lo = xs.iter().map(&pick).fold(f64::INFINITY, f64::min);
    let hi = xs.iter().map(&pick).fold(f64::NEG_INFINITY, f64::max);
    if (hi - lo).abs() < 5e-4 {
        pct(lo)
    } else {
        format!("{} .. {}", pct(lo), pct(hi))
    }
}

pub(super) fn table2_tracking(e: &Evidence) -> Claim {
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

pub(super) fn table2_periodic(e: &Evidence) -> Claim {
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

pub(super) fn table2_adaptive(e: &Evidence) -> Claim {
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

pub(super) fn text_adaptive_30(e: &Evidence) -> Result<Claim> {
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

pub(super) fn conclusion_periodic(e: &Evidence) -> Result<Claim> {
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

pub(super) fn conclusion_ninety(e: &Evidence) -> Claim {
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

//! The claims of the 1 s experiment: Fig. 4 (candidate strategies), Fig. 5a (gain
//! within T) and Fig. 5b (gain against speed).

use super::{by_count, not_tested, pct, signed, Claim, Evidence, Metric, Outcome};
use super::{AOBA, BASELINES, COMPARABLE};
use crate::stats::{Interval, Verdict};
use anyhow::Result;
use aoba_protocol::{CandidateStrategy, PAPER_STRATEGY};

pub(super) fn fig4_interleaved(e: &Evidence) -> Result<Claim> {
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
pub(super) fn strategy_names() -> (String, String, String) {
    (
        CandidateStrategy::Even.to_string(),
        PAPER_STRATEGY.to_string(),
        CandidateStrategy::Interleaved.to_string(),
    )
}

pub(super) fn fig4_uneven(e: &Evidence) -> Result<Claim> {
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
    let model = |st: &str| e.at("fig4", st, e.focus_mps);
    let why = match (ceiling(&even), ceiling(&uneven), model(&even), model(&uneven)) {
        (Some(ce), Some(cu), Some(me), Some(mu)) => {
            let held = format!(
                "at {} m/s the even window (5 beams either side) holds the true best beam at {} of the instants, the uneven one (2 behind, 8 ahead) at {}",
                e.focus_mps,
                pct(ce.accuracy),
                pct(cu.accuracy)
            );
            let (window_gap, model_gap) = (ce.accuracy - cu.accuracy, me.accuracy - mu.accuracy);
            if window_gap >= model_gap / 2.0 {
                format!("{held}: the uneven window loses the beam more often (when it moves back or the centre is misread), which is most of its {:.1}-point deficit", 100.0 * model_gap)
            } else {
                format!("{held}: both nearly always hold it, so the {:.1}-point deficit is in picking the beam inside the window, where the even window gives the model pilots on both sides of it", 100.0 * model_gap)
            }
        }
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

pub(super) fn fig5a_every_tau(e: &Evidence) -> Result<Claim> {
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

pub(super) fn fig5a_lstm_peak(e: &Evidence) -> Claim {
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

pub(super) fn fig5a_arima_ekf(e: &Evidence) -> Result<Claim> {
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

pub(super) fn fig5b_lstm_low_speed(e: &Evidence) -> Result<Claim> {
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

pub(super) fn fig5b_decay(e: &Evidence) -> Result<Claim> {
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

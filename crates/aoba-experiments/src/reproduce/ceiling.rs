//! The window oracles' section of `report.md`: whether the tracking ceiling (the
//! truly best beam among those AOBA's measured windows probed) lies above every
//! realisable tracking row at every instant of Fig. 5a and at every speed, and by
//! how little where it comes closest.

use super::lineup::TRACKING_CEILING;
use super::results::ResultRow;
use std::collections::BTreeMap;

/// Is `name` a realisable row at AOBA's overhead (the 1 s tracking rows)?
fn tracking_row(r: &ResultRow) -> bool {
    !r.genie && r.experiment == "1s" && r.method.contains("(track")
}

/// Where the ceiling comes closest to (or falls below) a tracking row.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Closest {
    /// The row.
    pub(super) method: String,
    /// The speed (m/s), or the tau of Fig. 5a.
    pub(super) at: f64,
    /// Ceiling − row there (negative: the ceiling is not a bound).
    pub(super) margin: f64,
}

/// The smallest margin of the ceiling over every tracking row: per instant of the
/// Fig. 5a curves (`per_tau`), and per speed of the mean gains (`rows`). `None`
/// where the run has no ceiling row.
pub(super) fn closest(
    rows: &[ResultRow],
    per_tau: &BTreeMap<String, Vec<(f64, f64)>>,
) -> (Option<Closest>, Option<Closest>) {
    let by_tau = per_tau.get(TRACKING_CEILING).and_then(|top| {
        rows.iter()
            .filter(|r| tracking_row(r))
            .filter_map(|r| per_tau.get(&r.method).map(|c| (&r.method, c)))
            .flat_map(|(name, c)| {
                top.iter().zip(c).map(move |(t, p)| Closest {
                    method: name.clone(),
                    at: t.0,
                    margin: t.1 - p.1,
                })
            })
            .min_by(|a, b| a.margin.total_cmp(&b.margin))
    });
    let by_speed = rows
        .iter()
        .filter(|r| tracking_row(r))
        .filter_map(|r| {
            let top = rows.iter().find(|c| {
                c.method == TRACKING_CEILING
                    && c.experiment == r.experiment
                    && c.speed_mps == r.speed_mps
            })?;
            Some(Closest {
                method: r.method.clone(),
                at: r.speed_mps,
                margin: top.mean_gain - r.mean_gain,
            })
        })
        .min_by(|a, b| a.margin.total_cmp(&b.margin));
    (by_tau, by_speed)
}

/// The section.
pub(super) fn section(rows: &[ResultRow], per_tau: &BTreeMap<String, Vec<(f64, f64)>>) -> String {
    let mut s = String::from("## The window oracles\n\n");
    s += &format!(
        "- **{TRACKING_CEILING}**: at every instant the truly best beam among those AOBA's own windows probed (chosen from \
         measurements, as every realisable tracking row's are). It bounds every row that uses a beam its window probed \
         (AOBA's ODE-LSTM, the tracking LSTM, hold); the EKF, drift and ARIMA may point outside the window.\n\
         - **genie-window oracle (genie)**: the same in windows centred on the true best beam (the authors' candidates). \
         Its windows are not the ones the realisable rows probe, so it is no bound of them.\n\n"
    );
    let (tau, speed) = closest(rows, per_tau);
    let say = |c: Option<Closest>, unit: &str| match c {
        None => "not measured in this run".to_string(),
        Some(c) if c.margin >= 0.0 => format!(
            "yes; closest to {} at {unit} {}: {:+.4}",
            c.method, c.at, c.margin
        ),
        Some(c) => format!(
            "**no**: {} is above it at {unit} {} by {:.4}",
            c.method, c.at, -c.margin
        ),
    };
    s += &format!(
        "Is the tracking ceiling above every realisable tracking row? At every instant of Fig. 5a: {}. At every speed (mean gain): {}.\n\n",
        say(tau, "tau ="),
        say(speed, "speed")
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::headline::tests::row;

    #[test]
    fn the_ceiling_check_finds_the_closest_row_and_a_row_above_it() {
        let rows = vec![
            row("1s", TRACKING_CEILING, 10.0, 4, |_| 0.99),
            row("1s", "hold (track, uneven)", 10.0, 4, |_| 0.9),
            row("1s", "EKF (scan every T)", 10.0, 4, |_| 0.995),
        ];
        let mut per_tau = BTreeMap::new();
        per_tau.insert(TRACKING_CEILING.to_string(), vec![(0.1, 0.99), (0.2, 0.98)]);
        per_tau.insert(
            "hold (track, uneven)".to_string(),
            vec![(0.1, 0.985), (0.2, 0.97)],
        );
        // A row at full overhead is not a tracking row, whatever its gain.
        per_tau.insert(
            "EKF (scan every T)".to_string(),
            vec![(0.1, 1.0), (0.2, 1.0)],
        );
        let (tau, speed) = closest(&rows, &per_tau);
        let tau = tau.unwrap();
        assert_eq!((tau.method.as_str(), tau.at), ("hold (track, uneven)", 0.1));
        assert!((tau.margin - 0.005).abs() < 1e-12);
        assert!((speed.unwrap().margin - 0.09).abs() < 1e-12);
        assert!(
            section(&rows, &per_tau).contains("At every instant of Fig. 5a: yes; closest to hold")
        );
        // A tracking row above the ceiling at one instant: the section says so.
        per_tau.insert(
            "hold (track, uneven)".to_string(),
            vec![(0.1, 0.995), (0.2, 0.97)],
        );
        let s = section(&rows, &per_tau);
        assert!(
            s.contains("**no**: hold (track, uneven) is above it at tau = 0.1 by 0.0050"),
            "{s}"
        );
        // Without a ceiling row: not measured.
        assert!(section(&rows[1..], &BTreeMap::new()).contains("not measured in this run"));
    }
}

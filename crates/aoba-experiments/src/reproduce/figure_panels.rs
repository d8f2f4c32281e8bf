//! Which series each figure of `reproduce` shows, in which order and under which
//! caption: the paper's figures (4, 5a, 5b, 6a, 6b) with the paper's methods, every
//! other row in numbered figures beyond the paper, at most [`MAX_SERIES`] series
//! a panel.

use super::config::ReproduceConfig;
use super::long::Long;
use super::one_second::OneSecond;
use crate::plot::{Series, MAX_SERIES};
use std::collections::BTreeMap;

const GAIN: &str = "normalised beamforming gain";
const TAU: (&str, &str) = ("tau (fraction of the period T)", "tau");
const SPEED: (&str, &str) = ("speed (m/s)", "speed_mps");

/// The 1 s rows of Fig. 5a and 5b, in drawing order: AOBA, the paper's three
/// baselines at full overhead (scan every T) and at AOBA's (tracking the same
/// windows), and the ODE-LSTM that scans.
pub(super) const PAPER_1S: [&str; 8] = [
    "AOBA ODE-LSTM (track, uneven)",
    "ODE-LSTM (scan every T)",
    "LSTM (scan every T)",
    "LSTM (track, uneven)",
    "ARIMA (scan every T)",
    "ARIMA (track, uneven)",
    "EKF (scan every T)",
    "EKF (track, uneven)",
];

/// The switching rules of Fig. 6a and 6b (AOBA's tracker under each, or the EKF's
/// when there is no tracking model), then the two that scan every period.
const PAPER_4S_RULES: [&str; 4] = [
    "track only",
    "periodic",
    "adaptive (measured gain)",
    "adaptive (genie gain)",
];
const PAPER_4S_SCANS: [&str; 2] = ["ODE-LSTM (scan every T)", "scan every T (no prediction)"];

/// The 4 s row every other switching rule is drawn against.
const LONG_REFERENCE: &str = "periodic";

/// How the numbers behind a panel are written beside its picture.
pub(super) enum Table {
    /// One column of x values (named so) and one column per series.
    Wide(&'static str),
    /// One row per point: method, speed, overhead, gain (`speeds[i][k]` is the
    /// speed of point `k` of series `i`).
    Overhead { speeds: Vec<Vec<f64>> },
}

/// One figure: a picture (PNG + SVG) and its table (CSV), all named `name`.
pub(super) struct Panel {
    /// The file name, without extension.
    pub(super) name: String,
    /// "Fig. N: what, scale, trajectories": the picture's title and the report's caption.
    pub(super) caption: String,
    pub(super) x_label: &'static str,
    pub(super) y_label: &'static str,
    pub(super) y_range: (f64, f64),
    pub(super) series: Vec<Series>,
    /// A text beside each point (`point_labels[i][k]` beside point `k` of series `i`).
    pub(super) point_labels: Vec<Vec<String>>,
    pub(super) table: Table,
}

/// What the trajectories of a caption are: "1 s trajectories at 10 m/s, quick
/// scale, 320 trajectories" (`at` a speed) or "..., 320 trajectories per speed".
fn scope(cfg: &ReproduceConfig, long: bool, at: Option<f64>) -> String {
    let (len, n) = if long {
        ("4 s", cfg.long_trajectories)
    } else {
        ("1 s", cfg.test_trajectories)
    };
    match at {
        Some(v) => format!(
            "{len} trajectories at {v} m/s, {} scale, {n} trajectories",
            cfg.scale
        ),
        None => format!(
            "{len} trajectories, {} scale, {n} trajectories per speed",
            cfg.scale
        ),
    }
}

/// The series of `names` that `m` has, in the order of `names`.
fn pick(m: &BTreeMap<String, Vec<(f64, f64)>>, names: &[String]) -> Vec<Series> {
    names
        .iter()
        .filter_map(|n| {
            m.get(n).map(|p| Series {
                label: n.clone(),
                points: p.clone(),
            })
        })
        .collect()
}

/// The 4 s row of rule `rule`: AOBA's tracker's, else the EKF's.
fn long_row(long: &Long, rule: &str) -> Option<String> {
    ["AOBA", "EKF"]
        .iter()
        .map(|who| format!("{who} {rule}"))
        .find(|n| long.by_speed.contains_key(n))
}

/// The rows of Fig. 6a and 6b that this run has, in drawing order.
fn paper_long(long: &Long) -> Vec<String> {
    PAPER_4S_RULES
        .iter()
        .filter_map(|r| long_row(long, r))
        .chain(PAPER_4S_SCANS.iter().map(|s| s.to_string()))
        .collect()
}

/// Whether a 1 s row is a variant of a paper method's design: other windows, the
/// paper's design of the network, RSRP reports, another training set.
fn is_variant(name: &str) -> bool {
    [
        "paper windows",
        "paper design",
        "RSRP reports",
        "trained on",
    ]
    .iter()
    .any(|k| name.contains(k))
}

/// A group of rows drawn in panels of their own: what they are (for the caption),
/// the row every panel repeats (when the run has it), and the rows.
struct Group {
    what: String,
    reference: Option<String>,
    rows: Vec<String>,
}

impl Group {
    /// The panels' rows: the reference first, then at most `MAX_SERIES - 1` rows a
    /// panel (`MAX_SERIES` without a reference); none for a group without rows.
    fn chunks(&self, has: &dyn Fn(&str) -> bool) -> Vec<Vec<String>> {
        let rows: Vec<&String> = self
            .rows
            .iter()
            .filter(|r| has(r) && Some(*r) != self.reference.as_ref())
            .collect();
        let reference = self.reference.clone().filter(|r| has(r));
        let room = MAX_SERIES - usize::from(reference.is_some());
        rows.chunks(room)
            .map(|c| {
                reference
                    .iter()
                    .cloned()
                    .chain(c.iter().map(|r| r.to_string()))
                    .collect()
            })
            .collect()
    }
}

/// The 1 s groups: the methods of Fig. 5a (when `with_paper`), AOBA's and the
/// baselines' design variants, and every other row (more baselines and the bounds).
fn one_second_groups(names: &[String], with_paper: bool) -> Vec<Group> {
    let aoba = PAPER_1S[0].to_string();
    let paper: Vec<String> = PAPER_1S.iter().map(|s| s.to_string()).collect();
    let (variants, others): (Vec<String>, Vec<String>) = names
        .iter()
        .filter(|n| !paper.contains(n))
        .cloned()
        .partition(|n| is_variant(n));
    let mut groups = Vec::new();
    if with_paper {
        groups.push(Group {
            what: "the methods of Fig. 5a".into(),
            reference: None,
            rows: paper,
        });
    }
    groups.push(Group {
        what: "design variants vs AOBA".into(),
        reference: Some(aoba.clone()),
        rows: variants,
    });
    groups.push(Group {
        what: "other baselines and bounds vs AOBA".into(),
        reference: Some(aoba),
        rows: others,
    });
    groups
}

/// The 4 s groups: the rules of Fig. 6a (when `with_paper`), and every other rule
/// against AOBA periodic.
fn long_groups(long: &Long, names: &[String], with_paper: bool) -> Vec<Group> {
    let paper = paper_long(long);
    let reference = long_row(long, LONG_REFERENCE);
    let others: Vec<String> = names
        .iter()
        .filter(|n| !paper.contains(n))
        .cloned()
        .collect();
    let mut groups = Vec::new();
    if with_paper {
        groups.push(Group {
            what: "the rules of Fig. 6a".into(),
            reference: None,
            rows: paper,
        });
    }
    groups.push(Group {
        what: format!(
            "other switching rules vs {}",
            reference.as_deref().unwrap_or("periodic")
        ),
        reference,
        rows: others,
    });
    groups
}

/// What a family of panels beyond the paper shows: `fig{number}{letter}_{stem}`,
/// "Fig. {number}{letter} (beyond the paper): {what}, {group}, {scope}".
struct Family<'a> {
    number: u32,
    stem: &'a str,
    what: &'a str,
    scope: String,
    x: (&'static str, &'static str),
    y_label: &'static str,
}

impl Family<'_> {
    /// One panel per chunk of each group, lettered a, b, ... when there are several.
    fn panels(&self, groups: &[Group], m: &BTreeMap<String, Vec<(f64, f64)>>) -> Vec<Panel> {
        let has = |n: &str| m.contains_key(n);
        let chunks: Vec<(&Group, Vec<String>)> = groups
            .iter()
            .flat_map(|g| g.chunks(&has).into_iter().map(move |c| (g, c)))
            .collect();
        let lettered = chunks.len() > 1;
        chunks
            .into_iter()
            .enumerate()
            .map(|(i, (g, rows))| {
                let letter = if lettered {
                    char::from(b'a' + i as u8).to_string()
                } else {
                    String::new()
                };
                let series = pick(m, &rows);
                Panel {
                    name: format!("fig{}{letter}_{}", self.number, self.stem),
                    caption: format!(
                        "Fig. {}{letter} (beyond the paper): {}, {}, {}",
                        self.number, self.what, g.what, self.scope
                    ),
                    x_label: self.x.0,
                    y_label: self.y_label,
                    y_range: zoom(&series),
                    series,
                    point_labels: Vec::new(),
                    table: Table::Wide(self.x.1),
                }
            })
            .collect()
    }
}

/// One of the paper's figures: the series of `names` that `m` has; `None` when
/// it has none.
fn paper_panel(
    name: &str,
    caption: String,
    x: (&'static str, &'static str),
    y_label: &'static str,
    m: &BTreeMap<String, Vec<(f64, f64)>>,
    names: &[String],
) -> Option<Panel> {
    let series = pick(m, names);
    (!series.is_empty()).then(|| Panel {
        name: name.into(),
        caption,
        x_label: x.0,
        y_label,
        y_range: zoom(&series),
        series,
        point_labels: Vec::new(),
        table: Table::Wide(x.1),
    })
}

/// Every panel `reproduce` draws, in the report's order: the paper's figures, then
/// those beyond it. `is_genie` tells the rows that read ground truth (left out of
/// the gain-against-overhead figures, which compare what a system can run).
pub(super) fn panels(
    cfg: &ReproduceConfig,
    one: &OneSecond,
    long: &Long,
    is_genie: &dyn Fn(&str) -> bool,
) -> Vec<Panel> {
    let v = cfg.focus_speed_mps;
    let mut out = Vec::new();
    let strategies: Vec<String> = one.candidates.keys().cloned().collect();
    let paper_1s: Vec<String> = PAPER_1S.iter().map(|s| s.to_string()).collect();
    let paper_4s = paper_long(long);
    out.extend(paper_panel(
        "fig4_candidates_vs_speed",
        format!(
            "Fig. 4: top-1 accuracy of the candidate strategies (tracking, S = {}) vs speed, {}",
            cfg.tracking_beams,
            scope(cfg, false, None)
        ),
        SPEED,
        "top-1 accuracy",
        &one.candidates,
        &strategies,
    ));
    out.extend(paper_panel(
        "fig5a_gain_vs_tau",
        format!(
            "Fig. 5a: normalised gain over tau, {}",
            scope(cfg, false, Some(v))
        ),
        TAU,
        GAIN,
        &one.per_tau,
        &paper_1s,
    ));
    out.extend(paper_panel(
        "fig5b_gain_vs_speed",
        format!(
            "Fig. 5b: mean normalised gain vs speed, {}",
            scope(cfg, false, None)
        ),
        SPEED,
        GAIN,
        &one.by_speed,
        &paper_1s,
    ));
    out.extend(paper_panel(
        "fig6a_gain_vs_tau",
        format!(
            "Fig. 6a: normalised gain over tau, mean over every period, {}",
            scope(cfg, true, Some(v))
        ),
        TAU,
        GAIN,
        &long.per_tau,
        &paper_4s,
    ));
    out.extend(paper_panel(
        "fig6b_gain_vs_speed",
        format!(
            "Fig. 6b: mean normalised gain vs speed with mode switching, {}",
            scope(cfg, true, None)
        ),
        SPEED,
        GAIN,
        &long.by_speed,
        &paper_4s,
    ));

    let cdfs: BTreeMap<String, Vec<(f64, f64)>> = one
        .cdfs
        .iter()
        .map(|s| (s.label.clone(), s.points.clone()))
        .collect();
    let names_1s: Vec<String> = one.by_speed.keys().cloned().collect();
    let names_4s: Vec<String> = long.by_speed.keys().cloned().collect();
    out.extend(
        Family {
            number: 7,
            stem: "bpd_cdf",
            what: "CDF of the beam-power difference (best over used beam)",
            scope: scope(cfg, false, Some(v)),
            x: ("beam-power difference (dB)", "bpd_db"),
            y_label: "CDF",
        }
        .panels(&one_second_groups(&names_1s, true), &cdfs),
    );
    out.extend(
        Family {
            number: 8,
            stem: "gain_vs_tau",
            what: "normalised gain over tau",
            scope: scope(cfg, false, Some(v)),
            x: TAU,
            y_label: GAIN,
        }
        .panels(&one_second_groups(&names_1s, false), &one.per_tau),
    );
    out.extend(
        Family {
            number: 9,
            stem: "gain_vs_speed",
            what: "mean normalised gain vs speed",
            scope: scope(cfg, false, None),
            x: SPEED,
            y_label: GAIN,
        }
        .panels(&one_second_groups(&names_1s, false), &one.by_speed),
    );
    out.extend(
        Family {
            number: 10,
            stem: "gain_vs_tau",
            what: "normalised gain over tau, mean over every period",
            scope: scope(cfg, true, Some(v)),
            x: TAU,
            y_label: GAIN,
        }
        .panels(&long_groups(long, &names_4s, false), &long.per_tau),
    );
    out.extend(
        Family {
            number: 11,
            stem: "gain_vs_speed",
            what: "mean normalised gain vs speed with mode switching",
            scope: scope(cfg, true, None),
            x: SPEED,
            y_label: GAIN,
        }
        .panels(&long_groups(long, &names_4s, false), &long.by_speed),
    );
    out.extend(
        Family {
            number: 12,
            stem: "gain_per_period",
            what: "mean normalised gain of each period over the 4 s",
            scope: scope(cfg, true, Some(v)),
            x: ("start of the period (s)", "time_s"),
            y_label: GAIN,
        }
        .panels(&long_groups(long, &names_4s, true), &long.per_period),
    );
    out.extend(overhead_panels(cfg, long, is_genie));
    out
}

/// Fig. 13 (beyond the paper): mean gain against training overhead, a point per
/// speed labelled with the speed, the points of a rule joined in order of speed;
/// realisable rules only.
fn overhead_panels(
    cfg: &ReproduceConfig,
    long: &Long,
    is_genie: &dyn Fn(&str) -> bool,
) -> Vec<Panel> {
    let names: Vec<String> = long
        .by_speed
        .keys()
        .filter(|n| !is_genie(n))
        .cloned()
        .collect();
    let family = Family {
        number: 13,
        stem: "gain_vs_overhead",
        what:
            "mean normalised gain vs training overhead, a point per speed (m/s), realisable rules",
        scope: scope(cfg, true, None),
        x: (
            "training overhead (beams probed / (Q x periods))",
            "overhead",
        ),
        y_label: GAIN,
    };
    // (overhead, gain) of each rule at each speed, and the speeds.
    let mut points: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut speeds: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for name in &names {
        let (Some(gains), Some(ov)) = (long.by_speed.get(name), long.overhead.get(name)) else {
            continue;
        };
        points.insert(
            name.clone(),
            ov.iter().zip(gains).map(|(o, g)| (o.1, g.1)).collect(),
        );
        speeds.insert(name.clone(), gains.iter().map(|g| g.0).collect());
    }
    let groups: Vec<Group> = long_groups(long, &names, true)
        .into_iter()
        .map(|mut g| {
            g.rows.retain(|r| !is_genie(r));
            g
        })
        .collect();
    family
        .panels(&groups, &points)
        .into_iter()
        .map(|mut p| {
            let sp: Vec<Vec<f64>> = p
                .series
                .iter()
                .map(|s| {
                    speeds
                        .get(&s.label)
                        .cloned()
                        .expect("a speed for every point")
                })
                .collect();
            p.point_labels = sp
                .iter()
                .map(|v| v.iter().map(|x| format!("{x}")).collect())
                .collect();
            p.table = Table::Overhead { speeds: sp };
            p
        })
        .collect()
}

/// The y range of a gain, accuracy or CDF figure: from the lowest value, less a
/// margin, rounded down to a multiple of 0.05 (never below 0), to 1.02, so that
/// lines that all lie between 0.6 and 1 are not pressed into the top of the plot.
pub(super) fn zoom(series: &[Series]) -> (f64, f64) {
    let low = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite())
        .fold(1.0_f64, f64::min);
    (((low - 0.02) / 0.05).floor().max(0.0) * 0.05, 1.02)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::plot::Look;

    /// The 1 s rows of a run with every model (as lineup.rs names them).
    pub(in crate::reproduce) const ROWS_1S: [&str; 22] = [
        "AOBA ODE-LSTM (track, uneven)",
        "AOBA ODE-LSTM (track, uneven, RSRP reports)",
        "AOBA ODE-LSTM (track, uneven, paper windows)",
        "AOBA ODE-LSTM (track, uneven, trained on O1)",
        "AOBA ODE-LSTM, paper design (track, uneven)",
        "ARIMA (scan every T)",
        "ARIMA (track, uneven)",
        "EKF (scan every T)",
        "EKF (track, uneven)",
        "EKF (track, uneven, RSRP reports)",
        "EKF (track, uneven, paper windows)",
        "LSTM (scan every T)",
        "LSTM (track, uneven)",
        "ODE-LSTM (scan every T)",
        "constant-velocity drift (scan every T)",
        "constant-velocity drift (track, uneven)",
        "constant-velocity drift (track, uneven, RSRP reports)",
        "hold (track, uneven)",
        "oracle (genie)",
        "scan every T (no prediction)",
        "tracking ceiling (genie)",
        "genie-window oracle (genie)",
    ];
    pub(in crate::reproduce) const ROWS_4S: [&str; 12] = [
        "AOBA adaptive (genie gain)",
        "AOBA adaptive (measured gain)",
        "AOBA periodic",
        "AOBA periodic, genie candidates",
        "AOBA periodic, paper windows",
        "AOBA track only",
        "AOBA triggered(drop 3 dB, at most 7 tracking)",
        "AOBA triggered(drop 3 dB, edge)",
        "AOBA triggered(drop 3 dB, edge, at most 7 tracking)",
        "AOBA triggered(drop 6 dB, edge, at most 7 tracking)",
        "ODE-LSTM (scan every T)",
        "scan every T (no prediction)",
    ];
    const SPEEDS: [f64; 6] = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0];

    /// A curve over `xs` for row `r`: every row within 0.002 of every other (as a
    /// headline and its twin are), so that every pair of a panel must look different.
    fn curve(r: usize, xs: impl Iterator<Item = f64>) -> Vec<(f64, f64)> {
        xs.map(|x| (x, 0.95 - 0.00005 * r as f64 - 0.001 * x.min(1.0)))
            .collect()
    }

    /// A run's series of every row in `rows_1s` and `rows_4s`, at six speeds.
    pub(in crate::reproduce) fn synthetic(rows_1s: &[&str], rows_4s: &[&str]) -> (OneSecond, Long) {
        let taus = || (1..=99).map(|i| i as f64 / 100.0);
        let mut one = OneSecond::default();
        for (r, name) in rows_1s.iter().enumerate() {
            let n = name.to_string();
            one.per_tau.insert(n.clone(), curve(r, taus()));
            one.by_speed.insert(n.clone(), curve(r, SPEEDS.into_iter()));
            one.cdfs.push(Series {
                label: n,
                points: curve(r, (1..=200).map(|i| i as f64 / 10.0)),
            });
        }
        for (r, st) in ["even", "interleaved", "uneven(J0=2)"].iter().enumerate() {
            one.candidates
                .insert(st.to_string(), curve(r, SPEEDS.into_iter()));
        }
        let mut long = Long::default();
        for (r, name) in rows_4s.iter().enumerate() {
            let n = name.to_string();
            long.per_tau.insert(n.clone(), curve(r, taus()));
            long.by_speed
                .insert(n.clone(), curve(r, SPEEDS.into_iter()));
            long.per_period
                .insert(n.clone(), curve(r, (0..40).map(|p| p as f64 / 10.0)));
            long.overhead.insert(
                n,
                SPEEDS.iter().map(|&v| (v, 0.2 + 0.01 * r as f64)).collect(),
            );
        }
        (one, long)
    }

    fn genie(name: &str) -> bool {
        name.contains("genie")
    }

    fn labels(p: &Panel) -> Vec<&str> {
        p.series.iter().map(|s| s.label.as_str()).collect()
    }

    fn agree(a: &Series, b: &Series) -> bool {
        a.points.len() == b.points.len()
            && a.points
                .iter()
                .zip(&b.points)
                .all(|(p, q)| (p.1 - q.1).abs() <= 0.002)
    }

    /// Every panel: at most eight series, no row twice, and series that agree
    /// within 0.002 everywhere differ in colour, marker and dash.
    fn check_panels(panels: &[Panel]) {
        for p in panels {
            assert!(!p.series.is_empty(), "{}", p.name);
            assert!(p.series.len() <= MAX_SERIES, "{}: {:?}", p.name, labels(p));
            let l = labels(p);
            for (i, a) in p.series.iter().enumerate() {
                assert!(!l[i + 1..].contains(&l[i]), "{}: {} twice", p.name, l[i]);
                for (j, b) in p.series.iter().enumerate().skip(i + 1) {
                    if agree(a, b) {
                        let (x, y) = (Look::of(i).unwrap(), Look::of(j).unwrap());
                        assert!(
                            x.color != y.color && x.marker != y.marker && x.dash != y.dash,
                            "{}: {} and {} look alike",
                            p.name,
                            l[i],
                            l[j]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn no_panel_has_more_than_eight_series_and_equal_lines_look_different() {
        let cfg = ReproduceConfig::quick();
        let (one, long) = synthetic(&ROWS_1S, &ROWS_4S);
        let panels = panels(&cfg, &one, &long, &genie);
        check_panels(&panels);
        // The synthetic rows do come in twins, so the check above has work to do.
        let p = panels
            .iter()
            .find(|p| p.name == "fig5a_gain_vs_tau")
            .unwrap();
        assert!(agree(&p.series[0], &p.series[1]));
        // Names are unique: one file per figure.
        let mut names: Vec<&str> = panels.iter().map(|p| p.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), panels.len());
    }

    #[test]
    fn the_papers_figures_show_the_papers_methods_in_order() {
        let cfg = ReproduceConfig::quick();
        let (one, long) = synthetic(&ROWS_1S, &ROWS_4S);
        let panels = panels(&cfg, &one, &long, &genie);
        let get = |n: &str| panels.iter().find(|p| p.name == n).unwrap();
        for n in ["fig5a_gain_vs_tau", "fig5b_gain_vs_speed"] {
            assert_eq!(labels(get(n)), PAPER_1S.to_vec(), "{n}");
        }
        let rules = [
            "AOBA track only",
            "AOBA periodic",
            "AOBA adaptive (measured gain)",
            "AOBA adaptive (genie gain)",
            "ODE-LSTM (scan every T)",
            "scan every T (no prediction)",
        ];
        for n in ["fig6a_gain_vs_tau", "fig6b_gain_vs_speed"] {
            assert_eq!(labels(get(n)), rules.to_vec(), "{n}");
        }
        // Fig. 6a is over tau within one period, from the per-instant gains.
        assert_eq!(get("fig6a_gain_vs_tau").series[0].points.len(), 99);
        assert_eq!(labels(get("fig4_candidates_vs_speed")).len(), 3);
    }

    #[test]
    fn every_row_is_drawn_in_some_figure_of_each_quantity() {
        let cfg = ReproduceConfig::quick();
        let (one, long) = synthetic(&ROWS_1S, &ROWS_4S);
        let panels = panels(&cfg, &one, &long, &genie);
        let shown = |prefixes: &[&str], row: &str| {
            panels
                .iter()
                .filter(|p| prefixes.iter().any(|x| p.name.starts_with(x)))
                .any(|p| labels(p).contains(&row))
        };
        for r in ROWS_1S {
            assert!(shown(&["fig5a_", "fig8"], r), "over tau, 1 s: {r}");
            assert!(shown(&["fig5b_", "fig9"], r), "vs speed, 1 s: {r}");
            assert!(shown(&["fig7"], r), "CDF: {r}");
        }
        for r in ROWS_4S {
            assert!(shown(&["fig6a_", "fig10"], r), "over tau, 4 s: {r}");
            assert!(shown(&["fig6b_", "fig11"], r), "vs speed, 4 s: {r}");
            assert!(shown(&["fig12"], r), "per period: {r}");
            // Gain against overhead: the realisable rules only.
            assert_eq!(shown(&["fig13"], r), !genie(r), "overhead: {r}");
        }
    }

    #[test]
    fn every_caption_says_the_figure_the_scale_and_the_trajectories() {
        let cfg = ReproduceConfig::quick();
        let (one, long) = synthetic(&ROWS_1S, &ROWS_4S);
        for p in panels(&cfg, &one, &long, &genie) {
            let c = &p.caption;
            assert!(c.starts_with("Fig. "), "{c}");
            assert!(c.contains("quick scale"), "{c}");
            let n = if c.contains("4 s trajectories") {
                cfg.long_trajectories
            } else {
                assert!(c.contains("1 s trajectories"), "{c}");
                cfg.test_trajectories
            };
            assert!(c.contains(&format!("{n} trajectories")), "{c}");
            let number: u32 = c[5..]
                .chars()
                .take_while(char::is_ascii_digit)
                .collect::<String>()
                .parse()
                .unwrap();
            // Figures past the paper's six say so.
            assert_eq!(number > 6, c.contains("(beyond the paper)"), "{c}");
        }
        let p = panels(&cfg, &one, &long, &genie);
        let f5a = p.iter().find(|p| p.name == "fig5a_gain_vs_tau").unwrap();
        assert_eq!(
            f5a.caption,
            format!(
                "Fig. 5a: normalised gain over tau, 1 s trajectories at {} m/s, quick scale, {} trajectories",
                cfg.focus_speed_mps, cfg.test_trajectories
            )
        );
    }

    #[test]
    fn gain_against_overhead_labels_each_point_with_its_speed() {
        let cfg = ReproduceConfig::quick();
        let (one, long) = synthetic(&ROWS_1S, &ROWS_4S);
        let panels = panels(&cfg, &one, &long, &genie);
        let p = panels.iter().find(|p| p.name.starts_with("fig13")).unwrap();
        let Table::Overhead { speeds } = &p.table else {
            panic!("{}: a table per point", p.name)
        };
        assert_eq!(speeds[0], SPEEDS.to_vec());
        assert_eq!(p.point_labels[0], ["5", "10", "15", "20", "25", "30"]);
        // x is the overhead, y the gain at that speed.
        let name = &p.series[0].label;
        assert_eq!(p.series[0].points[1].0, long.overhead[name][1].1);
        assert_eq!(p.series[0].points[1].1, long.by_speed[name][1].1);
    }

    #[test]
    fn without_learned_models_the_ekf_rules_take_the_switching_figures() {
        let cfg = ReproduceConfig::quick();
        let rows_4s: Vec<String> = ROWS_4S
            .iter()
            .map(|r| r.replace("AOBA ", "EKF "))
            .filter(|r| r != "ODE-LSTM (scan every T)")
            .collect();
        let rows_4s: Vec<&str> = rows_4s.iter().map(String::as_str).collect();
        let rows_1s: Vec<&str> = ROWS_1S
            .iter()
            .copied()
            .filter(|r| !r.contains("LSTM"))
            .collect();
        let (one, long) = synthetic(&rows_1s, &rows_4s);
        let panels = panels(&cfg, &one, &long, &genie);
        check_panels(&panels);
        let f6a = panels
            .iter()
            .find(|p| p.name == "fig6a_gain_vs_tau")
            .unwrap();
        assert_eq!(
            labels(f6a),
            [
                "EKF track only",
                "EKF periodic",
                "EKF adaptive (measured gain)",
                "EKF adaptive (genie gain)",
                "scan every T (no prediction)"
            ]
        );
        let f5a = panels
            .iter()
            .find(|p| p.name == "fig5a_gain_vs_tau")
            .unwrap();
        assert_eq!(labels(f5a).len(), 4);
    }

    fn line(ys: &[f64]) -> Series {
        Series {
            label: "l".into(),
            points: ys.iter().enumerate().map(|(i, &y)| (i as f64, y)).collect(),
        }
    }

    #[test]
    fn zoom_starts_a_margin_below_the_lowest_value_on_a_multiple_of_0_05() {
        let (lo, hi) = zoom(&[line(&[0.95, 0.9]), line(&[0.588, 0.7])]);
        assert!((lo - 0.55).abs() < 1e-12, "{lo}");
        assert_eq!(hi, 1.02);
        // Never below zero, and a value just above a multiple keeps the margin.
        assert_eq!(zoom(&[line(&[0.01])]).0, 0.0);
        assert!((zoom(&[line(&[0.71])]).0 - 0.65).abs() < 1e-12);
    }
}

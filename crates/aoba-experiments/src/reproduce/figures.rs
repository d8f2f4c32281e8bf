//! The figures of `reproduce` (PNG + SVG) and the numbers behind them (CSV):
//! one function per figure, each returning the name the report links.

use super::config::ReproduceConfig;
use super::long::Long;
use super::one_second::OneSecond;
use super::results::Recorder;
use crate::output::write_csv;
use crate::plot::{line_chart, Chart, Series};
use anyhow::Result;
use std::collections::BTreeMap;
use std::path::Path;

const GAIN: &str = "normalised beamforming gain";

/// One series per map entry, in name order.
pub(super) fn to_series(m: &BTreeMap<String, Vec<(f64, f64)>>) -> Vec<Series> {
    m.iter()
        .map(|(k, v)| Series {
            label: k.clone(),
            points: v.clone(),
        })
        .collect()
}

/// Draw every figure into `figs` (created), in the order the report lists
/// them; returns their names.
pub(super) fn draw_all(
    figs: &Path,
    cfg: &ReproduceConfig,
    one: &OneSecond,
    long: &Long,
    rec: &Recorder,
) -> Result<Vec<&'static str>> {
    std::fs::create_dir_all(figs)?;
    let mut figures = Vec::new();
    if !one.candidates.is_empty() {
        figures.push(fig4_candidates_vs_speed(figs, one)?);
    }
    figures.push(fig5a_gain_vs_tau(figs, cfg, one)?);
    figures.push(fig5b_gain_vs_speed(figs, one)?);
    figures.push(fig7_bpd_cdf(figs, cfg, one)?);
    figures.push(fig6a_gain_vs_time(figs, cfg, long)?);
    figures.push(fig6b_gain_vs_speed(figs, long)?);
    figures.push(fig6c_gain_vs_overhead(figs, long, rec)?);
    Ok(figures)
}

fn fig4_candidates_vs_speed(figs: &Path, one: &OneSecond) -> Result<&'static str> {
    figure(
        figs,
        "fig4_candidates_vs_speed",
        "Fig. 4: top-1 accuracy of candidate strategies vs speed (tracking, S = 11)",
        ("speed (m/s)", "speed_mps"),
        "top-1 accuracy",
        &to_series(&one.candidates),
    )
}

fn fig5a_gain_vs_tau(figs: &Path, cfg: &ReproduceConfig, one: &OneSecond) -> Result<&'static str> {
    figure(
        figs,
        "fig5a_gain_vs_tau",
        &format!(
            "Fig. 5a: normalised gain vs tau, 1 s, {} m/s",
            cfg.focus_speed_mps
        ),
        ("tau (fraction of T)", "tau"),
        GAIN,
        &to_series(&one.per_tau),
    )
}

fn fig5b_gain_vs_speed(figs: &Path, one: &OneSecond) -> Result<&'static str> {
    figure(
        figs,
        "fig5b_gain_vs_speed",
        "Fig. 5b: mean normalised gain vs speed, 1 s",
        ("speed (m/s)", "speed_mps"),
        GAIN,
        &to_series(&one.by_speed),
    )
}

fn fig7_bpd_cdf(figs: &Path, cfg: &ReproduceConfig, one: &OneSecond) -> Result<&'static str> {
    line_chart(
        &figs.join("fig7_bpd_cdf"),
        &Chart {
            title: &format!(
                "Beam-power difference CDF (best over used beam), 1 s, {} m/s",
                cfg.focus_speed_mps
            ),
            x_label: "beam-power difference (dB)",
            y_label: "CDF",
            y_range: (0.4, 1.01),
            series: &one.cdfs,
        },
    )?;
    write_series_csv(&figs.join("fig7_bpd_cdf.csv"), "bpd_db", &one.cdfs)?;
    Ok("fig7_bpd_cdf")
}

fn fig6a_gain_vs_time(figs: &Path, cfg: &ReproduceConfig, long: &Long) -> Result<&'static str> {
    figure(
        figs,
        "fig6a_gain_vs_time",
        &format!(
            "Fig. 6a: normalised gain per period, 4 s, {} m/s",
            cfg.focus_speed_mps
        ),
        ("time (s)", "time_s"),
        GAIN,
        &to_series(&long.per_period),
    )
}

fn fig6b_gain_vs_speed(figs: &Path, long: &Long) -> Result<&'static str> {
    figure(
        figs,
        "fig6b_gain_vs_speed",
        "Fig. 6b: mean normalised gain vs speed, 4 s with mode switching",
        ("speed (m/s)", "speed_mps"),
        GAIN,
        &to_series(&long.by_speed),
    )
}

/// Gain against overhead: one point per speed, a series per rule (realisable
/// rows only); the CSV is in long format, each series with its own x values.
fn fig6c_gain_vs_overhead(figs: &Path, long: &Long, rec: &Recorder) -> Result<&'static str> {
    let frontier: Vec<Series> = long
        .by_speed
        .iter()
        .filter(|(name, _)| !rec.is_genie(name))
        .filter_map(|(name, gains)| {
            let ov = long.overhead.get(name)?;
            let mut points: Vec<(f64, f64)> =
                ov.iter().zip(gains).map(|(o, g)| (o.1, g.1)).collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Some(Series {
                label: name.clone(),
                points,
            })
        })
        .collect();
    line_chart(
        &figs.join("fig6c_gain_vs_overhead"),
        &Chart {
            title: "Fig. 6c: mean normalised gain vs training overhead, 4 s (a point per speed)",
            x_label: "training overhead",
            y_label: GAIN,
            y_range: zoom(&frontier),
            series: &frontier,
        },
    )?;
    let rows: Vec<Vec<String>> = long
        .by_speed
        .iter()
        .flat_map(|(name, gains)| {
            let ov = long.overhead.get(name).cloned().unwrap_or_default();
            gains
                .iter()
                .zip(ov)
                .map(|(g, o)| {
                    vec![
                        format!("\"{name}\""),
                        format!("{}", g.0),
                        format!("{:.6}", o.1),
                        format!("{:.6}", g.1),
                    ]
                })
                .collect::<Vec<_>>()
        })
        .collect();
    write_csv(
        &figs.join("fig6c_gain_vs_overhead.csv"),
        &["method", "speed_mps", "overhead", "gain"],
        &rows,
    )?;
    Ok("fig6c_gain_vs_overhead")
}

/// Draw one figure (PNG + SVG) and write the numbers behind it (CSV);
/// returns its name for the report.
fn figure(
    dir: &Path,
    name: &'static str,
    title: &str,
    (x_label, x_column): (&str, &str),
    y_label: &str,
    series: &[Series],
) -> Result<&'static str> {
    line_chart(
        &dir.join(name),
        &Chart {
            title,
            x_label,
            y_label,
            y_range: zoom(series),
            series,
        },
    )?;
    write_series_csv(&dir.join(format!("{name}.csv")), x_column, series)?;
    Ok(name)
}

/// The y range of a gain or accuracy figure: from the lowest value, less a margin,
/// rounded down to a multiple of 0.05 (never below 0), to 1.02, so that lines that
/// all lie between 0.6 and 1 are not pressed into the top of the plot.
pub(super) fn zoom(series: &[Series]) -> (f64, f64) {
    let low = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite())
        .fold(1.0_f64, f64::min);
    (((low - 0.02) / 0.05).floor().max(0.0) * 0.05, 1.02)
}

/// Write `series` as a CSV table in wide format: column `x` (the x values of
/// the first series that has a row) and one column per series.
pub(super) fn write_series_csv(path: &Path, x: &str, series: &[Series]) -> Result<()> {
    let mut header = vec![x.to_string()];
    header.extend(series.iter().map(|s| format!("\"{}\"", s.label)));
    let n = series.iter().map(|s| s.points.len()).max().unwrap_or(0);
    let rows: Vec<Vec<String>> = (0..n)
        .map(|i| {
            let mut r = vec![series
                .iter()
                .find_map(|s| s.points.get(i))
                .map(|p| format!("{}", p.0))
                .unwrap_or_default()];
            r.extend(series.iter().map(|s| {
                s.points
                    .get(i)
                    .map(|p| format!("{:.6}", p.1))
                    .unwrap_or_default()
            }));
            r
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(path, &h, &rows)
}

/// Table II: the training overhead of each rule per speed, written to `path`
/// (CSV); returns its series for the report.
pub(super) fn table2_overhead(path: &Path, long: &Long) -> Result<Vec<Series>> {
    let sov = to_series(&long.overhead);
    write_series_csv(path, "speed_mps", &sov)?;
    Ok(sov)
}

#[cfg(test)]
mod tests {
    use super::*;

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

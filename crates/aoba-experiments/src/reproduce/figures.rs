//! The figures of `reproduce` (PNG + SVG) and the numbers behind them (CSV, one
//! per figure): draws the panels [`figure_panels::panels`] chooses and returns
//! each figure's name and caption for the report.

use super::config::ReproduceConfig;
use super::figure_panels::{self, Panel, Table};
use super::long::Long;
use super::one_second::OneSecond;
use super::results::Recorder;
use crate::output::write_csv;
use crate::plot::{line_chart_labelled, Chart, Series};
use anyhow::Result;
use std::collections::BTreeMap;
use std::path::Path;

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
/// them; returns their names (the files' stem) and captions.
pub(super) fn draw_all(
    figs: &Path,
    cfg: &ReproduceConfig,
    one: &OneSecond,
    long: &Long,
    rec: &Recorder,
) -> Result<Vec<(String, String)>> {
    std::fs::create_dir_all(figs)?;
    let drawn = figure_panels::panels(cfg, one, long, &|name| rec.is_genie(name))
        .iter()
        .map(|p| draw(figs, p))
        .collect::<Result<Vec<_>>>()?;
    let names: Vec<&str> = drawn.iter().map(|(n, _)| n.as_str()).collect();
    remove_stale(figs, &names)?;
    Ok(drawn)
}

/// Remove from `figs` the figures of an earlier run that this one did not draw
/// (`fig*.png`, `.svg`, `.csv` whose stem is not in `names`: figures renamed or
/// left out since), so that the folder holds the report's figures only.
fn remove_stale(figs: &Path, names: &[&str]) -> Result<()> {
    let read = |e: std::io::Error| anyhow::anyhow!("{}: {e}", figs.display());
    for entry in std::fs::read_dir(figs).map_err(read)? {
        let path = entry.map_err(read)?.path();
        let (Some(stem), Some(ext)) = (
            path.file_stem().and_then(|s| s.to_str()),
            path.extension().and_then(|s| s.to_str()),
        ) else {
            continue;
        };
        if stem.starts_with("fig")
            && ["png", "svg", "csv"].contains(&ext)
            && !names.contains(&stem)
            && path.is_file()
        {
            std::fs::remove_file(&path)
                .map_err(|e| anyhow::anyhow!("removing {}: {e}", path.display()))?;
        }
    }
    Ok(())
}

/// Draw panel `p` into `dir` (PNG + SVG) and write its table (CSV).
fn draw(dir: &Path, p: &Panel) -> Result<(String, String)> {
    line_chart_labelled(
        &dir.join(&p.name),
        &Chart {
            title: &p.caption,
            x_label: p.x_label,
            y_label: p.y_label,
            y_range: p.y_range,
            series: &p.series,
        },
        &p.point_labels,
    )?;
    let csv = dir.join(format!("{}.csv", p.name));
    match &p.table {
        Table::Wide(x) => write_series_csv(&csv, x, &p.series)?,
        Table::Overhead { speeds } => {
            let rows: Vec<Vec<String>> = p
                .series
                .iter()
                .zip(speeds)
                .flat_map(|(s, v)| {
                    s.points.iter().zip(v).map(|(&(o, g), v)| {
                        vec![
                            format!("\"{}\"", s.label),
                            format!("{v}"),
                            format!("{o:.6}"),
                            format!("{g:.6}"),
                        ]
                    })
                })
                .collect();
            write_csv(&csv, &["method", "speed_mps", "overhead", "gain"], &rows)?
        }
    }
    Ok((p.name.clone(), p.caption.clone()))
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
    use crate::reproduce::figure_panels::tests::{synthetic, ROWS_1S, ROWS_4S};

    #[test]
    fn every_panel_is_drawn_with_its_table_beside_it() {
        let dir = std::env::temp_dir().join(format!("aoba-draw-figs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (one, long) = synthetic(&ROWS_1S, &ROWS_4S);
        let cfg = ReproduceConfig::quick();
        let panels = figure_panels::panels(&cfg, &one, &long, &|n| n.contains("genie"));
        for p in &panels {
            let (name, caption) = draw(&dir, p).unwrap();
            assert_eq!((&name, &caption), (&p.name, &p.caption));
            for ext in ["png", "svg"] {
                assert!(dir.join(format!("{name}.{ext}")).is_file(), "{name}.{ext}");
            }
            let csv = std::fs::read_to_string(dir.join(format!("{name}.csv"))).unwrap();
            let mut lines = csv.lines();
            let header = lines.next().unwrap();
            match &p.table {
                // x, then one column per series, a row per point.
                Table::Wide(x) => {
                    assert!(header.starts_with(x), "{name}: {header}");
                    assert_eq!(header.split("\",\"").count(), p.series.len(), "{name}");
                    assert_eq!(lines.count(), p.series[0].points.len(), "{name}");
                }
                Table::Overhead { .. } => {
                    assert_eq!(header, "method,speed_mps,overhead,gain");
                    let points: usize = p.series.iter().map(|s| s.points.len()).sum();
                    assert_eq!(lines.count(), points, "{name}");
                }
            }
        }
        // The SVG carries the caption as its title.
        let svg = std::fs::read_to_string(dir.join("fig5a_gain_vs_tau.svg")).unwrap();
        assert!(svg.contains("Fig. 5a: normalised gain over tau"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_earlier_runs_figures_that_were_not_drawn_again_are_removed() {
        let dir = std::env::temp_dir().join(format!("aoba-stale-figs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = [
            "fig5a_gain_vs_tau.png",
            "fig5a_gain_vs_tau.csv",
            "fig6c_gain_vs_overhead.png",
            "fig6c_gain_vs_overhead.svg",
            "fig6c_gain_vs_overhead.csv",
            "notes.txt",
            "fig_user.txt",
        ];
        for f in files {
            std::fs::write(dir.join(f), "x").unwrap();
        }
        remove_stale(&dir, &["fig5a_gain_vs_tau"]).unwrap();
        let left = |f: &str| dir.join(f).exists();
        assert!(left("fig5a_gain_vs_tau.png") && left("fig5a_gain_vs_tau.csv"));
        assert!(!left("fig6c_gain_vs_overhead.png"));
        assert!(!left("fig6c_gain_vs_overhead.svg"));
        assert!(!left("fig6c_gain_vs_overhead.csv"));
        // Files that are not figures stay.
        assert!(left("notes.txt") && left("fig_user.txt"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

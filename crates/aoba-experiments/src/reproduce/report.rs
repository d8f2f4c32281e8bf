//! `results.json` (the configuration, the setting, the models and every
//! result row) and `report.md` (figures, Table II, the KPI table, all results
//! and the settings) of a `reproduce` run.

use super::config::{ReproduceConfig, Scale};
use super::models::LearnedModels;
use super::results::ResultRow;
use crate::kpis::legend;
use crate::plot::Series;
use crate::setting::Setting;
use anyhow::Result;
use aoba_channel::outdir::write_atomic;
use aoba_protocol::AlignerConfig;
use std::path::Path;

/// Write `results.json` to `path`.
pub(super) fn write_results_json(
    path: &Path,
    cfg: &ReproduceConfig,
    setting: &Setting,
    models: &dyn LearnedModels,
    results: &[ResultRow],
) -> Result<()> {
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "config": cfg,
        "setting": setting.description,
        "models": models.describe(),
        "results": results,
    }))?;
    Ok(write_atomic(path, json.as_bytes())?)
}

/// The text of `report.md`: `figures` are the names under `figures/`,
/// `overhead` the series of Table II.
pub(super) fn report_md(
    cfg: &ReproduceConfig,
    setting: &Setting,
    models: &dyn LearnedModels,
    figures: &[&str],
    overhead: &[Series],
    results: &[ResultRow],
) -> String {
    let mut s = String::new();
    s += "# aoba reproduce report\n\n";
    if cfg.scale == Scale::Quick {
        s += &format!(
            "**Quick run** (reduced sizes: {} test trajectories of 1 s and {} of 4 s per speed; learned models trained on reduced sets). \
             Numbers are indicative; `aoba reproduce --full` runs the paper's scale.\n\n",
            cfg.test_trajectories, cfg.long_trajectories
        );
    }
    s += &format!("Channels: {}.\n\n", setting.description);
    s += "Everything below uses only what a real system observes (measured pilots, received power), except rows marked *genie*: \
          the oracle and the authors' ablation that switches on the true gain.\n\n";
    let w = AlignerConfig::default();
    s += &format!(
        "Tracking windows: {} candidate beams, centred on the strongest measured beam of the last stage and led ahead \
         when the beam moves faster than the window reaches (centre `{}`); beams measured within {} dB of the strongest \
         stay in the window. Rows marked *paper windows* centre on the strongest measured beam and keep no other path.\n\n",
        cfg.tracking_beams, w.centre, w.keep_paths_db
    );
    s += "## Models\n\n";
    for d in models.describe() {
        s += &format!("- {d}\n");
    }
    s += "\n## Figures\n\n";
    for f in figures {
        s += &format!("![{f}](figures/{f}.png)\n\n");
    }
    s += "## Table II: training overhead (beams probed / (Q x periods)), 4 s\n\n| method |";
    let speeds: Vec<f64> = overhead
        .first()
        .map(|x| x.points.iter().map(|p| p.0).collect())
        .unwrap_or_default();
    for v in &speeds {
        s += &format!(" {v} m/s |");
    }
    s += "\n|---|";
    for _ in &speeds {
        s += "---|";
    }
    s += "\n";
    for o in overhead {
        s += &format!("| {} |", o.label);
        for p in &o.points {
            s += &format!(" {:.1}% |", 100.0 * p.1);
        }
        s += "\n";
    }
    s += "\n## KPIs as the industry scores beam prediction, 1 s\n\n";
    s += &legend();
    s += "\n\n| method | speed (m/s) | gain | Top-1 | Top-3 | Top-5 | ≤1 dB | ΔP mean (dB) | ΔP p90 | ΔP p95 | DBA | RS reduction |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in results.iter().filter(|r| r.experiment == "1s") {
        let k = &r.kpis;
        s += &format!(
            "| {}{} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} | {:.3} | {:.1}% |\n",
            r.method,
            if r.genie { " *genie*" } else { "" },
            r.speed_mps,
            r.mean_gain,
            k.top_k_accuracy[0],
            k.top_k_accuracy[2],
            k.top_k_accuracy[4],
            k.top1_within_1db,
            k.bpd_mean_db,
            k.bpd_p90_db,
            k.bpd_p95_db,
            k.dba,
            100.0 * k.overhead_reduction
        );
    }
    s += "\n## All results\n\n| experiment | method | speed (m/s) | gain | accuracy | overhead | SE (bit/s/Hz) |\n|---|---|---|---|---|---|---|\n";
    for r in results {
        s += &format!(
            "| {} | {}{} | {} | {:.3} | {:.3} | {:.3} | {:.2} |\n",
            r.experiment,
            r.method,
            if r.genie { " *genie*" } else { "" },
            r.speed_mps,
            r.mean_gain,
            r.accuracy,
            r.overhead,
            r.spectral_efficiency
        );
    }
    s += &format!(
        "\n## Settings\n\n```json\n{}\n```\n",
        serde_json::to_string_pretty(cfg).unwrap_or_default()
    );
    s
}

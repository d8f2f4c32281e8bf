//! `results.json` (the configuration, the setting, the models and every
//! result row) and `report.md` (figures, Table II, the KPI table, all results
//! and the settings) of a `reproduce` run.

use super::claims::{self, Claim, OverheadCount};
use super::config::{ReproduceConfig, Scale};
use super::headline;
use super::models::LearnedModels;
use super::names;
use super::results::ResultRow;
use crate::kpis::legend;
use crate::setting::Setting;
use crate::stats::Interval;
use anyhow::Result;
use aoba_channel::outdir::write_atomic;
use aoba_protocol::AlignerConfig;
use std::path::Path;

/// Table II both ways: the formulas, then each rule's overhead per speed as we
/// count it (with its 95% interval) and as the paper counts it.
fn table2(results: &[ResultRow], count: OverheadCount) -> String {
    let rows: Vec<&ResultRow> = results.iter().filter(|r| r.experiment == "4s").collect();
    let mut speeds: Vec<f64> = Vec::new();
    let mut names: Vec<&str> = Vec::new();
    for r in &rows {
        if !speeds.contains(&r.speed_mps) {
            speeds.push(r.speed_mps);
        }
        if !names.contains(&r.method.as_str()) {
            names.push(&r.method);
        }
    }
    let (q, s_beams, n) = (count.beams, count.tracking_beams, count.periods);
    let mut s = format!(
        "## Table II: training overhead, 4 s, counted two ways\n\n\
         - **As we count it**: beams probed over all {n} periods of a trajectory, the first period's full scan included, \
         over Q x {n} (Q = {q} beams probed every period). Tracking only: ({q} + {} x {s_beams}) / ({q} x {n}) = {:.1}%.\n\
         - **As the paper counts it**: the first scan, which every scheme makes, left out of both sides: \
         (beams probed in periods 2..{n}) / (Q x {}), that is (O x {n} − 1) / {} from ours. Tracking only: {s_beams} / {q} = {:.1}% \
         (the paper's 17%). The periodic rule scans every {} periods (T_s = {} T).\n\n\
         Each cell: ours [95% interval] · the paper's count.\n\n| method |",
        n - 1,
        100.0 * (q + (n - 1) * s_beams) as f64 / (q * n) as f64,
        n - 1,
        n - 1,
        100.0 * s_beams as f64 / q as f64,
        count.periodic_every,
        count.periodic_every,
    );
    for v in &speeds {
        s += &format!(" {v} m/s |");
    }
    s += "\n|---|";
    for _ in &speeds {
        s += "---|";
    }
    s += "\n";
    for name in names {
        s += &format!("| {name} |");
        for &v in &speeds {
            match rows.iter().find(|r| r.method == name && r.speed_mps == v) {
                Some(r) => {
                    s += &format!(
                        " {:.1}% [{:.1}, {:.1}] · {:.1}% |",
                        100.0 * r.overhead,
                        100.0 * r.overhead_ci.lo,
                        100.0 * r.overhead_ci.hi,
                        100.0 * count.paper(r.overhead)
                    )
                }
                None => s += " — |",
            }
        }
        s += "\n";
    }
    s += "\n";
    s
}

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
        "bootstrap": cfg.bootstrap(),
        "results": results,
    }))?;
    Ok(write_atomic(path, json.as_bytes())?)
}

/// `value [lo, hi]` to 3 decimals.
fn with_ci(value: f64, ci: &Interval) -> String {
    format!("{value:.3} [{:.3}, {:.3}]", ci.lo, ci.hi)
}

/// The spread over training seeds of a learned row (`± std (n seeds)`), `—` for a
/// classical one.
fn seed_cell(r: &ResultRow) -> String {
    if r.learned {
        format!(
            "± {:.3} ({} seed{})",
            r.seed_std,
            r.seeds,
            if r.seeds == 1 { "" } else { "s" }
        )
    } else {
        "—".into()
    }
}

/// What `report.md` is written from besides the rows.
pub(super) struct Inputs<'a> {
    /// The run's sizes and settings.
    pub(super) cfg: &'a ReproduceConfig,
    /// Its channel source and motion.
    pub(super) setting: &'a Setting,
    /// Its learned models.
    pub(super) models: &'a dyn LearnedModels,
    /// The figures under `figures/`: (name, caption).
    pub(super) figures: &'a [(String, String)],
    /// The paper's claims and what the run made of them.
    pub(super) claims: &'a [Claim],
    /// How overhead is counted (Table II both ways).
    pub(super) count: OverheadCount,
    /// The window oracles' section.
    pub(super) oracles: &'a str,
}

/// The text of `report.md`.
pub(super) fn report_md(inputs: &Inputs, results: &[ResultRow]) -> Result<String> {
    let Inputs {
        cfg,
        setting,
        models,
        figures,
        claims,
        count,
        oracles,
    } = *inputs;
    let boot = cfg.bootstrap();
    let mut s = String::new();
    s += "# aoba reproduce report\n\n";
    if cfg.scale == Scale::Quick {
        s += &format!(
            "**Quick run** (reduced sizes: {} test trajectories of 1 s and {} of 4 s per speed; learned models trained on reduced sets). \
             Numbers are indicative; `aoba reproduce --full` runs the paper's scale.\n\n",
            cfg.test_trajectories, cfg.long_trajectories
        );
    } else {
        s += &format!(
            "**The paper's scale**: {} test trajectories of 1 s and {} of 4 s per speed.\n\n",
            cfg.test_trajectories, cfg.long_trajectories
        );
    }
    s += &claims::section(claims);
    s += &names::legend();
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
    s += &format!(
        "Intervals: every `value [lo, hi]` is the 95% percentile bootstrap over the test trajectories ({} resamples; \
         a ratio metric resampled as the ratio of the resampled sums). A learned row is the mean over its training seeds, \
         its interval that of the seed mean, and `± s (n seeds)` the standard deviation of the seeds' mean gains. \
         A difference is called better or worse only where the paired interval (both rows resampled on the same \
         trajectories) excludes zero.\n\n",
        boot.resamples
    );
    s += "## Models\n\n";
    for d in models.describe() {
        s += &format!("- {d}\n");
    }
    s += "\n## Figures\n\n";
    for (f, caption) in figures {
        s += &format!("![{f}](figures/{f}.png)\n\n*{caption}* ([CSV](figures/{f}.csv))\n\n");
    }
    s += &table2(results, count);
    s += "\n## Headline comparisons (paired 95% intervals)\n\n";
    s += "AOBA's tracker against the better physics tracker (EKF or constant-velocity drift) at the same overhead, 1 s:\n\n";
    let track = headline::tracking(results, &boot)?;
    if track.is_empty() {
        s += "No learned tracker in this run.\n\n";
    } else {
        s += &headline::table(&track);
        s += "\n";
    }
    s += "AOBA's switching rules against tracking only and periodic scanning, 4 s:\n\n";
    let sw = headline::switching(results, &boot)?;
    if sw.is_empty() {
        s += "No switching rules in this run.\n\n";
    } else {
        s += &headline::table(&sw);
        s += "\n";
    }
    s += "\n## KPIs as the industry scores beam prediction, 1 s\n\n";
    s += &legend();
    s += "\n\n| method | speed (m/s) | gain [95% CI] | seeds | Top-1 | Top-3 | Top-5 | ≤1 dB | ΔP mean (dB) | ΔP p90 | ΔP p95 | DBA | RS reduction |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in results.iter().filter(|r| r.experiment == "1s") {
        let k = &r.kpis;
        let ci = &r.top_k_accuracy_ci;
        s += &format!(
            "| {}{} | {} | {} | {} | {} | {} | {} | {:.3} | {:.2} | {:.2} | {:.2} | {:.3} | {:.1}% |\n",
            r.method,
            if r.genie { " *genie*" } else { "" },
            r.speed_mps,
            with_ci(r.mean_gain, &r.mean_gain_ci),
            seed_cell(r),
            with_ci(k.top_k_accuracy[0], &ci[0]),
            with_ci(k.top_k_accuracy[2], &ci[2]),
            with_ci(k.top_k_accuracy[4], &ci[4]),
            k.top1_within_1db,
            k.bpd_mean_db,
            k.bpd_p90_db,
            k.bpd_p95_db,
            k.dba,
            100.0 * k.overhead_reduction
        );
    }
    s += "\n";
    s += oracles;
    s += "## All results\n\n| experiment | method | speed (m/s) | gain [95% CI] | seeds | accuracy [95% CI] | overhead [95% CI] | SE (bit/s/Hz) |\n|---|---|---|---|---|---|---|---|\n";
    for r in results {
        s += &format!(
            "| {} | {}{} | {} | {} | {} | {} | {} | {:.2} |\n",
            r.experiment,
            r.method,
            if r.genie { " *genie*" } else { "" },
            r.speed_mps,
            with_ci(r.mean_gain, &r.mean_gain_ci),
            seed_cell(r),
            with_ci(r.accuracy, &r.accuracy_ci),
            with_ci(r.overhead, &r.overhead_ci),
            r.spectral_efficiency
        );
    }
    s += &format!(
        "\n## Settings\n\n```json\n{}\n```\n",
        serde_json::to_string_pretty(cfg)?
    );
    Ok(s)
}

//! `reproduce`: the paper's experiments in one job. Builds the test sets
//! (1 s and 4 s per speed), takes the learned predictors from a
//! [`LearnedModels`] provider, runs every method on the same trajectories
//! through the protocol, and writes figures (PNG + SVG), the numbers behind
//! them (CSV), `results.json` and `report.md` into the output folder.
//! Finished steps (sets, models, each row's evaluation on each set) are cached
//! in `OUT/cache` so an interrupted run resumes.

mod ceiling;
mod claims;
mod config;
mod eval_cache;
mod figure_panels;
mod figures;
mod headline;
mod lineup;
#[cfg(test)]
mod lockstep_tests;
mod long;
mod models;
mod names;
mod one_second;
mod report;
mod results;
mod sets;

pub use config::{ReproduceConfig, Scale};
pub use lineup::triggered_rules;
pub use models::{LearnedModels, NoModels};
pub use results::ResultRow;
pub use sets::{test_set, test_set_path};

use crate::setting::Setting;
use anyhow::{Context, Result};
use lineup::Lineup;
use results::Recorder;
use std::path::{Path, PathBuf};

/// What `reproduce` produced.
pub struct ReproduceOutput {
    /// All result rows.
    pub results: Vec<ResultRow>,
    /// The report's path.
    pub report: PathBuf,
}

/// How the run's 4 s trajectories count training overhead: their periods and beams.
fn overhead_count(setting: &Setting, cfg: &ReproduceConfig) -> claims::OverheadCount {
    let spec = sets::test_spec(
        setting,
        cfg,
        aoba_dataset::DatasetKind::Long,
        cfg.focus_speed_mps,
    );
    claims::OverheadCount {
        beams: spec.beams,
        tracking_beams: cfg.tracking_beams,
        periods: spec.periods,
        periodic_every: cfg.periodic_every,
    }
}

/// Run the experiments: the 1 s comparison, the 4 s runs with mode
/// switching, then the figures, Table II, `results.json` and `report.md`.
pub fn reproduce(
    setting: &Setting,
    models: &dyn LearnedModels,
    cfg: &ReproduceConfig,
    out: &Path,
    log: &(dyn Fn(&str) + Sync),
) -> Result<ReproduceOutput> {
    let cache = out.join("cache");
    std::fs::create_dir_all(&cache).with_context(|| format!("creating {}", cache.display()))?;
    let lineup = Lineup::new(cfg, models)?;
    let mut rec = Recorder {
        cfg,
        results: Vec::new(),
        log,
        setting,
        cache: Some(eval_cache::EvalCache::new(&cache, models.fingerprint())),
        resumed: 0,
    };
    let one = one_second::run(&mut rec, setting, &lineup, &cache)?;
    let long = long::run(&mut rec, setting, &lineup, &cache)?;
    if rec.resumed > 0 {
        log(&format!(
            "{} of {} evaluations were an interrupted run's, taken from {}",
            rec.resumed,
            rec.results.len(),
            cache.join("eval").display()
        ));
    }

    let figures = figures::draw_all(&out.join("figures"), cfg, &one, &long, &rec)?;
    figures::table2_overhead(&out.join("table2_overhead.csv"), &long)?;
    report::write_results_json(
        &out.join("results.json"),
        cfg,
        setting,
        models,
        &rec.results,
    )?;
    let count = overhead_count(setting, cfg);
    let claims = claims::claims(&claims::Evidence {
        rows: &rec.results,
        per_tau: &one.per_tau,
        focus_mps: cfg.focus_speed_mps,
        count,
        boot: cfg.bootstrap(),
    })?;
    let report = out.join("report.md");
    let text = report::report_md(
        &report::Inputs {
            cfg,
            setting,
            models,
            figures: &figures,
            claims: &claims,
            count,
            oracles: &ceiling::section(&rec.results, &one.per_tau),
        },
        &rec.results,
    )?;
    aoba_channel::outdir::write_atomic(&report, text.as_bytes())?;
    // The finished evaluations served a resumed run; a run started afresh after
    // this one (a newer aoba, other models) evaluates again.
    let done = cache.join("eval");
    if done.exists() {
        std::fs::remove_dir_all(&done).with_context(|| format!("removing {}", done.display()))?;
    }
    Ok(ReproduceOutput {
        results: rec.results,
        report,
    })
}

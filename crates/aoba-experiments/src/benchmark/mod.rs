//! `benchmark`: the suites of issue 25 in one job. For each suite (the
//! paper's straight lines, routes, blockers, routes with blockers) it trains
//! the learned predictors on that suite's own data (every seed of the
//! plan), runs `reproduce` on its test sets into `OUT/SUITE/`, adds a row
//! for the paper suite's tracker evaluated on the harder suites (does it
//! generalise?), then writes one `benchmark.md` with a leaderboard per
//! suite and the goal checks on paired 95% intervals, and
//! `benchmark.json` with every row and its suite.

mod leaderboard;
mod suites;
mod transfer;

pub use suites::{default_suites, Suite};

use crate::learned::{train_models, TrainPlan};
use crate::reproduce::{reproduce, test_set, LearnedModels, ReproduceConfig, ResultRow};
use crate::source::SourceChoice;
use crate::streets::moved;
use anyhow::Result;
use aoba_dataset::{DatasetKind, Summary};
use aoba_predict::Device;
use std::path::{Path, PathBuf};
use transfer::Transfer;

/// What a benchmark runs.
pub struct BenchmarkConfig {
    /// Sizes and seed of every suite's `reproduce`.
    pub reproduce: ReproduceConfig,
    /// What is trained per suite.
    pub plan: TrainPlan,
    /// The suites, the paper's first.
    pub suites: Vec<Suite>,
}

impl BenchmarkConfig {
    /// The quick benchmark: `reproduce`'s quick sizes, and per suite the
    /// tracking ODE-LSTM (uneven, 14 epochs), the one-step LSTM on the same
    /// beams (14) and the all-beam ODE-LSTM (3), each with the plan's 3 seeds.
    pub fn quick(seed: u64) -> Self {
        let mut reproduce = ReproduceConfig::quick();
        reproduce.seed = seed;
        let mut plan = TrainPlan::for_run(&reproduce);
        plan.strategies = vec![aoba_protocol::PAPER_STRATEGY];
        plan.paper_track = false;
        plan.lstm = false;
        // The benchmark's own budget, as its committed results ran: fixed epochs.
        plan.epochs = 14;
        plan.scan_epochs = 3;
        plan.early_stop = None;
        Self {
            reproduce,
            plan,
            suites: default_suites(),
        }
    }
}

/// One suite's rows.
pub struct SuiteResults {
    /// The suite.
    pub suite: Suite,
    /// Its speeds (m/s).
    pub speeds_mps: Vec<f64>,
    /// Its rows (with their per-trajectory values).
    pub rows: Vec<ResultRow>,
    /// Its `reproduce` report.
    pub report: PathBuf,
    /// The summary of its 4 s test set at each speed (beam changes, LoS,
    /// blockage events).
    pub summaries: Vec<(f64, Summary)>,
}

/// Run every suite of `cfg` on the scenario of `choice` into `out`.
pub fn benchmark(
    choice: &SourceChoice,
    cfg: &BenchmarkConfig,
    out: &Path,
    device: Device,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(Vec<SuiteResults>, PathBuf)> {
    let (site, base) = choice.build_site()?;
    let mut results: Vec<SuiteResults> = Vec::new();
    let mut paper_models = None;
    let models_dir = out.join("models");
    for suite in &cfg.suites {
        log(&format!("suite `{}`: {}", suite.slug, suite.motion.name()));
        let setting = moved(&site, base.clone(), suite.motion.clone())?;
        let (mut rcfg, mut plan) = (cfg.reproduce.clone(), cfg.plan.clone());
        if let Some(v) = &suite.speeds_mps {
            rcfg.speeds_mps = v.clone();
            rcfg.focus_speed_mps = v[0];
            plan.speeds_mps = v.clone();
        }
        let models = if plan.seeds > 0 && !plan.strategies.is_empty() {
            Some(train_models(&setting, &plan, &models_dir, device, log)?)
        } else {
            None
        };
        let dir = out.join(&suite.slug);
        let output = match (&models, &paper_models) {
            (Some(own), Some(paper)) => {
                let t = Transfer::new(own, paper, "the paper's set")?;
                reproduce(&setting, &t, &rcfg, &dir, log)?
            }
            (Some(own), None) => reproduce(&setting, own as &dyn LearnedModels, &rcfg, &dir, log)?,
            (None, _) => reproduce(&setting, &crate::reproduce::NoModels, &rcfg, &dir, log)?,
        };
        let mut summaries = Vec::new();
        for &v in &rcfg.speeds_mps {
            let d = test_set(&setting, &rcfg, DatasetKind::Long, v, &dir.join("cache"))?;
            summaries.push((v, Summary::of(&d)));
        }
        if suite.motion == crate::motion::Motion::paper() && paper_models.is_none() {
            paper_models = models;
        }
        results.push(SuiteResults {
            speeds_mps: rcfg.speeds_mps.clone(),
            suite: suite.clone(),
            rows: output.results,
            report: output.report,
            summaries,
        });
    }
    let md = leaderboard::markdown(cfg, &base.description, &results)?;
    let report = out.join("benchmark.md");
    aoba_channel::outdir::write_atomic(&report, md.as_bytes())?;
    let json = leaderboard::json(cfg, &results)?;
    aoba_channel::outdir::write_atomic(&out.join("benchmark.json"), json.as_bytes())?;
    Ok((results, report))
}

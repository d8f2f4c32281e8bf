//! `aoba reproduce`: the paper's experiments in one command (quick by
//! default, `--full` for the paper's scale), written into `--out DIR`.

use crate::args::{engine_for, DesignArgs, MotionArgs, SourceArgs};
use crate::common::{check_out_dir, lock_output};
use anyhow::Result;
use aoba_experiments::{reproduce, train_models, NoModels, Recipe, ReproduceConfig, TrainPlan};
use aoba_predict::TrainEngine;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `aoba reproduce`.
#[derive(Args)]
pub struct ReproduceArgs {
    #[command(flatten)]
    source: SourceArgs,
    #[command(flatten)]
    motion: MotionArgs,
    /// Output folder (figures, CSV, results.json, report.md; cache/ for resuming),
    /// locked against a second run while this one writes it.
    #[arg(long, default_value = "aoba-out")]
    out: PathBuf,
    /// Reduced sizes, minutes on 2 cores (the default).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// The paper's scale (long; resumable from OUT/cache).
    #[arg(long)]
    full: bool,
    /// Base seed.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Skip the learned predictors (classical baselines only).
    #[arg(long)]
    no_models: bool,
    /// Training recipe: `fast` (lr 2e-3, early stopping within a budget of epochs:
    /// quick 20, all-beam models 10; full 8 and 6) or `paper` (60 epochs of every model
    /// at lr 3e-5).
    #[arg(long, default_value = "fast")]
    recipe: Recipe,
    /// Override the number of training epochs (of every model; with early stopping,
    /// the budget).
    #[arg(long)]
    epochs: Option<usize>,
    /// Early stopping: end a model's training once its validation loss has not
    /// improved by 0.1% for this many epochs, keeping the best epoch; 0 trains every
    /// epoch (the `fast` recipe's default is 4, the `paper` recipe's 0).
    #[arg(long)]
    early_stop: Option<usize>,
    /// Training device: `cpu` or `wgpu` (builds with `--features wgpu`).
    #[arg(long, default_value = "cpu")]
    device: String,
    /// Training engine: `native` (the CPU engine written for these models; the
    /// default with --device cpu) or `burn` (builds with `--features burn`: autodiff on --device, the reference; the
    /// default with --device wgpu).
    #[arg(long)]
    engine: Option<TrainEngine>,
    #[command(flatten)]
    design: DesignArgs,
}

/// Run `aoba reproduce`.
pub fn run(a: ReproduceArgs) -> Result<()> {
    check_out_dir("--out", &a.out)?;
    let device = aoba_predict::device_named(&a.device)?;
    let engine = engine_for(a.engine, &a.device)?;
    let (cfg, plan) = configs(&a, engine);
    // OUT/models/data-KEY/DESIGN/MODEL/ is the deepest folder written.
    let _lock = lock_output(&a.out, 4)?;
    let setting = a.source.setting(a.motion.motion()?)?;
    let t0 = std::time::Instant::now();
    let log = |s: &str| eprintln!("[{:>6.1} s] {s}", t0.elapsed().as_secs_f64());
    log(&format!(
        "aoba reproduce ({}) into {}",
        cfg.scale,
        a.out.display()
    ));
    let out = if a.no_models {
        reproduce(&setting, &NoModels, &cfg, &a.out, &log)?
    } else {
        let models = train_models(&setting, &plan, &a.out.join("models"), device, &log)?;
        reproduce(&setting, &models, &cfg, &a.out, &log)?
    };
    log(&format!(
        "done: {} results; report at {}",
        out.results.len(),
        out.report.display()
    ));
    println!("{}", out.report.display());
    Ok(())
}

/// The experiments at the scale of `--quick` / `--full` (decided here once) with
/// `--seed`, and the training plan derived from them ([`TrainPlan::for_run`]: the
/// same speeds, seed and S) with `--recipe`, the design flags, `engine` and
/// `--epochs`.
fn configs(a: &ReproduceArgs, engine: TrainEngine) -> (ReproduceConfig, TrainPlan) {
    let scale = if a.full {
        ReproduceConfig::full()
    } else {
        ReproduceConfig::quick()
    };
    let cfg = ReproduceConfig {
        seed: a.seed,
        ..scale
    };
    let mut plan = TrainPlan::for_run(&cfg).with_recipe(a.recipe);
    plan.refinements = a.design.refinements();
    plan.engine = engine;
    if let Some(e) = a.epochs {
        plan.epochs = e;
        plan.scan_epochs = e;
    }
    if let Some(p) = a.early_stop {
        plan.early_stop = (p > 0).then_some(p);
    }
    (cfg, plan)
}

//! `aoba benchmark`: the suites of issue 25 (the paper's straight lines,
//! routes with turns and stops, moving blockers, both) on one scenario,
//! written into `--out DIR` (`benchmark.md`, `benchmark.json`, one
//! `reproduce` folder per suite).

use crate::args::SourceArgs;
use crate::common::{check_out_dir, lock_output};
use anyhow::{bail, Result};
use aoba_experiments::{benchmark, BenchmarkConfig};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `aoba benchmark`.
#[derive(Args)]
pub struct BenchmarkArgs {
    #[command(flatten)]
    source: SourceArgs,
    /// Output folder, locked against a second run while this one writes it.
    #[arg(long, default_value = "aoba-benchmark")]
    out: PathBuf,
    /// Base seed of the sets, the models and the intervals.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Training seeds of every learned model.
    #[arg(long, default_value_t = 3)]
    seeds: usize,
    /// Suites to run, comma separated (paper, routes, blockers, routes_blockers,
    /// pedestrians); the paper's first, if at all, for the transfer rows.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "paper,routes,blockers,routes_blockers,pedestrians"
    )]
    suites: Vec<String>,
    /// Test trajectories (1 s) per speed and suite.
    #[arg(long)]
    test_trajectories: Option<usize>,
    /// Long trajectories (4 s) per speed and suite.
    #[arg(long)]
    long_trajectories: Option<usize>,
    /// Override the number of training epochs (of every model).
    #[arg(long)]
    epochs: Option<usize>,
}

/// Run `aoba benchmark`.
pub fn run(a: BenchmarkArgs) -> Result<()> {
    check_out_dir("--out", &a.out)?;
    let mut cfg = BenchmarkConfig::quick(a.seed);
    let all = cfg.suites.clone();
    cfg.suites = Vec::new();
    for name in &a.suites {
        match all.iter().find(|s| &s.slug == name) {
            Some(s) => cfg.suites.push(s.clone()),
            None => bail!(
                "--suites: unknown suite `{name}` (known: {})",
                all.iter()
                    .map(|s| s.slug.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
    if !(1..=10).contains(&a.seeds) {
        bail!("--seeds {}: must be in 1..=10", a.seeds);
    }
    cfg.plan.seeds = a.seeds;
    cfg.plan.engine = aoba_predict::TrainEngine::Native;
    if let Some(e) = a.epochs {
        cfg.plan.epochs = e;
        cfg.plan.scan_epochs = e;
    }
    if let Some(n) = a.test_trajectories {
        cfg.reproduce.test_trajectories = n;
    }
    if let Some(n) = a.long_trajectories {
        cfg.reproduce.long_trajectories = n;
    }
    // OUT/SUITE/... and OUT/models/data-KEY/DESIGN/MODEL/ are the deepest folders written.
    let _lock = lock_output(&a.out, 4)?;
    let t0 = std::time::Instant::now();
    let log = |s: &str| eprintln!("[{:>6.1} s] {s}", t0.elapsed().as_secs_f64());
    log(&format!("aoba benchmark into {}", a.out.display()));
    let (results, report) = benchmark(
        &a.source.choice()?,
        &cfg,
        &a.out,
        aoba_predict::Device::Cpu,
        &log,
    )?;
    log(&format!(
        "done: {} suites, {} rows; report at {}",
        results.len(),
        results.iter().map(|r| r.rows.len()).sum::<usize>(),
        report.display()
    ));
    println!("{}", report.display());
    Ok(())
}

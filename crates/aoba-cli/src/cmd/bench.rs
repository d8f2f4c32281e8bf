//! `aoba bench`: benchmarks that print figures. `aoba bench trace` measures
//! ray-tracing throughput (positions per second) on a scene, `aoba bench
//! dataset` data-set generation, `aoba bench train` training samples per
//! second and `aoba bench infer` single-user prediction latency.

use crate::args::{ModelArg, ScenarioArgs, SourceArgs};
use anyhow::{bail, Result};
use aoba_dataset::{DatasetKind, DatasetSpec};
use aoba_experiments::{dataset_generation_time, trace_throughput, Motion};
use aoba_predict::bench::{infer_latency, train_speed, train_speed_native, Engine};
use aoba_predict::{Device, TrainPrecision};
use clap::{Args, Subcommand, ValueEnum};

/// Most positions of `aoba bench trace`.
const MAX_BENCH_POSITIONS: usize = 10_000_000;
/// Most repetitions of `aoba bench trace`.
const MAX_REPEATS: usize = 1000;

/// Arguments of `aoba bench`.
#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    what: BenchWhat,
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Positions per second of the ray tracer.
    Trace {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Reflection order.
        #[arg(long, default_value_t = 3)]
        max_order: usize,
        /// Number of random positions (rows 100..900 of the user grid, or the
        /// user area of a mesh scene; 1..=10000000).
        #[arg(long, default_value_t = 20000)]
        positions: usize,
        /// Repetitions of the timed pass (the median is reported).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Seed of the positions.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Trajectories per second of data-set generation (train and test kinds).
    Dataset {
        #[command(flatten)]
        source: SourceArgs,
        /// Trajectories per timed run.
        #[arg(long, default_value_t = 256)]
        trajectories: usize,
        /// Speed (m/s).
        #[arg(long, default_value_t = 10.0)]
        speed: f64,
        /// Repetitions (the median is reported).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
    },
    /// Training samples per second (forward, loss, backward, Adam step).
    Train {
        /// Model (all four when omitted; the names of `aoba train --model`).
        #[arg(long, value_enum)]
        model: Option<ModelArg>,
        /// Batch size.
        #[arg(long, default_value_t = 32)]
        batch: usize,
        /// Timed steps (the median is reported), after 2 warm-up steps.
        #[arg(long, default_value_t = 15)]
        steps: usize,
        /// Training engine (`both`: each one this build has; burn needs `--features burn`).
        #[arg(long, value_enum, default_value = "both")]
        engine: EngineArg,
        /// Products of the native engine: `fp32`, or `bf16` (bf16 operands, FP32 sums;
        /// needs AVX512_BF16). Rows at bf16 are tagged `train-native-bf16`.
        #[arg(long, default_value = "fp32")]
        precision: TrainPrecision,
    },
    /// Latency of one user's prediction at the instants of a period.
    Infer {
        /// Model (all four when omitted; the names of `aoba train --model`).
        #[arg(long, value_enum)]
        model: Option<ModelArg>,
        /// Inference engine (`both`: each one this build has; burn needs `--features burn`).
        #[arg(long, value_enum, default_value = "both")]
        engine: EngineArg,
        /// Query instants per prediction.
        #[arg(long, default_value_t = 99)]
        instants: usize,
        /// Timed calls (the median is reported), after 2 warm-up calls.
        #[arg(long, default_value_t = 50)]
        runs: usize,
    },
}

/// Engines of `aoba bench train|infer`.
#[derive(Clone, Copy, ValueEnum)]
enum EngineArg {
    /// burn (flex CPU backend; builds with `--features burn`).
    Burn,
    /// The native engine (inference: the frozen copy; training: the native trainer).
    Native,
    /// Both, one after the other.
    Both,
}

/// Run `aoba bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    match a.what {
        BenchWhat::Trace {
            scenario,
            max_order,
            positions,
            repeats,
            seed,
        } => {
            if !(1..=MAX_BENCH_POSITIONS).contains(&positions) {
                bail!("--positions {positions}: must be in 1..={MAX_BENCH_POSITIONS}");
            }
            if repeats > MAX_REPEATS {
                bail!("--repeats {repeats}: at most {MAX_REPEATS}");
            }
            bench_trace(&scenario, max_order, positions, repeats.max(1), seed)
        }
        BenchWhat::Dataset {
            source,
            trajectories,
            speed,
            repeats,
        } => bench_dataset(&source, trajectories, speed, repeats.max(1)),
        BenchWhat::Train {
            model,
            batch,
            steps,
            engine,
            precision,
        } => {
            if batch == 0 {
                bail!("--batch must be at least 1");
            }
            if precision == TrainPrecision::Bf16 && matches!(engine, EngineArg::Burn) {
                bail!("--precision bf16 is an option of the native engine: measure it with `--engine native`");
            }
            println!(
                "aoba bench train: batch {batch}, 10 pilots x 9 queries, median of {steps} steps, {} threads",
                rayon::current_num_threads()
            );
            for m in ModelArg::bench_models(model) {
                let mut runs = Vec::new();
                if matches!(engine, EngineArg::Burn)
                    || (matches!(engine, EngineArg::Both) && aoba_predict::HAS_BURN)
                {
                    runs.push(("train ", train_speed(m, batch, steps, Device::Cpu)?));
                }
                if !matches!(engine, EngineArg::Burn) {
                    let tag = match precision {
                        TrainPrecision::Fp32 => "train-native",
                        TrainPrecision::Bf16 => "train-native-bf16",
                    };
                    let t = train_speed_native(m, batch, steps, precision)
                        .map_err(|e| anyhow::anyhow!("--precision {precision}: {e}"))?;
                    runs.push((tag, t));
                }
                for (tag, t) in runs {
                    println!(
                        "{tag} {m:<22} {:>8.1} ms/step  {:>8.0} samples/s",
                        t.seconds_per_step * 1e3,
                        t.samples_per_second
                    );
                }
            }
            Ok(())
        }
        BenchWhat::Infer {
            model,
            engine,
            instants,
            runs,
        } => {
            if instants == 0 {
                bail!("--instants must be at least 1");
            }
            let engines = match engine {
                EngineArg::Burn => vec![Engine::Burn],
                EngineArg::Native => vec![Engine::Native],
                EngineArg::Both if aoba_predict::HAS_BURN => vec![Engine::Burn, Engine::Native],
                EngineArg::Both => vec![Engine::Native],
            };
            println!(
                "aoba bench infer: one user, 10 pilots, {instants} instants, median of {runs} calls"
            );
            for m in ModelArg::bench_models(model) {
                for &e in &engines {
                    let l = infer_latency(m, e, instants, runs)?;
                    let tag = match e {
                        Engine::Burn => "infer",
                        Engine::Native => "infer-native",
                    };
                    println!(
                        "{tag:<13} {m:<22} {:>8.3} ms / {instants} instants (median of {runs})",
                        l.seconds * 1e3
                    );
                }
            }
            Ok(())
        }
    }
}

fn bench_trace(
    scenario: &ScenarioArgs,
    max_order: usize,
    n: usize,
    repeats: usize,
    seed: u64,
) -> Result<()> {
    let site = scenario.site()?;
    let bs = site.base_station(scenario.bs)?.id;
    let name = site.name().to_string();
    let b = trace_throughput(&site, bs, max_order, n, repeats, seed)?;
    let (s, m) = (b.single_s, b.multi_s);
    println!(
        "aoba bench trace: scene {name} BS{bs}, order {max_order}, {n} positions (seed {seed}) in {}",
        b.positions_from
    );
    match b.tree_size {
        Some(t) => println!(
            "  image tree: {t} face sequences, built in {:.1} ms",
            b.build_s * 1e3
        ),
        None => println!("  mesh tracer built in {:.1} ms", b.build_s * 1e3),
    }
    println!(
        "  mean paths per position (all, untruncated): {:.2}",
        b.paths as f64 / n as f64
    );
    println!(
        "  first pass (fills the cell cache), {} threads: {:.1} us/position",
        rayon::current_num_threads(),
        b.cold_s / n as f64 * 1e6
    );
    println!(
        "  warm, 1 thread:   {:>10.0} positions/s  ({:.2} us/position)  median of {repeats}",
        n as f64 / s,
        s / n as f64 * 1e6
    );
    println!(
        "  warm, {} threads: {:>10.0} positions/s  ({:.2} us/position)  median of {repeats}",
        rayon::current_num_threads(),
        n as f64 / m,
        m / n as f64 * 1e6
    );
    Ok(())
}

fn bench_dataset(source: &SourceArgs, n: usize, speed: f64, repeats: usize) -> Result<()> {
    let setting = source.setting(Motion::paper())?;
    println!(
        "aoba bench dataset: {n} trajectories at {speed} m/s, {} threads, {}",
        rayon::current_num_threads(),
        setting.description
    );
    for kind in [DatasetKind::Train, DatasetKind::Test] {
        let m = dataset_generation_time(&setting.source, &setting.users, kind, n, speed, repeats)?;
        let spec = DatasetSpec::new(kind, speed, 0);
        println!(
            "  {kind:<5}: {:>8.1} trajectories/s ({} periods x {} instants); the paper's {} trajectories: ~{:.0} s",
            n as f64 / m,
            spec.periods,
            spec.instants_per_period(),
            spec.trajectories,
            spec.trajectories as f64 * m / n as f64
        );
    }
    Ok(())
}

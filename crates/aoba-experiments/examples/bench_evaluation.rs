//! Benchmark: the evaluation part of `reproduce` (every method on the 1 s and
//! 4 s sets), timed with the trajectories in lockstep batches and one by one,
//! alternately, on the same sets and models, with their numbers compared.
//!
//! The models are the quick run's (trained into `OUT/models` if absent, else
//! reused); their inference costs what the full run's do, since the
//! architectures are the same. The sets have `--trajectories` 1 s and
//! `--long` 4 s trajectories per speed (the full run: 2,560 and 512 at six
//! speeds), built once into `OUT/cache` by a first, untimed pass.
//!
//! ```text
//! cargo run --release -p aoba-experiments --example bench_evaluation -- \
//!     --out /tmp/bench-eval --speeds 10 --trajectories 640 --long 128 --rounds 2
//! ```
//! It prints, per round and order, the evaluation's wall time and, at the end,
//! each row's median seconds both ways, the medians of the totals, their ratio
//! and whether every result row agreed.

use anyhow::{bail, Context, Result};
use aoba_experiments::{
    reproduce, train_models, ReproduceConfig, RunOrder, ScenarioOptions, SourceChoice, TrainPlan,
};
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

struct Args {
    out: std::path::PathBuf,
    speeds: Vec<f64>,
    trajectories: usize,
    long: usize,
    rounds: usize,
}

fn args() -> Result<Args> {
    let mut a = Args {
        out: "bench-evaluation".into(),
        speeds: vec![10.0],
        trajectories: 640,
        long: 128,
        rounds: 2,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--out" => a.out = value()?.into(),
            "--speeds" => {
                a.speeds = value()?
                    .split(',')
                    .map(|s| {
                        s.trim()
                            .parse::<f64>()
                            .with_context(|| format!("--speeds: `{s}`"))
                    })
                    .collect::<Result<_>>()?
            }
            "--trajectories" => a.trajectories = value()?.parse().context("--trajectories")?,
            "--long" => a.long = value()?.parse().context("--long")?,
            "--rounds" => a.rounds = value()?.parse().context("--rounds")?,
            other => bail!(
                "unknown flag `{other}` (flags: --out DIR --speeds 10,20 --trajectories N \
                 --long N --rounds N)"
            ),
        }
    }
    if a.rounds == 0 || a.trajectories == 0 || a.long == 0 || a.speeds.is_empty() {
        bail!("--rounds, --trajectories, --long and --speeds must be positive / non-empty");
    }
    Ok(a)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn main() -> Result<()> {
    let a = args()?;
    let choice = SourceChoice {
        scenario: ScenarioOptions::default(),
        deepmimo: None,
        max_paths: 5,
        max_order: 3,
    };
    let setting = choice.build()?;
    let quiet = |_: &str| {};
    let say = |s: &str| eprintln!("{s}");
    let quick = ReproduceConfig::quick();
    let plan = TrainPlan::for_run(&quick);
    let models = train_models(
        &setting,
        &plan,
        &a.out.join("models"),
        Default::default(),
        &say,
    )?;
    let cfg = |order| ReproduceConfig {
        speeds_mps: a.speeds.clone(),
        test_trajectories: a.trajectories,
        long_trajectories: a.long,
        focus_speed_mps: a.speeds[0],
        run_order: order,
        ..quick.clone()
    };
    eprintln!("building the sets (untimed) ...");
    reproduce(&setting, &models, &cfg(RunOrder::Lockstep), &a.out, &quiet)?;
    let mut times = [Vec::new(), Vec::new()];
    let mut rows: [Option<String>; 2] = [None, None];
    // Seconds of each row (experiment, speed and name), per order, over the rounds.
    let mut per_row: BTreeMap<String, [Vec<f64>; 2]> = BTreeMap::new();
    for round in 0..a.rounds {
        for (i, order) in [RunOrder::Lockstep, RunOrder::OneByOne]
            .into_iter()
            .enumerate()
        {
            let t0 = Instant::now();
            let last = Mutex::new(t0);
            let lines = Mutex::new(Vec::<(String, f64)>::new());
            // A row's line comes when its evaluation ends: it took the time since
            // the line before it.
            let timer = |line: &str| {
                let now = Instant::now();
                let mut last = last.lock().expect("timer");
                if let Some(at) = line.find(" gain ") {
                    let name = line[..at].split_whitespace().collect::<Vec<_>>().join(" ");
                    let took = now.duration_since(*last).as_secs_f64();
                    lines.lock().expect("rows").push((name, took));
                }
                *last = now;
            };
            let out = reproduce(&setting, &models, &cfg(order), &a.out, &timer)?;
            let s = t0.elapsed().as_secs_f64();
            println!(
                "round {round} {order:?}: {s:.1} s ({} rows)",
                out.results.len()
            );
            for (name, took) in lines.into_inner().expect("rows") {
                per_row.entry(name).or_default()[i].push(took);
            }
            times[i].push(s);
            rows[i] = Some(serde_json::to_string(&out.results)?);
        }
    }
    println!(
        "{:<70} {:>9} {:>9} {:>6}",
        "row (median s)", "lockstep", "1-by-1", "ratio"
    );
    for (name, [lock, one]) in &per_row {
        let (l, o) = (median(lock.clone()), median(one.clone()));
        println!("{name:<70} {l:>9.2} {o:>9.2} {:>6.2}", o / l.max(1e-9));
    }
    let (lock, one) = (median(times[0].clone()), median(times[1].clone()));
    println!(
        "median: lockstep {lock:.1} s, one by one {one:.1} s, ratio {:.2}x; rows agree: {}",
        one / lock,
        rows[0] == rows[1]
    );
    Ok(())
}

//! `aoba`: the command line of the aoba toolkit. Thin: it parses arguments
//! and hands each subcommand to its module under `cmd/`.

mod args;
mod cmd;
mod common;
mod oom;
mod progress;

use clap::{Parser, Subcommand};

/// Out of memory is reported with exit code 1, not a core dump (`oom.rs`).
#[global_allocator]
static ALLOCATOR: oom::Reporting = oom::Reporting;

/// Low-overhead beam alignment for mobile mmWave users with continuous-time beam prediction.
#[derive(Parser)]
#[command(name = "aoba", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Trace paths from a base station to given positions (JSON or CSV on stdout).
    Trace(cmd::trace::TraceArgs),
    /// Summarise a scene and draw its top view (PNG and SVG).
    Scene(cmd::scene::SceneArgs),
    /// Generate a data set (train / val / test / long) as .npz.
    Dataset(cmd::dataset::DatasetArgs),
    /// Train a predictor (ODE-LSTM tracking / scanning, or the one-step LSTM).
    Train(cmd::train::TrainArgs),
    /// Run a trained model through the protocol on a data set (per-instant CSV + summary).
    Predict(cmd::predict::PredictArgs),
    /// One method on one data set under a chosen protocol: the industry KPIs
    /// (Top-K, Top-1 within 1 dB, beam-power difference, DBA) as JSON, CSV and a CDF figure.
    Evaluate(cmd::evaluate::EvaluateArgs),
    /// The paper's experiments in one command: figures, tables, results.json, report.md.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Benchmarks that print figures (positions per second, ...).
    Bench(cmd::bench::BenchArgs),
    /// The benchmark suites (the paper's set, routes, blockers, both, pedestrians): every
    /// method with 95% intervals, learned rows over 3 seeds, one report.
    Benchmark(cmd::benchmark::BenchmarkArgs),
}

/// Rust ignores SIGPIPE, so a closed pipe (`aoba evaluate | head`) made the next
/// `println!` panic with "failed printing to stdout"; with the signal's default
/// action the process ends quietly as other Unix tools do.
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: called once at the start of main, before any thread is spawned;
    // SIG_DFL is a valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
fn default_sigpipe() {}

fn main() {
    default_sigpipe();
    oom::install();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Trace(a) => cmd::trace::run(a),
        Command::Scene(a) => cmd::scene::run(a),
        Command::Dataset(a) => cmd::dataset::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::Predict(a) => cmd::predict::run(a),
        Command::Evaluate(a) => cmd::evaluate::run(a),
        Command::Reproduce(a) => cmd::reproduce::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Benchmark(a) => cmd::benchmark::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

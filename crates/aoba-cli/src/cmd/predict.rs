//! `aoba predict`: run a trained model through the alignment protocol on
//! trajectories of a data set and write, per period and query instant, the
//! predicted beam, its probability, the true best beam and the normalised
//! gain (CSV), plus a summary.

use crate::args::MethodArgs;
use crate::common::{check_out_file, remove_stale_beside};
use anyhow::{bail, Result};
use aoba_channel::outdir::write_atomic;
use aoba_dataset::read_npz;
use aoba_experiments::{load_fitting_model, predict, Runner};
use aoba_predict::bridge::{protocol_predictor, PilotView};
use aoba_predict::UserPredictor;
use aoba_protocol::{AlignerConfig, SwitchingRule};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Arguments of `aoba predict`.
#[derive(Args)]
pub struct PredictArgs {
    #[command(flatten)]
    method: MethodArgs,
    /// Only this trajectory (default: all).
    #[arg(long)]
    trajectory: Option<usize>,
    /// Write the per-instant predictions here (CSV).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the switching rule of the model's protocol: a full scan every N
    /// periods (1: every period; 0: only the first, then tracking).
    #[arg(long)]
    scan_every: Option<usize>,
    /// Inference engine: the native frozen copy (fast, CPU) or burn (builds with
    /// `--features burn`).
    #[arg(long, value_enum, default_value = "native")]
    engine: EngineArg,
}

/// Inference engine of `aoba predict`.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum EngineArg {
    /// The model frozen into plain arrays (same function, faster on one user).
    Native,
    /// The burn model on the CPU device (builds with `--features burn`).
    Burn,
}

/// Run `aoba predict`.
pub fn run(a: PredictArgs) -> Result<()> {
    if let Some(out) = &a.out {
        check_out_file("--out", out, "predictions.csv")?;
    }
    let set = read_npz(&a.method.dataset)?;
    let q = set.spec.beams;
    let indices: Vec<usize> = match a.trajectory {
        Some(i) if i >= set.samples.len() => bail!(
            "--trajectory {i}: the data set has {} trajectories",
            set.samples.len()
        ),
        Some(i) => vec![i],
        None => (0..set.samples.len()).collect(),
    };
    let (mut runner, mut aligner) = match (&a.method.model, a.method.baseline) {
        (Some(model), _) => {
            let (runner, aligner) = model_runner(model, &a, q)?;
            (runner, aligner)
        }
        (None, Some(b)) => {
            let m = b.method(&set.spec, b.default_aligner())?;
            (Runner::Baseline((m.factory)()), m.aligner)
        }
        (None, None) => bail!("pass --model DIR or --baseline NAME"),
    };
    match a.scan_every {
        None => {}
        Some(0) => aligner.switching = SwitchingRule::None,
        Some(1) => aligner.switching = SwitchingRule::AlwaysScan,
        Some(every) => aligner.switching = SwitchingRule::Periodic { every },
    }
    let p = predict(&mut runner, &aligner, &set, &indices, &a.method.dataset)?;
    if let Some(out) = &a.out {
        remove_stale_beside(out);
        write_atomic(out, p.csv.as_bytes())?;
    }
    println!(
        "{} trajectories: mean normalised gain {:.3}, top-1 accuracy {:.3}, overhead {:.3}",
        indices.len(),
        p.metrics.mean_gain(),
        p.metrics.accuracy(),
        p.metrics.overhead()
    );
    Ok(())
}

/// The model of `dir` inside the protocol, and the protocol it was trained for.
fn model_runner(
    dir: &std::path::Path,
    a: &PredictArgs,
    q: usize,
) -> Result<(Runner, AlignerConfig)> {
    let loaded = load_fitting_model(dir, &a.method.dataset, q)?;
    let (view, aligner) = (loaded.protocol.view, loaded.protocol.aligner.clone());
    if let (PilotView::Scanning { beams, .. }, Some(e)) = (view, a.scan_every) {
        if e != 1 {
            bail!(
                "--scan-every {e}: the model in {} was trained on full scans of all {beams} \
                 beams and cannot see the tracking periods this rule has; pass --scan-every 1 \
                 or leave the flag out",
                dir.display()
            );
        }
    }
    let kind = loaded.model.kind();
    let engine: Box<dyn UserPredictor> = match a.engine {
        EngineArg::Native => Box::new(loaded.model.native()?),
        EngineArg::Burn => loaded.model.burn_predictor()?,
    };
    Ok((
        Runner::Model(protocol_predictor(engine, view, kind).from_folder(dir)),
        aligner,
    ))
}

//! `aoba train`: train one predictor (ODE-LSTM on tracking or all beams, or
//! the one-step LSTM) on data sets generated on the fly, with a progress bar
//! (live loss) and a line per epoch, a checkpoint every epoch (`--resume`
//! continues after a kill), early stopping, and the training curve as CSV and
//! PNG next to the model.

use crate::args::{engine_for, DesignArgs, ModelArg, MotionArgs, SourceArgs};
use crate::common::{check_out_dir, lock_output};
use crate::progress::TrainBar;
use anyhow::{bail, Context, Result};
use aoba_experiments::{training_sets, write_curve, TrainingSets};
use aoba_predict::bridge::{train_recipe, ModelRecipe, Preset, TrainJob};
use aoba_predict::{EarlyStopConfig, TrainConfig};
use aoba_predict::{TrainEngine, TrainPrecision, CHECKPOINT_FILE, WEIGHTS_FILE};
use aoba_protocol::CandidateStrategy;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `aoba train`.
#[derive(Args)]
pub struct TrainArgs {
    #[command(flatten)]
    source: SourceArgs,
    #[command(flatten)]
    motion: MotionArgs,
    /// Model to train (the names of `aoba bench train|infer`).
    #[arg(long, value_enum, default_value = "track")]
    model: ModelArg,
    #[command(flatten)]
    design: DesignArgs,
    /// Candidate strategy (tracking model): `even` (c-5 .. c+5), `uneven`
    /// (J0 = 2 beams behind, 8 ahead; the paper's) or `interleaved` (steps of 2 ahead).
    #[arg(long, default_value = "uneven")]
    strategy: CandidateStrategy,
    /// Speed(s) in m/s, comma separated: one model per speed is the paper's
    /// protocol; several speeds train one model for all.
    #[arg(long, value_delimiter = ',', default_value = "10")]
    speed: Vec<f64>,
    /// Training trajectories (1 s).
    #[arg(long, default_value_t = 10_240)]
    trajectories: usize,
    /// Validation trajectories.
    #[arg(long, default_value_t = 1_024)]
    val_trajectories: usize,
    /// Epochs.
    #[arg(long, default_value_t = 60)]
    epochs: usize,
    /// Initial learning rate, in (0, 1] (halved on validation plateau).
    #[arg(long, default_value_t = 3e-5, allow_hyphen_values = true)]
    lr: f64,
    /// Batch size (>= 1).
    #[arg(long, default_value_t = 32)]
    batch: usize,
    /// Stop after this many epochs without a better validation loss and keep
    /// the best epoch's weights (0: run all epochs, the authors' protocol).
    #[arg(long, default_value_t = 10)]
    early_stop: usize,
    /// Seed of the data sets and of the training run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Model directory (config.json, weights.bpk, checkpoint, curve), locked
    /// against a second run while this one writes it.
    #[arg(long)]
    out: PathBuf,
    /// Continue from checkpoint.bin in --out. Every setting must be the one the
    /// checkpoint was made with (data source, --model, design flags, --strategy,
    /// --speed, --trajectories, --val-trajectories, --lr, --batch, --early-stop,
    /// --seed), else the run stops naming the difference; only --epochs (the new
    /// total) and --device may change.
    #[arg(long)]
    resume: bool,
    /// Training device: `cpu` or `wgpu` (builds with `--features wgpu`).
    #[arg(long, default_value = "cpu")]
    device: String,
    /// Training engine: `native` (the CPU engine written for these models, several
    /// times faster than burn; the default with --device cpu) or `burn` (builds with `--features burn`: autodiff on
    /// --device, the reference; the default with --device wgpu). An unfinished
    /// checkpoint resumes only on the engine that wrote it.
    #[arg(long)]
    engine: Option<TrainEngine>,
    /// Products of the native engine's training steps: `fp32` (the default) or `bf16`
    /// (operands rounded to bf16, sums in FP32; needs a CPU with AVX512_BF16). Weights,
    /// gradients, Adam's state and validation stay FP32; recorded with the run (a
    /// checkpoint resumes only at its own precision).
    #[arg(long, default_value = "fp32")]
    precision: TrainPrecision,
}

/// The settings that need no data, checked before any is made.
fn check_settings(a: &TrainArgs) -> Result<()> {
    let engine = engine_for(a.engine, &a.device)?;
    TrainConfig {
        engine,
        precision: a.precision,
        ..TrainConfig::default()
    }
    .check_precision()
    .map_err(|e| anyhow::anyhow!("--precision {}: {e}", a.precision))?;
    if !(a.lr.is_finite() && a.lr > 0.0 && a.lr <= 1.0) {
        bail!(
            "--lr {}: the learning rate must be finite and in (0, 1]",
            a.lr
        );
    }
    if a.batch == 0 {
        bail!("--batch 0: the batch size must be at least 1");
    }
    let most = aoba_dataset::limits::MAX_TRAJECTORIES;
    for (flag, n, what) in [
        ("--trajectories", a.trajectories, "training"),
        ("--val-trajectories", a.val_trajectories, "validation"),
    ] {
        if !(1..=most).contains(&n) {
            bail!(
                "{flag} {n}: the {what} set needs 1..={most} trajectories (the validation \
                 set picks the kept epoch and stops training early)"
            );
        }
    }
    check_out_dir("--out", &a.out)?;
    let ckpt = a.out.join(CHECKPOINT_FILE);
    if a.resume {
        if !ckpt.exists() {
            bail!(
                "--resume: {} holds no {CHECKPOINT_FILE} to continue (nothing was changed); \
                 train without --resume into a new --out to start afresh",
                a.out.display()
            );
        }
        aoba_predict::check_checkpoint_file(&ckpt)
            .context("--resume: the checkpoint cannot be used")?;
    } else if ckpt.exists() || a.out.join(WEIGHTS_FILE).exists() {
        bail!(
            "{} already holds a model or checkpoint: pass --resume to continue it, or choose another --out (nothing was overwritten)",
            a.out.display()
        );
    }
    Ok(())
}

/// Run `aoba train`.
pub fn run(a: TrainArgs) -> Result<()> {
    check_settings(&a)?;
    let device = aoba_predict::device_named(&a.device)?;
    let created = !a.out.exists();
    let lock = lock_output(&a.out, 0)?;
    let result = train(&a, device);
    drop(lock);
    if result.is_err() && created {
        // Leave no empty folder behind (remove_dir fails on a non-empty one).
        let _ = std::fs::remove_dir(&a.out);
    }
    result
}

/// Train into the locked `a.out`.
fn train(a: &TrainArgs, device: aoba_predict::Device) -> Result<()> {
    let setting = a.source.setting(a.motion.motion()?)?;
    eprintln!(
        "generating {} training and {} validation trajectories ...",
        a.trajectories, a.val_trajectories
    );
    let sizes = TrainingSets {
        speeds_mps: &a.speed,
        train_trajectories: a.trajectories,
        val_trajectories: a.val_trajectories,
        seed: a.seed,
        motion: &setting.motion,
    };
    let (train, val) = training_sets(&sizes, &setting.source, &setting.users)?;
    let tc = TrainConfig {
        epochs: a.epochs,
        lr: a.lr,
        seed: a.seed,
        early_stop: (a.early_stop > 0).then(|| EarlyStopConfig::new(a.early_stop)),
        engine: engine_for(a.engine, &a.device)?,
        precision: a.precision,
        ..TrainConfig::default()
    };
    let recipe = ModelRecipe {
        refinements: a.design.refinements(),
        codebook_beams: train.spec.beams,
        ..ModelRecipe::new(a.model.kind(), Preset::Paper)
    }
    .with_strategy(a.strategy);
    eprintln!("training {}", recipe.describe());
    let t0 = std::time::Instant::now();
    let mut log = TrainBar::new(a.epochs);
    let job = TrainJob {
        train: &train,
        val: &val,
        config: tc,
        batch_size: a.batch,
        dir: &a.out,
        device,
    };
    let trained = train_recipe(&recipe, &job, &mut log)?.report();
    let (history, kept_epoch) = trained;
    if let Some(e) = kept_epoch {
        if e + 1 < history.len() {
            eprintln!(
                "{} epochs run; kept the weights of epoch {} (best validation loss)",
                history.len(),
                e + 1
            );
        }
    }
    write_curve(&a.out, &history)?;
    println!(
        "model in {} ({:.0} s); curve in curve.csv / curve.png",
        a.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

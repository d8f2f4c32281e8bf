//! `aoba.train(train_set, valid_set, out_dir, ...)`: train one model on two
//! data sets into a model folder, through the library call behind `aoba train`
//! (`aoba_predict::bridge::train_recipe` and `aoba_experiments::write_curve`),
//! with its defaults, its folder (`config.json`, `weights.bpk`, `protocol.json`,
//! the checkpoint, `curve.csv`/`.png`) and its refusals, the GIL released and
//! Ctrl-C stopping the run at its next batch (the checkpoint of the last
//! finished epoch stays, for `resume=True`).

use crate::dataset::DatasetArg;
use crate::errors::{value_error, OrPy};
use crate::interrupt::interruptible;
use crate::model::{load_model, Model};
use aoba_channel::outdir::{remove_stale_temps, OutputLock};
use aoba_experiments::write_curve;
use aoba_predict::bridge::{train_recipe, ModelKind, ModelRecipe, Preset, Refinements, TrainJob};
use aoba_predict::{BatchProgress, EarlyStopConfig, EpochStats, TrainConfig, TrainObserver};
use aoba_predict::{TrainEngine, CHECKPOINT_FILE, WEIGHTS_FILE};
use aoba_protocol::CandidateStrategy;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The model kind named as `aoba train --model` names it.
fn model_kind(name: &str) -> PyResult<ModelKind> {
    Ok(match name {
        "track" => ModelKind::Track,
        "scan" => ModelKind::Scan,
        "lstm" | "lstm-scan" => ModelKind::Lstm,
        "lstm-track" => ModelKind::LstmTrack,
        other => {
            return Err(value_error(format!(
                "kind `{other}`: expected track (ODE-LSTM on the tracking beams), scan \
                 (ODE-LSTM on all beams), lstm (one-step LSTM on all beams) or lstm-track"
            )))
        }
    })
}

/// The engine of `engine` on `device`, as `aoba train --engine/--device` picks it:
/// the native engine on the CPU by default, burn elsewhere.
fn engine_for(engine: Option<&str>, device: &str) -> PyResult<TrainEngine> {
    let engine = engine
        .map(|e| e.parse::<TrainEngine>())
        .transpose()
        .map_err(|e| value_error(format!("engine: {e}")))?;
    let cpu = matches!(device, "cpu" | "flex");
    if engine == Some(TrainEngine::Burn) && !aoba_predict::HAS_BURN {
        return Err(value_error(format!(
            "engine `burn`: {}",
            aoba_predict::NoBurn
        )));
    }
    Ok(match engine {
        Some(TrainEngine::Native) if !cpu => {
            return Err(value_error(format!(
                "engine `native` trains on the CPU; device `{device}` needs engine=\"burn\""
            )))
        }
        Some(e) => e,
        None if cpu => TrainEngine::Native,
        None => TrainEngine::Burn,
    })
}

/// The settings of `aoba.train` that need no data, checked before any work.
struct Settings {
    epochs: usize,
    lr: f64,
    batch: usize,
}

impl Settings {
    fn check(&self) -> PyResult<()> {
        if self.epochs == 0 {
            return Err(value_error("epochs=0: train at least 1 epoch"));
        }
        if !(self.lr.is_finite() && self.lr > 0.0 && self.lr <= 1.0) {
            return Err(value_error(format!(
                "lr={}: the learning rate must be finite and in (0, 1]",
                aoba_dataset::compact(self.lr)
            )));
        }
        if self.batch == 0 {
            return Err(value_error("batch=0: the batch size must be at least 1"));
        }
        Ok(())
    }
}

/// The folder `out_dir` can take a new run (or, with `resume`, holds one to continue).
fn check_out_dir(out: &Path, resume: bool) -> PyResult<()> {
    if out.exists() && !out.is_dir() {
        return Err(value_error(format!(
            "out_dir {}: is a file, and training writes a model folder; name a new folder \
             (the file is left as it is)",
            out.display()
        )));
    }
    let ckpt = out.join(CHECKPOINT_FILE);
    if resume {
        if !ckpt.exists() {
            return Err(value_error(format!(
                "resume=True: {} holds no {CHECKPOINT_FILE} to continue (nothing was changed); \
                 train with resume=False into a new out_dir to start afresh",
                out.display()
            )));
        }
        aoba_predict::check_checkpoint_file(&ckpt)
            .map_err(anyhow::Error::from)
            .map_err(|e| e.context("resume=True: the checkpoint cannot be used"))
            .or_py()?;
    } else if ckpt.exists() || out.join(WEIGHTS_FILE).exists() {
        return Err(value_error(format!(
            "out_dir {}: already holds a model or checkpoint: pass resume=True to continue it, \
             or choose another out_dir (nothing was overwritten)",
            out.display()
        )));
    }
    Ok(())
}

/// Why a run stopped early: Ctrl-C (carried out of the trainer by unwinding).
struct Interrupted;

/// Watches the run: stops it at the next batch once `stop` is set, and with
/// `progress` prints a line per epoch on stderr.
struct Watch<'a> {
    stop: &'a AtomicBool,
    progress: bool,
    epochs: usize,
}

impl TrainObserver for Watch<'_> {
    fn on_batch(&mut self, _p: &BatchProgress) {
        if self.stop.load(Ordering::Relaxed) {
            // `resume_unwind` runs no panic hook: nothing is printed.
            std::panic::resume_unwind(Box::new(Interrupted));
        }
    }

    fn on_epoch(&mut self, e: &EpochStats) {
        if self.progress {
            let val = e.valid.map_or(String::new(), |v| {
                format!("  val loss {:.4} acc {:.3}", v.loss, v.accuracy)
            });
            eprintln!(
                "epoch {:>3}/{}: lr {:.1e}  train loss {:.4} acc {:.3}{val}  ({:.1} s)",
                e.epoch + 1,
                self.epochs,
                e.lr,
                e.train.loss,
                e.train.accuracy,
                e.seconds
            );
        }
    }
}

/// Train a model of `kind` on `train_set` (validated on `valid_set`) into the
/// folder `out_dir`, as `aoba train` does (the same defaults), and load it.
#[pyfunction]
#[pyo3(signature = (train_set, valid_set, out_dir, *, kind="track", strategy="uneven", preset="refined", seed=1, epochs=60, lr=3e-5, batch=32, early_stop=10, device="cpu", engine=None, resume=false, progress=false))]
#[allow(clippy::too_many_arguments)]
pub fn train(
    py: Python<'_>,
    train_set: DatasetArg,
    valid_set: DatasetArg,
    out_dir: PathBuf,
    kind: &str,
    strategy: &str,
    preset: &str,
    seed: u64,
    epochs: usize,
    lr: f64,
    batch: usize,
    early_stop: usize,
    device: &str,
    engine: Option<&str>,
    resume: bool,
    progress: bool,
) -> PyResult<Model> {
    let kind = model_kind(kind)?;
    let strategy: CandidateStrategy = strategy
        .parse()
        .map_err(|e| value_error(format!("strategy: {e}")))?;
    let preset: Preset = preset
        .parse()
        .map_err(|e| value_error(format!("preset: {e}")))?;
    Settings { epochs, lr, batch }.check()?;
    let engine = engine_for(engine, device)?;
    let device =
        aoba_predict::device_named(device).map_err(|e| value_error(format!("device: {e}")))?;
    check_out_dir(&out_dir, resume)?;
    let (train, train_path) = train_set.resolve(py)?;
    let (val, val_path) = valid_set.resolve(py)?;
    for (arg, set, path) in [
        ("train_set", &train, &train_path),
        ("valid_set", &val, &val_path),
    ] {
        if set.samples.is_empty() {
            return Err(value_error(format!(
                "{arg} {}: the data set has no trajectories",
                path.display()
            )));
        }
    }
    if train.spec.beams != val.spec.beams {
        return Err(value_error(format!(
            "valid_set {}: {} beams, but train_set {} has {}; make both with the same codebook",
            val_path.display(),
            val.spec.beams,
            train_path.display(),
            train.spec.beams
        )));
    }
    let recipe = ModelRecipe {
        refinements: Refinements::of(preset),
        codebook_beams: train.spec.beams,
        ..ModelRecipe::new(kind, Preset::Paper)
    }
    .with_strategy(strategy);
    let config = TrainConfig {
        epochs,
        lr,
        seed,
        early_stop: (early_stop > 0).then(|| EarlyStopConfig::new(early_stop)),
        engine,
        ..TrainConfig::default()
    };
    let stop = AtomicBool::new(false);
    let created = !out_dir.exists();
    let dir = out_dir.clone();
    let outcome = interruptible(py, &stop, || -> anyhow::Result<bool> {
        let lock = OutputLock::acquire(&dir)?;
        for f in remove_stale_temps(&dir, 0) {
            eprintln!("note: removed {}, left by a killed run", f.display());
        }
        let job = TrainJob {
            train: &train,
            val: &val,
            config,
            batch_size: batch,
            dir: &dir,
            device,
        };
        let mut watch = Watch {
            stop: &stop,
            progress,
            epochs,
        };
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            train_recipe(&recipe, &job, &mut watch)
        }));
        let trained = match run {
            Ok(r) => r?,
            Err(payload) if payload.is::<Interrupted>() => return Ok(false),
            Err(payload) => std::panic::resume_unwind(payload),
        };
        let (history, _) = trained.report();
        write_curve(&dir, &history)?;
        drop(lock);
        Ok(true)
    });
    // A signal's exception (Ctrl-C) comes first.
    match outcome? {
        Ok(true) => load_model(py, out_dir),
        Ok(false) => Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
            "training interrupted",
        )),
        Err(e) => {
            if created {
                // Leave no empty folder behind (remove_dir fails on a non-empty one).
                let _ = std::fs::remove_dir(&out_dir);
            }
            Err(crate::errors::to_py(e))
        }
    }
}

//! Training the learned predictors that `reproduce` compares (ODE-LSTM on
//! tracking beams per candidate strategy, ODE-LSTM on all beams, the
//! one-step LSTM), or reusing them from an earlier run, and handing them to
//! the experiments as predictor factories.

use crate::cache_key::cache_key;
use crate::epoch_log::EpochLog;
use crate::methods::Factory;
use crate::reproduce::{LearnedModels, ReproduceConfig, Scale};
use crate::setting::Setting;
use anyhow::{anyhow, Result};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bridge::{
    protocol_predictor, train_recipe, ModelKind, ModelRecipe, Preset, Refinements, TrainJob,
};
use aoba_predict::{Device, EarlyStopConfig, EpochStats, TrainConfig, TrainEngine};
use aoba_protocol::{CandidateStrategy, PAPER_STRATEGY, PAPER_TRACKING_BEAMS};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What to train and on how much data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainPlan {
    /// Training trajectories (1 s), speeds mixed: one model over all speeds.
    pub train_trajectories: usize,
    /// Validation trajectories.
    pub val_trajectories: usize,
    /// Speeds mixed into the training set (m/s).
    pub speeds_mps: Vec<f64>,
    /// Epochs of the tracking models (with [`TrainPlan::early_stop`], the budget).
    pub epochs: usize,
    /// Epochs of the all-beam models (about 10x costlier per epoch; with
    /// [`TrainPlan::early_stop`], their budget).
    pub scan_epochs: usize,
    /// Initial learning rate.
    pub lr: f64,
    /// Batch size.
    pub batch_size: usize,
    /// Candidate strategies to train tracking models for.
    pub strategies: Vec<CandidateStrategy>,
    /// Train the all-beam ODE-LSTM.
    pub scanning: bool,
    /// Train the one-step LSTM baseline (all beams).
    pub lstm: bool,
    /// Train the one-step LSTM on the tracking beams (the same-overhead baseline).
    #[serde(default)]
    pub lstm_track: bool,
    /// Design of the ODE-LSTMs.
    #[serde(default = "refined")]
    pub refinements: Refinements,
    /// Also train the authors' design (`paper` preset) on the uneven tracking
    /// beams, so the report shows both designs side by side (skipped when
    /// `refinements` already is the paper's).
    #[serde(default)]
    pub paper_track: bool,
    /// Tracking beams S.
    pub tracking_beams: usize,
    /// Seed (of the data and of training seed 0).
    pub seed: u64,
    /// Training seeds: every model is trained this many times ([`training_seed`]),
    /// and `reproduce` reports the mean and spread over them (absent in older
    /// files: 1).
    #[serde(default = "one_seed")]
    pub seeds: usize,
    /// The engine that trains every model: the native one in [`TrainPlan::quick`] and
    /// [`TrainPlan::full`] (absent in files written before the engine was recorded:
    /// burn, which trained them).
    #[serde(default = "engine_of_older_files")]
    pub engine: TrainEngine,
    /// Early stopping: every model trains until its validation loss has not improved
    /// (by 0.1% of itself) for this many epochs, within its budget of
    /// epochs, and keeps its best epoch's weights. `None` (older files, the paper's
    /// recipe): every model trains its epochs to the end. Models of a plan with early
    /// stopping live in their own folder (`stop{patience}/` under the data's), since a
    /// checkpoint resumes only under the rule it was trained with.
    #[serde(default)]
    pub early_stop: Option<usize>,
}

/// The relative improvement of the validation loss an early-stopped model needs in
/// `patience` epochs to train on: 0.1%.
pub const PLATEAU_THRESHOLD: f64 = 1e-3;

/// The fast recipe's early-stopping patience: 4 epochs, twice the learning-rate
/// schedule's (which halves the rate after 2 epochs without improvement), so that a
/// run stops only after a halved rate, too, brought nothing.
pub const EARLY_STOP_PATIENCE: usize = 4;

impl TrainPlan {
    /// The plan that trains what `reproduce` evaluates under `run`: the sizes and
    /// epochs of the run's scale ([`TrainPlan::quick`] or [`TrainPlan::full`]), with
    /// the run's speeds, seed and tracking beams S, so training and evaluation
    /// cannot disagree on them (`reproduce` also refuses models of another S).
    pub fn for_run(run: &ReproduceConfig) -> Self {
        let sizes = match run.scale {
            Scale::Quick => Self::quick(run.seed),
            Scale::Full => Self::full(run.seed),
        };
        Self {
            speeds_mps: run.speeds_mps.clone(),
            tracking_beams: run.tracking_beams,
            ..sizes
        }
    }

    /// Small sets; every model trains until its validation loss stops improving for 4
    /// epochs (two halvings of the learning rate), within 20 epochs (all-beam models
    /// 10): minutes on 2 cores.
    pub fn quick(seed: u64) -> Self {
        Self {
            train_trajectories: 1536,
            val_trajectories: 192,
            speeds_mps: vec![5.0, 10.0, 15.0, 20.0, 25.0, 30.0],
            epochs: 20,
            scan_epochs: 10,
            lr: 2e-3,
            batch_size: 32,
            strategies: vec![
                CandidateStrategy::Even,
                PAPER_STRATEGY,
                CandidateStrategy::Interleaved,
            ],
            scanning: true,
            lstm: true,
            lstm_track: true,
            refinements: Refinements::of(Preset::Refined),
            paper_track: true,
            engine: TrainEngine::Native,
            tracking_beams: PAPER_TRACKING_BEAMS,
            seed,
            seeds: 3,
            early_stop: Some(EARLY_STOP_PATIENCE),
        }
    }
    /// The paper's data (10,240 training trajectories per speed, here one model over all
    /// speeds) with the fast recipe: lr 2e-3 as in [`TrainPlan::quick`], 3 training seeds,
    /// and early stopping (patience 4) within 8 epochs of the tracking models and 6 of the
    /// all-beam ones (each epoch 40x the quick run's steps, on fresh trajectories).
    /// [`TrainPlan::with_recipe`] `(Recipe::Paper)` gives the paper's 60 epochs at lr 3e-5.
    pub fn full(seed: u64) -> Self {
        Self {
            train_trajectories: 10_240 * 6,
            val_trajectories: 2_560,
            epochs: 8,
            scan_epochs: 6,
            ..Self::quick(seed)
        }
    }
    /// The plan's epochs in words, for the report.
    fn epochs_said(&self) -> String {
        match self.early_stop {
            Some(p) => format!(
                "until the validation loss improves by less than {}% in {p} epochs, at most {} epochs (all-beam models {}), keeping the best epoch",
                PLATEAU_THRESHOLD * 100.0,
                self.epochs,
                self.scan_epochs
            ),
            None => format!(
                "{} epochs (all-beam models {})",
                self.epochs, self.scan_epochs
            ),
        }
    }

    /// This plan trained with `recipe` (the data and models unchanged).
    pub fn with_recipe(self, recipe: Recipe) -> Self {
        match recipe {
            Recipe::Fast => self,
            Recipe::Paper => Self {
                epochs: 60,
                scan_epochs: 60,
                lr: 3e-5,
                early_stop: None,
                ..self
            },
        }
    }
}

/// How the models are trained: the epochs and the learning rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Recipe {
    /// The plan's own epochs and early stopping at lr 2e-3 ([`TrainPlan::quick`],
    /// [`TrainPlan::full`]):
    /// at the quick scale it reaches a higher validation accuracy than the paper's
    /// recipe in a quarter of the time (`bench/README.md`, "Time to quality").
    #[default]
    Fast,
    /// The paper's: 60 epochs of every model at lr 3e-5.
    Paper,
}

impl std::fmt::Display for Recipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Fast => "fast",
            Self::Paper => "paper",
        })
    }
}

impl std::str::FromStr for Recipe {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "fast" => Ok(Self::Fast),
            "paper" => Ok(Self::Paper),
            _ => Err(format!("unknown recipe `{s}` (expected fast or paper)")),
        }
    }
}

fn one_seed() -> usize {
    1
}

fn engine_of_older_files() -> TrainEngine {
    TrainEngine::Burn
}

/// The seed of training seed `k` of a plan seeded `seed`: `seed` itself for `k = 0`
/// (so models trained before there were several seeds are reused), then well apart.
pub fn training_seed(seed: u64, k: usize) -> u64 {
    seed.wrapping_add((k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The folder of training seed `k` of the model trained in `dir` for seed 0: `dir`
/// itself for `k = 0`, else `dir` with `_seed{k}` appended (beside it, no deeper).
fn seed_folder(dir: &Path, k: usize) -> PathBuf {
    if k == 0 {
        return dir.to_path_buf();
    }
    let mut name = dir.file_name().unwrap_or_default().to_os_string();
    name.push(format!("_seed{k}"));
    dir.with_file_name(name)
}

fn refined() -> Refinements {
    Refinements::of(Preset::Refined)
}

/// The trained models, one set per training seed ([`LearnedModels::seed`]).
pub struct TrainedModels {
    /// The models of each seed; never empty.
    per_seed: Vec<SeedModels>,
    notes: Vec<String>,
    /// The plan's tracking beams S.
    tracking_beams: usize,
}

/// The models of one training seed.
#[derive(Default)]
struct SeedModels {
    tracking: BTreeMap<String, Factory>,
    scanning: Option<Factory>,
    lstm: Option<Factory>,
    lstm_track: Option<Factory>,
    paper_track: Option<Factory>,
    notes: Vec<String>,
    /// `folder: CRC-32 of weights.bpk` of every model, in training order.
    weights: Vec<String>,
}

impl LearnedModels for TrainedModels {
    fn tracking(&self, strategy: CandidateStrategy) -> Option<Factory> {
        self.per_seed[0].tracking(strategy)
    }
    fn scanning(&self) -> Option<Factory> {
        self.per_seed[0].scanning()
    }
    fn lstm(&self) -> Option<Factory> {
        self.per_seed[0].lstm()
    }
    fn lstm_tracking(&self) -> Option<Factory> {
        self.per_seed[0].lstm_tracking()
    }
    fn paper_tracking(&self) -> Option<Factory> {
        self.per_seed[0].paper_tracking()
    }
    fn tracking_beams(&self) -> Option<usize> {
        Some(self.tracking_beams)
    }
    fn describe(&self) -> Vec<String> {
        self.notes.clone()
    }
    fn seeds(&self) -> usize {
        self.per_seed.len()
    }
    fn fingerprint(&self) -> Option<String> {
        let all: Vec<&str> = self
            .per_seed
            .iter()
            .flat_map(|m| m.weights.iter().map(String::as_str))
            .collect();
        Some(all.join("; "))
    }
    fn seed(&self, k: usize) -> Option<&dyn LearnedModels> {
        match k {
            0 => None,
            _ => self.per_seed.get(k).map(|m| m as &dyn LearnedModels),
        }
    }
}

impl LearnedModels for SeedModels {
    fn tracking(&self, strategy: CandidateStrategy) -> Option<Factory> {
        self.tracking.get(&strategy.to_string()).cloned()
    }
    fn scanning(&self) -> Option<Factory> {
        self.scanning.clone()
    }
    fn lstm(&self) -> Option<Factory> {
        self.lstm.clone()
    }
    fn lstm_tracking(&self) -> Option<Factory> {
        self.lstm_track.clone()
    }
    fn paper_tracking(&self) -> Option<Factory> {
        self.paper_track.clone()
    }
    fn describe(&self) -> Vec<String> {
        self.notes.clone()
    }
}

fn set(
    setting: &Setting,
    kind: DatasetKind,
    n: usize,
    plan: &TrainPlan,
    salt: u64,
) -> Result<Dataset> {
    let mut spec = DatasetSpec::new(kind, plan.speeds_mps[0], plan.seed * 7919 + salt);
    spec.trajectories = n;
    spec.speeds_mps = plan.speeds_mps.clone();
    setting.motion.apply(&mut spec);
    Ok(
        DatasetGenerator::new(spec, setting.source.clone(), setting.users.clone())?
            .generate(&|_| {})?,
    )
}

/// How a model was trained, for the report: the epochs run out of `budget`, whether
/// early stopping ended the run, the epoch kept and its validation accuracy.
fn note(
    name: &str,
    history: &[EpochStats],
    kept: Option<usize>,
    reused: bool,
    seconds: f64,
    budget: usize,
) -> String {
    let from = if reused {
        " (reused from an earlier run)".to_string()
    } else {
        format!(" in {seconds:.0} s")
    };
    let Some(last) = history.last() else {
        return match reused {
            true => format!("{name}: reused from an earlier run"),
            false => format!("{name}: no epochs"),
        };
    };
    let n = history.len();
    let kept = kept.and_then(|e| history.get(e)).unwrap_or(last);
    let ended = if n < budget {
        "stopped early (validation loss on a plateau)"
    } else {
        "the budget reached"
    };
    let accuracy = kept
        .valid
        .map(|v| format!("{:.3}", v.accuracy))
        .unwrap_or_else(|| "not measured".into());
    format!(
        "{name}: {n} of {budget} epochs{from}, {ended}; kept epoch {}: validation accuracy {accuracy}, train loss {:.3}",
        kept.epoch + 1,
        kept.train.loss
    )
}

/// The folder under `dir` of the models trained on `train` and `val` in `setting`: named
/// by the [`cache_key`] of the source and both sets' specs, so that models of another
/// source (scene, base station, DeepMIMO folder) or other sets are never reused.
pub fn models_dir(setting: &Setting, train: &Dataset, val: &Dataset, dir: &Path) -> PathBuf {
    dir.join(format!(
        "data-{}",
        cache_key(setting, &(&train.spec, &val.spec))
    ))
}

/// Train (or reuse from `dir`) every model of `plan` on `device` (evaluation then runs
/// on the native CPU engine).
pub fn train_models(
    setting: &Setting,
    plan: &TrainPlan,
    dir: &Path,
    device: Device,
    log: &(dyn Fn(&str) + Sync),
) -> Result<TrainedModels> {
    anyhow::ensure!(plan.seeds >= 1, "a training plan of 0 seeds trains nothing");
    log(&format!(
        "training sets: {} + {} validation trajectories of 1 s, speeds {:?} mixed",
        plan.train_trajectories, plan.val_trajectories, plan.speeds_mps
    ));
    let train = set(
        setting,
        DatasetKind::Train,
        plan.train_trajectories,
        plan,
        1,
    )?;
    let val = set(setting, DatasetKind::Val, plan.val_trajectories, plan, 2)?;
    let dir = &models_dir(setting, &train, &val, dir);
    let mut notes = vec![format!(
        "trained on {} trajectories (speeds {:?} mixed, one model for all speeds), {}, lr {}, batch {}; ODE-LSTM design `{}`; {} training seed{}",
        plan.train_trajectories, plan.speeds_mps, plan.epochs_said(), plan.lr, plan.batch_size, plan.refinements,
        plan.seeds, if plan.seeds == 1 { "" } else { "s" }
    )];
    let mut per_seed = Vec::with_capacity(plan.seeds);
    for k in 0..plan.seeds {
        if plan.seeds > 1 {
            log(&format!(
                "training seed {k} of {} (seed {})",
                plan.seeds,
                training_seed(plan.seed, k)
            ));
        }
        let m = train_seed(plan, k, (&train, &val), dir, device, log)?;
        notes.extend(m.notes.iter().map(|n| match plan.seeds {
            1 => n.clone(),
            _ => format!("seed {k}: {n}"),
        }));
        per_seed.push(m);
    }
    Ok(TrainedModels {
        per_seed,
        notes,
        tracking_beams: plan.tracking_beams,
    })
}

/// Train (or reuse) every model of `plan` for training seed `k`, each in the
/// folder [`seed_folder`] of `k` under `dir`.
fn train_seed(
    plan: &TrainPlan,
    k: usize,
    (train, val): (&Dataset, &Dataset),
    dir: &Path,
    device: Device,
    log: &(dyn Fn(&str) + Sync),
) -> Result<SeedModels> {
    let tc = TrainConfig {
        epochs: plan.epochs,
        lr: plan.lr,
        seed: training_seed(plan.seed, k),
        engine: plan.engine,
        early_stop: plan.early_stop.map(|patience| EarlyStopConfig {
            patience,
            threshold: PLATEAU_THRESHOLD,
            restore_best: true,
        }),
        ..TrainConfig::default()
    };
    let dir = &match plan.early_stop {
        Some(p) => dir.join(format!("stop{p}")),
        None => dir.to_path_buf(),
    };
    let mut out = SeedModels::default();
    let sets = (train, val);
    // The one-step LSTMs do not depend on the ODE-LSTM design; the ODE-LSTMs live in
    // a folder per design, so that designs never overwrite each other's models.
    let ode_dir = dir.join(plan.refinements.slug());
    let recipe = |kind| ModelRecipe {
        refinements: plan.refinements,
        tracking_beams: plan.tracking_beams,
        codebook_beams: train.spec.beams,
        ..ModelRecipe::new(kind, Preset::Paper)
    };
    let mut notes = Vec::new();
    let mut weights = Vec::new();
    let mut train = |r: ModelRecipe, label, path: std::path::PathBuf, tc: &TrainConfig| {
        let folder = seed_folder(&path, k);
        let f = train_one(
            &r,
            label,
            &folder,
            tc.clone(),
            sets,
            plan,
            device,
            log,
            &mut notes,
        )?;
        weights.push(weights_checksum(&folder)?);
        Ok::<_, anyhow::Error>(f)
    };
    for &st in &plan.strategies {
        let r = recipe(ModelKind::Track).with_strategy(st);
        let f = train(r, "ODE-LSTM", ode_dir.join(track_folder(st)), &tc)?;
        out.tracking.insert(st.to_string(), f);
    }
    let uneven = PAPER_STRATEGY;
    let paper = Refinements::of(Preset::Paper);
    if plan.paper_track && plan.refinements != paper {
        let r = ModelRecipe {
            refinements: paper,
            ..recipe(ModelKind::Track).with_strategy(uneven)
        };
        // The folder a `paper` run trains the same model in, so the two share it.
        let sub = dir.join(paper.slug()).join(track_folder(uneven));
        out.paper_track = Some(train(r, "ODE-LSTM", sub, &tc)?);
    }
    if plan.lstm_track {
        let r = recipe(ModelKind::LstmTrack).with_strategy(uneven);
        out.lstm_track = Some(train(r, "LSTM", dir.join("lstm_track"), &tc)?);
    }
    let tc = TrainConfig {
        epochs: plan.scan_epochs,
        ..tc
    };
    if plan.scanning {
        let r = recipe(ModelKind::Scan);
        out.scanning = Some(train(r, "ODE-LSTM", ode_dir.join("ode_lstm_scan"), &tc)?);
    }
    if plan.lstm {
        let r = recipe(ModelKind::Lstm);
        out.lstm = Some(train(r, "LSTM", dir.join("lstm_scan"), &tc)?);
    }
    out.notes = notes;
    out.weights = weights;
    Ok(out)
}

/// `folder: CRC-32` of the model's weights file, which tells its training apart.
fn weights_checksum(folder: &Path) -> Result<String> {
    let path = folder.join(aoba_predict::WEIGHTS_FILE);
    let bytes = aoba_channel::limits::read_capped(
        &path,
        aoba_predict::MAX_WEIGHTS_BYTES,
        "a model's weights",
    )
    .map_err(|e| anyhow!("reading {}: {e}", path.display()))?;
    Ok(format!(
        "{}: {:08x}",
        folder.display(),
        crc32fast::hash(&bytes)
    ))
}

/// The folder, inside its design's, of the tracking ODE-LSTM for `strategy`.
fn track_folder(strategy: CandidateStrategy) -> String {
    format!(
        "ode_lstm_track_{}",
        strategy.to_string().replace(['(', ')', '='], "_")
    )
}

/// Train (or reuse) one model, note how it went, and return its factory.
#[allow(clippy::too_many_arguments)]
fn train_one(
    recipe: &ModelRecipe,
    label: &'static str,
    dir: &Path,
    train_config: TrainConfig,
    (train, val): (&Dataset, &Dataset),
    plan: &TrainPlan,
    device: Device,
    log: &(dyn Fn(&str) + Sync),
    notes: &mut Vec<String>,
) -> Result<Factory> {
    let name = recipe.describe();
    log(&format!("training {name}"));
    let t0 = std::time::Instant::now();
    let mut on_epoch = EpochLog::new(&name, log, std::time::Duration::from_secs(30));
    let budget = train_config.epochs;
    let job = TrainJob {
        train,
        val,
        config: train_config,
        batch_size: plan.batch_size,
        dir,
        device,
    };
    let m = train_recipe(recipe, &job, &mut on_epoch).map_err(|e| anyhow!("{name}: {e}"))?;
    notes.push(note(
        &name,
        &m.history,
        m.epoch,
        m.reused,
        t0.elapsed().as_secs_f64(),
        budget,
    ));
    // The native engine computes the same function as the burn model, several
    // times faster (aoba-predict tests/native.rs); evaluation hands it the users of
    // a period as one batch (`batched`), each answered as alone.
    let native = m.model.native().map_err(|e| anyhow!("{name}: {e}"))?;
    let view = recipe.view();
    let dir = dir.to_path_buf();
    Ok(Arc::new(move || {
        Box::new(
            protocol_predictor(native.clone(), view, label)
                .from_folder(&dir)
                .batched(),
        )
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_0_keeps_the_plans_seed_and_folder_and_old_plans_read_one_seed() {
        assert_eq!(training_seed(2024, 0), 2024);
        let s: Vec<u64> = (0..3).map(|k| training_seed(2024, k)).collect();
        assert!(s[0] != s[1] && s[1] != s[2] && s[0] != s[2]);
        let d = Path::new("m/data-x/refined/ode_lstm_scan");
        assert_eq!(seed_folder(d, 0), d);
        assert_eq!(
            seed_folder(d, 2),
            Path::new("m/data-x/refined/ode_lstm_scan_seed2")
        );
        let mut old = serde_json::to_value(TrainPlan::quick(1)).unwrap();
        old.as_object_mut().unwrap().remove("seeds");
        old.as_object_mut().unwrap().remove("engine");
        old.as_object_mut().unwrap().remove("early_stop");
        let back: TrainPlan = serde_json::from_value(old).unwrap();
        assert_eq!(back.seeds, 1);
        assert_eq!(back.early_stop, None, "older plans ran their epochs");
        // Plans written before the engine was recorded were trained on burn; a plan
        // made now trains on the native engine, the default build's.
        assert_eq!(back.engine, TrainEngine::Burn);
        assert_eq!(TrainPlan::quick(1).engine, TrainEngine::Native);
        assert_eq!(TrainPlan::quick(1).engine, TrainEngine::default());
    }

    #[test]
    fn a_plan_for_a_run_takes_its_speeds_seed_and_tracking_size() {
        let mut run = ReproduceConfig::full();
        run.seed = 77;
        run.speeds_mps = vec![5.0, 20.0];
        run.tracking_beams = 9;
        let plan = TrainPlan::for_run(&run);
        assert_eq!(plan.seed, 77);
        assert_eq!(plan.speeds_mps, vec![5.0, 20.0]);
        assert_eq!(plan.tracking_beams, 9);
        // The full scale's sizes, the paper's strategy among those trained.
        assert_eq!(
            plan.train_trajectories,
            TrainPlan::full(77).train_trajectories
        );
        assert!(plan.strategies.contains(&PAPER_STRATEGY));
        let quick = TrainPlan::for_run(&ReproduceConfig::quick());
        assert_eq!(quick, TrainPlan::quick(ReproduceConfig::quick().seed));
    }

    #[test]
    fn the_paper_recipe_keeps_the_data_and_sets_60_epochs_at_lr_3e_5() {
        let full = TrainPlan::full(7);
        let paper = full.clone().with_recipe("paper".parse().unwrap());
        assert_eq!((paper.epochs, paper.scan_epochs, paper.lr), (60, 60, 3e-5));
        assert_eq!(paper.train_trajectories, 61_440);
        assert_eq!(paper.val_trajectories, full.val_trajectories);
        assert_eq!(full.clone().with_recipe(Recipe::Fast), full);
        assert_eq!((full.epochs, full.scan_epochs, full.lr), (8, 6, 2e-3));
        assert_eq!(Recipe::Paper.to_string(), "paper");
        assert_eq!((TrainPlan::quick(7).seeds, full.seeds), (3, 3));
        // The fast recipe stops early at both scales; the paper's runs its epochs.
        assert_eq!(
            (TrainPlan::quick(7).early_stop, full.early_stop),
            (Some(EARLY_STOP_PATIENCE), Some(EARLY_STOP_PATIENCE))
        );
        assert_eq!(paper.early_stop, None);
        assert!("slow"
            .parse::<Recipe>()
            .unwrap_err()
            .contains("fast or paper"));
    }

    #[test]
    fn a_note_says_how_the_run_ended_and_which_epoch_it_kept() {
        let stats = |loss, accuracy| aoba_predict::EvalStats {
            loss,
            accuracy,
            samples: 8,
        };
        let epoch = |e: usize, acc: f64| EpochStats {
            epoch: e,
            lr: 1e-3,
            train: stats(10.0 - e as f64, 0.5),
            valid: Some(stats(9.0, acc)),
            seconds: 1.0,
        };
        let h = vec![
            epoch(0, 0.70),
            epoch(1, 0.80),
            epoch(2, 0.75),
            epoch(3, 0.74),
        ];
        let n = note("m", &h, Some(1), false, 12.0, 10);
        assert!(n.contains("4 of 10 epochs in 12 s, stopped early"), "{n}");
        assert!(n.contains("kept epoch 2: validation accuracy 0.800"), "{n}");
        let n = note("m", &h, None, true, 0.0, 4);
        assert!(
            n.contains("4 of 4 epochs (reused from an earlier run), the budget reached"),
            "{n}"
        );
        assert!(n.contains("kept epoch 4: validation accuracy 0.740"), "{n}");
        assert_eq!(
            note("m", &[], None, true, 0.0, 4),
            "m: reused from an earlier run"
        );
    }
}

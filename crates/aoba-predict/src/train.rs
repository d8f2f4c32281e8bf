//! Training loop core: Adam, learning-rate halving on a validation plateau, per-tensor
//! gradient clipping, per-epoch validation, non-finite-loss detection and atomic
//! checkpoints that let an interrupted run resume and reproduce the uninterrupted one.
//!
//! # Reproducibility
//! Every random draw is seeded from [`TrainConfig::seed`]: the initial weights
//! ([`init_seeded`]), dropout (the backend RNG is re-seeded before each batch's forward pass
//! from `(seed, epoch, batch)`, see [`crate::rng`]), and shuffling (the caller's
//! [`BatchSource`] draws from the run's [`SeedRng`], stored in [`TrainState`]). With the
//! same seed, data and configuration, two runs give the same loss curve bit for bit (on
//! the same machine and backend).
//!
//! # Checkpoints
//! After every epoch the trainer writes one file (temporary file + rename, so a kill never
//! leaves a torn checkpoint) holding the weights, the Adam state, the epoch counter, the
//! scheduler state, the RNG state and the history. A run killed mid-epoch loses only that
//! epoch: [`Trainer::resume_or_new`] reloads the file and continues from the next epoch.
//!
//! # Early stopping
//! With [`TrainConfig::early_stop`] set, the run ends once the validation loss (the
//! training loss without a validation source) has not improved for `patience` epochs;
//! with `restore_best`, the model it returns is the one of the best epoch. The best
//! weights are part of the checkpoint, so a resumed run stops and restores identically.
//!
//! # Progress
//! [`Trainer::fit_observed`] reports every training batch (running loss and accuracy,
//! batches done and, when the source knows it, batches per pass) and every epoch to a
//! [`TrainObserver`], e.g. a progress bar.
//!
//! # Gradient clipping
//! burn clips each parameter tensor's gradient on its own ([`GradClip::PerTensorNorm`]
//! rescales a tensor whose L2 norm exceeds the threshold; [`GradClip::Value`] clamps every
//! component); there is no global-norm clipping. The authors used none.

use crate::batch::{BatchError, BatchSource, HostBatch};
use crate::checkpoint;
use crate::files::{
    config_diff, diff_values, model_from_bytes, model_to_bytes, write_atomic, FieldDiff,
    ModelFileError,
};
use crate::loss::{query_cross_entropy, top1_counts};
use crate::predictor::{BeamPredictor, PredictorConfig};
use crate::rng::{derive_seed, with_backend_seed, SeedRng};
use burn::grad_clipping::GradientClipping;
use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Bytes, Device, Tensor};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Gradient clipping, applied by burn to each parameter tensor separately.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum GradClip {
    /// No clipping.
    None,
    /// Clamp every gradient component to `[-v, v]`.
    Value(f32),
    /// Rescale each parameter tensor's gradient to L2 norm at most `v` (per tensor, not global).
    PerTensorNorm(f32),
}

/// Reduce-on-plateau schedule (PyTorch `ReduceLROnPlateau`, mode min, relative threshold,
/// no cooldown).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlateauConfig {
    /// Multiplier applied to the learning rate on a plateau.
    pub factor: f64,
    /// Epochs without improvement tolerated before reducing.
    pub patience: usize,
    /// Relative improvement needed: `metric < best * (1 - threshold)`.
    pub threshold: f64,
    /// Lower bound of the learning rate.
    pub min_lr: f64,
}

impl Default for PlateauConfig {
    fn default() -> Self {
        Self {
            factor: 0.5,
            patience: 2,
            threshold: 1e-4,
            min_lr: 1e-7,
        }
    }
}

/// State of the plateau scheduler.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct PlateauState {
    /// Best metric so far.
    pub best: Option<f64>,
    /// Epochs since the last improvement.
    pub num_bad_epochs: usize,
}

impl PlateauState {
    /// Feeds one epoch's metric; returns the learning rate for the next epoch.
    pub fn step(&mut self, cfg: &PlateauConfig, metric: f64, lr: f64) -> f64 {
        let improved = match self.best {
            None => true,
            Some(best) => metric < best * (1.0 - cfg.threshold),
        };
        if improved {
            self.best = Some(metric);
            self.num_bad_epochs = 0;
        } else {
            self.num_bad_epochs += 1;
        }
        if self.num_bad_epochs > cfg.patience {
            self.num_bad_epochs = 0;
            let new_lr = (lr * cfg.factor).max(cfg.min_lr);
            if lr - new_lr > 1e-12 {
                return new_lr;
            }
        }
        lr
    }
}

/// Early stopping on the validation loss (relative threshold, like [`PlateauConfig`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EarlyStopConfig {
    /// Epochs without improvement after which the run ends.
    pub patience: usize,
    /// Relative improvement needed: `metric < best * (1 - threshold)`.
    pub threshold: f64,
    /// Return the weights of the best epoch instead of the last one.
    pub restore_best: bool,
}

impl EarlyStopConfig {
    /// Stop after `patience` epochs without improvement, restoring the best weights.
    pub fn new(patience: usize) -> Self {
        Self {
            patience,
            threshold: 1e-4,
            restore_best: true,
        }
    }
}

/// State of early stopping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct EarlyStopState {
    /// Best metric so far.
    pub best: Option<f64>,
    /// Epoch (0-based) of the best metric.
    pub best_epoch: Option<usize>,
    /// Epochs since the best one.
    pub bad_epochs: usize,
    /// Epoch after which the run stopped early, if it did.
    pub stopped_after: Option<usize>,
}

impl EarlyStopState {
    /// Feeds epoch `epoch`'s metric; returns whether it is the best so far.
    pub fn step(&mut self, cfg: &EarlyStopConfig, epoch: usize, metric: f64) -> bool {
        let improved = match self.best {
            None => true,
            Some(best) => metric < best * (1.0 - cfg.threshold),
        };
        if improved {
            self.best = Some(metric);
            self.best_epoch = Some(epoch);
            self.bad_epochs = 0;
        } else {
            self.bad_epochs += 1;
            if self.bad_epochs >= cfg.patience {
                self.stopped_after = Some(epoch);
            }
        }
        improved
    }
}

/// Training hyper-parameters (defaults: the authors' values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Total number of epochs of the run (a resumed run continues up to this).
    pub epochs: usize,
    /// Initial learning rate (3e-5).
    pub lr: f64,
    /// Adam beta 1 (0.9).
    pub beta1: f32,
    /// Adam beta 2 (0.999).
    pub beta2: f32,
    /// Adam epsilon (1e-8, PyTorch's default).
    pub adam_epsilon: f32,
    /// Learning-rate schedule.
    pub plateau: PlateauConfig,
    /// Gradient clipping (default: per-tensor L2 norm 1.0).
    pub grad_clip: GradClip,
    /// Seed of every random draw of the run.
    pub seed: u64,
    /// Early stopping (default: none, the authors ran a fixed number of epochs).
    #[serde(default)]
    pub early_stop: Option<EarlyStopConfig>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            epochs: 60,
            lr: 3e-5,
            beta1: 0.9,
            beta2: 0.999,
            adam_epsilon: 1e-8,
            plateau: PlateauConfig::default(),
            grad_clip: GradClip::PerTensorNorm(1.0),
            seed: 0,
            early_stop: None,
        }
    }
}

impl TrainConfig {
    fn optimizer(&self) -> ModuleOptimizer {
        let optim = AdamConfig::new()
            .with_beta_1(self.beta1)
            .with_beta_2(self.beta2)
            .with_epsilon(self.adam_epsilon)
            .init();
        match self.grad_clip {
            GradClip::None => optim,
            GradClip::Value(v) => optim.with_grad_clipping(GradientClipping::Value(v)),
            GradClip::PerTensorNorm(v) => optim.with_grad_clipping(GradientClipping::Norm(v)),
        }
    }
}

/// Loss and top-1 accuracy over one pass of a source.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalStats {
    /// Mean per-sample loss (loss summed over periods and instants).
    pub loss: f64,
    /// Fraction of query instants whose arg-max equals the label.
    pub accuracy: f64,
    /// Number of samples.
    pub samples: usize,
}

/// What happened in one epoch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochStats {
    /// Epoch index (0-based).
    pub epoch: usize,
    /// Learning rate used during the epoch.
    pub lr: f64,
    /// Training loss and accuracy (dropout on, weights changing during the pass).
    pub train: EvalStats,
    /// Validation loss and accuracy, if a validation source was given.
    pub valid: Option<EvalStats>,
    /// Wall-clock seconds of the epoch (training + validation).
    pub seconds: f64,
}

/// Everything besides weights and optimizer moments that a resumed run needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainState {
    /// Seed of the run.
    pub seed: u64,
    /// Completed epochs.
    pub epochs_done: usize,
    /// Learning rate for the next epoch.
    pub lr: f64,
    /// Scheduler state.
    pub plateau: PlateauState,
    /// Shuffling generator handed to the training source.
    pub rng: SeedRng,
    /// Per-epoch statistics so far.
    pub history: Vec<EpochStats>,
    /// Early-stopping state (unused without [`TrainConfig::early_stop`]).
    #[serde(default)]
    pub early_stop: EarlyStopState,
}

/// Progress inside a training pass, reported after every batch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatchProgress {
    /// Epoch index (0-based).
    pub epoch: usize,
    /// Batches done in this pass.
    pub batches_done: usize,
    /// Batches in a pass, if the source knows.
    pub batches_per_pass: Option<usize>,
    /// Samples done in this pass.
    pub samples: usize,
    /// Loss of the batch just done (per sample).
    pub batch_loss: f64,
    /// Mean per-sample loss of the pass so far.
    pub loss: f64,
    /// Top-1 accuracy of the pass so far.
    pub accuracy: f64,
    /// Learning rate of the epoch.
    pub lr: f64,
}

/// Receives training progress from [`Trainer::fit_observed`]. Both methods default to
/// doing nothing.
pub trait TrainObserver {
    /// After every training batch.
    fn on_batch(&mut self, _progress: &BatchProgress) {}
    /// After every epoch (validation done, checkpoint written).
    fn on_epoch(&mut self, _stats: &EpochStats) {}
}

/// A closure called after every epoch, as a [`TrainObserver`].
pub struct OnEpoch<F>(pub F);

impl<F: FnMut(&EpochStats)> TrainObserver for OnEpoch<F> {
    fn on_epoch(&mut self, stats: &EpochStats) {
        (self.0)(stats)
    }
}

/// Errors of training.
#[derive(Debug)]
pub enum TrainError {
    /// The loss of a batch was NaN or infinite; the weights were not updated by it.
    NonFiniteLoss {
        /// Epoch index.
        epoch: usize,
        /// Batch index within the epoch.
        batch: usize,
        /// The loss value.
        value: f64,
    },
    /// A batch source failed.
    Source {
        /// Epoch index.
        epoch: usize,
        /// Batch index within the epoch.
        batch: usize,
        /// The cause.
        source: BatchError,
    },
    /// A batch had inconsistent shapes or labels.
    BadBatch {
        /// Epoch index.
        epoch: usize,
        /// Batch index within the epoch.
        batch: usize,
        /// What is wrong.
        message: String,
    },
    /// A source yielded no batch in a pass.
    EmptySource {
        /// Epoch index.
        epoch: usize,
    },
    /// Reading or writing a checkpoint failed, or it does not match this run.
    Checkpoint(ModelFileError),
    /// A checkpoint was made by a run with other settings (model, training
    /// configuration other than `epochs`, or the caller's context).
    ResumeMismatch {
        /// The checkpoint.
        path: PathBuf,
        /// Each differing setting: expected (this run) and found (the checkpoint).
        diffs: Vec<FieldDiff>,
    },
}

impl fmt::Display for TrainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrainError::NonFiniteLoss {
                epoch,
                batch,
                value,
            } => write!(
                f,
                "non-finite training loss {value} at epoch {epoch}, batch {batch}: \
                 training stopped before applying this batch (lower the learning rate, \
                 enable gradient clipping, or check the input for NaN/inf)"
            ),
            TrainError::Source {
                epoch,
                batch,
                source,
            } => {
                write!(
                    f,
                    "batch source failed at epoch {epoch}, batch {batch}: {source}"
                )
            }
            TrainError::BadBatch {
                epoch,
                batch,
                message,
            } => {
                write!(f, "bad batch at epoch {epoch}, batch {batch}: {message}")
            }
            TrainError::EmptySource { epoch } => {
                write!(f, "batch source yielded no batch in epoch {epoch}")
            }
            TrainError::Checkpoint(e) => write!(f, "checkpoint: {e}"),
            TrainError::ResumeMismatch { path, diffs } => {
                write!(
                    f,
                    "{}: the checkpoint was made with other settings, so this run cannot \
                     resume it (resume with the same settings, or train into another folder); \
                     {} differing (expected: this run, found: the checkpoint): ",
                    path.display(),
                    diffs.len()
                )?;
                for (i, d) in diffs.iter().enumerate() {
                    if i > 0 {
                        write!(f, "; ")?;
                    }
                    write!(f, "{d}")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for TrainError {}

impl From<ModelFileError> for TrainError {
    fn from(e: ModelFileError) -> Self {
        TrainError::Checkpoint(e)
    }
}

struct Materialize;

impl ModuleVisitor for Materialize {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// Builds a model whose initial weights are a function of `seed` only.
///
/// burn initialises parameters lazily from its global backend RNG; this seeds that RNG and
/// forces every parameter to initialise under [`crate::rng::BACKEND_RNG_LOCK`].
pub fn init_seeded<C: PredictorConfig>(config: &C, device: &Device, seed: u64) -> C::Model {
    with_backend_seed(device, derive_seed(seed, &[0x1417]), || {
        let model = config.init(device);
        model.visit(&mut Materialize);
        model
    })
}

/// The next batch of a pass, checked; `None` at the end of the pass.
fn next_checked(
    source: &mut (dyn BatchSource + '_),
    epoch: usize,
    batch: usize,
) -> Result<Option<HostBatch>, TrainError> {
    let next = source.next_batch().map_err(|source| TrainError::Source {
        epoch,
        batch,
        source,
    })?;
    if let Some(b) = &next {
        b.validate().map_err(|message| TrainError::BadBatch {
            epoch,
            batch,
            message,
        })?;
    }
    Ok(next)
}

/// Running loss and accuracy of a pass.
#[derive(Default)]
struct Tally {
    loss_sum: f64,
    correct: usize,
    total: usize,
    samples: usize,
}

impl Tally {
    fn add(&mut self, loss: f64, samples: usize, (correct, total): (usize, usize)) {
        self.loss_sum += loss * samples as f64;
        self.correct += correct;
        self.total += total;
        self.samples += samples;
    }

    fn stats(&self) -> EvalStats {
        EvalStats {
            loss: self.loss_sum / self.samples.max(1) as f64,
            accuracy: self.correct as f64 / self.total.max(1) as f64,
            samples: self.samples,
        }
    }

    fn finish(&self, epoch: usize) -> Result<EvalStats, TrainError> {
        if self.samples == 0 {
            return Err(TrainError::EmptySource { epoch });
        }
        Ok(self.stats())
    }
}

/// Evaluates `model` (put in validation mode: dropout off, BatchNorm running statistics)
/// over one pass of `source`. `rng` is handed to the source's `start_epoch`.
pub fn evaluate<M: BeamPredictor>(
    model: &M,
    source: &mut dyn BatchSource,
    device: &Device,
    epoch: usize,
    rng: &mut SeedRng,
) -> Result<EvalStats, TrainError> {
    let model = model.valid();
    let device = device.clone().without_autodiff();
    source.start_epoch(epoch, rng);
    let mut tally = Tally::default();
    let mut batch_idx = 0;
    while let Some(batch) = next_checked(source, epoch, batch_idx)? {
        let (x, o, y) = batch.to_tensors(&device);
        let logits = model.forward_queries(x, o);
        let loss: f64 = query_cross_entropy(logits.clone(), y.clone()).into_scalar::<f32>() as f64;
        tally.add(loss, batch.batch_size(), top1_counts(logits, y));
        batch_idx += 1;
    }
    tally.finish(epoch)
}

#[derive(Serialize, Deserialize)]
struct CheckpointMeta {
    kind: String,
    model_config: serde_json::Value,
    train_config: TrainConfig,
    state: TrainState,
    /// The caller's description of what else shaped the run (data, protocol, batch
    /// size); a resumed run must give the same.
    #[serde(default)]
    context: serde_json::Value,
}

/// Reads the checkpoint at `path` and checks its framing and checksum, without
/// building a model: a cheap test of a file before a run spends time on data.
pub fn check_checkpoint_file(path: &Path) -> Result<(), ModelFileError> {
    let bytes = std::fs::read(path).map_err(|source| ModelFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    checkpoint::decode(path, &bytes).map(|_| ())
}

/// Owns a model on an autodiff device, its optimizer and the run state.
pub struct Trainer<M: BeamPredictor> {
    model: M,
    optim: ModuleOptimizer,
    state: TrainState,
    config: TrainConfig,
    device: Device,
    checkpoint: Option<PathBuf>,
    /// The caller's run context, stored in every checkpoint (see [`Trainer::resume_or_new_in`]).
    context: serde_json::Value,
    /// Weights of the best epoch so far as model-file bytes (kept only with early stopping
    /// and `restore_best`). A byte snapshot, not a clone: clones of a burn module share
    /// their BatchNorm running statistics, which later epochs keep updating.
    best: Option<Vec<u8>>,
}

impl<M: BeamPredictor> Trainer<M> {
    /// A fresh run: weights from [`init_seeded`] with `config.seed`. `device` is made an
    /// autodiff device if it is not one.
    pub fn new(model_config: &M::Config, config: TrainConfig, device: &Device) -> Self {
        let device = device.clone().autodiff();
        let model = init_seeded(model_config, &device, config.seed);
        Self::from_model(model, config, &device)
    }

    /// A fresh run starting from the given model's weights.
    pub fn from_model(model: M, config: TrainConfig, device: &Device) -> Self {
        let device = device.clone().autodiff();
        let model = model.fork(&device).train();
        let state = TrainState {
            seed: config.seed,
            epochs_done: 0,
            lr: config.lr,
            plateau: PlateauState::default(),
            rng: SeedRng::new(derive_seed(config.seed, &[0x5eed])),
            history: Vec::new(),
            early_stop: EarlyStopState::default(),
        };
        Self {
            optim: config.optimizer(),
            model,
            state,
            config,
            device,
            checkpoint: None,
            context: serde_json::Value::Null,
            best: None,
        }
    }

    /// Resumes from the checkpoint at `path` if the file exists, else starts a fresh run;
    /// either way a checkpoint is written to `path` after every epoch.
    pub fn resume_or_new(
        model_config: &M::Config,
        config: TrainConfig,
        device: &Device,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        Self::resume_or_new_in(model_config, config, serde_json::Value::Null, device, path)
    }

    /// [`Trainer::resume_or_new`] for a run described by `context`: whatever else shapes
    /// it (the data, the protocol, the batch size), as JSON. The context is stored in
    /// every checkpoint, and resuming one made with another context fails with
    /// [`TrainError::ResumeMismatch`] naming each differing field.
    pub fn resume_or_new_in(
        model_config: &M::Config,
        config: TrainConfig,
        context: serde_json::Value,
        device: &Device,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        let path = path.as_ref();
        let mut trainer = if path.exists() {
            Self::load_checkpoint_in(model_config, config, &context, device, path)?
        } else {
            Self::new(model_config, config, device)
        };
        trainer.context = context;
        Ok(trainer.with_checkpoint(path))
    }

    /// Writes a checkpoint to `path` after every epoch.
    pub fn with_checkpoint(mut self, path: impl AsRef<Path>) -> Self {
        self.checkpoint = Some(path.as_ref().to_path_buf());
        self
    }

    /// The model (on the autodiff device, training mode).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The model in validation mode on the plain device (for inference or saving).
    pub fn valid_model(&self) -> M {
        self.model.valid()
    }

    /// Run state (epochs done, learning rate, scheduler, RNG, history).
    pub fn state(&self) -> &TrainState {
        &self.state
    }

    /// Per-epoch statistics so far.
    pub fn history(&self) -> &[EpochStats] {
        &self.state.history
    }

    /// The training configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// Trains until `config.epochs` epochs are done. See [`Trainer::fit_observed`].
    pub fn fit(
        &mut self,
        train: &mut dyn BatchSource,
        valid: Option<&mut dyn BatchSource>,
    ) -> Result<(), TrainError> {
        self.fit_observed(train, valid, &mut OnEpoch(|_: &EpochStats| {}))
    }

    /// Like [`Trainer::fit_observed`], calling `on_epoch` after each epoch.
    pub fn fit_with(
        &mut self,
        train: &mut dyn BatchSource,
        valid: Option<&mut dyn BatchSource>,
        on_epoch: &mut dyn FnMut(&EpochStats),
    ) -> Result<(), TrainError> {
        self.fit_observed(train, valid, &mut OnEpoch(on_epoch))
    }

    /// Trains until `config.epochs` epochs are done or early stopping ends the run,
    /// reporting every batch and epoch to `observer` (an epoch is reported after its
    /// checkpoint is written). The plateau schedule and early stopping follow the
    /// validation loss, or the training loss when no validation source is given.
    pub fn fit_observed(
        &mut self,
        train: &mut dyn BatchSource,
        mut valid: Option<&mut dyn BatchSource>,
        observer: &mut dyn TrainObserver,
    ) -> Result<(), TrainError> {
        while !self.finished() {
            let stats = self.run_epoch_observed(train, valid.as_deref_mut(), observer)?;
            observer.on_epoch(&stats);
        }
        Ok(())
    }

    /// Whether the run is over: all epochs done, or stopped early.
    pub fn finished(&self) -> bool {
        self.state.epochs_done >= self.config.epochs
            || (self.config.early_stop.is_some() && self.state.early_stop.stopped_after.is_some())
    }

    /// Runs one epoch (training pass, validation, schedule step, checkpoint).
    pub fn run_epoch(
        &mut self,
        train: &mut dyn BatchSource,
        valid: Option<&mut (dyn BatchSource + '_)>,
    ) -> Result<EpochStats, TrainError> {
        self.run_epoch_observed(train, valid, &mut OnEpoch(|_: &EpochStats| {}))
    }

    /// [`Trainer::run_epoch`], reporting every training batch to `observer` (the epoch
    /// itself is not reported: that is the caller's, see [`Trainer::fit_observed`]).
    pub fn run_epoch_observed(
        &mut self,
        train: &mut dyn BatchSource,
        valid: Option<&mut (dyn BatchSource + '_)>,
        observer: &mut dyn TrainObserver,
    ) -> Result<EpochStats, TrainError> {
        let start = Instant::now();
        let epoch = self.state.epochs_done;
        let lr = self.state.lr;
        let seed = self.state.seed;
        // Work on a copy of the RNG so that a failed epoch leaves the state untouched.
        let mut rng = self.state.rng.clone();
        train.start_epoch(epoch, &mut rng);
        let batches_per_pass = train.batches_per_pass();
        let mut model = self.model.clone();
        let mut optim = self.optim.clone();
        let mut tally = Tally::default();
        let mut batch_idx = 0usize;
        while let Some(batch) = next_checked(train, epoch, batch_idx)? {
            let (x, o, y) = batch.to_tensors(&self.device);
            let dropout_seed = derive_seed(seed, &[epoch as u64, batch_idx as u64]);
            let logits =
                with_backend_seed(&self.device, dropout_seed, || model.forward_queries(x, o));
            let loss = query_cross_entropy(logits.clone(), y.clone());
            let value = loss.clone().into_scalar::<f32>() as f64;
            if !value.is_finite() {
                return Err(TrainError::NonFiniteLoss {
                    epoch,
                    batch: batch_idx,
                    value,
                });
            }
            let counts = top1_counts(logits, y);
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(lr, model, grads);
            tally.add(value, batch.batch_size(), counts);
            batch_idx += 1;
            let so_far = tally.stats();
            observer.on_batch(&BatchProgress {
                epoch,
                batches_done: batch_idx,
                batches_per_pass,
                samples: so_far.samples,
                batch_loss: value,
                loss: so_far.loss,
                accuracy: so_far.accuracy,
                lr,
            });
        }
        let train_stats = tally.finish(epoch)?;
        let valid_stats = match valid {
            Some(src) => {
                let mut vrng = SeedRng::new(derive_seed(seed, &[0xa11d, epoch as u64]));
                Some(evaluate(&model, src, &self.device, epoch, &mut vrng)?)
            }
            None => None,
        };
        let metric = valid_stats.map(|v| v.loss).unwrap_or(train_stats.loss);
        let mut plateau = self.state.plateau.clone();
        let next_lr = plateau.step(&self.config.plateau, metric, lr);
        let mut early = self.state.early_stop.clone();
        let mut best = self.best.clone();
        if let Some(cfg) = &self.config.early_stop {
            if early.step(cfg, epoch, metric) && cfg.restore_best {
                best = Some(model_to_bytes(&model)?);
            }
        }
        let stats = EpochStats {
            epoch,
            lr,
            train: train_stats,
            valid: valid_stats,
            seconds: start.elapsed().as_secs_f64(),
        };
        // Commit the epoch.
        self.model = model;
        self.optim = optim;
        self.best = best;
        self.state.epochs_done = epoch + 1;
        self.state.lr = next_lr;
        self.state.plateau = plateau;
        self.state.early_stop = early;
        self.state.rng = rng;
        self.state.history.push(stats.clone());
        if let Some(path) = self.checkpoint.clone() {
            self.save_checkpoint(&path)?;
        }
        Ok(stats)
    }

    /// Writes a checkpoint (weights, Adam state, run state) atomically to `path`.
    pub fn save_checkpoint(&self, path: impl AsRef<Path>) -> Result<(), TrainError> {
        let meta = CheckpointMeta {
            kind: M::KIND.to_string(),
            model_config: serde_json::to_value(self.model.config()).expect("config serialises"),
            train_config: self.config.clone(),
            state: self.state.clone(),
            context: self.context.clone(),
        };
        let meta = serde_json::to_vec(&meta).expect("checkpoint meta serialises");
        let weights = model_to_bytes(&self.model)?;
        let optim = self
            .optim
            .into_bytes()
            .map_err(|e| ModelFileError::Record(format!("optimizer state: {e}")))?;
        let best = self.best.as_deref().unwrap_or(&[]);
        let out = checkpoint::encode([&meta, &weights, &optim, best]);
        write_atomic(path.as_ref(), &out)?;
        Ok(())
    }

    /// Restores a run from the checkpoint at `path`.
    ///
    /// The stored model kind and configuration must equal `model_config`, and the stored
    /// training configuration must equal `config` in everything but `epochs` (the one
    /// setting a resumed run may change), else [`TrainError::ResumeMismatch`] names the
    /// fields. A damaged file is [`ModelFileError::Checksum`] or
    /// [`ModelFileError::Truncated`].
    pub fn load_checkpoint(
        model_config: &M::Config,
        config: TrainConfig,
        device: &Device,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        Self::load_checkpoint_in(model_config, config, &serde_json::Value::Null, device, path)
    }

    /// [`Trainer::load_checkpoint`] of a run described by `context` (see
    /// [`Trainer::resume_or_new_in`]).
    pub fn load_checkpoint_in(
        model_config: &M::Config,
        config: TrainConfig,
        context: &serde_json::Value,
        device: &Device,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| ModelFileError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let bad = |m: &str| ModelFileError::Json {
            path: path.to_path_buf(),
            message: m.to_string(),
        };
        let parts = checkpoint::decode(path, &bytes)?;
        let meta: CheckpointMeta =
            serde_json::from_slice(&parts[0]).map_err(|e| bad(&format!("metadata: {e}")))?;
        if meta.kind != M::KIND {
            return Err(ModelFileError::KindMismatch {
                expected: M::KIND.into(),
                found: meta.kind,
            }
            .into());
        }
        let stored: M::Config = serde_json::from_value(meta.model_config)
            .map_err(|e| bad(&format!("model config: {e}")))?;
        let mut diffs = config_diff(model_config, &stored);
        let comparable = TrainConfig {
            epochs: meta.train_config.epochs,
            ..config.clone()
        };
        diffs.extend(config_diff(&comparable, &meta.train_config));
        if meta.state.seed != config.seed && !diffs.iter().any(|d| d.path == "seed") {
            diffs.push(FieldDiff {
                path: "seed".into(),
                expected: config.seed.to_string(),
                found: meta.state.seed.to_string(),
            });
        }
        let mut context_diffs = Vec::new();
        diff_values("", context, &meta.context, &mut context_diffs);
        diffs.extend(context_diffs);
        if !diffs.is_empty() {
            return Err(TrainError::ResumeMismatch {
                path: path.to_path_buf(),
                diffs,
            });
        }
        let device = device.clone().autodiff();
        let model = model_from_bytes(stored.init(&device), parts[1].clone())?;
        let best = parts.get(3).filter(|p| !p.is_empty()).cloned();
        let optim = config
            .optimizer()
            .from_bytes(Bytes::from_bytes_vec(parts[2].clone()))
            .map_err(|e| ModelFileError::Record(format!("optimizer state: {e}")))?;
        Ok(Self {
            model,
            optim,
            state: meta.state,
            config,
            device,
            checkpoint: None,
            context: meta.context,
            best,
        })
    }

    /// Epoch (0-based) whose weights [`Trainer::into_valid_model`] returns: the best one
    /// under early stopping with `restore_best`, else the last one done.
    pub fn returned_epoch(&self) -> Option<usize> {
        match &self.best {
            Some(_) => self.state.early_stop.best_epoch,
            None => self.state.epochs_done.checked_sub(1),
        }
    }

    /// Consumes the trainer, returning the model in validation mode on the plain device:
    /// the best epoch's weights under early stopping with `restore_best`, else the last.
    ///
    /// # Panics
    /// If the stored best weights cannot be read back (they were written by this run).
    pub fn into_valid_model(self) -> M {
        match self.best {
            Some(bytes) => model_from_bytes(self.model.config().init(&self.device), bytes)
                .expect("best weights written by this run load back")
                .valid(),
            None => self.model.valid(),
        }
    }
}

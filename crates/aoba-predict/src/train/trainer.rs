//! The trainer: a model on an autodiff device, its optimizer and the run state, trained
//! epoch by epoch with [`Trainer::fit`].

use super::checkpoint::{self, CheckpointMeta};
use super::config::TrainConfig;
use super::config::TrainEngine;
use super::errors::{CheckpointError, TrainError};
use super::observe::{BatchProgress, EpochStats, TrainObserver};
use super::pass::{checked_view, evaluate, evaluate_net, next_checked, Tally};
use super::schedule::{EarlyStopState, PlateauState};
use super::state::TrainState;
use crate::batch::BatchSource;
use crate::beam_model::{BeamModel, BeamModelConfig};
use crate::files::{
    config_diff, diff_values, model_from_bytes, model_to_bytes, write_atomic, FieldDiff,
};
use crate::loss::{query_cross_entropy, top1_counts};
use crate::native::{Adam, Mode};
use crate::rng::{derive_seed, with_backend_seed, SeedRng, INIT_SEED_PART};
use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::{Bytes, Device, Tensor};
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Materialize;

impl ModuleVisitor for Materialize {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// Builds a model whose initial weights are a function of `seed` only.
///
/// burn initialises parameters lazily from its global backend RNG; this seeds that RNG and
/// forces every parameter to initialise while it holds the lock around that RNG (see
/// [`with_backend_seed`](crate::with_backend_seed)).
pub fn init_seeded<C: BeamModelConfig>(config: &C, device: &Device, seed: u64) -> C::Model {
    with_backend_seed(device, derive_seed(seed, &[INIT_SEED_PART]), || {
        let model = config.init(device);
        model.visit(&mut Materialize);
        model
    })
}

/// Owns a model on an autodiff device, its optimizer and the run state.
pub struct Trainer<M: BeamModel> {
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
    /// The native engine's Adam state (native runs; `None` until the first step).
    native_adam: Option<Adam>,
}

impl<M: BeamModel> Trainer<M> {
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
            native_adam: None,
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

    /// Trains until `config.epochs` epochs are done or early stopping ends the run,
    /// reporting every batch and epoch to `observer` (an epoch is reported after its
    /// checkpoint is written; pass `&mut ()` to watch nothing, or an [`OnEpoch`] closure).
    /// The plateau schedule and early stopping follow the validation loss, or the
    /// training loss when no validation source is given. A finished run does nothing.
    ///
    /// [`OnEpoch`]: super::OnEpoch
    pub fn fit(
        &mut self,
        train: &mut dyn BatchSource,
        mut valid: Option<&mut dyn BatchSource>,
        observer: &mut dyn TrainObserver,
    ) -> Result<(), TrainError> {
        while !self.finished() {
            let stats = self.epoch(train, valid.as_deref_mut(), observer)?;
            observer.on_epoch(&stats);
        }
        Ok(())
    }

    /// Whether the run is over: all epochs done, or stopped early.
    pub fn finished(&self) -> bool {
        self.state.epochs_done >= self.config.epochs
            || (self.config.early_stop.is_some() && self.state.early_stop.stopped_after.is_some())
    }

    /// One epoch (training pass, validation, schedule step, checkpoint), reporting every
    /// training batch to `observer` (the epoch itself is [`Trainer::fit`]'s to report).
    /// A failed epoch leaves the trainer as it was.
    fn epoch(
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
        let mut native = match self.config.engine {
            TrainEngine::Burn => None,
            TrainEngine::Native => {
                let net = model.to_net()?;
                let adam = self
                    .native_adam
                    .clone()
                    .unwrap_or_else(|| Adam::new(self.config.native_adam(), net.params.data.len()));
                Some((net, adam))
            }
        };
        let mut tally = Tally::default();
        let mut batch_idx = 0usize;
        while let Some(batch) = next_checked(train, epoch, batch_idx)? {
            let dropout_seed = derive_seed(seed, &[epoch as u64, batch_idx as u64]);
            let (value, counts) = match native.as_mut() {
                Some((net, adam)) => {
                    let v = checked_view(net, &batch, epoch, batch_idx)?;
                    let mask = net.dropout_mask(dropout_seed, &v);
                    let out = net.step(&v, Mode::Train(mask.as_deref()));
                    if !out.loss.is_finite() {
                        return Err(TrainError::NonFiniteLoss {
                            epoch,
                            batch: batch_idx,
                            value: out.loss,
                        });
                    }
                    net.update_running(&out.stats);
                    let mut grads = out.grads.expect("a training step has gradients");
                    adam.step(&mut net.params, &mut grads, lr);
                    (out.loss, (out.correct, out.total))
                }
                None => {
                    let (x, o, y) = batch.to_tensors(&self.device);
                    let logits = with_backend_seed(&self.device, dropout_seed, || {
                        model.forward_queries(x, o)
                    });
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
                    (value, counts)
                }
            };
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
        let (native_adam, native_net) = match native {
            Some((net, adam)) => {
                model = model.with_net(&net);
                (Some(adam), Some(net))
            }
            None => (self.native_adam.clone(), None),
        };
        let train_stats = tally.finish(epoch)?;
        let valid_stats = match valid {
            Some(src) => {
                let mut vrng = SeedRng::new(derive_seed(seed, &[0xa11d, epoch as u64]));
                Some(match &native_net {
                    Some(net) => evaluate_net(net, src, epoch, &mut vrng)?,
                    None => evaluate(&model, src, &self.device, epoch, &mut vrng)?,
                })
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
        self.native_adam = native_adam;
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
        let optim = match self.config.engine {
            TrainEngine::Burn => self
                .optim
                .into_bytes()
                .map_err(|e| CheckpointError::Optimizer(e.to_string()))?
                .to_vec(),
            TrainEngine::Native => self
                .native_adam
                .as_ref()
                .map(Adam::to_bytes)
                .unwrap_or_default(),
        };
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
    /// fields. A damaged file is [`CheckpointError::Checksum`] or
    /// [`CheckpointError::Truncated`] (inside [`TrainError::Checkpoint`]).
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
        let bytes = checkpoint::read(path)?;
        let bad = |m: &str| CheckpointError::Metadata {
            path: path.to_path_buf(),
            message: m.to_string(),
        };
        let parts = checkpoint::decode(path, &bytes)?;
        let meta: CheckpointMeta =
            serde_json::from_slice(&parts[0]).map_err(|e| bad(&format!("metadata: {e}")))?;
        if meta.kind != M::KIND {
            return Err(crate::files::ModelFileError::KindMismatch {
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
            engine: meta.train_config.engine,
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
        let stored_engine = meta.train_config.engine;
        let finished = meta.state.epochs_done >= config.epochs
            || (config.early_stop.is_some() && meta.state.early_stop.stopped_after.is_some());
        if stored_engine != config.engine && !finished {
            return Err(TrainError::ResumeMismatch {
                path: path.to_path_buf(),
                diffs: vec![FieldDiff {
                    path: format!(
                        "engine (the run is unfinished: resume it on its engine, `--engine {stored_engine}`)"
                    ),
                    expected: config.engine.to_string(),
                    found: stored_engine.to_string(),
                }],
            });
        }
        let device = device.clone().autodiff();
        let model = model_from_bytes(stored.init(&device), parts[1].clone())?;
        let best = parts.get(3).filter(|p| !p.is_empty()).cloned();
        // A finished run on the other engine trains no further: its optimizer state is
        // not needed, so it is not read.
        let (optim, native_adam) = match (stored_engine, config.engine) {
            (TrainEngine::Burn, TrainEngine::Burn) => (
                config
                    .optimizer()
                    .from_bytes(Bytes::from_bytes_vec(parts[2].clone()))
                    .map_err(|e| CheckpointError::Optimizer(e.to_string()))?,
                None,
            ),
            (TrainEngine::Native, TrainEngine::Native) if !parts[2].is_empty() => {
                let len = model.to_net()?.params.data.len();
                let adam =
                    Adam::from_bytes(config.native_adam(), len, &parts[2]).ok_or_else(|| {
                        CheckpointError::Optimizer(format!(
                            "native Adam state of {} bytes, expected {} for {len} parameters",
                            parts[2].len(),
                            8 + 8 * len
                        ))
                    })?;
                (config.optimizer(), Some(adam))
            }
            _ => (config.optimizer(), None),
        };
        Ok(Self {
            model,
            optim,
            state: meta.state,
            config,
            device,
            checkpoint: None,
            context: meta.context,
            best,
            native_adam,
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

//! The trainer: a network, its optimizer and the run state, trained epoch by epoch with
//! [`Trainer::fit`] on the native engine or (with the `burn` cargo feature) on burn's
//! autodiff.

use crate::batch::BatchSource;
use crate::device::Device;
use crate::engine::files::{config_diff, diff_values, write_atomic, FieldDiff, ModelFileError};
use crate::engine::network::Network;
use crate::engine::{Adam, Mode, NetState};
use crate::rng::{derive_seed, SeedRng};
use crate::train::checkpoint::{self, CheckpointMeta};
use crate::train::config::{TrainConfig, TrainEngine};
use crate::train::errors::{CheckpointError, TrainError};
use crate::train::observe::{BatchProgress, EpochStats, EvalStats, TrainObserver};
use crate::train::pass::{checked_view, evaluate_net, next_checked, Tally};
use crate::train::schedule::{EarlyStopState, PlateauState};
use crate::train::state::TrainState;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A configuration the [`Trainer`] trains: every [`NetConfig`](crate::NetConfig) (with the
/// `burn` cargo feature, one that also builds a burn module, as both of this crate's do).
#[cfg(feature = "burn")]
pub trait Trainable: crate::NetConfig + crate::BeamModelConfig {}
#[cfg(feature = "burn")]
impl<C: crate::NetConfig + crate::BeamModelConfig> Trainable for C {}
/// A configuration the [`Trainer`] trains: every [`NetConfig`](crate::NetConfig) (with the
/// `burn` cargo feature, one that also builds a burn module, as both of this crate's do).
#[cfg(not(feature = "burn"))]
pub trait Trainable: crate::NetConfig {}
#[cfg(not(feature = "burn"))]
impl<C: crate::NetConfig> Trainable for C {}

/// Owns a network, its optimizer state and the run state.
pub struct Trainer<C: Trainable> {
    net: Network<C>,
    state: TrainState,
    config: TrainConfig,
    /// The burn engine's device (the native engine runs on the CPU).
    device: Device,
    checkpoint: Option<PathBuf>,
    /// The caller's run context, stored in every checkpoint (see [`Trainer::resume_or_new_in`]).
    context: serde_json::Value,
    /// The network of the best epoch so far (kept only with early stopping and
    /// `restore_best`).
    best: Option<Network<C>>,
    /// The native engine's Adam state (native runs; `None` until the first step).
    native_adam: Option<Adam>,
    /// The burn engine's model and optimizer (burn runs).
    #[cfg(feature = "burn")]
    burn: crate::burn_ref::train::BurnSide<C>,
}

/// The engine of one epoch, with the state it changes.
enum Run<C: Trainable> {
    Native(Box<(NetState, Adam)>),
    #[cfg(feature = "burn")]
    Burn(crate::burn_ref::train::BurnRun<C>),
    #[cfg(not(feature = "burn"))]
    #[allow(dead_code)]
    Never(std::marker::PhantomData<C>),
}

impl<C: Trainable> Trainer<C> {
    /// A fresh run: the initial weights of `config.seed` ([`Network::init`], the same
    /// as `crate::init_seeded`'s).
    ///
    /// # Panics
    /// If `model_config` is invalid (`ModelSpec::validate`).
    pub fn new(model_config: &C, config: TrainConfig) -> Self {
        let net = Network::init(model_config, config.seed)
            .unwrap_or_else(|e| panic!("invalid model configuration: {e}"));
        Self::from_network(net, config)
    }

    /// A fresh run starting from the weights of `net`.
    pub fn from_network(net: Network<C>, config: TrainConfig) -> Self {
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
            net,
            state,
            config,
            device: Device::Cpu,
            checkpoint: None,
            context: serde_json::Value::Null,
            best: None,
            native_adam: None,
            #[cfg(feature = "burn")]
            burn: crate::burn_ref::train::BurnSide::None,
        }
    }

    /// Trains on `device` with the burn engine (the native engine runs on the CPU
    /// whatever this says). The CPU by default.
    pub fn on_device(mut self, device: Device) -> Self {
        self.device = device;
        self
    }

    /// Resumes from the checkpoint at `path` if the file exists, else starts a fresh run;
    /// either way a checkpoint is written to `path` after every epoch.
    pub fn resume_or_new(
        model_config: &C,
        config: TrainConfig,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        Self::resume_or_new_in(model_config, config, serde_json::Value::Null, path)
    }

    /// [`Trainer::resume_or_new`] for a run described by `context`: whatever else shapes
    /// it (the data, the protocol, the batch size), as JSON. The context is stored in
    /// every checkpoint, and resuming one made with another context fails with
    /// [`TrainError::ResumeMismatch`] naming each differing field.
    pub fn resume_or_new_in(
        model_config: &C,
        config: TrainConfig,
        context: serde_json::Value,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        let path = path.as_ref();
        let mut trainer = if path.exists() {
            Self::load_checkpoint_in(model_config, config, &context, path)?
        } else {
            Self::new(model_config, config)
        };
        trainer.context = context;
        Ok(trainer.with_checkpoint(path))
    }

    /// Writes a checkpoint to `path` after every epoch.
    pub fn with_checkpoint(mut self, path: impl AsRef<Path>) -> Self {
        self.checkpoint = Some(path.as_ref().to_path_buf());
        self
    }

    /// The network as it is now (the last epoch's weights).
    pub fn network(&self) -> &Network<C> {
        &self.net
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
    /// [`OnEpoch`]: crate::train::OnEpoch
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

    /// The engine of the next epoch, from the state after the last one.
    fn start_run(&self) -> Result<Run<C>, TrainError> {
        self.config.check_precision()?;
        match self.config.engine {
            TrainEngine::Native => {
                let mut net = self.net.state.clone();
                net.net.precision = self.config.precision;
                let adam = self
                    .native_adam
                    .clone()
                    .unwrap_or_else(|| Adam::new(self.config.native_adam(), net.params.data.len()));
                Ok(Run::Native(Box::new((net, adam))))
            }
            #[cfg(feature = "burn")]
            TrainEngine::Burn => Ok(Run::Burn(self.burn.run(
                &self.net,
                &self.config,
                self.device,
            )?)),
            #[cfg(not(feature = "burn"))]
            TrainEngine::Burn => Err(TrainError::NoBurn),
        }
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
        let mut run = self.start_run()?;
        // Work on a copy of the RNG so that a failed epoch leaves the state untouched.
        let mut rng = self.state.rng.clone();
        let train_stats = self.train_pass(&mut run, train, &mut rng, observer)?;
        let (net, valid_stats) = self.validate(&run, valid)?;
        let net = Network::from_state(self.net.config.clone(), net);
        let stats = EpochStats {
            epoch,
            lr,
            train: train_stats,
            valid: valid_stats,
            seconds: start.elapsed().as_secs_f64(),
        };
        self.commit(run, net, rng, &stats)?;
        Ok(stats)
    }

    /// The training pass of this epoch over `train`, one step per batch on `run`,
    /// each reported to `observer`; the pass's loss and accuracy.
    fn train_pass(
        &self,
        run: &mut Run<C>,
        train: &mut dyn BatchSource,
        rng: &mut SeedRng,
        observer: &mut dyn TrainObserver,
    ) -> Result<EvalStats, TrainError> {
        let (epoch, lr, seed) = (self.state.epochs_done, self.state.lr, self.state.seed);
        train.start_epoch(epoch, rng);
        let batches_per_pass = train.batches_per_pass();
        let mut tally = Tally::default();
        let mut batch_idx = 0usize;
        while let Some(batch) = next_checked(train, epoch, batch_idx)? {
            let dropout_seed = derive_seed(seed, &[epoch as u64, batch_idx as u64]);
            let (value, counts) = match run {
                Run::Native(b) => native_step(b, &batch, dropout_seed, lr, epoch, batch_idx)?,
                #[cfg(feature = "burn")]
                Run::Burn(b) => b.step(&batch, dropout_seed, lr, epoch, batch_idx)?,
                #[cfg(not(feature = "burn"))]
                Run::Never(_) => unreachable!(),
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
        tally.finish(epoch)
    }

    /// The network after this epoch's pass on `run`, and its statistics on `valid`.
    fn validate(
        &self,
        run: &Run<C>,
        valid: Option<&mut (dyn BatchSource + '_)>,
    ) -> Result<(NetState, Option<EvalStats>), TrainError> {
        let epoch = self.state.epochs_done;
        let mut vrng = SeedRng::new(derive_seed(self.state.seed, &[0xa11d, epoch as u64]));
        Ok(match run {
            Run::Native(b) => {
                let net = &b.0;
                let stats = match valid {
                    Some(src) => Some(evaluate_net(net, src, epoch, &mut vrng)?),
                    None => None,
                };
                (net.clone(), stats)
            }
            #[cfg(feature = "burn")]
            Run::Burn(b) => {
                let stats = match valid {
                    Some(src) => Some(b.evaluate(src, epoch, &mut vrng)?),
                    None => None,
                };
                (b.net()?, stats)
            }
            #[cfg(not(feature = "burn"))]
            Run::Never(_) => unreachable!(),
        })
    }

    /// Commits the epoch of `stats`: the schedule and early-stopping steps on its
    /// validation loss (the training loss without validation), the engine state of
    /// `run`, the network `net`, the RNG `rng`, then the checkpoint.
    fn commit(
        &mut self,
        run: Run<C>,
        net: Network<C>,
        rng: SeedRng,
        stats: &EpochStats,
    ) -> Result<(), TrainError> {
        let (epoch, lr) = (stats.epoch, stats.lr);
        let metric = stats.valid.map(|v| v.loss).unwrap_or(stats.train.loss);
        let mut plateau = self.state.plateau.clone();
        let next_lr = plateau.step(&self.config.plateau, metric, lr);
        let mut early = self.state.early_stop.clone();
        let mut best = self.best.clone();
        if let Some(cfg) = &self.config.early_stop {
            if early.step(cfg, epoch, metric) && cfg.restore_best {
                best = Some(net.clone());
            }
        }
        match run {
            Run::Native(b) => self.native_adam = Some(b.1),
            #[cfg(feature = "burn")]
            Run::Burn(b) => self.burn = crate::burn_ref::train::BurnSide::Live(b),
            #[cfg(not(feature = "burn"))]
            Run::Never(_) => unreachable!(),
        }
        self.net = net;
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
        Ok(())
    }

    /// The weights and optimizer state parts of a checkpoint.
    fn engine_parts(&self) -> Result<(Vec<u8>, Vec<u8>), TrainError> {
        match self.config.engine {
            TrainEngine::Native => Ok((
                self.net.to_bytes()?,
                self.native_adam
                    .as_ref()
                    .map(Adam::to_bytes)
                    .unwrap_or_default(),
            )),
            #[cfg(feature = "burn")]
            TrainEngine::Burn => self.burn.parts(&self.net, &self.config, self.device),
            #[cfg(not(feature = "burn"))]
            TrainEngine::Burn => Err(TrainError::NoBurn),
        }
    }

    /// Writes a checkpoint (weights, optimizer state, run state) atomically to `path`.
    pub fn save_checkpoint(&self, path: impl AsRef<Path>) -> Result<(), TrainError> {
        let meta = CheckpointMeta {
            kind: C::KIND.to_string(),
            model_config: serde_json::to_value(self.net.config()).expect("config serialises"),
            train_config: self.config.clone(),
            state: self.state.clone(),
            context: self.context.clone(),
        };
        let meta = serde_json::to_vec(&meta).expect("checkpoint meta serialises");
        let (weights, optim) = self.engine_parts()?;
        let best = match &self.best {
            Some(b) => b.to_bytes()?,
            None => Vec::new(),
        };
        let out = checkpoint::encode([&meta, &weights, &optim, &best]);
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
        model_config: &C,
        config: TrainConfig,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        Self::load_checkpoint_in(model_config, config, &serde_json::Value::Null, path)
    }

    /// [`Trainer::load_checkpoint`] of a run described by `context` (see
    /// [`Trainer::resume_or_new_in`]).
    pub fn load_checkpoint_in(
        model_config: &C,
        config: TrainConfig,
        context: &serde_json::Value,
        path: impl AsRef<Path>,
    ) -> Result<Self, TrainError> {
        let path = path.as_ref();
        let bytes = checkpoint::read(path)?;
        let bad = |m: &str| CheckpointError::Metadata {
            path: path.to_path_buf(),
            message: m.to_string(),
        };
        let mut parts = checkpoint::decode(path, &bytes)?;
        let meta: CheckpointMeta =
            serde_json::from_slice(&parts[0]).map_err(|e| bad(&format!("metadata: {e}")))?;
        if meta.kind != C::KIND {
            return Err(ModelFileError::KindMismatch {
                expected: C::KIND.into(),
                found: meta.kind,
            }
            .into());
        }
        let stored: C = serde_json::from_value(meta.model_config)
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
        let weights = std::mem::take(&mut parts[1]);
        let optim = std::mem::take(&mut parts[2]);
        // Both engines' weights are burnpack files with the same tensors.
        let net = Network::from_bytes(&stored, weights.clone())?;
        let best = match parts.get(3).filter(|p| !p.is_empty()) {
            Some(b) => Some(Network::from_bytes(&stored, b.clone())?),
            None => None,
        };
        // A finished run on the other engine trains no further: its optimizer state is
        // not needed, so it is not read.
        let native_adam = match (stored_engine, config.engine) {
            (TrainEngine::Native, TrainEngine::Native) if !optim.is_empty() => {
                let len = net.state.params.data.len();
                Some(
                    Adam::from_bytes(config.native_adam(), len, &optim).ok_or_else(|| {
                        CheckpointError::Optimizer(format!(
                            "native Adam state of {} bytes, expected {} for {len} parameters",
                            optim.len(),
                            8 + 8 * len
                        ))
                    })?,
                )
            }
            _ => None,
        };
        #[cfg(feature = "burn")]
        let burn = match (stored_engine, config.engine) {
            (TrainEngine::Burn, TrainEngine::Burn) => {
                crate::burn_ref::train::BurnSide::Pending { weights, optim }
            }
            _ => crate::burn_ref::train::BurnSide::None,
        };
        #[cfg(not(feature = "burn"))]
        let _ = (weights, optim);
        Ok(Self {
            net,
            state: meta.state,
            config,
            device: Device::Cpu,
            checkpoint: None,
            context: meta.context,
            best,
            native_adam,
            #[cfg(feature = "burn")]
            burn,
        })
    }

    /// Epoch (0-based) whose weights [`Trainer::into_network`] returns: the best one
    /// under early stopping with `restore_best`, else the last one done.
    pub fn returned_epoch(&self) -> Option<usize> {
        match &self.best {
            Some(_) => self.state.early_stop.best_epoch,
            None => self.state.epochs_done.checked_sub(1),
        }
    }

    /// Consumes the trainer, returning the network: the best epoch's weights under
    /// early stopping with `restore_best`, else the last.
    pub fn into_network(self) -> Network<C> {
        self.best.unwrap_or(self.net)
    }
}

/// One native training step on `batch`: forward, backward, the BatchNorm running
/// statistics and Adam at `lr`; the batch's loss and (correct, total) counts.
fn native_step(
    b: &mut (NetState, Adam),
    batch: &crate::HostBatch,
    dropout_seed: u64,
    lr: f64,
    epoch: usize,
    batch_idx: usize,
) -> Result<(f64, (usize, usize)), TrainError> {
    let (net, adam) = b;
    let v = checked_view(net, batch, epoch, batch_idx)?;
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
    Ok((out.loss, (out.correct, out.total)))
}

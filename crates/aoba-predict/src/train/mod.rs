//! Training loop core: Adam, learning-rate halving on a validation plateau, per-tensor
//! gradient clipping, per-epoch validation, non-finite-loss detection and atomic
//! checkpoints that let an interrupted run resume and reproduce the uninterrupted one.
//!
//! This module holds the pieces both engines share: the hyper-parameters (`config`),
//! the schedule and early stopping (`schedule`), what a run reports (`observe`), one
//! pass of a source (`pass`), the run state (`state`), the checkpoint file
//! (`checkpoint`) and the errors (`errors`). The trainer that ties them together over
//! either engine is [`crate::Trainer`] (`src/trainer.rs`, beside this module, so that
//! the burn engine in `burn_ref/` can use these pieces without an import circle).
//!
//! # Reproducibility
//! Every random draw is seeded from [`TrainConfig::seed`]: the initial weights
//! ([`crate::Network::init`], the same as burn's `init_seeded`), dropout (a mask seeded from
//! `(seed, epoch, batch)` per batch, drawn as burn's dropout draws it), and shuffling (the
//! caller's [`BatchSource`](crate::BatchSource) draws from the run's
//! [`SeedRng`](crate::SeedRng), stored in [`TrainState`]). With the same seed, data and
//! configuration, two runs give the same loss curve bit for bit, on 1 or 2 threads.
//!
//! # Checkpoints
//! After every epoch the trainer writes one file (temporary file + rename, so a kill never
//! leaves a torn checkpoint) holding the weights, the Adam state, the epoch counter, the
//! scheduler state, the RNG state and the history. A run killed mid-epoch loses only that
//! epoch: [`crate::Trainer::resume_or_new`] reloads the file and continues from the next epoch.
//!
//! # Early stopping
//! With [`TrainConfig::early_stop`] set, the run ends once the validation loss (the
//! training loss without a validation source) has not improved for `patience` epochs;
//! with `restore_best`, the model it returns is the one of the best epoch. The best
//! weights are part of the checkpoint, so a resumed run stops and restores identically.
//!
//! # Progress
//! [`crate::Trainer::fit`] reports every training batch (running loss and accuracy, batches done
//! and, when the source knows it, batches per pass) and every epoch to a
//! [`TrainObserver`], e.g. a progress bar.
//!
//! # Gradient clipping
//! burn clips each parameter tensor's gradient on its own ([`GradClip::PerTensorNorm`]
//! rescales a tensor whose L2 norm exceeds the threshold; [`GradClip::Value`] clamps every
//! component); there is no global-norm clipping. The authors used none.

pub(crate) mod checkpoint;
pub(crate) mod config;
pub(crate) mod errors;
pub(crate) mod observe;
pub(crate) mod pass;
pub(crate) mod schedule;
pub(crate) mod state;

pub use checkpoint::{check_checkpoint_file, CHECKPOINT_FILE};
pub use config::{GradClip, TrainConfig, TrainEngine, TrainPrecision};
pub use errors::{CheckpointError, TrainError};
pub use observe::{BatchProgress, EpochStats, EvalStats, OnEpoch, TrainObserver};
pub use pass::evaluate_network;
pub use schedule::{EarlyStopConfig, EarlyStopState, PlateauConfig, PlateauState};
pub use state::TrainState;

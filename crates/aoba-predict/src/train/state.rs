//! The run state that a checkpoint carries besides weights and optimizer moments.

use super::observe::EpochStats;
use super::schedule::{EarlyStopState, PlateauState};
use crate::rng::SeedRng;
use serde::{Deserialize, Serialize};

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
    /// Early-stopping state (unused without [`TrainConfig::early_stop`](super::TrainConfig::early_stop)).
    #[serde(default)]
    pub early_stop: EarlyStopState,
}

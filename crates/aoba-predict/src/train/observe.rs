//! What a run reports: statistics of a pass and of an epoch, progress after every batch,
//! and the [`TrainObserver`] that receives them.

use serde::{Deserialize, Serialize};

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

/// Receives training progress from [`Trainer::fit`](crate::Trainer::fit). Both methods
/// default to doing nothing; `()` is the observer that watches nothing.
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

/// Watches nothing.
impl TrainObserver for () {}

//! The learning-rate schedule (reduce on plateau) and early stopping: both follow one
//! metric per epoch (the validation loss, else the training loss) and count epochs without
//! a relative improvement.

use serde::{Deserialize, Serialize};

/// Whether `metric` improves on `best` by more than the relative `threshold`
/// (`metric < best * (1 - threshold)`); the first metric always does.
fn improves(best: Option<f64>, metric: f64, threshold: f64) -> bool {
    match best {
        None => true,
        Some(best) => metric < best * (1.0 - threshold),
    }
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
        let improved = improves(self.best, metric, cfg.threshold);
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
        let improved = improves(self.best, metric, cfg.threshold);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plateau_and_early_stopping_count_the_same_improvements() {
        // 1.0, then a drop of 1e-5 (under the 1e-4 threshold), then a real drop.
        let metrics = [1.0, 1.0 - 1e-5, 0.5];
        let mut plateau = PlateauState::default();
        let cfg = PlateauConfig::default();
        let mut early = EarlyStopState::default();
        let early_cfg = EarlyStopConfig::new(5);
        for (epoch, &m) in metrics.iter().enumerate() {
            let improved = early.step(&early_cfg, epoch, m);
            plateau.step(&cfg, m, 1e-3);
            assert_eq!(improved, epoch != 1, "epoch {epoch}");
            assert_eq!(plateau.best, early.best, "epoch {epoch}");
            assert_eq!(plateau.num_bad_epochs, early.bad_epochs, "epoch {epoch}");
        }
        assert_eq!(early.best_epoch, Some(2));
    }
}

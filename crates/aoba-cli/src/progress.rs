//! Training progress on the terminal: a bar per epoch that advances with every
//! batch and shows the running loss and accuracy, then one summary line per
//! epoch (the line alone when stderr is not a terminal).

use aoba_predict::{BatchProgress, EpochStats, TrainObserver};
use indicatif::{ProgressBar, ProgressStyle};

/// A [`TrainObserver`] that draws the progress of `epochs` epochs on stderr.
pub struct TrainBar {
    epochs: usize,
    bar: Option<ProgressBar>,
}

impl TrainBar {
    /// Progress of a run of `epochs` epochs.
    pub fn new(epochs: usize) -> Self {
        Self { epochs, bar: None }
    }
}

impl TrainObserver for TrainBar {
    fn on_batch(&mut self, p: &BatchProgress) {
        let bar = self.bar.get_or_insert_with(|| {
            let bar = ProgressBar::new(p.batches_per_pass.unwrap_or(0) as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{msg} [{bar:25}] {pos}/{len} batches, {per_sec}, eta {eta}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            bar
        });
        bar.set_position(p.batches_done as u64);
        let phase = if Some(p.batches_done) == p.batches_per_pass {
            ", validating"
        } else {
            ""
        };
        bar.set_message(format!(
            "epoch {}/{}: loss {:.4} acc {:.3} lr {:.1e}{phase}",
            p.epoch + 1,
            self.epochs,
            p.loss,
            p.accuracy,
            p.lr
        ));
    }

    fn on_epoch(&mut self, e: &EpochStats) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        eprintln!(
            "epoch {:>3}/{}: lr {:.1e}  train loss {:.4} acc {:.3}  val loss {:.4} acc {:.3}  ({:.1} s, {:.0} samples/s)",
            e.epoch + 1,
            self.epochs,
            e.lr,
            e.train.loss,
            e.train.accuracy,
            e.valid.map(|v| v.loss).unwrap_or(f64::NAN),
            e.valid.map(|v| v.accuracy).unwrap_or(f64::NAN),
            e.seconds,
            e.train.samples as f64 / e.seconds.max(1e-9)
        );
    }
}

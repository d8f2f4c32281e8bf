//! Training progress as log lines (what `reproduce` prints while it trains): a line
//! every half minute inside a long epoch (batches done, running loss, time left in
//! the pass), then one line per epoch.

use aoba_predict::{BatchProgress, EpochStats, TrainObserver};
use std::time::{Duration, Instant};

/// A [`TrainObserver`] that writes the progress of the model `name` through `log`.
pub struct EpochLog<'a> {
    name: &'a str,
    log: &'a (dyn Fn(&str) + Sync),
    every: Duration,
    pass_start: Instant,
    last_line: Instant,
    epoch: Option<usize>,
}

impl<'a> EpochLog<'a> {
    /// Progress of `name`, a line at most every `every` inside an epoch.
    pub fn new(name: &'a str, log: &'a (dyn Fn(&str) + Sync), every: Duration) -> Self {
        let now = Instant::now();
        Self {
            name,
            log,
            every,
            pass_start: now,
            last_line: now,
            epoch: None,
        }
    }

    /// The line for `p`, `elapsed` into its pass.
    fn progress_line(&self, p: &BatchProgress, elapsed: Duration) -> String {
        let left = p.batches_per_pass.and_then(|total| {
            (p.batches_done > 0 && total >= p.batches_done).then(|| {
                elapsed.as_secs_f64() * (total - p.batches_done) as f64 / p.batches_done as f64
            })
        });
        let total = p
            .batches_per_pass
            .map_or_else(|| "?".to_string(), |t| t.to_string());
        let left = left.map_or_else(String::new, |s| {
            format!(", about {s:.0} s left in the pass")
        });
        format!(
            "  {} epoch {}: {}/{total} batches, loss {:.3}{left}",
            self.name,
            p.epoch + 1,
            p.batches_done,
            p.loss
        )
    }
}

impl TrainObserver for EpochLog<'_> {
    fn on_batch(&mut self, p: &BatchProgress) {
        let now = Instant::now();
        if self.epoch != Some(p.epoch) {
            // The first batch of a pass: its time counts from the pass's start, which is
            // about one batch earlier; good enough for an estimate.
            self.epoch = Some(p.epoch);
            self.pass_start = now;
            self.last_line = now;
            return;
        }
        let unfinished = p.batches_per_pass != Some(p.batches_done);
        if unfinished && now.duration_since(self.last_line) >= self.every {
            self.last_line = now;
            (self.log)(&self.progress_line(p, now.duration_since(self.pass_start)));
        }
    }

    fn on_epoch(&mut self, e: &EpochStats) {
        (self.log)(&format!(
            "  {} epoch {}: train loss {:.3}, val accuracy {:.3}, {:.1} s",
            self.name,
            e.epoch + 1,
            e.train.loss,
            e.valid.map(|v| v.accuracy).unwrap_or(f64::NAN),
            e.seconds
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    fn batch(epoch: usize, done: usize) -> BatchProgress {
        BatchProgress {
            epoch,
            batches_done: done,
            batches_per_pass: Some(10),
            samples: done * 32,
            batch_loss: 2.0,
            loss: 1.5,
            accuracy: 0.5,
            lr: 1e-3,
        }
    }

    #[test]
    fn a_line_inside_an_epoch_only_after_the_interval_and_none_for_the_last_batch() {
        let lines = Mutex::new(Vec::<String>::new());
        let log = |s: &str| lines.lock().unwrap().push(s.to_string());
        // A zero interval: every batch but the pass's first and last gives a line.
        let mut obs = EpochLog::new("m", &log, Duration::ZERO);
        for done in 1..=10 {
            obs.on_batch(&batch(0, done));
        }
        let got = lines.lock().unwrap().clone();
        assert_eq!(got.len(), 8, "{got:?}");
        assert!(got[0].starts_with("  m epoch 1: 2/10 batches, loss 1.500, about "));
        assert!(got[0].ends_with(" s left in the pass"), "{}", got[0]);
        // A long interval: nothing inside the epoch, then the epoch's line.
        lines.lock().unwrap().clear();
        let mut obs = EpochLog::new("m", &log, Duration::from_secs(3600));
        for done in 1..=10 {
            obs.on_batch(&batch(1, done));
        }
        obs.on_epoch(&EpochStats {
            epoch: 1,
            lr: 1e-3,
            train: aoba_predict::EvalStats {
                loss: 1.25,
                accuracy: 0.5,
                samples: 320,
            },
            valid: None,
            seconds: 3.0,
        });
        let got = lines.lock().unwrap().clone();
        assert_eq!(
            got,
            vec!["  m epoch 2: train loss 1.250, val accuracy NaN, 3.0 s"]
        );
    }

    #[test]
    fn the_time_left_scales_the_elapsed_time_by_the_batches_to_go() {
        let log = |_: &str| {};
        let obs = EpochLog::new("m", &log, Duration::ZERO);
        let line = obs.progress_line(&batch(0, 4), Duration::from_secs(8));
        assert!(line.ends_with("about 12 s left in the pass"), "{line}");
        let unknown = BatchProgress {
            batches_per_pass: None,
            ..batch(0, 4)
        };
        assert_eq!(
            obs.progress_line(&unknown, Duration::from_secs(8)),
            "  m epoch 1: 4/? batches, loss 1.500"
        );
    }
}

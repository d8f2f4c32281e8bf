//! One pass of a batch source: the checked next batch, the running loss and accuracy
//! ([`Tally`]) (the evaluation pass of a burn model is `burn_ref/evaluate.rs`).

use super::errors::TrainError;
use super::observe::EvalStats;
use crate::batch::{BatchSource, HostBatch};
use crate::engine::{BatchView, Mode, NetState};
use crate::rng::SeedRng;

/// The next batch of a pass, checked; `None` at the end of the pass.
pub(crate) fn next_checked(
    source: &mut (dyn BatchSource + '_),
    epoch: usize,
    batch: usize,
) -> Result<Option<HostBatch>, TrainError> {
    let next = source.next_batch().map_err(|cause| TrainError::Source {
        epoch,
        batch,
        cause,
    })?;
    if let Some(b) = &next {
        b.validate().map_err(|problem| TrainError::BadBatch {
            epoch,
            batch,
            problem,
        })?;
    }
    Ok(next)
}

/// Running loss and accuracy of a pass.
#[derive(Default)]
pub(crate) struct Tally {
    loss_sum: f64,
    correct: usize,
    total: usize,
    samples: usize,
}

impl Tally {
    pub(crate) fn add(&mut self, loss: f64, samples: usize, (correct, total): (usize, usize)) {
        self.loss_sum += loss * samples as f64;
        self.correct += correct;
        self.total += total;
        self.samples += samples;
    }

    pub(crate) fn stats(&self) -> EvalStats {
        EvalStats {
            loss: self.loss_sum / self.samples.max(1) as f64,
            accuracy: self.correct as f64 / self.total.max(1) as f64,
            samples: self.samples,
        }
    }

    pub(crate) fn finish(&self, epoch: usize) -> Result<EvalStats, TrainError> {
        if self.samples == 0 {
            return Err(TrainError::EmptySource { epoch });
        }
        Ok(self.stats())
    }
}

/// The batch's arrays as the native engine reads them, once its channels and beams are
/// checked against the model's (burn's model asserts them; the engine indexes by them).
pub(crate) fn checked_view<'a>(
    net: &NetState,
    batch: &'a HostBatch,
    epoch: usize,
    index: usize,
) -> Result<BatchView<'a>, TrainError> {
    let [_, c, _, n] = batch.pilots_shape;
    let (model_channels, model_beams) = net.input_shape();
    if (c, n) != (model_channels, model_beams) {
        return Err(TrainError::BadBatch {
            epoch,
            batch: index,
            problem: crate::error::BatchShapeError::ModelShape {
                channels: c,
                beams: n,
                model_channels,
                model_beams,
            },
        });
    }
    Ok(BatchView::of(batch))
}

/// [`evaluate`] on the native engine (running statistics, no dropout).
pub(crate) fn evaluate_net(
    net: &NetState,
    source: &mut dyn BatchSource,
    epoch: usize,
    rng: &mut SeedRng,
) -> Result<EvalStats, TrainError> {
    source.start_epoch(epoch, rng);
    let mut tally = Tally::default();
    let mut batch_idx = 0;
    while let Some(batch) = next_checked(source, epoch, batch_idx)? {
        let out = net.step(&checked_view(net, &batch, epoch, batch_idx)?, Mode::Eval);
        tally.add(out.loss, batch.batch_size(), (out.correct, out.total));
        batch_idx += 1;
    }
    tally.finish(epoch)
}

/// The loss and top-1 accuracy of `net` on one pass of `source` (validation mode:
/// running statistics, no dropout), on the native engine. `epoch` and `rng` go to
/// [`BatchSource::start_epoch`].
pub fn evaluate_network<C: crate::ModelSpec>(
    net: &crate::Network<C>,
    source: &mut dyn BatchSource,
    epoch: usize,
    rng: &mut SeedRng,
) -> Result<EvalStats, TrainError> {
    evaluate_net(&net.state, source, epoch, rng)
}

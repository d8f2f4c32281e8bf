//! The evaluation pass of a burn model over a batch source (validation mode).

use crate::batch::BatchSource;
use crate::rng::SeedRng;
use crate::train::pass::{next_checked, Tally};
use crate::train::{EvalStats, TrainError};

/// Evaluates `model` (put in validation mode: dropout off, BatchNorm running statistics)
/// over one pass of `source`. `rng` is handed to the source's `start_epoch`.
pub fn evaluate<M: crate::BeamModel>(
    model: &M,
    source: &mut dyn BatchSource,
    device: &burn::tensor::Device,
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
        let loss: f64 =
            super::loss::query_cross_entropy(logits.clone(), y.clone()).into_scalar::<f32>() as f64;
        tally.add(
            loss,
            batch.batch_size(),
            super::loss::top1_counts(logits, y),
        );
        batch_idx += 1;
    }
    tally.finish(epoch)
}

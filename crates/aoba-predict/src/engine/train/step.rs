//! One step of the training engine over a batch: the batch is cut into chunks of
//! [`CHUNK_SAMPLES`] samples (a cut that does not depend on the number of threads),
//! every chunk runs on a rayon thread, and the chunks meet only where BatchNorm needs
//! the statistics of the whole batch and where the chunks' gradients are summed, both
//! in chunk order. So a seed gives the same numbers on one thread or many.

use super::net::{NetState, Running};
use rayon::prelude::*;

/// Samples per chunk of a batch.
pub(crate) const CHUNK_SAMPLES: usize = 8;

/// A batch as the engine reads it (the arrays of a [`crate::HostBatch`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BatchView<'a> {
    /// `[B][C][P][N]`.
    pub pilots: &'a [f32],
    /// `[B][P][K]`.
    pub offsets: &'a [f32],
    /// `[B][P][K]`.
    pub labels: &'a [i64],
    pub batch: usize,
    pub periods: usize,
    pub queries: usize,
}

impl<'a> BatchView<'a> {
    /// The arrays of `batch`.
    pub(crate) fn of(batch: &'a crate::HostBatch) -> Self {
        let [b, _, p, _] = batch.pilots_shape;
        Self {
            pilots: &batch.pilots,
            offsets: &batch.offsets,
            labels: &batch.labels,
            batch: b,
            periods: p,
            queries: batch.queries,
        }
    }
}

/// What a step computes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Mode<'a> {
    /// Batch statistics, dropout with this mask (`None`: no dropout), loss, gradients.
    Train(Option<&'a [f32]>),
    /// Running statistics, no dropout, loss only.
    Eval,
}

/// The result of a step.
#[derive(Clone, Debug)]
pub(crate) struct StepOut {
    /// Cross-entropy summed over periods and queries, averaged over the batch.
    pub loss: f64,
    /// Queries whose arg-max is the label.
    pub correct: usize,
    /// Queries.
    pub total: usize,
    /// Gradient of `loss`, in the parameters' layout (training only).
    pub grads: Option<Vec<f32>>,
    /// Each BatchNorm's batch mean and biased variance (training only).
    pub stats: Vec<Running>,
}

/// One chunk's activations, gradients and results.
#[derive(Default)]
pub(crate) struct Chunk {
    /// First sample of the chunk in the batch, and its sample count.
    pub first: usize,
    pub samples: usize,
    /// `samples * P`, rows ordered (sample, pilot).
    pub rows: usize,
    /// Raw pilots per row, `[rows][C][N]`.
    pub raw: Vec<f32>,
    /// Input of each BatchNorm (by running index), channels last.
    pub norm_in: Vec<Vec<f32>>,
    /// Normalised values of each BatchNorm.
    pub norm_hat: Vec<Vec<f32>>,
    /// `maps[0]`: the (normalised) input, `maps[l + 1]`: after conv `l` and ReLU;
    /// each `[rows][width][channels]`.
    pub maps: Vec<Vec<f32>>,
    /// Patches of each conv, `[rows * wout][cin * k]`.
    pub patches: Vec<Vec<f32>>,
    /// Flattened last map in burn's `[channel][width]` order (projection only).
    pub flat: Vec<f32>,
    /// Feature vectors `[rows][F]`.
    pub feats: Vec<f32>,
    /// LSTM gate activations, cell, tanh(cell), hidden: time-major `[P][samples][..]`.
    pub gates: Vec<f32>,
    pub cell: Vec<f32>,
    pub tcell: Vec<f32>,
    pub hid: Vec<f32>,
    /// Hidden state after each pilot, `[rows][H]`.
    pub hidden: Vec<f32>,
    /// Logits, then the gradient of the loss with respect to them.
    pub logits: Vec<f32>,
    /// Partial gradients of the parameters.
    pub grads: Vec<f32>,
    /// Gradient with respect to the map being back-propagated.
    pub d_map: Vec<f32>,
    pub loss: f64,
    pub correct: usize,
}

impl NetState {
    /// Runs `mode` on `batch`: a training step with [`crate::TrainPrecision::Bf16`] takes
    /// bf16 products (its weights packed once for the step), evaluation FP32 ones.
    pub(crate) fn step(&self, batch: &BatchView<'_>, mode: Mode<'_>) -> StepOut {
        let train = matches!(mode, Mode::Train(_));
        if train && self.net.precision == crate::TrainPrecision::Bf16 && self.net.bf16.0.is_none() {
            return self.for_bf16_step().step(batch, mode);
        }
        let mut chunks: Vec<Chunk> = (0..batch.batch)
            .step_by(CHUNK_SAMPLES)
            .map(|first| {
                let samples = CHUNK_SAMPLES.min(batch.batch - first);
                Chunk {
                    first,
                    samples,
                    rows: samples * batch.periods,
                    ..Chunk::default()
                }
            })
            .collect();
        let stats = self.extract_forward(&mut chunks, batch, train);
        let mask = match mode {
            Mode::Train(m) => m,
            Mode::Eval => None,
        };
        chunks
            .par_iter_mut()
            .for_each(|c| self.sequence(c, batch, train, mask));
        let loss = chunks.iter().map(|c| c.loss).sum::<f64>() / batch.batch as f64;
        let correct = chunks.iter().map(|c| c.correct).sum();
        let total = batch.batch * batch.periods * batch.queries;
        if !train {
            return StepOut {
                loss,
                correct,
                total,
                grads: None,
                stats,
            };
        }
        let mut grads = vec![0.0f32; self.params.data.len()];
        self.extract_backward(&mut chunks, &stats, &mut grads);
        for c in &chunks {
            for (g, &v) in grads.iter_mut().zip(&c.grads) {
                *g += v;
            }
        }
        StepOut {
            loss,
            correct,
            total,
            grads: Some(grads),
            stats,
        }
    }
}

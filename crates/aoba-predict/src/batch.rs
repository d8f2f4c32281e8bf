//! Host-side batches and the [`BatchSource`] trait through which a caller feeds training
//! and validation data, plus [`InMemorySource`], a shuffling source over samples in memory.

use crate::error::BatchShapeError;
use crate::rng::SeedRng;

/// Error type a [`BatchSource`] may return.
pub type BatchError = Box<dyn std::error::Error + Send + Sync>;

/// One batch in host memory, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct HostBatch {
    /// Received pilots, `[batch, 2, P, beams]` (real, imaginary).
    pub pilots: Vec<f32>,
    /// Shape of `pilots`.
    pub pilots_shape: [usize; 4],
    /// Query offsets as fractions of the period, `[batch, P, K]`, increasing along `K`.
    pub offsets: Vec<f32>,
    /// Candidate-relative labels, `[batch, P, K]`, in `0..beams`.
    pub labels: Vec<i64>,
    /// Number of queries per period, `K`.
    pub queries: usize,
}

impl HostBatch {
    /// Builds a batch, checking that the lengths agree with the shapes and labels are in range.
    pub fn new(
        pilots: Vec<f32>,
        pilots_shape: [usize; 4],
        offsets: Vec<f32>,
        labels: Vec<i64>,
        queries: usize,
    ) -> Result<Self, BatchShapeError> {
        let b = Self {
            pilots,
            pilots_shape,
            offsets,
            labels,
            queries,
        };
        b.validate()?;
        Ok(b)
    }

    /// Batch size.
    pub fn batch_size(&self) -> usize {
        self.pilots_shape[0]
    }

    /// Shape of offsets and labels, `[batch, P, K]`.
    pub fn query_shape(&self) -> [usize; 3] {
        [self.pilots_shape[0], self.pilots_shape[2], self.queries]
    }

    /// Checks shapes and label range.
    pub fn validate(&self) -> Result<(), BatchShapeError> {
        let [b, c, p, n] = self.pilots_shape;
        if b == 0 || c == 0 || p == 0 || n == 0 || self.queries == 0 {
            return Err(BatchShapeError::EmptyDimension {
                pilots_shape: self.pilots_shape,
                queries: self.queries,
            });
        }
        if self.pilots.len() != b * c * p * n {
            return Err(BatchShapeError::Pilots {
                values: self.pilots.len(),
                pilots_shape: self.pilots_shape,
            });
        }
        let q = b * p * self.queries;
        if self.offsets.len() != q || self.labels.len() != q {
            return Err(BatchShapeError::Queries {
                offsets: self.offsets.len(),
                labels: self.labels.len(),
                expected: q,
                batch: b,
                periods: p,
                queries: self.queries,
            });
        }
        if let Some(&l) = self.labels.iter().find(|&&l| l < 0 || l as usize >= n) {
            return Err(BatchShapeError::Label { label: l, beams: n });
        }
        Ok(())
    }
}

/// A supplier of batches, one pass (epoch) at a time.
pub trait BatchSource {
    /// Starts a new pass. `rng` is the run's shuffling generator: a source that shuffles must
    /// draw only from it (it is saved in checkpoints, so a resumed run shuffles identically).
    fn start_epoch(&mut self, epoch: usize, rng: &mut SeedRng);

    /// The next batch of the pass, or `None` when the pass is over.
    fn next_batch(&mut self) -> Result<Option<HostBatch>, BatchError>;

    /// Number of batches in one pass, if known (for progress bars); `None` by default.
    fn batches_per_pass(&self) -> Option<usize> {
        None
    }
}

/// An empty vector with room for `len` values of `T`, reserved fallibly: a
/// [`BatchShapeError::OutOfMemory`] naming `array` and its size where the memory is
/// short, not an abort.
pub(crate) fn try_vec<T>(array: &'static str, len: usize) -> Result<Vec<T>, BatchShapeError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| BatchShapeError::OutOfMemory {
            array,
            elements: len,
            bytes: len.saturating_mul(std::mem::size_of::<T>()),
        })?;
    Ok(v)
}

/// Samples held in memory, served in batches, optionally reshuffled every epoch.
#[derive(Clone, Debug)]
pub struct InMemorySource {
    pilots: Vec<f32>,
    offsets: Vec<f32>,
    labels: Vec<i64>,
    sample_shape: [usize; 3],
    queries: usize,
    batch_size: usize,
    shuffle: bool,
    drop_last: bool,
    order: Vec<usize>,
    pos: usize,
}

impl InMemorySource {
    /// `pilots` `[n, 2, P, beams]`, `offsets` and `labels` `[n, P, K]`.
    pub fn new(
        pilots: Vec<f32>,
        pilots_shape: [usize; 4],
        offsets: Vec<f32>,
        labels: Vec<i64>,
        queries: usize,
        batch_size: usize,
    ) -> Result<Self, BatchShapeError> {
        // Validated in place (moved in and out, never copied: the samples of a
        // large set are held once).
        let batch = HostBatch {
            pilots,
            pilots_shape,
            offsets,
            labels,
            queries,
        };
        batch.validate()?;
        let HostBatch {
            pilots,
            offsets,
            labels,
            ..
        } = batch;
        if batch_size == 0 {
            return Err(BatchShapeError::ZeroBatchSize);
        }
        let [n, c, p, b] = pilots_shape;
        let mut order = try_vec("sample order", n)?;
        order.extend(0..n);
        Ok(Self {
            pilots,
            offsets,
            labels,
            sample_shape: [c, p, b],
            queries,
            batch_size,
            shuffle: true,
            drop_last: false,
            order,
            pos: 0,
        })
    }

    /// Whether to reshuffle every epoch (default true).
    pub fn with_shuffle(mut self, shuffle: bool) -> Self {
        self.shuffle = shuffle;
        self
    }

    /// Whether to drop a last, smaller batch (default false).
    pub fn with_drop_last(mut self, drop_last: bool) -> Self {
        self.drop_last = drop_last;
        self
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }
}

impl BatchSource for InMemorySource {
    fn start_epoch(&mut self, _epoch: usize, rng: &mut SeedRng) {
        self.order = (0..self.order.len()).collect();
        if self.shuffle {
            rng.shuffle(&mut self.order);
        }
        self.pos = 0;
    }

    fn next_batch(&mut self) -> Result<Option<HostBatch>, BatchError> {
        let left = self.order.len() - self.pos;
        if left == 0 || (self.drop_last && left < self.batch_size) {
            return Ok(None);
        }
        let take = left.min(self.batch_size);
        let [c, p, n] = self.sample_shape;
        let (ps, qs) = (c * p * n, p * self.queries);
        let mut batch = HostBatch {
            pilots: Vec::with_capacity(take * ps),
            pilots_shape: [take, c, p, n],
            offsets: Vec::with_capacity(take * qs),
            labels: Vec::with_capacity(take * qs),
            queries: self.queries,
        };
        for &i in &self.order[self.pos..self.pos + take] {
            batch
                .pilots
                .extend_from_slice(&self.pilots[i * ps..(i + 1) * ps]);
            batch
                .offsets
                .extend_from_slice(&self.offsets[i * qs..(i + 1) * qs]);
            batch
                .labels
                .extend_from_slice(&self.labels[i * qs..(i + 1) * qs]);
        }
        self.pos += take;
        Ok(Some(batch))
    }

    fn batches_per_pass(&self) -> Option<usize> {
        let n = self.order.len();
        Some(if self.drop_last {
            n / self.batch_size
        } else {
            n.div_ceil(self.batch_size)
        })
    }
}

impl HostBatch {
    /// A random batch of `channels` input channels: `b` samples of `p` pilots on
    /// `beams` beams (standard normal), `k` sorted offsets in `[0, 1)` per period,
    /// uniform labels, all from `seed` (for speed measurements and engine tests).
    ///
    /// # Panics
    /// If a size is zero.
    pub fn random(
        channels: usize,
        beams: usize,
        b: usize,
        p: usize,
        k: usize,
        seed: u64,
    ) -> HostBatch {
        let mut rng = SeedRng::new(seed);
        let pilots = (0..b * channels * p * beams)
            .map(|_| rng.normal() as f32)
            .collect();
        let mut offsets = Vec::with_capacity(b * p * k);
        for _ in 0..b * p {
            let mut t: Vec<f32> = (0..k).map(|_| rng.next_f32()).collect();
            t.sort_by(f32::total_cmp);
            offsets.extend(t);
        }
        let labels = (0..b * p * k)
            .map(|_| rng.below(beams as u64) as i64)
            .collect();
        HostBatch::new(pilots, [b, channels, p, beams], offsets, labels, k)
            .expect("random batch is consistent")
    }
}

#[cfg(test)]
mod memory_tests {
    use super::*;

    #[test]
    fn an_array_past_the_memory_is_an_error_with_its_size() {
        // 1 PiB: more than any address space holds, so the reservation fails.
        let e = try_vec::<f32>("pilots", 1 << 48).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the training samples' pilots (281474976710656 values, 1125899906842624 bytes) \
             do not fit in the memory available now: train on fewer trajectories \
             (--trajectories) or periods, or free memory"
        );
        let v = try_vec::<f32>("pilots", 10).unwrap();
        assert!(v.is_empty() && v.capacity() >= 10);
    }

    #[test]
    fn the_source_keeps_the_samples_it_is_given() {
        let src = InMemorySource::new(vec![1.0; 8], [2, 1, 2, 2], vec![0.5; 4], vec![1; 4], 1, 1)
            .unwrap();
        assert_eq!(src.len(), 2);
        assert_eq!(src.pilots, vec![1.0; 8]);
        assert_eq!(src.order, vec![0, 1]);
        let bad = InMemorySource::new(vec![1.0; 7], [2, 1, 2, 2], vec![0.5; 4], vec![1; 4], 1, 1);
        assert!(matches!(
            bad,
            Err(BatchShapeError::Pilots { values: 7, .. })
        ));
    }
}

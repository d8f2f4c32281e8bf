//! Shared helpers of the integration tests: a small synthetic task whose label depends on
//! the pilots *and* on the query offset, so only a model that uses time can solve it.
#![allow(dead_code)]

use aoba_predict::SeedRng;
use aoba_predict::{BatchError, BatchSource, HostBatch, InMemorySource};

pub const BEAMS: usize = 11;

/// A small ODE-LSTM for the synthetic task (11 beams).
pub fn small_ode() -> aoba_predict::OdeLstmConfig {
    aoba_predict::OdeLstmConfig::new(
        aoba_predict::ExtractorConfig::with_channels(BEAMS, vec![8, 16]),
        16,
    )
    .with_dropout(0.1)
}

/// A small one-step LSTM for the synthetic task.
pub fn small_lstm() -> aoba_predict::LstmBaselineConfig {
    aoba_predict::LstmBaselineConfig {
        extractor: aoba_predict::ExtractorConfig::with_channels(BEAMS, vec![8, 16]),
        hidden_size: 16,
        dropout: 0.1,
    }
}

/// Synthetic data set: per sample a bump at beam `c_p = c_0 + d*p` in period `p`
/// (`d = ±1`, shown in the sign of the imaginary part), small noise; the label at offset
/// `tau` is `c_p` for `tau < 0.5` and `c_p + d` after.
pub struct Synthetic {
    pub pilots: Vec<f32>,
    pub offsets: Vec<f32>,
    pub labels: Vec<i64>,
    pub n: usize,
    pub p: usize,
    pub k: usize,
}

pub fn synthetic(n: usize, p: usize, k: usize, seed: u64) -> Synthetic {
    assert!(p <= 3, "positions are sized for P <= 3");
    let mut rng = SeedRng::new(seed);
    let mut pilots = vec![0f32; n * 2 * p * BEAMS];
    let mut offsets = Vec::with_capacity(n * p * k);
    let mut labels = Vec::with_capacity(n * p * k);
    for s in 0..n {
        let c0 = 3 + rng.below(5) as i64; // 3..=7
        let d: i64 = if rng.below(2) == 0 { -1 } else { 1 };
        for pp in 0..p {
            let c = c0 + d * pp as i64;
            for b in 0..BEAMS {
                let bump = (-((b as f64 - c as f64).powi(2)) / 2.0).exp();
                let re = bump + 0.05 * rng.normal();
                let im = 0.5 * d as f64 * bump + 0.05 * rng.normal();
                pilots[((s * 2) * p + pp) * BEAMS + b] = re as f32;
                pilots[((s * 2 + 1) * p + pp) * BEAMS + b] = im as f32;
            }
            let mut taus: Vec<f32> = (0..k).map(|_| 0.02 + 0.96 * rng.next_f32()).collect();
            taus.sort_by(|a, b| a.partial_cmp(b).unwrap());
            for &t in &taus {
                offsets.push(t);
                labels.push(if t < 0.5 { c } else { c + d });
            }
        }
    }
    Synthetic {
        pilots,
        offsets,
        labels,
        n,
        p,
        k,
    }
}

impl Synthetic {
    /// The same pilots with labels drawn at random: nothing to learn, so the loss on it
    /// rises as a model fits the real task.
    pub fn with_random_labels(mut self, seed: u64) -> Self {
        let mut rng = SeedRng::new(seed);
        for l in &mut self.labels {
            *l = rng.below(BEAMS as u64) as i64;
        }
        self
    }

    pub fn source(&self, batch: usize) -> InMemorySource {
        InMemorySource::new(
            self.pilots.clone(),
            [self.n, 2, self.p, BEAMS],
            self.offsets.clone(),
            self.labels.clone(),
            self.k,
            batch,
        )
        .unwrap()
    }

    /// The same samples with `channels` (> 2) input channels: real, imaginary, the
    /// beam positions `j / (beams - 1)`, then the first pilot's value of channel 0.
    #[allow(dead_code)]
    pub fn source_channels(&self, batch: usize, channels: usize) -> InMemorySource {
        let (n, p) = (self.n, self.p);
        let mut pilots = vec![0f32; n * channels * p * BEAMS];
        for s in 0..n {
            for c in 0..channels {
                for pp in 0..p {
                    for b in 0..BEAMS {
                        pilots[((s * channels + c) * p + pp) * BEAMS + b] = match c {
                            0 | 1 => self.pilots[((s * 2 + c) * p + pp) * BEAMS + b],
                            2 => b as f32 / (BEAMS - 1) as f32,
                            _ => self.pilots[(s * 2 * p + pp) * BEAMS],
                        };
                    }
                }
            }
        }
        InMemorySource::new(
            pilots,
            [n, channels, p, BEAMS],
            self.offsets.clone(),
            self.labels.clone(),
            self.k,
            batch,
        )
        .unwrap()
    }

    /// The whole set as one batch.
    pub fn batch(&self) -> HostBatch {
        HostBatch::new(
            self.pilots.clone(),
            [self.n, 2, self.p, BEAMS],
            self.offsets.clone(),
            self.labels.clone(),
            self.k,
        )
        .unwrap()
    }
}

/// Wraps a source and fails at (epoch, batch), simulating a killed run.
pub struct FailAt<S> {
    pub inner: S,
    pub epoch: usize,
    pub batch: usize,
    cur_epoch: usize,
    cur_batch: usize,
}

impl<S> FailAt<S> {
    pub fn new(inner: S, epoch: usize, batch: usize) -> Self {
        Self {
            inner,
            epoch,
            batch,
            cur_epoch: 0,
            cur_batch: 0,
        }
    }
}

impl<S: BatchSource> BatchSource for FailAt<S> {
    fn start_epoch(&mut self, epoch: usize, rng: &mut SeedRng) {
        self.cur_epoch = epoch;
        self.cur_batch = 0;
        self.inner.start_epoch(epoch, rng);
    }

    fn next_batch(&mut self) -> Result<Option<HostBatch>, BatchError> {
        if self.cur_epoch == self.epoch && self.cur_batch == self.batch {
            return Err("simulated kill".into());
        }
        self.cur_batch += 1;
        self.inner.next_batch()
    }

    fn batches_per_pass(&self) -> Option<usize> {
        self.inner.batches_per_pass()
    }
}

/// Max absolute difference of two equally long slices.
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// A random batch: `b` samples of `p` pilots on `beams` beams (standard normal, real and
/// imaginary part), `k` sorted offsets in `[0, 1)` per period, uniform labels.
pub fn random_batch(beams: usize, b: usize, p: usize, k: usize, seed: u64) -> HostBatch {
    HostBatch::random(2, beams, b, p, k, seed)
}

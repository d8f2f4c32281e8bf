//! Alignment stages and what a real system can observe: the environment
//! gives pilots on the beams it is asked to probe and the power received on
//! the data beam; ground truth sits behind a separate [`Genie`] trait that
//! only labelled ablations and the evaluation may use.

use num_complex::Complex32;
use serde::{Deserialize, Serialize};

/// Operation mode of one alignment stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Pilots on all Q beams.
    Scan,
    /// Pilots on the S candidate beams.
    Track,
}

/// What one alignment stage probed and received.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    /// Period index n.
    pub period: usize,
    /// Mode used.
    pub mode: Mode,
    /// Probed beams (global indices, ascending).
    pub probed: Vec<usize>,
    /// Received pilot on each probed beam.
    pub pilots: Vec<Complex32>,
    /// Noise variance of the pilots (the receiver knows its noise floor).
    pub noise_variance: f64,
}

impl Stage {
    /// The probed beam with the strongest received pilot.
    pub fn strongest_beam(&self) -> usize {
        self.probed[self.strongest_index()]
    }
    /// Index (into `probed`) of the strongest received pilot.
    pub fn strongest_index(&self) -> usize {
        let mut best = 0;
        for (i, y) in self.pilots.iter().enumerate() {
            if y.norm_sqr() > self.pilots[best].norm_sqr() {
                best = i;
            }
        }
        best
    }
    /// Power of the strongest received pilot.
    pub fn strongest_power(&self) -> f64 {
        self.pilots[self.strongest_index()].norm_sqr() as f64
    }
}

/// What the base station and the user can observe of one trajectory.
pub trait Environment {
    /// Number of alignment periods.
    fn periods(&self) -> usize;
    /// Codebook size Q.
    fn beams(&self) -> usize;
    /// Query instants of period `n` as fractions of T.
    fn query_taus(&self, n: usize) -> Vec<f64>;
    /// Received pilots of stage `n` on `probed` beams.
    fn pilots(&mut self, n: usize, probed: &[usize]) -> Vec<Complex32>;
    /// Noise variance of the pilots of stage `n`.
    fn noise_variance(&self, n: usize) -> f64;
    /// Power the user measures while receiving data on `beam` at query
    /// instant `k` of period `n` (noisy estimate, channel units).
    fn data_power(&mut self, n: usize, k: usize, beam: usize) -> f64;
}

/// Ground truth: only for genie ablations, the oracle and evaluation.
pub trait Genie {
    /// True best beam at query instant `k` of period `n` (`k = None`: the pilot instant).
    fn best_beam(&self, n: usize, k: Option<usize>) -> usize;
    /// Normalised gain of `beam` at query instant `k` of period `n`.
    fn normalized_gain(&self, n: usize, k: usize, beam: usize) -> f64;
    /// Spectral efficiency `log2(1 + SNR)` (bit/s/Hz) of data sent on `beam`
    /// at query instant `k` of period `n`.
    fn spectral_efficiency(&self, n: usize, k: usize, beam: usize) -> f64;
}

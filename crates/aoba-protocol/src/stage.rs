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
    /// The fractional global beam of the power peak of the stage, from the strongest
    /// probed beam `q` and the stronger of its probed codebook neighbours: with `Q = M`
    /// DFT beams one path gives `|y_q| ~ |sinc(d)|` and `|y_(q+1)| ~ |sinc(d - 1)|` at
    /// an offset `d` of the path from beam `q`, so `d = |y_(q+1)| / (|y_q| + |y_(q+1)|)`
    /// (mirrored towards `q - 1`). Without a probed neighbour, the beam itself.
    pub fn fractional_peak(&self) -> f32 {
        let i = self.strongest_index();
        let b = self.probed[i];
        let mag_of = |beam: usize| {
            self.probed
                .iter()
                .position(|&x| x == beam)
                .map(|j| self.pilots[j].norm())
        };
        let c = self.pilots[i].norm();
        let l = b.checked_sub(1).and_then(mag_of).unwrap_or(0.0);
        let r = mag_of(b + 1).unwrap_or(0.0);
        let off = if r >= l && c + r > 0.0 {
            r / (c + r)
        } else if c + l > 0.0 {
            -l / (c + l)
        } else {
            0.0
        };
        b as f32 + off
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
    /// at query instant `k` of period `n`: `f64::INFINITY` where the pilots are
    /// noiseless and the beam has signal (an infinite SNR), 0 without signal.
    fn spectral_efficiency(&self, n: usize, k: usize, beam: usize) -> f64;
}

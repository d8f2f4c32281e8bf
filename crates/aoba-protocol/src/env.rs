//! A data-set trajectory as the protocol's [`Environment`] (pilots on the
//! probed beams, a noisy measurement of the data-beam power) and, as a
//! separate object, its [`Genie`] (true best beams and gains, for
//! evaluation and ablations).

use crate::stage::{Environment, Genie};
use aoba_dataset::TrajectorySample;
use num_complex::{Complex32, Complex64};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Data symbols averaged into one received-power measurement.
pub const POWER_AVERAGING_SYMBOLS: f64 = 100.0;

/// One trajectory of a data set.
pub struct SampleEnvironment<'a> {
    sample: &'a TrajectorySample,
    rng: ChaCha8Rng,
}

impl<'a> SampleEnvironment<'a> {
    /// Wrap `sample`; `seed` drives the power-measurement noise.
    pub fn new(sample: &'a TrajectorySample, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(sample.index as u64);
        Self { sample, rng }
    }
}

impl Environment for SampleEnvironment<'_> {
    fn periods(&self) -> usize {
        self.sample.periods
    }
    fn beams(&self) -> usize {
        self.sample.beams
    }
    fn query_taus(&self, n: usize) -> Vec<f64> {
        let s = self.sample;
        s.tau[s.at(n, 1)..s.at(n, 0) + s.instants].to_vec()
    }
    fn pilots(&mut self, n: usize, probed: &[usize]) -> Vec<Complex32> {
        let (re, im) = self.sample.pilots(n);
        probed
            .iter()
            .map(|&b| Complex32::new(re[b], im[b]))
            .collect()
    }
    fn noise_variance(&self, n: usize) -> f64 {
        self.sample.noise_variance[n]
    }
    fn data_power(&mut self, n: usize, k: usize, beam: usize) -> f64 {
        let g = self.sample.gains(n, k + 1)[beam] as f64;
        let var = self.sample.noise_variance[n] / POWER_AVERAGING_SYMBOLS;
        let s = (var / 2.0).sqrt();
        let z = Complex64::new(
            s * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut self.rng),
            s * <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut self.rng),
        );
        (Complex64::new(g.sqrt(), 0.0) + z).norm_sqr()
    }
}

/// Ground truth of one trajectory.
pub struct SampleGenie<'a>(pub &'a TrajectorySample);

impl Genie for SampleGenie<'_> {
    fn best_beam(&self, n: usize, k: Option<usize>) -> usize {
        let s = self.0;
        s.best_beam[s.at(n, k.map_or(0, |k| k + 1))] as usize
    }
    fn normalized_gain(&self, n: usize, k: usize, beam: usize) -> f64 {
        self.0.normalized_gain(n, k + 1, beam)
    }
    fn spectral_efficiency(&self, n: usize, k: usize, beam: usize) -> f64 {
        let g = self.0.gains(n, k + 1)[beam] as f64;
        let var = self.0.noise_variance[n];
        if var > 0.0 {
            (1.0 + g / var).log2()
        } else if g == 0.0 {
            // No signal on the beam (no path): no rate, noise or not.
            0.0
        } else {
            // Noiseless pilots: an infinite SNR (see `Metrics::defined_spectral_efficiency`).
            f64::INFINITY
        }
    }
}

//! Pilots: the received pilot per probed beam `y_q = h^T f_q s + z` with
//! complex AWGN whose power comes from a link budget (transmit power,
//! bandwidth, noise figure, thermal floor) or from an explicit SNR.
//!
//! Pilots are expressed in channel units: divided by `sqrt(P_tx)`, so the
//! noise-free part equals `h^T f_q` and the noise variance is `N / P_tx`.

use crate::error::{ChannelError, Result};
use crate::limits::{show, Limit};
use num_complex::Complex64;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Thermal noise density at 290 K (dBm/Hz).
pub const THERMAL_FLOOR_DBM_PER_HZ: f64 = -174.0;

/// A link budget.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkBudget {
    /// Base-station transmit power (dBm).
    pub tx_power_dbm: f64,
    /// Bandwidth (Hz).
    pub bandwidth_hz: f64,
    /// Receiver noise figure (dB).
    pub noise_figure_db: f64,
}

impl Default for LinkBudget {
    fn default() -> Self {
        Self {
            tx_power_dbm: 30.0,
            bandwidth_hz: 50e6,
            noise_figure_db: 5.0,
        }
    }
}

impl LinkBudget {
    /// Noise power over the bandwidth (dBm).
    pub fn noise_power_dbm(&self) -> f64 {
        THERMAL_FLOOR_DBM_PER_HZ + 10.0 * self.bandwidth_hz.log10() + self.noise_figure_db
    }
    /// Noise variance in channel units: `N / P_tx` (linear).
    pub fn noise_variance(&self) -> f64 {
        10f64.powf((self.noise_power_dbm() - self.tx_power_dbm) / 10.0)
    }
    /// SNR (dB) of a beam whose noise-free gain `|h^T f|^2` is `gain`.
    pub fn snr_db(&self, gain: f64) -> f64 {
        10.0 * (gain / self.noise_variance()).log10()
    }
}

/// Bandwidth of the link budget (Hz).
pub const BANDWIDTH: Limit = Limit::above(0.0, 1e12, "Hz");
/// Transmit power of the link budget (dBm).
pub const POWER_DBM: Limit = Limit::closed(-200.0, 200.0, "dBm");
/// Noise figure of the link budget (dB).
pub const NOISE_FIGURE: Limit = Limit::closed(-50.0, 100.0, "dB");
/// SNR of the best beam (dB).
pub const SNR: Limit = Limit::closed(-200.0, 300.0, "dB");

/// How the pilot noise is set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum NoiseModel {
    /// From the link budget (the default).
    LinkBudget(LinkBudget),
    /// Fixed SNR of the best beam at each position: noise variance =
    /// `max_q |h^T f_q|^2 / 10^(snr_db / 10)`.
    Snr {
        /// SNR on the best beam (dB).
        snr_db: f64,
    },
    /// No noise at all.
    Noiseless,
}

impl Default for NoiseModel {
    fn default() -> Self {
        Self::LinkBudget(LinkBudget::default())
    }
}

impl NoiseModel {
    /// Check ranges: every number finite and within the bounds below.
    pub fn validate(&self) -> Result<()> {
        let check = |name: &str, v: f64, limit: Limit| {
            if limit.contains(v) {
                Ok(())
            } else {
                Err(ChannelError::param(
                    name,
                    show(v),
                    format!("must lie in {limit}"),
                ))
            }
        };
        match self {
            Self::LinkBudget(lb) => {
                check("bandwidth_hz", lb.bandwidth_hz, BANDWIDTH)?;
                check("tx_power_dbm", lb.tx_power_dbm, POWER_DBM)?;
                check("noise_figure_db", lb.noise_figure_db, NOISE_FIGURE)?;
            }
            Self::Snr { snr_db } => check("snr_db", *snr_db, SNR)?,
            Self::Noiseless => {}
        }
        Ok(())
    }

    /// Complex noise variance (channel units) for a position whose
    /// noise-free beam gains are `gains`.
    pub fn variance(&self, gains: &[f64]) -> f64 {
        match self {
            Self::LinkBudget(lb) => lb.noise_variance(),
            Self::Snr { snr_db } => {
                gains.iter().cloned().fold(0.0, f64::max) / 10f64.powf(snr_db / 10.0)
            }
            Self::Noiseless => 0.0,
        }
    }
}

/// One draw of circularly symmetric complex Gaussian noise of variance `var`.
pub fn complex_noise<R: Rng + ?Sized>(var: f64, rng: &mut R) -> Complex64 {
    let s = (var / 2.0).sqrt();
    let re: f64 = StandardNormal.sample(rng);
    let im: f64 = StandardNormal.sample(rng);
    Complex64::new(re * s, im * s)
}

/// Noisy pilots on every beam of `responses` (`h^T f_q` per beam).
pub fn noisy_pilots<R: Rng + ?Sized>(
    responses: &[Complex64],
    var: f64,
    rng: &mut R,
) -> Vec<Complex64> {
    responses
        .iter()
        .map(|r| r + complex_noise(var, rng))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn link_budget_numbers() {
        let lb = LinkBudget::default();
        // -174 + 10 log10(50e6) + 5 = -92.01 dBm
        assert!((lb.noise_power_dbm() + 92.0103).abs() < 1e-3);
        assert!((10.0 * lb.noise_variance().log10() + 122.0103).abs() < 1e-3);
    }

    #[test]
    fn noise_power_matches_variance() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let var = 3.0e-12;
        let n = 200_000;
        let p: f64 = (0..n)
            .map(|_| complex_noise(var, &mut rng).norm_sqr())
            .sum::<f64>()
            / n as f64;
        assert!((p / var - 1.0).abs() < 0.01, "{}", p / var);
        let snr = NoiseModel::Snr { snr_db: 20.0 };
        assert!((snr.variance(&[1.0, 4.0]) - 0.04).abs() < 1e-12);
    }
}

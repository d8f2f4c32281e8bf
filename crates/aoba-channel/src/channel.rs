//! Narrowband MISO channel from paths: `h = sum_l alpha_l a(AoD_l)`, and the
//! per-position summary used everywhere else (beam gains, best beam).

use crate::array::Ula;
use crate::codebook::{best_beam, Codebook};
use crate::raytrace::Path;
use num_complex::Complex64;

/// A path as a channel source sees it: complex gain and departure angles.
/// (DeepMIMO imports produce these without the geometry.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathGain {
    /// Complex gain at the carrier.
    pub gain: Complex64,
    /// Departure azimuth (degrees).
    pub aod_az_deg: f64,
    /// Departure zenith (degrees).
    pub aod_zen_deg: f64,
    /// True for the line-of-sight path.
    pub los: bool,
}

impl From<&Path> for PathGain {
    fn from(p: &Path) -> Self {
        Self {
            gain: p.gain,
            aod_az_deg: p.aod_az_deg,
            aod_zen_deg: p.aod_zen_deg,
            los: p.order == 0,
        }
    }
}

/// The BS-side channel vector of a single-antenna user.
pub fn narrowband_channel(paths: &[PathGain], ula: &Ula) -> Vec<Complex64> {
    let mut h = vec![Complex64::new(0.0, 0.0); ula.elements];
    for p in paths {
        ula.accumulate(p.aod_az_deg, p.aod_zen_deg, p.gain, &mut h);
    }
    h
}

/// Beamformed responses, gains and best beam of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamSnapshot {
    /// Noise-free `h^T f_q` per beam.
    pub responses: Vec<Complex64>,
    /// `|h^T f_q|^2` per beam.
    pub gains: Vec<f64>,
    /// Index of the strongest beam.
    pub best_beam: usize,
}

impl BeamSnapshot {
    /// Evaluate a channel on a codebook.
    pub fn new(h: &[Complex64], codebook: &Codebook) -> Self {
        let responses = codebook.responses(h);
        let gains: Vec<f64> = responses.iter().map(|r| r.norm_sqr()).collect();
        let best_beam = best_beam(&gains);
        Self {
            responses,
            gains,
            best_beam,
        }
    }

    /// Normalised gain of beam `q`: `gain[q] / max gain` (0 when there is no signal).
    pub fn normalized_gain(&self, q: usize) -> f64 {
        let m = self.gains[self.best_beam];
        if m > 0.0 {
            self.gains[q] / m
        } else {
            0.0
        }
    }
}

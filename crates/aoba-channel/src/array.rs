//! Uniform linear arrays in DeepMIMO's convention: a "[M, 1]" ULA lies along
//! the y axis with broadside +x; element m responds with
//! `exp(j k d m sin(zenith) sin(azimuth))`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// A ULA along y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ula {
    /// Number of elements M.
    pub elements: usize,
    /// Element spacing in wavelengths (0.5 = lambda/2).
    pub spacing_wavelengths: f64,
}

impl Default for Ula {
    fn default() -> Self {
        Self {
            elements: 64,
            spacing_wavelengths: 0.5,
        }
    }
}

impl Ula {
    /// Array response towards azimuth `az_deg`, zenith `zen_deg`.
    pub fn steering(&self, az_deg: f64, zen_deg: f64) -> Vec<Complex64> {
        let mut out = vec![Complex64::new(0.0, 0.0); self.elements];
        self.accumulate(az_deg, zen_deg, Complex64::new(1.0, 0.0), &mut out);
        out
    }

    /// Add `alpha * steering(az, zen)` to `h` (one path of a narrowband channel).
    pub fn accumulate(&self, az_deg: f64, zen_deg: f64, alpha: Complex64, h: &mut [Complex64]) {
        let u = 2.0
            * std::f64::consts::PI
            * self.spacing_wavelengths
            * zen_deg.to_radians().sin()
            * az_deg.to_radians().sin();
        let step = Complex64::from_polar(1.0, u);
        let mut w = alpha;
        for hm in h.iter_mut().take(self.elements) {
            *hm += w;
            w *= step;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn broadside_is_all_ones_and_endfire_alternates() {
        let a = Ula::default();
        let s = a.steering(0.0, 90.0);
        assert!(s
            .iter()
            .all(|v| (v - Complex64::new(1.0, 0.0)).norm() < 1e-12));
        let s = a.steering(90.0, 90.0);
        // half-wavelength spacing, endfire: phase pi per element
        assert!((s[1] + Complex64::new(1.0, 0.0)).norm() < 1e-9);
        assert!((s[2] - Complex64::new(1.0, 0.0)).norm() < 1e-9);
    }
}

//! A propagation path: its interaction sequence, geometry, delay, angles and
//! complex gain at the carrier.

use crate::geometry::Vec3;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// One path from the base station to the user.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// Number of specular reflections (0 = line of sight).
    pub order: usize,
    /// Object hit at each reflection (`ground` or a building name).
    pub objects: Vec<String>,
    /// Vertices: transmitter, reflection points, receiver.
    pub vertices: Vec<Vec3>,
    /// Total length (m).
    pub length_m: f64,
    /// Propagation delay (s).
    pub delay_s: f64,
    /// Departure azimuth at the base station (degrees, from +x counter-clockwise).
    pub aod_az_deg: f64,
    /// Departure zenith at the base station (degrees, 90 = horizon).
    pub aod_zen_deg: f64,
    /// Arrival azimuth at the user: direction from the user towards where the path comes from.
    pub aoa_az_deg: f64,
    /// Arrival zenith at the user.
    pub aoa_zen_deg: f64,
    /// Complex gain at the carrier (free-space loss, reflections, polarisation, phase).
    pub gain: Complex64,
}

impl Path {
    /// DeepMIMO-style label: `LoS`, `R`, `RR`, `RRR`, ...
    pub fn interactions(&self) -> String {
        if self.order == 0 {
            "LoS".to_string()
        } else {
            "R".repeat(self.order)
        }
    }
    /// Path power in dB (`20 log10 |gain|`).
    pub fn power_db(&self) -> f64 {
        20.0 * self.gain.norm().log10()
    }
}

//! The JSON schema of `aoba trace` (also the schema of the Sionna RT
//! reference fixture): paths per position in DeepMIMO's angle convention,
//! the best beam and the beam gains normalised to it.

use crate::array::Ula;
use crate::channel::{narrowband_channel, BeamSnapshot, PathGain};
use crate::codebook::{normalized, Codebook};
use crate::geometry::Vec3;
use crate::raytrace::Path;
use serde::{Deserialize, Serialize};

/// One path in the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathRecord {
    /// `LoS`, `R`, `RR`, ...
    pub interactions: String,
    /// Objects hit, in order (optional in fixtures).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<String>,
    /// Delay (s).
    pub delay_s: f64,
    /// Departure azimuth (degrees).
    pub aod_az_deg: f64,
    /// Departure zenith (degrees).
    pub aod_zen_deg: f64,
    /// Arrival azimuth (degrees).
    pub aoa_az_deg: f64,
    /// Arrival zenith (degrees).
    pub aoa_zen_deg: f64,
    /// Real part of the complex gain.
    pub gain_re: f64,
    /// Imaginary part of the complex gain.
    pub gain_im: f64,
    /// `20 log10 |gain|`.
    pub power_db: f64,
}

impl From<&Path> for PathRecord {
    fn from(p: &Path) -> Self {
        Self {
            interactions: p.interactions(),
            objects: p.objects.clone(),
            delay_s: p.delay_s,
            aod_az_deg: p.aod_az_deg,
            aod_zen_deg: p.aod_zen_deg,
            aoa_az_deg: p.aoa_az_deg,
            aoa_zen_deg: p.aoa_zen_deg,
            gain_re: p.gain.re,
            gain_im: p.gain.im,
            power_db: p.power_db(),
        }
    }
}

impl PathRecord {
    /// As a channel path.
    pub fn path_gain(&self) -> PathGain {
        PathGain {
            gain: num_complex::Complex64::new(self.gain_re, self.gain_im),
            aod_az_deg: self.aod_az_deg,
            aod_zen_deg: self.aod_zen_deg,
            los: self.interactions == "LoS",
        }
    }
}

/// Paths and beams at one position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionRecord {
    /// Receiver position `[x, y, z]`.
    pub position: [f64; 3],
    /// Paths, strongest first.
    pub paths: Vec<PathRecord>,
    /// Best beam (absent in fixtures that have no beams).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_beam: Option<usize>,
    /// Beam gains normalised to the best beam.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub beam_gains: Vec<f64>,
}

impl PositionRecord {
    /// Build the record of `paths` at `position`, evaluating beams on `codebook`.
    pub fn new(position: Vec3, paths: &[Path], ula: &Ula, codebook: &Codebook) -> Self {
        let paths: Vec<PathRecord> = paths.iter().map(PathRecord::from).collect();
        let mut r = Self {
            position: position.to_array(),
            paths,
            best_beam: None,
            beam_gains: Vec::new(),
        };
        r.fill_beams(ula, codebook);
        r
    }

    /// (Re)compute `best_beam` and `beam_gains` from the paths.
    pub fn fill_beams(&mut self, ula: &Ula, codebook: &Codebook) {
        let pg: Vec<PathGain> = self.paths.iter().map(PathRecord::path_gain).collect();
        let snap = BeamSnapshot::new(&narrowband_channel(&pg, ula), codebook);
        self.best_beam = Some(snap.best_beam);
        self.beam_gains = normalized(&snap.gains);
    }
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceReport {
    /// What produced it and with which settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<serde_json::Value>,
    /// One record per position.
    pub positions: Vec<PositionRecord>,
}

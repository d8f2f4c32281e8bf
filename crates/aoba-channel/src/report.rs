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

/// Writes a [`TraceReport`] as the same pretty JSON that
/// `serde_json::to_string_pretty` gives (plus a final newline), one record
/// at a time, so a report of any size never sits in memory whole.
pub struct ReportWriter<W: std::io::Write> {
    out: W,
    records: usize,
}

/// Write `text` (pretty JSON) with every line after the first indented.
fn write_indented<W: std::io::Write>(out: &mut W, text: &str, indent: &str) -> std::io::Result<()> {
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.write_all(b"\n")?;
            out.write_all(indent.as_bytes())?;
        }
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

impl<W: std::io::Write> ReportWriter<W> {
    /// Start the document, with the `generator` object when given.
    pub fn new(mut out: W, generator: Option<&serde_json::Value>) -> std::io::Result<Self> {
        out.write_all(b"{\n")?;
        if let Some(g) = generator {
            out.write_all(b"  \"generator\": ")?;
            write_indented(&mut out, &serde_json::to_string_pretty(g)?, "  ")?;
            out.write_all(b",\n")?;
        }
        out.write_all(b"  \"positions\": [")?;
        Ok(Self { out, records: 0 })
    }

    /// Append one position.
    pub fn record(&mut self, r: &PositionRecord) -> std::io::Result<()> {
        self.out.write_all(if self.records == 0 {
            b"\n    "
        } else {
            b",\n    "
        })?;
        write_indented(&mut self.out, &serde_json::to_string_pretty(r)?, "    ")?;
        self.records += 1;
        Ok(())
    }

    /// Close the document and hand back the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        if self.records > 0 {
            self.out.write_all(b"\n  ")?;
        }
        self.out.write_all(b"]\n}\n")?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(k: usize) -> PositionRecord {
        PositionRecord {
            position: [k as f64, 2.5, -1e-300],
            paths: (0..k)
                .map(|j| PathRecord {
                    interactions: "R".repeat(j),
                    objects: vec!["a \"quoted\"\nname".into(); j],
                    delay_s: 1e-7 * j as f64,
                    aod_az_deg: -3.0,
                    aod_zen_deg: 90.0,
                    aoa_az_deg: 1.0 / 3.0,
                    aoa_zen_deg: 0.0,
                    gain_re: 1e-5,
                    gain_im: -2e-6,
                    power_db: -99.5,
                })
                .collect(),
            best_beam: k.is_multiple_of(2).then_some(k),
            beam_gains: vec![0.5; k],
        }
    }

    #[test]
    fn streamed_json_is_byte_identical_to_serde_pretty() {
        let generator =
            serde_json::json!({"tool": "aoba", "beams": 64, "nested": {"a": [1, 2]}, "empty": {}});
        for g in [None, Some(generator)] {
            for n in [0, 1, 3] {
                let report = TraceReport {
                    generator: g.clone(),
                    positions: (0..n).map(record).collect(),
                };
                let want = serde_json::to_string_pretty(&report).unwrap() + "\n";
                let mut w = ReportWriter::new(Vec::new(), g.as_ref()).unwrap();
                for r in &report.positions {
                    w.record(r).unwrap();
                }
                let got = String::from_utf8(w.finish().unwrap()).unwrap();
                assert_eq!(got, want, "generator {}, {n} records", g.is_some());
            }
        }
    }
}

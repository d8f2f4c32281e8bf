//! `aoba trace`'s output: positions traced in parallel, a chunk at a time,
//! and written as they come as one JSON document or as CSV rows (one per
//! path; a position with no path gets one row with empty path fields), so
//! memory is bounded by the chunk. Angles are global; the best beam and
//! the beam gains are those of the array as it is turned (its azimuth).

use crate::rotated::rotate_azimuth;
use crate::site::SceneTracer;
use anyhow::Result;
use aoba_channel::{Codebook, Path, Ula, Vec3};
use aoba_channel::{PositionRecord, ReportWriter};
use rayon::prelude::*;
use std::io::Write;

/// Positions traced (in parallel) and written per step.
const CHUNK: usize = 4096;

/// Header of the CSV format.
const CSV_HEADER: &str = "position_index,x,y,z,path_index,interactions,delay_s,aod_az_deg,aod_zen_deg,aoa_az_deg,aoa_zen_deg,gain_re,gain_im,power_db,best_beam\n";

/// How traced positions are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceFormat {
    /// One JSON document (see the README for the schema) with a `generator` header.
    Json,
    /// One CSV row per path; a position with no path gets one row whose
    /// path fields (and best_beam) are empty.
    Csv,
}

impl std::str::FromStr for TraceFormat {
    type Err = String;

    /// `json` or `csv`.
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "json" => Ok(Self::Json),
            "csv" => Ok(Self::Csv),
            other => Err(format!("format `{other}`: expected json or csv")),
        }
    }
}

/// What a trace is made with: the tracer, and the array (with its azimuth)
/// and codebook of the beam gains and best beam of each position.
pub struct TraceSetup<'a> {
    /// The tracer (box or mesh scene).
    pub tracer: &'a SceneTracer,
    /// The base station's array.
    pub ula: &'a Ula,
    /// Azimuth of the array's broadside (degrees from +x; 0 = the ULA's own +x).
    pub azimuth_deg: f64,
    /// The codebook.
    pub codebook: &'a Codebook,
}

impl TraceSetup<'_> {
    /// The record of `paths` at `p`: global angles, and the beams of the
    /// array as it is turned.
    pub fn record(&self, p: Vec3, paths: &[Path]) -> PositionRecord {
        let mut r = PositionRecord::new(p, paths, self.ula, self.codebook);
        if self.azimuth_deg != 0.0 {
            let mut local = r.clone();
            for q in &mut local.paths {
                q.aod_az_deg = rotate_azimuth(q.aod_az_deg, self.azimuth_deg);
            }
            local.fill_beams(self.ula, self.codebook);
            r.best_beam = local.best_beam;
            r.beam_gains = local.beam_gains;
        }
        r
    }
}

/// Trace `positions` and write them to `w` in `format` (JSON with the
/// `generator` header); returns how many positions have no path.
pub fn write_trace(
    w: &mut dyn Write,
    format: TraceFormat,
    positions: &[Vec3],
    setup: &TraceSetup,
    generator: &serde_json::Value,
) -> Result<usize> {
    let trace_chunk = |chunk: &[Vec3]| -> Result<Vec<PositionRecord>> {
        Ok(chunk
            .par_iter()
            .map(|&p| Ok(setup.record(p, &setup.tracer.trace(p)?)))
            .collect::<aoba_channel::Result<_>>()?)
    };
    let mut pathless = 0usize;
    match format {
        TraceFormat::Json => {
            let mut report = ReportWriter::new(w, Some(generator))?;
            for chunk in positions.chunks(CHUNK) {
                for r in trace_chunk(chunk)? {
                    pathless += r.paths.is_empty() as usize;
                    report.record(&r)?;
                }
            }
            report.finish()?;
        }
        TraceFormat::Csv => {
            w.write_all(CSV_HEADER.as_bytes())?;
            for (c, chunk) in positions.chunks(CHUNK).enumerate() {
                for (k, r) in trace_chunk(chunk)?.iter().enumerate() {
                    pathless += r.paths.is_empty() as usize;
                    write_csv_rows(w, c * CHUNK + k, r)?;
                }
            }
        }
    }
    Ok(pathless)
}

/// The CSV rows of position `i`: one per path, or one with empty path
/// fields when it has none.
fn write_csv_rows(w: &mut dyn Write, i: usize, r: &PositionRecord) -> std::io::Result<()> {
    let [x, y, z] = r.position;
    if r.paths.is_empty() {
        return writeln!(w, "{i},{x},{y},{z},,,,,,,,,,,");
    }
    for (j, p) in r.paths.iter().enumerate() {
        writeln!(
            w,
            "{i},{x},{y},{z},{j},{},{:e},{},{},{},{},{:e},{:e},{},{}",
            p.interactions,
            p.delay_s,
            p.aod_az_deg,
            p.aod_zen_deg,
            p.aoa_az_deg,
            p.aoa_zen_deg,
            p.gain_re,
            p.gain_im,
            p.power_db,
            r.best_beam.unwrap_or(0)
        )?;
    }
    Ok(())
}

//! `aoba trace`: paths, best beam and beam gains at given positions.
//! Positions are checked against the scene when read (naming the line or
//! the `--at` value); output is traced and written in chunks, streamed to
//! stdout or atomically to `--out`, so its size is bounded by the chunk.
//! A position with no path gets one CSV row with empty path fields and is
//! counted in a notice on stderr.

use crate::common::{load_scene, parse_at, write_streamed};
use anyhow::{bail, Result};
use aoba_channel::report::{PositionRecord, ReportWriter};
use aoba_channel::{positions, Codebook, CodebookKind, TraceConfig, Tracer, Ula, Vec3};
use clap::{Args, ValueEnum};
use rayon::prelude::*;
use std::io::Write;
use std::path::PathBuf;

/// Positions traced (in parallel) and written per step.
const CHUNK: usize = 4096;

/// Header of the CSV format.
const CSV_HEADER: &str = "position_index,x,y,z,path_index,interactions,delay_s,aod_az_deg,aod_zen_deg,aoa_az_deg,aoa_zen_deg,gain_re,gain_im,power_db,best_beam\n";

/// Output format.
#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    /// One JSON document (see the README for the schema).
    Json,
    /// One CSV row per path; a position with no path gets one row whose
    /// path fields (and best_beam) are empty.
    Csv,
}

/// Arguments of `aoba trace`.
#[derive(Args)]
pub struct TraceArgs {
    /// Built-in scenario name (`o1`) or a scene TOML file.
    #[arg(long, default_value = "o1")]
    scenario: String,
    /// Base station id.
    #[arg(long, default_value_t = 1)]
    bs: u32,
    /// CSV file of positions, one `x,y,z` per line.
    #[arg(long)]
    positions: Option<PathBuf>,
    /// A single position `x,y,z` (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    at: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Codebook: `centered` (phase-centred DFT) or `paper` (`f_q[m] = e^{j 2 pi m q / Q}`).
    #[arg(long, default_value = "centered")]
    codebook: CodebookKind,
    /// Number of beams Q.
    #[arg(long, default_value_t = 64)]
    beams: usize,
    /// Number of BS antennas M.
    #[arg(long, default_value_t = 64)]
    elements: usize,
    /// Highest reflection order.
    #[arg(long, default_value_t = 3)]
    max_order: usize,
    /// Paths kept per position (strongest first).
    #[arg(long, default_value_t = 5)]
    max_paths: usize,
    /// Carrier frequency (Hz).
    #[arg(long, default_value_t = 28e9)]
    frequency: f64,
    /// Write here instead of stdout (atomically).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Run `aoba trace`.
pub fn run(a: TraceArgs) -> Result<()> {
    let scene = load_scene(&a.scenario)?;
    let mut pts: Vec<Vec3> = Vec::new();
    if let Some(p) = &a.positions {
        pts.extend(positions::read_positions_csv_in(p, &scene)?);
    }
    for s in &a.at {
        pts.push(parse_at("--at", s, &scene)?);
    }
    if pts.is_empty() {
        bail!("no positions: give --positions FILE.csv or --at x,y,z");
    }
    let cfg = TraceConfig {
        frequency_hz: a.frequency,
        max_order: a.max_order,
        max_paths: a.max_paths,
        ..TraceConfig::default()
    };
    let tracer = Tracer::new(scene.clone(), a.bs, cfg.clone())?;
    let ula = Ula {
        elements: a.elements,
        ..Ula::default()
    };
    let codebook = Codebook::dft(a.codebook, a.beams, a.elements)?;
    let trace_chunk = |chunk: &[Vec3]| -> Result<Vec<PositionRecord>> {
        Ok(chunk
            .par_iter()
            .map(|&p| Ok(PositionRecord::new(p, &tracer.trace(p)?, &ula, &codebook)))
            .collect::<aoba_channel::Result<_>>()?)
    };
    let mut pathless = 0usize;
    write_streamed(a.out.as_deref(), |w| {
        match a.format {
            Format::Json => {
                let generator = serde_json::json!({
                    "tool": "aoba",
                    "version": env!("CARGO_PKG_VERSION"),
                    "scenario": scene.name,
                    "bs": a.bs,
                    "bs_position": tracer.source().to_array(),
                    "frequency_hz": cfg.frequency_hz,
                    "max_order": cfg.max_order,
                    "max_paths": cfg.max_paths,
                    "codebook": a.codebook.to_string(),
                    "beams": a.beams,
                    "elements": a.elements,
                });
                let mut report = ReportWriter::new(w, Some(&generator))?;
                for chunk in pts.chunks(CHUNK) {
                    for r in trace_chunk(chunk)? {
                        pathless += r.paths.is_empty() as usize;
                        report.record(&r)?;
                    }
                }
                report.finish()?;
            }
            Format::Csv => {
                w.write_all(CSV_HEADER.as_bytes())?;
                for (c, chunk) in pts.chunks(CHUNK).enumerate() {
                    for (k, r) in trace_chunk(chunk)?.iter().enumerate() {
                        pathless += r.paths.is_empty() as usize;
                        write_csv_rows(w, c * CHUNK + k, r)?;
                    }
                }
            }
        }
        Ok(())
    })?;
    if pathless > 0 {
        eprintln!(
            "note: {pathless} of {} positions have no path from BS{}{}",
            pts.len(),
            a.bs,
            match a.format {
                Format::Csv => " (each has one CSV row with empty path fields)",
                Format::Json => " (their `paths` are empty)",
            }
        );
    }
    Ok(())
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

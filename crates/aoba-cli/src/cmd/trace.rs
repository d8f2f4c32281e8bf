//! `aoba trace`: paths, best beam and beam gains at given positions.
//! Positions are checked against the scene when read (naming the line or
//! the `--at` value); the output (aoba-experiments' `write_trace`) is
//! streamed to stdout or atomically to `--out`. A position with no path is
//! counted in a notice on stderr.

use crate::common::{load_scene, parse_at, write_streamed};
use anyhow::{bail, Result};
use aoba_channel::{read_positions_csv_in, Codebook, CodebookKind, TraceConfig, Tracer, Ula, Vec3};
use aoba_experiments::{write_trace, TraceFormat, TraceSetup};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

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
        pts.extend(read_positions_csv_in(p, &scene)?);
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
    let format = match a.format {
        Format::Json => TraceFormat::Json,
        Format::Csv => TraceFormat::Csv,
    };
    let setup = TraceSetup {
        tracer: &tracer,
        ula: &ula,
        codebook: &codebook,
    };
    let mut pathless = 0usize;
    write_streamed(a.out.as_deref(), |w| {
        pathless = write_trace(w, format, &pts, &setup, &generator)?;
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

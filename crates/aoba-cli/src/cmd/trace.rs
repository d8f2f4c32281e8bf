//! `aoba trace`: paths, best beam and beam gains at given positions.

use crate::common::{load_scene, parse_at, write_atomic};
use anyhow::{bail, Result};
use aoba_channel::report::{PositionRecord, TraceReport};
use aoba_channel::{positions, Codebook, CodebookKind, TraceConfig, Tracer, Ula, Vec3};
use clap::{Args, ValueEnum};
use rayon::prelude::*;
use std::io::Write;
use std::path::PathBuf;

/// Output format.
#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    /// One JSON document (see the README for the schema).
    Json,
    /// One CSV row per path.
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
        pts.extend(positions::read_positions_csv(p)?);
    }
    for s in &a.at {
        pts.push(parse_at(s)?);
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
    let records: Vec<PositionRecord> = pts
        .par_iter()
        .map(|&p| Ok(PositionRecord::new(p, &tracer.trace(p)?, &ula, &codebook)))
        .collect::<aoba_channel::Result<_>>()?;
    let text = match a.format {
        Format::Json => {
            let report = TraceReport {
                generator: Some(serde_json::json!({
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
                })),
                positions: records,
            };
            serde_json::to_string_pretty(&report)? + "\n"
        }
        Format::Csv => {
            let mut s = String::from("position_index,x,y,z,path_index,interactions,delay_s,aod_az_deg,aod_zen_deg,aoa_az_deg,aoa_zen_deg,gain_re,gain_im,power_db,best_beam\n");
            for (i, r) in records.iter().enumerate() {
                for (j, p) in r.paths.iter().enumerate() {
                    s += &format!(
                        "{i},{},{},{},{j},{},{:e},{},{},{},{},{:e},{:e},{},{}\n",
                        r.position[0],
                        r.position[1],
                        r.position[2],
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
                    );
                }
            }
            s
        }
    };
    match &a.out {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => std::io::stdout().lock().write_all(text.as_bytes())?,
    }
    Ok(())
}

//! `aoba trace`: paths, best beam and beam gains at given positions, on a
//! box scene or a mesh scene (`--scenario FILE.xml --bs-position X,Y,Z`).
//! Positions are checked against a box scene when read (naming the line or
//! the `--at` value), by the mesh tracer when traced; the output (aoba-experiments' `write_trace`) is
//! streamed to stdout or atomically to `--out`. A position with no path is
//! counted in a notice on stderr.

use crate::args::ScenarioArgs;
use crate::common::{check_out_file, parse_at_site, read_positions_site, write_streamed};
use anyhow::{bail, Result};
use aoba_channel::{Codebook, CodebookKind, TraceConfig, Ula, Vec3};
use aoba_experiments::{write_trace, TraceFormat, TraceSetup};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `aoba trace`.
#[derive(Args)]
pub struct TraceArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// CSV file of positions, one `x,y,z` per line.
    #[arg(long)]
    positions: Option<PathBuf>,
    /// A single position `x,y,z` (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    at: Vec<String>,
    /// Output format: `json` (one document, see the README for the schema) or `csv`
    /// (one row per path; a position with no path gets one row whose path fields and
    /// best_beam are empty).
    #[arg(long, default_value = "json")]
    format: TraceFormat,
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
    if let Some(out) = &a.out {
        check_out_file("--out", out, "paths.json")?;
    }
    let site = a.scenario.site()?;
    let bs = site.base_station(a.scenario.bs)?;
    let mut pts: Vec<Vec3> = Vec::new();
    if let Some(p) = &a.positions {
        pts.extend(read_positions_site(p, &site)?);
    }
    for s in &a.at {
        pts.push(parse_at_site("--at", s, &site)?);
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
    let tracer = site.tracer(bs.id, cfg.clone())?;
    let ula = Ula {
        elements: a.elements,
        ..Ula::default()
    };
    let codebook = Codebook::dft(a.codebook, a.beams, a.elements)?;
    let mut generator = serde_json::json!({
        "tool": "aoba",
        "version": env!("CARGO_PKG_VERSION"),
        "scenario": site.name(),
        "bs": bs.id,
        "bs_position": tracer.source().to_array(),
        "frequency_hz": cfg.frequency_hz,
        "max_order": cfg.max_order,
        "max_paths": cfg.max_paths,
        "codebook": a.codebook.to_string(),
        "beams": a.beams,
        "elements": a.elements,
    });
    if bs.azimuth_deg != 0.0 {
        generator["bs_azimuth_deg"] = bs.azimuth_deg.into();
    }
    if site.scenario.is_mesh() {
        generator["scene"] = site.scenario.to_string().into();
        if let Some(o) = &site.setup_origin {
            generator["setup"] = o.clone().into();
        }
    }
    let format = a.format;
    let setup = TraceSetup {
        tracer: &tracer,
        ula: &ula,
        azimuth_deg: bs.azimuth_deg,
        codebook: &codebook,
    };
    let mut pathless = 0usize;
    write_streamed(a.out.as_deref(), |w| {
        pathless = write_trace(w, format, &pts, &setup, &generator)?;
        Ok(())
    })
    .map_err(|e| name_the_file(a.out.as_deref(), e))?;
    if pathless > 0 {
        eprintln!(
            "note: {pathless} of {} positions have no path from BS{}{}",
            pts.len(),
            bs.id,
            match a.format {
                TraceFormat::Csv => " (each has one CSV row with empty path fields)",
                TraceFormat::Json => " (their `paths` are empty)",
            }
        );
    }
    Ok(())
}

/// A bare I/O error of writing `--out` (a full disk mid-stream) given the
/// file's name and what to do; other errors, which name what they are about,
/// as they are.
fn name_the_file(out: Option<&std::path::Path>, e: anyhow::Error) -> anyhow::Error {
    match (out, e.downcast_ref::<std::io::Error>()) {
        (Some(out), Some(io)) if e.chain().count() == 1 => {
            let remedy = match io.kind() {
                std::io::ErrorKind::StorageFull => "free space or choose another --out",
                _ => "choose another --out",
            };
            anyhow::anyhow!("{}: {io}: {remedy}", out.display())
        }
        _ => e,
    }
}

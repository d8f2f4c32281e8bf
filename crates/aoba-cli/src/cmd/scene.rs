//! `aoba scene`: a summary of a scene and its top-view picture.

use crate::common::{load_scene, parse_at};
use anyhow::{bail, Context, Result};
use aoba_channel::{TraceConfig, Tracer};
use aoba_dataset::limits::check_trajectory;
use aoba_experiments::{example_trajectories, render, Overlay};
use clap::Args;
use std::path::PathBuf;

/// Most example trajectories `aoba scene` draws.
const MAX_TRAJECTORIES: usize = 10_000;

/// Arguments of `aoba scene`.
#[derive(Args)]
pub struct SceneArgs {
    /// Built-in scenario name (`o1`) or a scene TOML file.
    #[arg(long, default_value = "o1")]
    scenario: String,
    /// Output prefix: writes PREFIX.png and PREFIX.svg [default: scene-NAME].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Base station to highlight (and to trace from with --paths-to).
    #[arg(long, default_value_t = 1)]
    bs: u32,
    /// Draw the paths from --bs to this position `x,y,z`.
    #[arg(long, allow_hyphen_values = true)]
    paths_to: Option<String>,
    /// Highest reflection order for --paths-to.
    #[arg(long, default_value_t = 3)]
    max_order: usize,
    /// Mark user-grid rows FIRST..LAST as the active region.
    #[arg(long, num_args = 2, value_names = ["FIRST", "LAST"], default_values_t = [100, 900])]
    rows: Vec<u32>,
    /// Draw this many example trajectories (the authors' mobility model; at most 10000).
    #[arg(long, default_value_t = 0)]
    trajectories: usize,
    /// Speed of the example trajectories (m/s, 0..=1000).
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    speed: f64,
    /// Duration of the example trajectories (s, up to 3600).
    #[arg(long, default_value_t = 4.0, allow_hyphen_values = true)]
    duration: f64,
    /// Seed of the example trajectories.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Picture width in pixels (300..=10000).
    #[arg(long, default_value_t = 900)]
    width: u32,
    /// Print the scene as TOML (the schema scene files use) and exit.
    #[arg(long)]
    toml: bool,
}

/// Run `aoba scene`.
pub fn run(a: SceneArgs) -> Result<()> {
    let scene = load_scene(&a.scenario)?;
    if a.toml {
        print!("{}", scene.to_toml_string());
        return Ok(());
    }
    scene.base_station(a.bs)?;
    if a.rows[0] == 0 || a.rows[0] > a.rows[1] {
        bail!(
            "--rows {} {}: need 1 <= FIRST <= LAST",
            a.rows[0],
            a.rows[1]
        );
    }
    if a.trajectories > MAX_TRAJECTORIES {
        bail!(
            "--trajectories {}: at most {MAX_TRAJECTORIES} in a picture",
            a.trajectories
        );
    }
    if a.trajectories > 0 {
        check_trajectory(a.speed, a.duration)
            .map_err(|e| anyhow::anyhow!("--speed / --duration: {e}"))?;
    }
    let paths = match &a.paths_to {
        Some(s) => {
            let p = parse_at("--paths-to", s, &scene)?;
            let cfg = TraceConfig {
                max_order: a.max_order,
                max_paths: 1000,
                ..TraceConfig::default()
            };
            Tracer::new(scene.clone(), a.bs, cfg)?.trace(p)?
        }
        None => Vec::new(),
    };
    let mut trajectories = Vec::new();
    if a.trajectories > 0 {
        let grid = scene
            .user_grid
            .as_ref()
            .context("--trajectories needs a scene with a [user_grid]")?;
        trajectories = example_trajectories(grid, a.speed, a.duration, a.trajectories, a.seed)?;
    }
    let prefix = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("scene-{}", scene.name)));
    let png = prefix.with_extension("png");
    let svg = prefix.with_extension("svg");
    let ov = Overlay {
        highlight_bs: Some(a.bs),
        paths: &paths,
        trajectories: &trajectories,
        // Rows beyond a small grid are clamped to its last row.
        active_rows: scene
            .user_grid
            .as_ref()
            .map(|g| (a.rows[0].min(g.rows), a.rows[1].min(g.rows))),
    };
    render(&scene, &ov, &png, &svg, a.width)?;

    println!("scene `{}`: {}", scene.name, scene.description);
    let g = &scene.ground;
    println!(
        "  ground: x {:.1}..{:.1} m, y {:.1}..{:.1} m, z {:.1} m, {}",
        g.x[0], g.x[1], g.y[0], g.y[1], g.z, g.material
    );
    let (hmin, hmax) = scene
        .buildings
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), b| {
            (lo.min(b.height), hi.max(b.height))
        });
    if scene.buildings.is_empty() {
        println!("  buildings: none");
    } else {
        println!(
            "  buildings: {} (height {hmin:.0}..{hmax:.0} m)",
            scene.buildings.len()
        );
    }
    for bs in &scene.base_stations {
        let p = bs.position;
        println!("  BS{:<3} ({:.1}, {:.1}, {:.1})", bs.id, p[0], p[1], p[2]);
    }
    if let Some(ug) = &scene.user_grid {
        let (xr, yr) = ug.region(1, ug.rows);
        println!(
            "  user grid {}: {} rows x {} columns, spacing {} m, x {:.1}..{:.1}, y {:.1}..{:.1}, height {} m",
            ug.name, ug.rows, ug.columns, ug.spacing, xr[0], xr[1], yr[0], yr[1], ug.height
        );
    }
    for p in &paths {
        println!(
            "  path {:<4} {:>8.2} ns {:>7.1} dB  via {}",
            p.interactions(),
            p.delay_s * 1e9,
            p.power_db(),
            if p.objects.is_empty() {
                "-".to_string()
            } else {
                p.objects.join(" > ")
            }
        );
    }
    println!("wrote {} and {}", png.display(), svg.display());
    Ok(())
}

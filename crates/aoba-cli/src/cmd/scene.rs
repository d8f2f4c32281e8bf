//! `aoba scene`: a summary of a scene and its top-view picture: a box
//! scene's buildings and user grid, or a mesh scene's triangles with its
//! base stations and user area (free, covered cells).

use crate::args::ScenarioArgs;
use crate::common::{check_out_file, parse_at_site};
use anyhow::{bail, Context, Result};
use aoba_channel::{MeshScene, Path, Scene, TraceConfig};
use aoba_dataset::limits::check_trajectory;
use aoba_dataset::Users;
use aoba_experiments::{describe_users, example_trajectories, render, Overlay};
use aoba_experiments::{render_mesh, MeshFill, MeshOverlay, MeshSetup, Site, SiteScene};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;

/// Most example trajectories `aoba scene` draws.
const MAX_TRAJECTORIES: usize = 10_000;

/// Arguments of `aoba scene`.
#[derive(Args)]
pub struct SceneArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Output prefix: writes PREFIX.png and PREFIX.svg [default: scene-NAME].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw the paths from --bs to this position `x,y,z`.
    #[arg(long, allow_hyphen_values = true)]
    paths_to: Option<String>,
    /// Highest reflection order for --paths-to (and, on a mesh scene, of the
    /// tracing that finds the user area's covered cells).
    #[arg(long, default_value_t = 3)]
    max_order: usize,
    /// How a mesh scene's triangles are coloured: by `height` above the ground or
    /// by radio `material`.
    #[arg(long, default_value = "height")]
    fill: MeshFill,
    /// Mark user-grid rows FIRST..LAST as the active region (box scenes).
    #[arg(long, num_args = 2, value_names = ["FIRST", "LAST"], default_values_t = [100, 900])]
    rows: Vec<u32>,
    /// Draw this many example trajectories (the authors' mobility model, in
    /// the user grid or area; at most 10000).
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

/// Run `aoba scene`: the scene as TOML, or its picture and summary.
pub fn run(a: SceneArgs) -> Result<()> {
    let site = a.scenario.site()?;
    if a.toml {
        return print_toml(&site);
    }
    let picture = Picture::of(&a, &site);
    // --out is a name prefix: its folder must take the two pictures.
    check_out_file("--out", &picture.png, "scene-o1")?;
    let bs = site.base_station(a.scenario.bs)?.id;
    check_options(&a)?;
    let cfg = TraceConfig {
        max_order: a.max_order,
        max_paths: 1000,
        ..TraceConfig::default()
    };
    let paths = paths_to(&a, &site, bs, &cfg)?;
    match &site.scene {
        SiteScene::Box(scene) => {
            draw_box(&a, scene, bs, &paths, &picture)?;
            print_box(scene);
        }
        SiteScene::Mesh(scene) => {
            let users = draw_mesh(&a, &site, scene, bs, cfg, &paths, &picture)?;
            print_mesh(&site, scene, &users);
        }
    }
    print_paths(&paths);
    println!(
        "wrote {} and {}",
        picture.png.display(),
        picture.svg.display()
    );
    Ok(())
}

/// `--toml`: print a box scene as TOML (a mesh scene is an error).
fn print_toml(site: &Site) -> Result<()> {
    let SiteScene::Box(scene) = &site.scene else {
        bail!(
            "--toml: scenario `{}` is a mesh scene; only box scenes are written as TOML",
            site.scenario
        );
    };
    print!("{}", scene.to_toml_string());
    Ok(())
}

/// Check `--rows`, `--trajectories`, `--speed` and `--duration` before anything is traced.
fn check_options(a: &SceneArgs) -> Result<()> {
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
    Ok(())
}

/// The paths from base station `bs` to `--paths-to` (none without it).
fn paths_to(a: &SceneArgs, site: &Site, bs: u32, cfg: &TraceConfig) -> Result<Vec<Path>> {
    match &a.paths_to {
        Some(s) => {
            let p = parse_at_site("--paths-to", s, site)?;
            Ok(site.tracer(bs, cfg.clone())?.trace(p)?)
        }
        None => Ok(Vec::new()),
    }
}

/// The picture's files (PREFIX.png and PREFIX.svg) and width.
struct Picture {
    png: PathBuf,
    svg: PathBuf,
    width: u32,
}

impl Picture {
    /// From `--out` (default `scene-NAME`) and `--width`.
    fn of(a: &SceneArgs, site: &Site) -> Self {
        let prefix = a
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("scene-{}", site.name())));
        Self {
            png: prefix.with_extension("png"),
            svg: prefix.with_extension("svg"),
            width: a.width,
        }
    }
}

/// Draw a mesh scene with its base stations and user area; its users.
fn draw_mesh(
    a: &SceneArgs,
    site: &Site,
    scene: &Arc<MeshScene>,
    bs: u32,
    cfg: TraceConfig,
    paths: &[Path],
    picture: &Picture,
) -> Result<Users> {
    let source = site.source(bs, cfg)?;
    let users = site.users(bs, &*source)?;
    let trajectories = if a.trajectories > 0 {
        example_trajectories(&users, a.speed, a.duration, a.trajectories, a.seed)?
    } else {
        Vec::new()
    };
    let stations: Vec<_> = site
        .base_stations
        .iter()
        .map(|b| (b.id, b.position))
        .collect();
    let ov = MeshOverlay {
        base_stations: &stations,
        highlight_bs: Some(bs),
        ground: &mesh_setup(site).ground,
        area: users.area(),
        trajectories: &trajectories,
        paths,
        fill: a.fill,
    };
    render_mesh(scene, &ov, &picture.png, &picture.svg, picture.width)?;
    Ok(users)
}

/// The setup of a mesh site.
fn mesh_setup(site: &Site) -> &MeshSetup {
    site.setup.as_ref().expect("a mesh site has a setup")
}

/// Summarise a mesh scene: its triangles, setup, base stations and users.
fn print_mesh(site: &Site, scene: &MeshScene, users: &Users) {
    let bb = scene.bounds();
    println!(
        "scene `{}` ({}): {} triangles, {} objects, {} materials ({})",
        scene.name,
        scene.origin,
        scene.triangles.len(),
        scene.objects.len(),
        scene.materials.len(),
        scene
            .materials
            .iter()
            .map(|m| m.id.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "  bounds: x {:.1}..{:.1} m, y {:.1}..{:.1} m, z {:.1}..{:.1} m",
        bb.min.x, bb.max.x, bb.min.y, bb.max.y, bb.min.z, bb.max.z
    );
    println!(
        "  setup: {}; ground objects {:?}",
        site.setup_origin.as_deref().unwrap_or("defaults"),
        mesh_setup(site).ground
    );
    for b in &site.base_stations {
        let p = b.position;
        println!(
            "  BS{:<3} ({:.1}, {:.1}, {:.1}), array broadside at azimuth {} deg",
            b.id, p.x, p.y, p.z, b.azimuth_deg
        );
    }
    println!("  {}", describe_users(users));
}

/// Draw a box scene (its buildings, user grid and active rows).
fn draw_box(
    a: &SceneArgs,
    scene: &Arc<Scene>,
    bs: u32,
    paths: &[Path],
    picture: &Picture,
) -> Result<()> {
    let mut trajectories = Vec::new();
    if a.trajectories > 0 {
        let grid = scene
            .user_grid
            .as_ref()
            .context("--trajectories needs a scene with a [user_grid]")?;
        trajectories = example_trajectories(
            &grid.clone().into(),
            a.speed,
            a.duration,
            a.trajectories,
            a.seed,
        )?;
    }
    let ov = Overlay {
        highlight_bs: Some(bs),
        paths,
        trajectories: &trajectories,
        // Rows beyond a small grid are clamped to its last row.
        active_rows: scene
            .user_grid
            .as_ref()
            .map(|g| (a.rows[0].min(g.rows), a.rows[1].min(g.rows))),
    };
    render(scene, &ov, &picture.png, &picture.svg, picture.width)?;
    Ok(())
}

/// Summarise a box scene: its ground, buildings, base stations and user grid.
fn print_box(scene: &Scene) {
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
}

/// Print the traced paths of `--paths-to`.
fn print_paths(paths: &[Path]) {
    for p in paths {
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
}

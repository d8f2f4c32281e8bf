//! Top-view picture of a scene: buildings shaded by height, base stations,
//! the user grid, and optionally traced paths to one position and example
//! trajectories (drawn by [`example_trajectories`]). Written as PNG and SVG.

use super::font::ensure_font;
use super::write_error::drawing_error;
use anyhow::{anyhow, Result};
use aoba_channel::outdir::write_atomic_at;
use aoba_channel::{Path as RayPath, Scene};
use aoba_dataset::{MobilityConfig, Users};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use rand::SeedableRng;
use std::path::Path;

/// What to draw on top of the scene.
#[derive(Default)]
pub struct Overlay<'a> {
    /// Highlight the base station with this id.
    pub highlight_bs: Option<u32>,
    /// Paths to draw (projected onto the ground).
    pub paths: &'a [RayPath],
    /// Trajectories (xy polylines).
    pub trajectories: &'a [Vec<(f64, f64)>],
    /// Rows of the user grid to mark as the active region.
    pub active_rows: Option<(u32, u32)>,
}

/// `count` example trajectories where `users` are (the authors' mobility
/// model, on a grid or in a user area) of `duration_s` at `speed_mps`,
/// drawn from `seed`, each as 101 points evenly spaced in time.
pub fn example_trajectories(
    users: &Users,
    speed_mps: f64,
    duration_s: f64,
    count: usize,
    seed: u64,
) -> Result<Vec<Vec<(f64, f64)>>> {
    let mobility = MobilityConfig::default();
    mobility.validate_for(users)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut trajectories = Vec::new();
    for _ in 0..count {
        let t = mobility.draw_in(users, speed_mps, duration_s, &mut rng)?;
        trajectories.push(
            (0..=100)
                .map(|k| {
                    let p = t.position(duration_s * k as f64 / 100.0);
                    (p.x, p.y)
                })
                .collect(),
        );
    }
    Ok(trajectories)
}

/// Light grey (low) to dark slate (`hmax` and above).
pub(super) fn height_color(h: f64, hmax: f64) -> RGBColor {
    let t = (h / hmax.max(1.0)).clamp(0.0, 1.0);
    let lo = (215.0, 220.0, 228.0);
    let hi = (45.0, 60.0, 90.0);
    let mix = |a: f64, b: f64| (a + (b - a) * t) as u8;
    RGBColor(mix(lo.0, hi.0), mix(lo.1, hi.1), mix(lo.2, hi.2))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scene: &Scene,
    ov: &Overlay,
    file: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| drawing_error(file, e);
    root.fill(&WHITE).map_err(e)?;
    let (main, legend) = root.split_horizontally(root.dim_in_pixel().0 - 120);
    let g = &scene.ground;
    let mut chart = ChartBuilder::on(&main)
        .caption(
            format!("scene `{}` (top view)", scene.name),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(g.x[0]..g.x[1], g.y[0]..g.y[1])
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    let hmax = scene.buildings.iter().map(|b| b.height).fold(0.0, f64::max);
    for b in &scene.buildings {
        let c = height_color(b.height, hmax);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(b.x[0], b.y[0]), (b.x[1], b.y[1])],
                c.filled(),
            )))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(b.x[0], b.y[0]), (b.x[1], b.y[1])],
                BLACK.stroke_width(1),
            )))
            .map_err(e)?;
    }
    if let Some(ug) = &scene.user_grid {
        let (xr, yr) = ug.region(1, ug.rows);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(xr[0], yr[0]), (xr[1], yr[1])],
                BLUE.mix(0.10).filled(),
            )))
            .map_err(e)?
            .label(format!("user grid {}", ug.name))
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], BLUE.mix(0.3).filled()));
        if let Some((r0, r1)) = ov.active_rows {
            let (xr, yr) = ug.region(r0, r1);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(xr[0], yr[0]), (xr[1], yr[1])],
                    BLUE.stroke_width(2),
                )))
                .map_err(e)?
                .label(format!("rows {r0}..{r1}"))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], BLUE.stroke_width(2)));
        }
    }
    draw_tracks_and_paths(&mut chart, ov.trajectories, ov.paths, file)?;
    for bs in &scene.base_stations {
        let hl = ov.highlight_bs == Some(bs.id);
        let (x, y) = (bs.position[0], bs.position[1]);
        let c = if hl { RED } else { RGBColor(200, 80, 0) };
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (x, y),
                if hl { 8 } else { 5 },
                c.filled(),
            )))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("BS{}", bs.id),
                (x + 3.0, y + 3.0),
                ("sans-serif", 11),
            )))
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(e)?;
    draw_height_bar(&legend, hmax, file)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Narrowest and widest picture (pixels).
pub const WIDTH_RANGE: (u32, u32) = (300, 10_000);
/// Tallest picture (pixels).
pub const MAX_HEIGHT: u32 = 20_000;

/// The height colour bar (0 to `hmax` m, five labels) in the legend panel;
/// shared by the box and the mesh scene pictures.
pub(super) fn draw_height_bar<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    hmax: f64,
    file: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| drawing_error(file, e);
    let (_, lh) = legend.dim_in_pixel();
    let top = 60i32;
    let bottom = lh as i32 - 60;
    legend
        .draw(&Text::new("height (m)", (10, top - 25), ("sans-serif", 14)))
        .map_err(e)?;
    let steps = 50;
    for i in 0..steps {
        let t0 = i as f64 / steps as f64;
        let y0 = bottom - ((bottom - top) as f64 * t0) as i32;
        let y1 = bottom - ((bottom - top) as f64 * (t0 + 1.0 / steps as f64)) as i32;
        legend
            .draw(&Rectangle::new(
                [(20, y1), (45, y0)],
                height_color(t0 * hmax, hmax).filled(),
            ))
            .map_err(e)?;
    }
    for k in 0..=4 {
        let h = hmax * k as f64 / 4.0;
        let y = bottom - ((bottom - top) as f64 * k as f64 / 4.0) as i32;
        legend
            .draw(&Text::new(
                format!("{h:.0}"),
                (52, y - 6),
                ("sans-serif", 12),
            ))
            .map_err(e)?;
    }
    Ok(())
}

/// Draw the trajectories (green) and the paths (coloured by order: LoS red,
/// then magenta, cyan, yellow) seen from above; shared by the box and the
/// mesh scene pictures.
pub(super) fn draw_tracks_and_paths<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    trajectories: &[Vec<(f64, f64)>],
    paths: &[RayPath],
    file: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| drawing_error(file, e);
    for t in trajectories {
        chart
            .draw_series(std::iter::once(PathElement::new(
                t.clone(),
                GREEN.stroke_width(2),
            )))
            .map_err(e)?;
    }
    for p in paths {
        let color = match p.order {
            0 => RED,
            1 => MAGENTA,
            2 => CYAN,
            _ => YELLOW,
        };
        let pts: Vec<(f64, f64)> = p.vertices.iter().map(|v| (v.x, v.y)).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                pts,
                color.stroke_width(1),
            )))
            .map_err(e)?;
    }
    Ok(())
}

/// Pixel size of the picture for a scene (keeps metres square); an error
/// when the width is out of [`WIDTH_RANGE`] or the scene's aspect ratio
/// would make it taller than [`MAX_HEIGHT`].
pub fn picture_size(scene: &Scene, width: u32) -> Result<(u32, u32)> {
    if !(WIDTH_RANGE.0..=WIDTH_RANGE.1).contains(&width) {
        return Err(anyhow!(
            "--width {width}: must be in {}..={}",
            WIDTH_RANGE.0,
            WIDTH_RANGE.1
        ));
    }
    let g = &scene.ground;
    let aspect = (g.y[1] - g.y[0]) / (g.x[1] - g.x[0]);
    let plot_w = width.saturating_sub(120 + 80) as f64;
    let height = plot_w * aspect + 100.0;
    if !(height.is_finite() && height <= MAX_HEIGHT as f64) {
        return Err(anyhow!(
            "scene `{}`: its ground ({} x {} m) would make a picture {width} pixels wide and {height:.0} tall; at most {MAX_HEIGHT} (try a smaller --width)",
            scene.name,
            g.x[1] - g.x[0],
            g.y[1] - g.y[0]
        ));
    }
    Ok((width, height as u32))
}

/// Draw the scene to `png` and `svg`.
pub fn render(scene: &Scene, ov: &Overlay, png: &Path, svg: &Path, width: u32) -> Result<()> {
    ensure_font();
    let size = picture_size(scene, width)?;
    write_atomic_at(png, |tmp| {
        draw(
            BitMapBackend::new(tmp, size).into_drawing_area(),
            scene,
            ov,
            png,
        )
    })?;
    write_atomic_at(svg, |tmp| {
        draw(
            SVGBackend::new(tmp, size).into_drawing_area(),
            scene,
            ov,
            svg,
        )
    })
}

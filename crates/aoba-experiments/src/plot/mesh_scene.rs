//! Top view of a triangle-mesh scene: every non-vertical triangle filled by
//! its height above the ground (or by its radio material), higher ones drawn
//! over lower ones, the ground light; the user area's usable cells (line of
//! sight and not), example trajectories, traced paths and the base stations;
//! a height bar or a material legend. The view is the user area and the base
//! stations with a margin (the whole scene without an area). PNG and SVG,
//! written atomically, as the box scenes' picture (`scene.rs`).

use super::font::ensure_font;
use super::scene::{draw_height_bar, draw_tracks_and_paths, height_color};
use super::write_error::drawing_error;
use anyhow::{anyhow, Result};
use aoba_channel::outdir::write_atomic_at;
use aoba_channel::{MeshScene, Path as RayPath, Vec3};
use aoba_dataset::UserArea;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// What colours a mesh scene's triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MeshFill {
    /// Height above the ground (a colour bar).
    #[default]
    Height,
    /// Radio material (a legend of the materials).
    Material,
}

impl std::str::FromStr for MeshFill {
    type Err = String;

    /// `height` or `material`.
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "height" => Ok(Self::Height),
            "material" => Ok(Self::Material),
            other => Err(format!("fill `{other}`: expected height or material")),
        }
    }
}

/// What to draw on a mesh scene.
#[derive(Default)]
pub struct MeshOverlay<'a> {
    /// Base stations: id and position.
    pub base_stations: &'a [(u32, Vec3)],
    /// Highlight this base station.
    pub highlight_bs: Option<u32>,
    /// Names of the ground objects (drawn light, not by height).
    pub ground: &'a [String],
    /// The user area.
    pub area: Option<&'a UserArea>,
    /// Trajectories (xy polylines).
    pub trajectories: &'a [Vec<(f64, f64)>],
    /// Paths to draw (projected onto the ground).
    pub paths: &'a [RayPath],
    /// How triangles are coloured.
    pub fill: MeshFill,
}

/// Distinct colours of materials, in the order of the scene's materials.
const PALETTE: [RGBColor; 10] = [
    RGBColor(190, 150, 110),
    RGBColor(120, 120, 135),
    RGBColor(178, 80, 60),
    RGBColor(150, 110, 60),
    RGBColor(160, 160, 150),
    RGBColor(90, 140, 170),
    RGBColor(110, 150, 90),
    RGBColor(200, 170, 80),
    RGBColor(140, 100, 150),
    RGBColor(70, 70, 70),
];

/// The view `([x0, x1], [y0, y1])`: the area and the base stations with a
/// margin, within the scene's bounds; the scene's bounds without an area.
pub fn mesh_view(scene: &MeshScene, ov: &MeshOverlay) -> ([f64; 2], [f64; 2]) {
    let bb = scene.bounds();
    let whole = ([bb.min.x, bb.max.x], [bb.min.y, bb.max.y]);
    let Some(a) = ov.area else {
        return whole;
    };
    let g = a.grid();
    let h = g.spacing / 2.0;
    let mut x = [g.column_x(1.0) - h, g.column_x(g.columns as f64) + h];
    let mut y = [g.row_y(1.0) - h, g.row_y(g.rows as f64) + h];
    for (_, p) in ov.base_stations {
        x = [x[0].min(p.x), x[1].max(p.x)];
        y = [y[0].min(p.y), y[1].max(p.y)];
    }
    let m = (0.05 * (x[1] - x[0]).max(y[1] - y[0])).max(5.0);
    (
        [(x[0] - m).max(whole.0[0]), (x[1] + m).min(whole.0[1])],
        [(y[0] - m).max(whole.1[0]), (y[1] + m).min(whole.1[1])],
    )
}

/// Clip a polygon to the rectangle `x` by `y` (Sutherland-Hodgman).
fn clip(poly: Vec<(f64, f64)>, x: [f64; 2], y: [f64; 2]) -> Vec<(f64, f64)> {
    type Edge = (usize, f64, bool);
    let edges: [Edge; 4] = [
        (0, x[0], true),
        (0, x[1], false),
        (1, y[0], true),
        (1, y[1], false),
    ];
    let mut out = poly;
    for (axis, v, keep_above) in edges {
        let at = |p: (f64, f64)| if axis == 0 { p.0 } else { p.1 };
        let inside = |p: (f64, f64)| if keep_above { at(p) >= v } else { at(p) <= v };
        let input = std::mem::take(&mut out);
        for (i, &p) in input.iter().enumerate() {
            let q = input[(i + 1) % input.len()];
            let (pi, qi) = (inside(p), inside(q));
            if pi {
                out.push(p);
            }
            if pi != qi {
                let t = (v - at(p)) / (at(q) - at(p));
                out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// A triangle's outline from above, clipped to the view.
type Outline = Vec<(f64, f64)>;

/// The triangles to draw, lowest first: clipped outline, colour.
fn faces(
    scene: &MeshScene,
    ov: &MeshOverlay,
    view: ([f64; 2], [f64; 2]),
    level: f64,
    hmax: f64,
) -> Vec<(Outline, RGBColor)> {
    let ground: Vec<bool> = scene
        .objects
        .iter()
        .map(|o| ov.ground.contains(o))
        .collect();
    let mut out: Vec<(f64, Outline, RGBColor)> = Vec::new();
    for (i, t) in scene.triangles.iter().enumerate() {
        let c = scene.corners(i);
        let area2 = (c[1].x - c[0].x) * (c[2].y - c[0].y) - (c[2].x - c[0].x) * (c[1].y - c[0].y);
        if area2.abs() < 1e-9 {
            continue; // a wall: a line from above
        }
        let poly = clip(c.iter().map(|v| (v.x, v.y)).collect(), view.0, view.1);
        if poly.len() < 3 {
            continue;
        }
        let z = (c[0].z + c[1].z + c[2].z) / 3.0;
        let is_ground = ground.get(t.object as usize).copied().unwrap_or(false);
        let colour = match (is_ground, ov.fill) {
            (true, _) => RGBColor(245, 245, 240),
            (false, MeshFill::Height) => height_color(z - level, hmax),
            (false, MeshFill::Material) => PALETTE[t.material as usize % PALETTE.len()],
        };
        out.push((if is_ground { f64::NEG_INFINITY } else { z }, poly, colour));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter().map(|(_, p, c)| (p, c)).collect()
}

/// The area's usable cells as rectangles, runs along each row: (x0, x1, y0, y1, los).
fn area_runs(a: &UserArea) -> Vec<(f64, f64, f64, f64, bool)> {
    let g = a.grid();
    let h = g.spacing / 2.0;
    let mut runs = Vec::new();
    for r in 0..g.rows {
        let mut start: Option<(u32, bool)> = None;
        for c in 0..=g.columns {
            let state = (c < g.columns)
                .then(|| a.cell_state(r * g.columns + c))
                .and_then(|(free, covered, los)| (free && covered).then_some(los));
            if let Some((c0, los)) = start {
                if state != Some(los) {
                    let y = g.row_y((r + 1) as f64);
                    runs.push((
                        g.column_x((c0 + 1) as f64) - h,
                        g.column_x(c as f64) + h,
                        y - h,
                        y + h,
                        los,
                    ));
                    start = None;
                }
            }
            if start.is_none() {
                start = state.map(|los| (c, los));
            }
        }
    }
    runs
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scene: &MeshScene,
    ov: &MeshOverlay,
    file: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| drawing_error(file, e);
    root.fill(&WHITE).map_err(e)?;
    let (main, legend) = root.split_horizontally(root.dim_in_pixel().0 - 140);
    let view = mesh_view(scene, ov);
    let level = ov
        .area
        .map(|a| a.grid().height - a.config().height_m)
        .unwrap_or(scene.bounds().min.z);
    let hmax = (scene.bounds().max.z - level).max(1.0);
    let mut chart = ChartBuilder::on(&main)
        .caption(
            format!(
                "scene `{}` (top view, {} triangles)",
                scene.name,
                scene.triangles.len()
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(view.0[0]..view.0[1], view.1[0]..view.1[1])
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(
            faces(scene, ov, view, level, hmax)
                .into_iter()
                .map(|(p, c)| Polygon::new(p, c.filled())),
        )
        .map_err(e)?;
    if let Some(a) = ov.area {
        let n = a.counts();
        for (los, colour, label) in [
            (
                true,
                BLUE.mix(0.22),
                format!("users, line of sight ({} cells)", n.los),
            ),
            (
                false,
                MAGENTA.mix(0.18),
                format!("users, no line of sight ({} cells)", n.covered - n.los),
            ),
        ] {
            chart
                .draw_series(area_runs(a).into_iter().filter(|r| r.4 == los).map(|r| {
                    let (x0, x1) = (r.0.max(view.0[0]), r.1.min(view.0[1]));
                    let (y0, y1) = (r.2.max(view.1[0]), r.3.min(view.1[1]));
                    Rectangle::new([(x0, y0), (x1, y1)], colour.filled())
                }))
                .map_err(e)?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
                });
        }
    }
    draw_tracks_and_paths(&mut chart, ov.trajectories, ov.paths, file)?;
    for &(id, p) in ov.base_stations {
        let hl = ov.highlight_bs == Some(id);
        let c = if hl { RED } else { RGBColor(200, 80, 0) };
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (p.x, p.y),
                if hl { 8 } else { 5 },
                c.filled(),
            )))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("BS{id}"),
                (p.x, p.y),
                ("sans-serif", 12),
            )))
            .map_err(e)?;
    }
    if ov.area.is_some() {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(e)?;
    }
    // The material list starts where the height bar does.
    let top = 60i32;
    match ov.fill {
        MeshFill::Height => draw_height_bar(&legend, hmax, file)?,
        MeshFill::Material => {
            legend
                .draw(&Text::new("material", (10, top - 25), ("sans-serif", 14)))
                .map_err(e)?;
            for (i, m) in scene.materials.iter().enumerate().take(30) {
                let y = top + 20 * i as i32;
                legend
                    .draw(&Rectangle::new(
                        [(10, y), (28, y + 14)],
                        PALETTE[i % PALETTE.len()].filled(),
                    ))
                    .map_err(e)?;
                legend
                    .draw(&Text::new(m.id.clone(), (34, y), ("sans-serif", 12)))
                    .map_err(e)?;
            }
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Pixel size of the picture of `scene` with `ov` (metres square), or an
/// error when the width is out of [`super::WIDTH_RANGE`] or the picture
/// would be taller than [`super::MAX_HEIGHT`].
pub fn mesh_picture_size(scene: &MeshScene, ov: &MeshOverlay, width: u32) -> Result<(u32, u32)> {
    let (lo, hi) = super::WIDTH_RANGE;
    if !(lo..=hi).contains(&width) {
        return Err(anyhow!("--width {width}: must be in {lo}..={hi}"));
    }
    let (x, y) = mesh_view(scene, ov);
    let aspect = (y[1] - y[0]) / (x[1] - x[0]);
    let height = width.saturating_sub(140 + 80) as f64 * aspect + 100.0;
    if !(height.is_finite() && height <= super::MAX_HEIGHT as f64) {
        return Err(anyhow!(
            "scene `{}`: its view ({:.0} x {:.0} m) would make a picture {width} pixels wide and {height:.0} tall; at most {} (try a smaller --width)",
            scene.name,
            x[1] - x[0],
            y[1] - y[0],
            super::MAX_HEIGHT
        ));
    }
    Ok((width, height as u32))
}

/// Draw the mesh scene to `png` and `svg`.
pub fn render_mesh(
    scene: &MeshScene,
    ov: &MeshOverlay,
    png: &Path,
    svg: &Path,
    width: u32,
) -> Result<()> {
    ensure_font();
    let size = mesh_picture_size(scene, ov, width)?;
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

#[cfg(test)]
mod tests {
    use super::clip;

    #[test]
    fn clipping_keeps_the_inside_and_cuts_at_the_edges() {
        let sq = vec![(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)];
        assert_eq!(clip(sq.clone(), [-1.0, 5.0], [-1.0, 5.0]), sq);
        let c = clip(sq, [1.0, 2.0], [1.0, 3.0]);
        assert_eq!(c.len(), 4);
        assert!(c
            .iter()
            .all(|p| (1.0..=2.0).contains(&p.0) && (1.0..=3.0).contains(&p.1)));
        assert!(clip(
            vec![(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)],
            [5.0, 6.0],
            [5.0, 6.0]
        )
        .is_empty());
    }
}

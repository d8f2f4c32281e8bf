//! Line charts for the figures and training curves (PNG and SVG, atomically).

use super::font::ensure_font;
use super::write_error::drawing_error;
use anyhow::{ensure, Result};
use aoba_channel::outdir::write_atomic_at;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One line of a chart.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// A chart description.
pub struct Chart<'a> {
    /// Title.
    pub title: &'a str,
    /// x-axis label.
    pub x_label: &'a str,
    /// y-axis label.
    pub y_label: &'a str,
    /// y range.
    pub y_range: (f64, f64),
    /// Lines.
    pub series: &'a [Series],
}

/// The most series one chart draws: each has its own colour, marker and dash
/// pattern ([`Look::of`]), and more could not be told apart.
pub(crate) const MAX_SERIES: usize = 8;

/// The marker drawn on a series' points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
    Plus,
    TriangleDown,
    Ring,
}

/// How a series' line is stroked: solid, or dashes of `on` pixels every
/// `on + off`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Dash {
    Solid,
    Dashed { on: u32, off: u32 },
}

/// How series `i` of a chart is drawn: the `i`-th colour, marker and dash
/// pattern, so that within a chart no two series share any of the three, and
/// a wider line for the first series, so that a later one drawn on top of an
/// equal earlier one leaves its edges visible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Look {
    pub(crate) color: RGBColor,
    pub(crate) marker: Marker,
    pub(crate) dash: Dash,
    pub(crate) width: u32,
}

const COLORS: [RGBColor; MAX_SERIES] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

const MARKERS: [Marker; MAX_SERIES] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
    Marker::Cross,
    Marker::Plus,
    Marker::TriangleDown,
    Marker::Ring,
];

const DASHES: [Dash; MAX_SERIES] = [
    Dash::Solid,
    Dash::Dashed { on: 12, off: 5 },
    Dash::Dashed { on: 4, off: 4 },
    Dash::Dashed { on: 20, off: 6 },
    Dash::Dashed { on: 2, off: 5 },
    Dash::Dashed { on: 8, off: 9 },
    Dash::Dashed { on: 16, off: 3 },
    Dash::Dashed { on: 3, off: 10 },
];

impl Look {
    /// The look of series `i` (0-based) of a chart; `None` past [`MAX_SERIES`].
    pub(crate) fn of(i: usize) -> Option<Self> {
        Some(Self {
            color: *COLORS.get(i)?,
            marker: MARKERS[i],
            dash: DASHES[i],
            width: match i {
                0 => 5,
                1 | 2 => 3,
                _ => 2,
            },
        })
    }

    /// The marker's half size in pixels: larger for the first series, so that
    /// equal points of several series stack into visible rings.
    fn size(&self) -> i32 {
        self.width.max(3) as i32 + 1
    }

    /// Draws the marker at the pixel `p` of `area`.
    fn mark<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        p: (i32, i32),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let fill = self.color.filled();
        let line = self.color.stroke_width(2);
        let r = self.size();
        let (x, y) = p;
        match self.marker {
            Marker::Circle => area.draw(&Circle::new(p, r, fill)),
            Marker::Ring => area.draw(&Circle::new(p, r, line)),
            Marker::Square => area.draw(&Rectangle::new([(x - r, y - r), (x + r, y + r)], fill)),
            Marker::Triangle => area.draw(&Polygon::new(
                vec![(x, y - r - 1), (x - r - 1, y + r), (x + r + 1, y + r)],
                fill,
            )),
            Marker::TriangleDown => area.draw(&Polygon::new(
                vec![(x, y + r + 1), (x - r - 1, y - r), (x + r + 1, y - r)],
                fill,
            )),
            Marker::Diamond => area.draw(&Polygon::new(
                vec![
                    (x, y - r - 1),
                    (x + r + 1, y),
                    (x, y + r + 1),
                    (x - r - 1, y),
                ],
                fill,
            )),
            Marker::Cross => area.draw(&Cross::new(p, r + 1, line)),
            Marker::Plus => {
                area.draw(&PathElement::new([(x - r - 1, y), (x + r + 1, y)], line))?;
                area.draw(&PathElement::new([(x, y - r - 1), (x, y + r + 1)], line))
            }
        }
    }
}

/// Which points of series `i` of `n`, with `len` points, carry a marker: every
/// point of a short series; on a long one every `step`-th point, the series
/// starting at staggered offsets so that the markers of equal lines do not
/// fall on each other.
fn marked(i: usize, n: usize, len: usize) -> impl Iterator<Item = usize> {
    let step = if len <= 12 { 1 } else { len.div_ceil(10) };
    let offset = if step == 1 { 0 } else { i * step / n.max(1) };
    (offset..len).step_by(step)
}

/// Width in pixels of the legend panel right of the plot: room for the longest label.
fn legend_width(series: &[Series]) -> u32 {
    let chars = series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    (chars as u32 * 7 + 50).clamp(120, 460)
}

/// Height in pixels of one legend row.
const LEGEND_ROW: i32 = 20;

/// Strokes `points` (in `area`'s coordinates) in `look`'s dash pattern.
fn stroke<DB: DrawingBackend, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    points: Vec<CT::From>,
    look: &Look,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    CT::From: Clone,
{
    let style = look.color.stroke_width(look.width);
    match look.dash {
        Dash::Solid => area.draw(&PathElement::new(points, style)),
        Dash::Dashed { on, off } => area.draw(&DashedPathElement::new(points, on, off, style)),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    c: &Chart,
    labels: &[Vec<String>],
    file: &Path,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| drawing_error(file, e);
    root.fill(&WHITE).map_err(e)?;
    // The whole picture: markers and texts are drawn at the chart's backend pixels,
    // which count from its top left corner.
    let canvas = root.clone();
    let (width, _) = root.dim_in_pixel();
    let title = title_lines(c.title, width);
    let title_font = ("sans-serif", 18)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (k, line) in title.iter().enumerate() {
        root.draw(&Text::new(
            line.clone(),
            (width as i32 / 2, 8 + TITLE_ROW * k as i32),
            title_font.clone(),
        ))
        .map_err(e)?;
    }
    let (_, root) = root.split_vertically(title_height(title.len()));
    let (plot, legend) = root.split_horizontally(width - legend_width(c.series));
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in c.series {
        for &(x, _) in &s.points {
            x0 = x0.min(x);
            x1 = x1.max(x);
        }
    }
    if !x0.is_finite() || x0 >= x1 {
        x0 = 0.0;
        x1 = 1.0;
    }
    // Room right of the last point for a point's label.
    let pad = if labels.is_empty() { 0.02 } else { 0.06 } * (x1 - x0);
    let mut chart = ChartBuilder::on(&plot)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), c.y_range.0..c.y_range.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(c.x_label)
        .y_desc(c.y_label)
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .draw()
        .map_err(e)?;
    let n = c.series.len();
    let label_font = ("sans-serif", 12).into_font();
    let mut placed: Vec<[i32; 4]> = Vec::new();
    for (i, s) in c.series.iter().enumerate() {
        let look = Look::of(i).expect("line_chart checked the number of series");
        let px: Vec<(i32, i32)> = s.points.iter().map(|p| chart.backend_coord(p)).collect();
        stroke(chart.plotting_area(), s.points.clone(), &look).map_err(e)?;
        for k in marked(i, n, px.len()) {
            look.mark(&canvas, px[k]).map_err(e)?;
        }
        if let Some(texts) = labels.get(i) {
            for (p, t) in px.iter().zip(texts) {
                let at = place_label(&mut placed, *p, t, look.size() + 3);
                canvas
                    .draw(&Text::new(t.clone(), at, label_font.color(&look.color)))
                    .map_err(e)?;
            }
        }
    }
    // The legend, one row a series in drawing order, beside the plot so it covers no line.
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    for (i, s) in c.series.iter().enumerate() {
        let look = Look::of(i).expect("line_chart checked the number of series");
        let y = 40 + LEGEND_ROW * i as i32;
        stroke(&legend, vec![(4, y), (40, y)], &look).map_err(e)?;
        look.mark(&legend, (22, y)).map_err(e)?;
        legend
            .draw(&Text::new(s.label.clone(), (48, y - 7), font.clone()))
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Where the text `t` beside the point `p` (pixels) goes: its top left corner,
/// right of the point (`gap` pixels away), else left of it, else further out, the
/// first place that overlaps no text in `placed` (to which its box is added).
fn place_label(placed: &mut Vec<[i32; 4]>, p: (i32, i32), t: &str, gap: i32) -> (i32, i32) {
    let (w, h) = (7 * t.chars().count() as i32, 12);
    let overlaps = |b: &[i32; 4]| {
        placed
            .iter()
            .any(|o| b[0] < o[2] && o[0] < b[2] && b[1] < o[3] && o[1] < b[3])
    };
    let spots = [
        (p.0 + gap, p.1 - h / 2),
        (p.0 - gap - w, p.1 - h / 2),
        (p.0 + gap + 22, p.1 - h / 2),
        (p.0 - gap - w - 22, p.1 - h / 2),
        (p.0 + gap + 44, p.1 - h / 2),
        (p.0 - gap - w - 44, p.1 - h / 2),
    ];
    let boxed = |(x, y): (i32, i32)| [x, y, x + w, y + h];
    let at = spots
        .into_iter()
        .find(|&s| !overlaps(&boxed(s)))
        .unwrap_or(spots[0]);
    placed.push(boxed(at));
    at
}

/// An axis tick's text: the value to 6 decimals without trailing zeros ("5", "0.95").
fn tick(v: f64) -> String {
    let t = format!("{v:.6}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.into()
    }
}

/// Height in pixels of one line of the title.
const TITLE_ROW: i32 = 22;

/// The height of a title of `lines` lines, with its margins.
fn title_height(lines: usize) -> u32 {
    12 + TITLE_ROW as u32 * lines as u32
}

/// `title` broken after commas into lines that fit a picture `width` pixels wide
/// (about 9 pixels a character); a part longer than a line stays whole.
fn title_lines(title: &str, width: u32) -> Vec<String> {
    let fit = (width.saturating_sub(40) / 9).max(20) as usize;
    let mut lines: Vec<String> = Vec::new();
    for part in title.split_inclusive(", ") {
        match lines.last_mut() {
            Some(l) if l.chars().count() + part.trim_end().chars().count() <= fit => {
                l.push_str(part)
            }
            _ => lines.push(part.to_string()),
        }
    }
    lines.iter().map(|l| l.trim_end().to_string()).collect()
}

/// The size in pixels of a chart of `series`: the plot, 820 x 520, with its legend
/// in a panel to the right (taller for long legends) and the title above.
fn chart_size(title: &str, series: &[Series]) -> (u32, u32) {
    let width = 820 + legend_width(series);
    let lines = title_lines(title, width).len();
    (
        width,
        title_height(lines) + 520.max(60 + LEGEND_ROW as u32 * series.len() as u32),
    )
}

/// Draw `chart` to `prefix.png` and `prefix.svg`: the title across the top, the plot
/// with its legend in a panel to the right. At most eight series, each its
/// own colour, marker and dash pattern.
pub fn line_chart(prefix: &Path, chart: &Chart) -> Result<()> {
    line_chart_labelled(prefix, chart, &[])
}

/// [`line_chart`], with a text beside each point: `labels[i][k]` beside point `k` of
/// series `i` (series or points past the end of `labels` have none).
pub(crate) fn line_chart_labelled(
    prefix: &Path,
    chart: &Chart,
    labels: &[Vec<String>],
) -> Result<()> {
    let png = prefix.with_extension("png");
    ensure!(
        chart.series.len() <= MAX_SERIES,
        "{}: {} series in one chart, at most {MAX_SERIES} can each have their own colour, marker and dash",
        png.display(),
        chart.series.len()
    );
    ensure_font();
    let size = chart_size(chart.title, chart.series);
    let svg = prefix.with_extension("svg");
    write_atomic_at(&png, |tmp| {
        draw(
            BitMapBackend::new(tmp, size).into_drawing_area(),
            chart,
            labels,
            &png,
        )
    })?;
    write_atomic_at(&svg, |tmp| {
        draw(
            SVGBackend::new(tmp, size).into_drawing_area(),
            chart,
            labels,
            &svg,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart_pixels(series: &[Series]) -> (u32, u32, Vec<u8>) {
        let chart = Chart {
            title: "t",
            x_label: "x",
            y_label: "y",
            y_range: (0.0, 1.0),
            series,
        };
        ensure_font();
        let (w, h) = chart_size("t", series);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        draw(
            BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
            &chart,
            &[],
            Path::new("memory"),
        )
        .unwrap();
        (w, h, buf)
    }

    #[test]
    fn the_series_of_a_chart_differ_in_colour_marker_and_dash_each() {
        let looks: Vec<Look> = (0..MAX_SERIES).map(|i| Look::of(i).unwrap()).collect();
        for (i, a) in looks.iter().enumerate() {
            for b in &looks[i + 1..] {
                assert_ne!(a.color, b.color);
                assert_ne!(a.marker, b.marker);
                assert_ne!(a.dash, b.dash);
            }
        }
        assert!(Look::of(MAX_SERIES).is_none());
    }

    #[test]
    fn a_chart_of_more_series_than_looks_is_refused_naming_the_file() {
        let series: Vec<Series> = (0..=MAX_SERIES)
            .map(|i| Series {
                label: format!("s{i}"),
                points: vec![(0.0, 0.5), (1.0, 0.5)],
            })
            .collect();
        let dir = std::env::temp_dir().join(format!("aoba-line-{}", std::process::id()));
        let chart = Chart {
            title: "t",
            x_label: "x",
            y_label: "y",
            y_range: (0.0, 1.0),
            series: &series,
        };
        let err = line_chart(&dir.join("nine"), &chart)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("nine.png") && err.contains("9 series"),
            "{err}"
        );
        assert!(!dir.join("nine.png").exists());
    }

    #[test]
    fn a_long_title_is_broken_after_commas_into_lines_that_fit() {
        let title = "Fig. 7b (beyond the paper): CDF of the beam-power difference, design variants vs AOBA, 1 s trajectories at 10 m/s, full scale, 2560 trajectories";
        let lines = title_lines(title, 1000);
        assert!(lines.len() >= 2, "{lines:?}");
        assert!(lines.iter().all(|l| l.chars().count() <= 106), "{lines:?}");
        assert_eq!(lines.join(" "), title);
        assert_eq!(title_lines("short, title", 1000), ["short, title"]);
    }

    #[test]
    fn the_labels_of_close_points_do_not_overlap() {
        let mut placed = Vec::new();
        // Three points 5 pixels apart vertically: each label finds its own place.
        for y in [100, 105, 110] {
            place_label(&mut placed, (200, y), "30", 7);
        }
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                let apart = a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1];
                assert!(apart, "{a:?} {b:?}");
            }
        }
        // A lone point's label is right of it.
        assert_eq!(place_label(&mut Vec::new(), (200, 100), "5", 7), (207, 94));
    }

    #[test]
    fn ticks_are_written_without_trailing_zeros() {
        assert_eq!(tick(5.0), "5");
        assert_eq!(tick(0.95), "0.95");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(20.0), "20");
    }

    #[test]
    fn the_markers_of_equal_long_lines_fall_on_other_points() {
        let a: Vec<usize> = marked(0, 8, 99).collect();
        let b: Vec<usize> = marked(1, 8, 99).collect();
        assert!(a.len() >= 9 && b.len() >= 9);
        assert!(a.iter().all(|k| !b.contains(k)), "{a:?} {b:?}");
        // Every point of a short series.
        assert_eq!(marked(3, 8, 6).collect::<Vec<_>>(), vec![0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn the_legend_covers_no_line() {
        // A line low across the plot, where the legend used to sit (lower left), under
        // seven more series with long labels.
        let mut series = vec![Series {
            label: "the low line with a long label to make the legend wide".into(),
            points: vec![(0.0, 0.1), (1.0, 0.1)],
        }];
        for i in 1..MAX_SERIES {
            series.push(Series {
                label: format!("series {i} with another rather long legend label"),
                points: vec![(0.0, 0.9), (1.0, 0.9)],
            });
        }
        let (w, h, buf) = chart_pixels(&series);
        let RGBColor(r, g, b) = COLORS[0];
        // A row of the low line's colour across the plot's left third (x 100..300).
        let rows_with_line = (0..h)
            .filter(|&y| {
                (100..300u32).all(|x| {
                    let i = ((y * w + x) * 3) as usize;
                    buf[i] == r && buf[i + 1] == g && buf[i + 2] == b
                })
            })
            .count();
        assert!(
            rows_with_line >= 1,
            "the low line is hidden in the plot's left third"
        );
    }
}

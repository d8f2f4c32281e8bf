//! Line charts for the figures and training curves (PNG and SVG, atomically).

use super::font::ensure_font;
use super::write_error::drawing_error;
use anyhow::{ensure, Result};
use aoba_channel::outdir::write_atomic_at;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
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
        self.width as i32 + 2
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
    let root = root
        .titled(c.title, ("sans-serif", 18).into_font().color(&BLACK))
        .map_err(e)?;
    let (width, _) = root.dim_in_pixel();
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
        .draw()
        .map_err(e)?;
    let n = c.series.len();
    let label_font = ("sans-serif", 12).into_font().color(&BLACK);
    for (i, s) in c.series.iter().enumerate() {
        let look = Look::of(i).expect("line_chart checked the number of series");
        let px: Vec<(i32, i32)> = s.points.iter().map(|p| chart.backend_coord(p)).collect();
        stroke(chart.plotting_area(), s.points.clone(), &look).map_err(e)?;
        for k in marked(i, n, px.len()) {
            look.mark(&plot, px[k]).map_err(e)?;
        }
        if let Some(texts) = labels.get(i) {
            for (p, t) in px.iter().zip(texts) {
                plot.draw(&Text::new(
                    t.clone(),
                    (p.0 + look.size() + 3, p.1 - 6),
                    label_font.clone(),
                ))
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

/// The size in pixels of a chart of `series`: the plot, 820 x 520, with its legend
/// in a panel to the right (taller for long legends) and the title above.
fn chart_size(series: &[Series]) -> (u32, u32) {
    (
        820 + legend_width(series),
        550.max(90 + LEGEND_ROW as u32 * series.len() as u32),
    )
}

/// Draw `chart` to `prefix.png` and `prefix.svg`: the title across the top, the plot
/// with its legend in a panel to the right. At most [`MAX_SERIES`] series, each its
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
    let size = chart_size(chart.series);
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
        let (w, h) = chart_size(series);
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

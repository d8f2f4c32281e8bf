//! Line charts for the figures and training curves (PNG and SVG, atomically).

use super::font::ensure_font;
use super::write_error::drawing_error;
use anyhow::Result;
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

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// How series `i` is drawn: a colour of the palette, and past the palette's ten a
/// dashed line and another marker, so no two of up to forty series look alike.
#[derive(Clone, Copy)]
struct Look {
    color: RGBColor,
    dashed: bool,
    marker: Marker,
}

#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Square,
    Triangle,
    Cross,
}

impl Look {
    fn of(i: usize) -> Self {
        let round = i / COLORS.len();
        Self {
            color: COLORS[i % COLORS.len()],
            dashed: round % 2 == 1,
            marker: [
                Marker::Circle,
                Marker::Triangle,
                Marker::Square,
                Marker::Cross,
            ][round % 4],
        }
    }

    /// Draws the marker at the pixel `p` of `area`.
    fn mark<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        p: (i32, i32),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let fill = self.color.filled();
        match self.marker {
            Marker::Circle => area.draw(&Circle::new(p, 3, fill)),
            Marker::Square => area.draw(&Rectangle::new(
                [(p.0 - 3, p.1 - 3), (p.0 + 3, p.1 + 3)],
                fill,
            )),
            Marker::Triangle => area.draw(&TriangleMarker::new(p, 4, fill)),
            Marker::Cross => area.draw(&Cross::new(p, 4, self.color.stroke_width(2))),
        }
    }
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
const LEGEND_ROW: i32 = 18;

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &Chart, file: &Path) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| drawing_error(file, e);
    root.fill(&WHITE).map_err(e)?;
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
    let pad = 0.02 * (x1 - x0);
    let mut chart = ChartBuilder::on(&plot)
        .caption(c.title, ("sans-serif", 20))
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
    for (i, s) in c.series.iter().enumerate() {
        let look = Look::of(i);
        let style = look.color.stroke_width(2);
        if look.dashed {
            chart
                .draw_series(DashedLineSeries::new(s.points.clone(), 8, 5, style))
                .map_err(e)?;
        } else {
            chart
                .draw_series(LineSeries::new(s.points.clone(), style))
                .map_err(e)?;
        }
        if s.points.len() <= 20 {
            for p in &s.points {
                look.mark(&plot, chart.backend_coord(p)).map_err(e)?;
            }
        }
    }
    // The legend, one row a series in drawing order, beside the plot so it covers no line.
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    for (i, s) in c.series.iter().enumerate() {
        let look = Look::of(i);
        let y = 50 + LEGEND_ROW * i as i32;
        let style = look.color.stroke_width(2);
        let line = [(4, y), (30, y)];
        if look.dashed {
            legend
                .draw(&DashedPathElement::new(line, 6, 4, style))
                .map_err(e)?;
        } else {
            legend.draw(&PathElement::new(line, style)).map_err(e)?;
        }
        look.mark(&legend, (17, y)).map_err(e)?;
        legend
            .draw(&Text::new(s.label.clone(), (38, y - 7), font.clone()))
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Draw `chart` to `prefix.png` and `prefix.svg`: the plot, 820 x 520 pixels, with its
/// legend in a panel to the right (taller for long legends).
pub fn line_chart(prefix: &Path, chart: &Chart) -> Result<()> {
    ensure_font();
    let rows = chart.series.len() as u32;
    let size = (
        820 + legend_width(chart.series),
        520.max(60 + LEGEND_ROW as u32 * rows),
    );
    let png = prefix.with_extension("png");
    let svg = prefix.with_extension("svg");
    write_atomic_at(&png, |tmp| {
        draw(
            BitMapBackend::new(tmp, size).into_drawing_area(),
            chart,
            &png,
        )
    })?;
    write_atomic_at(&svg, |tmp| {
        draw(SVGBackend::new(tmp, size).into_drawing_area(), chart, &svg)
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
        let (w, h) = (820 + legend_width(series), 520);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        draw(
            BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
            &chart,
            Path::new("memory"),
        )
        .unwrap();
        (w, h, buf)
    }

    #[test]
    fn forty_series_have_forty_looks() {
        let mut seen = std::collections::HashSet::new();
        for i in 0..40 {
            let l = Look::of(i);
            seen.insert((l.color, l.dashed, l.marker as u8));
        }
        assert_eq!(seen.len(), 40);
    }

    #[test]
    fn the_legend_of_twenty_series_covers_no_line() {
        // A line low across the plot, where the legend used to sit (lower left), under
        // nineteen more series with long labels.
        let mut series = vec![Series {
            label: "the low line with a long label to make the legend wide".into(),
            points: vec![(0.0, 0.1), (1.0, 0.1)],
        }];
        for i in 1..20 {
            series.push(Series {
                label: format!("series {i} with another rather long legend label"),
                points: vec![(0.0, 0.9), (1.0, 0.9)],
            });
        }
        let (w, _, buf) = chart_pixels(&series);
        let RGBColor(r, g, b) = COLORS[0];
        // A row of the low line's colour across the plot's left third (x 100..300).
        let rows_with_line = (0..520u32)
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

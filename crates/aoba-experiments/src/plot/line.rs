//! Line charts for the figures and training curves (PNG and SVG, atomically).

use super::font::ensure_font;
use anyhow::{anyhow, Result};
use aoba_channel::outdir::write_atomic_at;
use plotters::coord::Shift;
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

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &Chart) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing: {e:?}");
    root.fill(&WHITE).map_err(e)?;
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
    let mut chart = ChartBuilder::on(&root)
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
        let col = COLORS[i % COLORS.len()];
        let style = col.stroke_width(2);
        chart
            .draw_series(LineSeries::new(s.points.clone(), style))
            .map_err(e)?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
        if s.points.len() <= 20 {
            chart
                .draw_series(s.points.iter().map(|&p| Circle::new(p, 3, col.filled())))
                .map_err(e)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::LowerLeft)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Draw `chart` to `prefix.png` and `prefix.svg`.
pub fn line_chart(prefix: &Path, chart: &Chart) -> Result<()> {
    ensure_font();
    let size = (820, 520);
    let png = prefix.with_extension("png");
    let svg = prefix.with_extension("svg");
    write_atomic_at(&png, |tmp| {
        draw(BitMapBackend::new(tmp, size).into_drawing_area(), chart)
    })?;
    write_atomic_at(&svg, |tmp| {
        draw(SVGBackend::new(tmp, size).into_drawing_area(), chart)
    })
}

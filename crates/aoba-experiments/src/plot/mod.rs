//! Every figure aoba draws, PNG and SVG written atomically with an embedded
//! font: line charts ([`line_chart`], [`line_chart_labelled`]: the
//! experiments' figures, training curves; at most eight series a chart) and
//! the top view of a scene ([`render`] for boxes, [`render_mesh`] for
//! triangle meshes).

mod font;
mod line;
mod mesh_scene;
mod scene;
mod write_error;

pub use font::ensure_font;
#[cfg(test)]
pub(crate) use line::Look;
pub use line::{line_chart, Chart, Series};
pub(crate) use line::{line_chart_labelled, MAX_SERIES};
pub use mesh_scene::{mesh_picture_size, mesh_view, render_mesh, MeshFill, MeshOverlay};
pub use scene::{example_trajectories, picture_size, render, Overlay, MAX_HEIGHT, WIDTH_RANGE};

//! Every figure aoba draws, PNG and SVG written atomically with an embedded
//! font: line charts ([`line_chart`]: the experiments' figures, training
//! curves) and the top view of a scene ([`render`]).

mod font;
mod line;
mod scene;

pub use font::ensure_font;
pub use line::{line_chart, Chart, Series};
pub use scene::{example_trajectories, picture_size, render, Overlay, MAX_HEIGHT, WIDTH_RANGE};

//! The embedded DejaVu Sans font every figure draws with, so no system
//! fonts are needed.

use plotters::style::FontStyle;
use std::sync::Once;

static FONT: Once = Once::new();

/// Register the embedded DejaVu Sans font under `sans-serif`.
pub fn ensure_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

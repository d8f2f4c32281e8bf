//! Where channels come from and who the users are: the [`Setting`] that every
//! experiment, cache key and report starts from.

use aoba_channel::PathSource;
use std::sync::Arc;

/// Where channels come from and who the users are.
pub struct Setting {
    /// Path source.
    pub source: Arc<dyn PathSource>,
    /// User grid.
    pub grid: aoba_channel::UserGrid,
    /// Description for the report.
    pub description: String,
}

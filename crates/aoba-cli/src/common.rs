//! Helpers shared by the subcommands: scene loading, position parsing,
//! and the atomic file writes of `aoba-experiments`.

use anyhow::Result;
use aoba_channel::{positions, Scene, Vec3};
use std::sync::Arc;

/// Load a preset or a scene file.
pub fn load_scene(name_or_path: &str) -> Result<Arc<Scene>> {
    Ok(Arc::new(Scene::load(name_or_path)?))
}

/// Parse a `--at x,y,z` value.
pub fn parse_at(s: &str) -> Result<Vec3> {
    Ok(positions::parse_position(s, "--at")?)
}

pub use aoba_experiments::output::{commit, temp_sibling, write_atomic};

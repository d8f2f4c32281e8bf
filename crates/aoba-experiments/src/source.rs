//! Where channels come from, as a user chooses it: the ray tracer on a
//! built-in or TOML scene from one base station, or a DeepMIMO v4 scenario
//! folder; with the user grid of the scene, where users move.

use anyhow::{Context, Result};
use aoba_channel::UserGrid;
use aoba_channel::{DeepMimoScenario, DeepMimoSelection};
use aoba_channel::{PathSource, Scene, TraceConfig, Tracer};
use std::path::PathBuf;
use std::sync::Arc;

/// A channel source and the scene it is set in.
#[derive(Debug, Clone)]
pub struct SourceChoice {
    /// Built-in scenario name (`o1`) or a scene TOML file.
    pub scenario: String,
    /// Base station id.
    pub bs: u32,
    /// A DeepMIMO v4 scenario folder (nearest grid user) instead of the ray tracer.
    pub deepmimo: Option<PathBuf>,
    /// Paths kept per position.
    pub max_paths: usize,
    /// Highest reflection order of the ray tracer.
    pub max_order: usize,
}

impl SourceChoice {
    /// Build the path source and return it with the scene's user grid.
    pub fn build(&self) -> Result<(Arc<dyn PathSource>, UserGrid)> {
        let scene = Arc::new(Scene::load(&self.scenario)?);
        let grid = scene.user_grid.clone().with_context(|| {
            format!("scene `{}` has no [user_grid] to move users on", scene.name)
        })?;
        let source: Arc<dyn PathSource> = match &self.deepmimo {
            Some(dir) => Arc::new(DeepMimoScenario::open(
                dir,
                &DeepMimoSelection {
                    max_paths: self.max_paths,
                    ..DeepMimoSelection::default()
                },
            )?),
            None => Arc::new(Tracer::new(
                scene,
                self.bs,
                TraceConfig {
                    max_paths: self.max_paths,
                    max_order: self.max_order,
                    ..TraceConfig::default()
                },
            )?),
        };
        Ok((source, grid))
    }
}

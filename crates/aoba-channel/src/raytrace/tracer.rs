//! The image-method ray tracer for one base station: line of sight plus
//! specular reflections off the ground, walls and roofs up to a configurable
//! order, exact specular points, occlusion by every building, polarimetric
//! Fresnel reflection and free-space loss. Candidate face sequences per
//! region of space are cached so a position costs microseconds.

use super::cells::CellCache;
use super::config::TraceConfig;
use super::face::FaceSet;
use super::image_tree::ImageTree;
use super::occlusion::Occluders;
use super::path::Path;
use super::polarimetry::{make_path, sort_strongest_first, Bounce};
use crate::error::Result;
use crate::geometry::Vec3;
use crate::scene::Scene;
use num_complex::Complex64;
use std::sync::Arc;

/// Refuses a scene with more buildings than the tracer handles in seconds at
/// reflection order `max_order` (its image tree grows as the buildings to the
/// power of the order).
fn check_work(scene: &Scene, max_order: usize) -> Result<()> {
    let most = crate::limits::max_buildings_for_order(max_order);
    let n = scene.buildings.len();
    if n <= most {
        return Ok(());
    }
    Err(crate::error::ChannelError::scene(
        &scene.name,
        "buildings",
        format!(
            "{n} buildings, more than the {most} the tracer takes at reflection order \
             {max_order} (its work grows as buildings^order; order 1 takes up to {}): \
             lower the reflection order (--max-order) or trace a smaller part of the scene",
            crate::limits::MAX_BUILDINGS
        ),
    ))
}

/// Ray tracer bound to one scene and one base station.
pub struct Tracer {
    scene: Arc<Scene>,
    config: TraceConfig,
    source: Vec3,
    faces: FaceSet,
    /// Complex relative permittivity per material, at the carrier.
    etas: Vec<Complex64>,
    occluders: Occluders,
    tree: ImageTree,
    cells: CellCache,
}

impl Tracer {
    /// Compile the scene for base station `bs_id`. A scene of more buildings
    /// than [`crate::limits::max_buildings_for_order`] allows at the
    /// configured reflection order is refused before any work is done.
    pub fn new(scene: Arc<Scene>, bs_id: u32, config: TraceConfig) -> Result<Tracer> {
        config.validate()?;
        check_work(&scene, config.max_order)?;
        let source = Vec3::from(scene.base_station(bs_id)?.position);
        Ok(Self::from_source(scene, source, config))
    }

    /// Compile the scene for a transmitter at an arbitrary position (neither
    /// the settings nor the work bound are checked: [`Tracer::new`] checks
    /// both).
    pub fn from_source(scene: Arc<Scene>, source: Vec3, config: TraceConfig) -> Tracer {
        let faces = FaceSet::from_scene(&scene);
        let etas = faces
            .materials
            .iter()
            .map(|m| m.relative_permittivity(config.frequency_hz))
            .collect();
        let occluders = Occluders::new(
            scene
                .buildings
                .iter()
                .map(|b| scene.building_box(b))
                .collect(),
        );
        let (tree, _) = ImageTree::build(source, &faces.faces, config.max_order, usize::MAX);
        Tracer {
            scene,
            cells: CellCache::new(config.cell_size_m),
            config,
            source,
            faces,
            etas,
            occluders,
            tree,
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    /// The settings.
    pub fn config(&self) -> &TraceConfig {
        &self.config
    }
    /// The transmitter position.
    pub fn source(&self) -> Vec3 {
        self.source
    }
    /// Number of face sequences in the pruned image tree.
    pub fn tree_size(&self) -> usize {
        self.tree.nodes.len()
    }

    fn candidates(&self, p: Vec3) -> Arc<[u32]> {
        self.cells.get(p, |cell| {
            (0..self.tree.nodes.len())
                .filter(|&i| self.tree.may_reach(i, cell))
                .map(|i| i as u32)
                .collect()
        })
    }

    /// All paths to `rx` (strongest first, at most `max_paths`).
    pub fn trace(&self, rx: Vec3) -> Result<Vec<Path>> {
        self.scene.check_position(rx)?;
        let mut paths = self.trace_all(rx);
        paths.truncate(self.config.max_paths);
        Ok(paths)
    }

    /// Every valid path to `rx`, strongest first, without truncation or
    /// position checks.
    pub fn trace_all(&self, rx: Vec3) -> Vec<Path> {
        let mut paths = Vec::new();
        if !self.occluders.blocked(self.source, rx) {
            paths.push(self.make_path(vec![self.source, rx], &[]));
        }
        let mut pts: Vec<Vec3> = Vec::with_capacity(8);
        let mut seq: Vec<u32> = Vec::with_capacity(8);
        for &ni in self.candidates(rx).iter() {
            let ni = ni as usize;
            if !self.tree.in_beam(ni, rx) {
                continue;
            }
            let blocked = |a, b, _, _| self.occluders.blocked(a, b);
            if self.tree.unfold(ni, rx, blocked, &mut pts, &mut seq) {
                paths.push(self.make_path(pts.clone(), &seq));
            }
        }
        sort_strongest_first(&mut paths);
        paths
    }

    fn make_path(&self, vertices: Vec<Vec3>, faces: &[u32]) -> Path {
        let face = |k: usize| &self.faces.faces[faces[k] as usize];
        make_path(
            vertices,
            |k| Bounce {
                normal: face(k).plane.normal,
                eta: self.etas[face(k).material],
                thickness_m: None,
            },
            (0..faces.len()).map(|k| face(k).object.clone()).collect(),
            &self.config,
        )
    }
}

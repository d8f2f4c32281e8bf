//! The image-method ray tracer for one base station: line of sight plus
//! specular reflections off the ground, walls and roofs up to a configurable
//! order, exact specular points, occlusion by every building, polarimetric
//! Fresnel reflection and free-space loss. Candidate face sequences per
//! region of space are cached so a position costs microseconds.

use super::face::FaceSet;
use super::image_tree::ImageTree;
use super::occlusion::Occluders;
use super::path::Path;
use crate::angles::{direction_angles_deg, phi_hat, theta_hat};
use crate::error::{ChannelError, Result};
use crate::geometry::{Aabb, Vec3};
use crate::limits::{show, CELL_SIZE, FREQUENCY};
use crate::material::{fresnel, SPEED_OF_LIGHT};
use crate::scene::Scene;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::{Arc, RwLock};

/// Antenna polarisation (same at both ends; antennas are isotropic).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Polarization {
    /// Vertical (field along theta-hat), DeepMIMO's and Sionna's default.
    #[default]
    Vertical,
    /// Horizontal (field along phi-hat).
    Horizontal,
}

/// Settings of the tracer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TraceConfig {
    /// Carrier frequency (Hz).
    pub frequency_hz: f64,
    /// Highest number of reflections per path.
    pub max_order: usize,
    /// Keep this many strongest paths per position.
    pub max_paths: usize,
    /// Antenna polarisation.
    pub polarization: Polarization,
    /// Edge of the cubic cells of the candidate cache (m).
    pub cell_size_m: f64,
}

impl Default for TraceConfig {
    fn default() -> Self {
        Self {
            frequency_hz: 28e9,
            max_order: 3,
            max_paths: 5,
            polarization: Polarization::Vertical,
            cell_size_m: 2.0,
        }
    }
}

impl TraceConfig {
    /// Check ranges (see [`crate::limits`]).
    pub fn validate(&self) -> Result<()> {
        if !FREQUENCY.contains(self.frequency_hz) {
            return Err(ChannelError::param(
                "frequency_hz",
                show(self.frequency_hz),
                format!("must lie in {FREQUENCY}"),
            ));
        }
        if self.max_order > 6 {
            return Err(ChannelError::param(
                "max_order",
                self.max_order,
                "at most 6",
            ));
        }
        if self.max_paths == 0 || self.max_paths > 1000 {
            return Err(ChannelError::param(
                "max_paths",
                self.max_paths,
                "must be in 1..=1000",
            ));
        }
        if !CELL_SIZE.contains(self.cell_size_m) {
            return Err(ChannelError::param(
                "cell_size_m",
                show(self.cell_size_m),
                format!("must lie in {CELL_SIZE}"),
            ));
        }
        Ok(())
    }
    /// Carrier wavelength (m).
    pub fn wavelength(&self) -> f64 {
        SPEED_OF_LIGHT / self.frequency_hz
    }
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
    cells: RwLock<HashMap<[i64; 3], Arc<[u32]>>>,
}

type CVec3 = [Complex64; 3];

fn cdot(e: &CVec3, v: Vec3) -> Complex64 {
    e[0] * v.x + e[1] * v.y + e[2] * v.z
}

fn cvec(v: Vec3, s: Complex64) -> CVec3 {
    [s * v.x, s * v.y, s * v.z]
}

fn cadd(a: CVec3, b: CVec3) -> CVec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

impl Tracer {
    /// Compile the scene for base station `bs_id`.
    pub fn new(scene: Arc<Scene>, bs_id: u32, config: TraceConfig) -> Result<Tracer> {
        config.validate()?;
        let source = Vec3::from(scene.base_station(bs_id)?.position);
        Ok(Self::from_source(scene, source, config))
    }

    /// Compile the scene for a transmitter at an arbitrary position.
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
        let tree = ImageTree::build(source, &faces.faces, config.max_order);
        Tracer {
            scene,
            config,
            source,
            faces,
            etas,
            occluders,
            tree,
            cells: RwLock::new(HashMap::new()),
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
        let s = self.config.cell_size_m;
        let key = [
            (p.x / s).floor() as i64,
            (p.y / s).floor() as i64,
            (p.z / s).floor() as i64,
        ];
        if let Some(c) = self.cells.read().expect("cache lock").get(&key) {
            return c.clone();
        }
        let lo = Vec3::new(key[0] as f64 * s, key[1] as f64 * s, key[2] as f64 * s);
        let cell = Aabb::new(lo, lo + Vec3::new(s, s, s));
        let list: Arc<[u32]> = (0..self.tree.nodes.len())
            .filter(|&i| self.tree.may_reach(i, &cell))
            .map(|i| i as u32)
            .collect();
        self.cells
            .write()
            .expect("cache lock")
            .entry(key)
            .or_insert(list)
            .clone()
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
            paths.push(self.make_path(vec![self.source, rx], Vec::new()));
        }
        let mut pts: Vec<Vec3> = Vec::with_capacity(8);
        let mut seq: Vec<u32> = Vec::with_capacity(8);
        for &ni in self.candidates(rx).iter() {
            let ni = ni as usize;
            if !self.tree.in_beam(ni, rx) {
                continue;
            }
            // Walk back from the receiver to the source through the images.
            pts.clear();
            seq.clear();
            pts.push(rx);
            let mut cur = Some(ni);
            let mut ok = true;
            while let Some(i) = cur {
                let node = &self.tree.nodes[i];
                let face = &self.faces.faces[node.face as usize];
                let last = *pts.last().expect("non-empty");
                let Some(t) = face.plane.intersect_param(last, node.image) else {
                    ok = false;
                    break;
                };
                let q = last + (node.image - last) * t;
                if self.occluders.blocked(q, last) {
                    ok = false;
                    break;
                }
                pts.push(q);
                seq.push(node.face);
                cur = node.parent.map(|p| p as usize);
            }
            if !ok
                || self
                    .occluders
                    .blocked(self.source, *pts.last().expect("non-empty"))
            {
                continue;
            }
            pts.push(self.source);
            pts.reverse();
            seq.reverse();
            paths.push(self.make_path(pts.clone(), seq.clone()));
        }
        paths.sort_by(|a, b| b.gain.norm_sqr().total_cmp(&a.gain.norm_sqr()));
        paths
    }

    fn make_path(&self, vertices: Vec<Vec3>, faces: Vec<u32>) -> Path {
        let length: f64 = vertices.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let dep = (vertices[1] - vertices[0]).normalized();
        let n = vertices.len();
        let arr = (vertices[n - 2] - vertices[n - 1]).normalized();
        let pol = |d: Vec3| match self.config.polarization {
            Polarization::Vertical => theta_hat(d),
            Polarization::Horizontal => phi_hat(d),
        };
        let one = Complex64::new(1.0, 0.0);
        let mut e: CVec3 = cvec(pol(dep), one);
        for (k, &fi) in faces.iter().enumerate() {
            let face = &self.faces.faces[fi as usize];
            let k_in = (vertices[k + 1] - vertices[k]).normalized();
            let k_out = (vertices[k + 2] - vertices[k + 1]).normalized();
            let nrm = face.plane.normal;
            let cos_i = -k_in.dot(nrm);
            let mut e_s = k_in.cross(nrm);
            if e_s.norm() < 1e-12 {
                // Normal incidence: any direction perpendicular to k_in.
                let helper = if k_in.x.abs() < 0.9 {
                    Vec3::new(1.0, 0.0, 0.0)
                } else {
                    Vec3::new(0.0, 1.0, 0.0)
                };
                e_s = k_in.cross(helper);
            }
            let e_s = e_s.normalized();
            let e_pi = e_s.cross(k_in);
            let e_pr = e_s.cross(k_out);
            let (r_te, r_tm) = fresnel(self.etas[face.material], cos_i);
            e = cadd(
                cvec(e_s, r_te * cdot(&e, e_s)),
                cvec(e_pr, r_tm * cdot(&e, e_pi)),
            );
        }
        let lambda = self.config.wavelength();
        let amplitude = lambda / (4.0 * std::f64::consts::PI * length);
        let phase = -2.0 * std::f64::consts::PI * length / lambda;
        let gain = cdot(&e, pol(arr)) * Complex64::from_polar(amplitude, phase);
        let (aod_az, aod_zen) = direction_angles_deg(dep);
        let (aoa_az, aoa_zen) = direction_angles_deg(arr);
        Path {
            order: faces.len(),
            objects: faces
                .iter()
                .map(|&f| self.faces.faces[f as usize].object.clone())
                .collect(),
            vertices,
            length_m: length,
            delay_s: length / SPEED_OF_LIGHT,
            aod_az_deg: aod_az,
            aod_zen_deg: aod_zen,
            aoa_az_deg: aoa_az,
            aoa_zen_deg: aoa_zen,
            gain,
        }
    }
}

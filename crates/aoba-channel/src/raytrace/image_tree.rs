//! The image tree of one source, pruned by beam tracing: node = a sequence of
//! faces; it keeps the image of the source in the last face and the "beam"
//! (apex at the image, through the part of the last face that the previous
//! beam lights) as a list of half-spaces. A receiver has a specular path
//! through that sequence exactly when it lies inside the beam (occlusion
//! aside). Built once per base station.

use super::face::Face;
use crate::geometry::{clip_polygon, polygon_area, polygon_centroid, Aabb, Plane, Vec3};

/// Points closer than this to a beam boundary (m) count as outside.
const EPS: f64 = 1e-9;
/// Apertures smaller than this (m^2) are dropped.
const MIN_AREA: f64 = 1e-8;

/// One face sequence of the tree.
#[derive(Debug, Clone)]
pub struct ImageNode {
    /// Last face of the sequence.
    pub face: u32,
    /// Parent node, `None` for first-order reflections.
    pub parent: Option<u32>,
    /// Image of the source in the sequence.
    pub image: Vec3,
    planes_start: u32,
    planes_len: u32,
}

/// The pruned image tree of one source.
#[derive(Debug, Clone)]
pub struct ImageTree {
    /// Nodes, parents before children.
    pub nodes: Vec<ImageNode>,
    planes: Vec<Plane>,
}

impl ImageTree {
    /// Build the tree of `source` over `faces` up to `max_order` reflections.
    pub fn build(source: Vec3, faces: &[Face], max_order: usize) -> ImageTree {
        let mut tree = ImageTree {
            nodes: Vec::new(),
            planes: Vec::new(),
        };
        if max_order == 0 {
            return tree;
        }
        for (fi, f) in faces.iter().enumerate() {
            if f.plane.signed_distance(source) > EPS {
                let image = f.plane.mirror(source);
                tree.push(fi as u32, None, image, &f.polygon, f.plane);
            }
        }
        let mut level = 0..tree.nodes.len();
        for _ in 2..=max_order {
            let start = tree.nodes.len();
            for ni in level.clone() {
                let node = tree.nodes[ni].clone();
                for (gi, g) in faces.iter().enumerate() {
                    if gi as u32 == node.face || g.plane.signed_distance(node.image) <= EPS {
                        continue;
                    }
                    let mut poly = g.polygon.clone();
                    for pl in tree.beam(ni) {
                        poly = clip_polygon(&poly, pl, 0.0);
                        if poly.len() < 3 {
                            break;
                        }
                    }
                    if polygon_area(&poly) < MIN_AREA {
                        continue;
                    }
                    let image = g.plane.mirror(node.image);
                    tree.push(gi as u32, Some(ni as u32), image, &poly, g.plane);
                }
            }
            level = start..tree.nodes.len();
        }
        tree
    }

    fn push(
        &mut self,
        face: u32,
        parent: Option<u32>,
        image: Vec3,
        aperture: &[Vec3],
        face_plane: Plane,
    ) {
        let planes_start = self.planes.len() as u32;
        self.planes.push(face_plane);
        let c = polygon_centroid(aperture);
        for i in 0..aperture.len() {
            let a = aperture[i];
            let b = aperture[(i + 1) % aperture.len()];
            let n = (a - image).cross(b - image);
            if n.norm() < 1e-12 {
                continue;
            }
            let mut n = n.normalized();
            if n.dot(c - image) < 0.0 {
                n = -n;
            }
            self.planes.push(Plane::new(n, image));
        }
        self.nodes.push(ImageNode {
            face,
            parent,
            image,
            planes_start,
            planes_len: self.planes.len() as u32 - planes_start,
        });
    }

    /// The half-spaces of node `i`'s beam (first: in front of its face).
    pub fn beam(&self, i: usize) -> &[Plane] {
        let n = &self.nodes[i];
        &self.planes[n.planes_start as usize..(n.planes_start + n.planes_len) as usize]
    }

    /// True when `p` lies strictly inside node `i`'s beam.
    pub fn in_beam(&self, i: usize, p: Vec3) -> bool {
        self.beam(i).iter().all(|pl| pl.signed_distance(p) > EPS)
    }

    /// False only when node `i`'s beam surely misses the box `b`
    /// (all corners outside one half-space).
    pub fn may_reach(&self, i: usize, b: &Aabb) -> bool {
        let corners = b.corners();
        !self
            .beam(i)
            .iter()
            .any(|pl| corners.iter().all(|&c| pl.signed_distance(c) <= EPS))
    }
}

//! Occlusion queries: does a segment pass through the inside of any
//! building? A bounding-volume hierarchy over the building boxes keeps a
//! query logarithmic in the number of buildings.

use crate::geometry::{Aabb, Vec3};

#[derive(Debug, Clone)]
enum Node {
    Leaf {
        bbox: Aabb,
    },
    Inner {
        bbox: Aabb,
        left: usize,
        right: usize,
    },
}

/// A BVH over boxes (the buildings).
#[derive(Debug, Clone)]
pub struct Occluders {
    boxes: Vec<Aabb>,
    nodes: Vec<Node>,
    root: Option<usize>,
}

/// Segment ends this close (in metres) to a surface do not count as inside.
const SURFACE_EPS: f64 = 1e-6;

impl Occluders {
    /// Build the hierarchy.
    pub fn new(boxes: Vec<Aabb>) -> Self {
        let mut me = Self {
            boxes,
            nodes: Vec::new(),
            root: None,
        };
        let mut items: Vec<usize> = (0..me.boxes.len()).collect();
        if !items.is_empty() {
            me.root = Some(me.build(&mut items));
        }
        me
    }

    fn build(&mut self, items: &mut [usize]) -> usize {
        let bbox = items
            .iter()
            .fold(Aabb::empty(), |b, &i| b.union(&self.boxes[i]));
        if items.len() == 1 {
            self.nodes.push(Node::Leaf { bbox });
            return self.nodes.len() - 1;
        }
        let ext = bbox.max - bbox.min;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        items.sort_by(|&a, &b| {
            let ca = self.boxes[a].center().axis(axis);
            let cb = self.boxes[b].center().axis(axis);
            ca.total_cmp(&cb)
        });
        let mid = items.len() / 2;
        let (l, r) = items.split_at_mut(mid);
        let left = self.build(l);
        let right = self.build(r);
        self.nodes.push(Node::Inner { bbox, left, right });
        self.nodes.len() - 1
    }

    /// True when the open segment `a -> b` runs through the interior of a box.
    pub fn blocked(&self, a: Vec3, b: Vec3) -> bool {
        let Some(root) = self.root else {
            return false;
        };
        let d = b - a;
        let len = d.norm();
        if len <= 2.0 * SURFACE_EPS {
            return false;
        }
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let (lo, hi) = (SURFACE_EPS / len, 1.0 - SURFACE_EPS / len);
        let mut stack = [0usize; 64];
        let mut top = 1;
        stack[0] = root;
        while top > 0 {
            top -= 1;
            match &self.nodes[stack[top]] {
                Node::Leaf { bbox, .. } => {
                    if let Some((t0, t1)) = bbox.ray_interval(a, inv) {
                        // Inside the box for a stretch that overlaps the segment.
                        if t1 > lo && t0 < hi && t1.min(hi) - t0.max(lo) > 0.0 {
                            return true;
                        }
                    }
                }
                Node::Inner { bbox, left, right } => {
                    if let Some((t0, t1)) = bbox.ray_interval(a, inv) {
                        if t1 > lo && t0 < hi {
                            stack[top] = *left;
                            stack[top + 1] = *right;
                            top += 2;
                        }
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_through_not_along_or_from_surface() {
        let boxes = vec![
            Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)),
            Aabb::new(Vec3::new(5.0, 0.0, 0.0), Vec3::new(6.0, 1.0, 1.0)),
            Aabb::new(Vec3::new(10.0, 0.0, 0.0), Vec3::new(11.0, 1.0, 1.0)),
        ];
        let o = Occluders::new(boxes);
        assert!(o.blocked(Vec3::new(-1.0, 0.5, 0.5), Vec3::new(12.0, 0.5, 0.5)));
        assert!(!o.blocked(Vec3::new(-1.0, 1.5, 0.5), Vec3::new(12.0, 1.5, 0.5)));
        // Leaving a wall outwards is not blocked.
        assert!(!o.blocked(Vec3::new(1.0, 0.5, 0.5), Vec3::new(4.0, 0.5, 0.5)));
        // Ending on a wall from outside is not blocked.
        assert!(!o.blocked(Vec3::new(2.0, 0.5, 0.5), Vec3::new(5.0, 0.5, 0.5)));
        // Passing over the roof is not blocked.
        assert!(!o.blocked(Vec3::new(-1.0, 0.5, 2.0), Vec3::new(7.0, 0.5, 1.5)));
    }
}

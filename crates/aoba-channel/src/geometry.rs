//! Small 3-D geometry for the ray tracer: vectors, planes, axis-aligned boxes
//! and convex planar polygons (clipping against half-spaces).

use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// A point or direction in metres, scene coordinates (x, y, z up).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec3 {
    /// x coordinate.
    pub x: f64,
    /// y coordinate.
    pub y: f64,
    /// z coordinate (height).
    pub z: f64,
}

impl Vec3 {
    /// A new vector.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }
    /// Dot product.
    pub fn dot(self, o: Self) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product.
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// Euclidean length.
    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// Unit vector in the same direction (the zero vector stays zero).
    pub fn normalized(self) -> Self {
        let n = self.norm();
        if n > 0.0 {
            self * (1.0 / n)
        } else {
            self
        }
    }
    /// Component `axis` (0 = x, 1 = y, 2 = z).
    pub fn axis(self, axis: usize) -> f64 {
        match axis {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }
    /// True when every component is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// As an array `[x, y, z]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

impl From<[f64; 3]> for Vec3 {
    fn from(a: [f64; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }
}

impl Add for Vec3 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Vec3 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Mul<f64> for Vec3 {
    type Output = Self;
    fn mul(self, s: f64) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}
impl Neg for Vec3 {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

/// An oriented plane `normal · p = offset`; "in front" means `normal · p > offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vec3,
    /// Offset along the normal.
    pub offset: f64,
}

impl Plane {
    /// Plane through `point` with unit `normal`.
    pub fn new(normal: Vec3, point: Vec3) -> Self {
        Self {
            normal,
            offset: normal.dot(point),
        }
    }
    /// Signed distance of `p` (positive in front).
    pub fn signed_distance(&self, p: Vec3) -> f64 {
        self.normal.dot(p) - self.offset
    }
    /// Mirror image of `p` in the plane.
    pub fn mirror(&self, p: Vec3) -> Vec3 {
        p - self.normal * (2.0 * self.signed_distance(p))
    }
    /// Intersection of the line through `a` and `b` with the plane, as the
    /// parameter `t` of `a + t (b - a)`; `None` when parallel.
    pub fn intersect_param(&self, a: Vec3, b: Vec3) -> Option<f64> {
        let da = self.signed_distance(a);
        let db = self.signed_distance(b);
        let den = da - db;
        if den.abs() < 1e-300 {
            None
        } else {
            Some(da / den)
        }
    }
}

/// Axis-aligned box `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Aabb {
    /// Box from its corners.
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }
    /// The empty box (union identity).
    pub fn empty() -> Self {
        let inf = f64::INFINITY;
        Self::new(Vec3::new(inf, inf, inf), Vec3::new(-inf, -inf, -inf))
    }
    /// Smallest box holding both.
    pub fn union(&self, o: &Self) -> Self {
        Self::new(
            Vec3::new(
                self.min.x.min(o.min.x),
                self.min.y.min(o.min.y),
                self.min.z.min(o.min.z),
            ),
            Vec3::new(
                self.max.x.max(o.max.x),
                self.max.y.max(o.max.y),
                self.max.z.max(o.max.z),
            ),
        )
    }
    /// Centre point.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// True when `p` lies strictly inside, `margin` away from every face.
    pub fn contains_strict(&self, p: Vec3, margin: f64) -> bool {
        p.x > self.min.x + margin
            && p.x < self.max.x - margin
            && p.y > self.min.y + margin
            && p.y < self.max.y - margin
            && p.z > self.min.z + margin
            && p.z < self.max.z - margin
    }
    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
    /// Slab test: the parameter interval `(t0, t1)` of `origin + t dir` inside
    /// the box, if it is non-empty.
    pub fn ray_interval(&self, origin: Vec3, inv_dir: Vec3) -> Option<(f64, f64)> {
        let mut t0 = f64::NEG_INFINITY;
        let mut t1 = f64::INFINITY;
        for axis in 0..3 {
            let o = origin.axis(axis);
            let inv = inv_dir.axis(axis);
            let (lo, hi) = (self.min.axis(axis), self.max.axis(axis));
            if inv.is_infinite() {
                // Ray parallel to this slab: inside only if the origin is.
                if o <= lo || o >= hi {
                    return None;
                }
                continue;
            }
            let mut ta = (lo - o) * inv;
            let mut tb = (hi - o) * inv;
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 >= t1 {
                return None;
            }
        }
        Some((t0, t1))
    }
}

/// Clip a convex polygon to the half-space in front of `plane` (points with
/// signed distance `>= -eps` are kept). Returns the clipped polygon.
pub fn clip_polygon(poly: &[Vec3], plane: &Plane, eps: f64) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(poly.len() + 2);
    if poly.is_empty() {
        return out;
    }
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        let da = plane.signed_distance(a);
        let db = plane.signed_distance(b);
        let a_in = da >= -eps;
        let b_in = db >= -eps;
        if a_in {
            out.push(a);
        }
        if a_in != b_in {
            let t = da / (da - db);
            out.push(a + (b - a) * t);
        }
    }
    out
}

/// Area of a planar polygon (any orientation).
pub fn polygon_area(poly: &[Vec3]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut s = Vec3::default();
    for i in 1..poly.len() - 1 {
        s = s + (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]);
    }
    0.5 * s.norm()
}

/// Centroid (vertex mean) of a polygon.
pub fn polygon_centroid(poly: &[Vec3]) -> Vec3 {
    let mut s = Vec3::default();
    for p in poly {
        s = s + *p;
    }
    s * (1.0 / poly.len().max(1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_and_intersection() {
        let pl = Plane::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0));
        let m = pl.mirror(Vec3::new(5.0, 1.0, 2.0));
        assert!((m - Vec3::new(-1.0, 1.0, 2.0)).norm() < 1e-12);
        let t = pl
            .intersect_param(Vec3::new(0.0, 0.0, 0.0), Vec3::new(4.0, 0.0, 0.0))
            .unwrap();
        assert!((t - 0.5).abs() < 1e-12);
    }

    #[test]
    fn clip_square_in_half() {
        let sq = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        let pl = Plane::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
        let c = clip_polygon(&sq, &pl, 0.0);
        assert!((polygon_area(&c) - 2.0).abs() < 1e-12);
        let pl2 = Plane::new(Vec3::new(1.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0));
        assert!(polygon_area(&clip_polygon(&sq, &pl2, 0.0)) < 1e-12);
    }

    #[test]
    fn slab_test() {
        let b = Aabb::new(Vec3::new(1.0, 1.0, 0.0), Vec3::new(2.0, 2.0, 1.0));
        let o = Vec3::new(0.0, 1.5, 0.5);
        let d = Vec3::new(1.0, 0.0, 0.0);
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let (t0, t1) = b.ray_interval(o, inv).unwrap();
        assert!((t0 - 1.0).abs() < 1e-12 && (t1 - 2.0).abs() < 1e-12);
        let o2 = Vec3::new(0.0, 2.5, 0.5);
        assert!(b.ray_interval(o2, inv).is_none());
    }
}

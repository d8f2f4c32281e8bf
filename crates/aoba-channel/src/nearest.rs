//! Nearest point in the horizontal plane among a fixed set of points (the
//! users of a DeepMIMO scenario): a uniform grid over the points' bounding
//! box with at most about `3 n + 1` cells, whatever their layout (a square,
//! one row, one point), searched ring by ring from the query's cell with an
//! exact stopping bound, so a query never visits more than every cell once.
//! Ties go to the lowest index.

use crate::geometry::Vec3;

/// A grid index over points, by their `x`, `y`.
#[derive(Debug, Clone)]
pub struct NearestIndex {
    xy: Vec<[f64; 2]>,
    lo: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c + 1]` indexes `items` for cell `c = iy * nx + ix`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl NearestIndex {
    /// Index `points`; `None` when there are none or a coordinate is not finite.
    pub fn new(points: &[Vec3]) -> Option<Self> {
        let n = points.len();
        if n == 0 || n > u32::MAX as usize || points.iter().any(|p| !p.is_finite()) {
            return None;
        }
        let xy: Vec<[f64; 2]> = points.iter().map(|p| [p.x, p.y]).collect();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in &xy {
            for k in 0..2 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        // About one point per cell, but never more than n + 1 cells per side:
        // then (w / s + 1)(h / s + 1) <= 3 n + 1.
        let mut cell = (w * h / n as f64).sqrt().max(w.max(h) / n as f64);
        if !(cell.is_finite() && cell > 0.0) {
            cell = 1.0; // every point at one place
        }
        let side = |extent: f64| ((extent / cell).floor() as usize).min(n) + 1;
        let (nx, ny) = (side(w), side(h));
        let cell_of = |q: &[f64; 2]| {
            let ix = (((q[0] - lo[0]) / cell).floor() as usize).min(nx - 1);
            let iy = (((q[1] - lo[1]) / cell).floor() as usize).min(ny - 1);
            iy * nx + ix
        };
        let mut start = vec![0u32; nx * ny + 1];
        for q in &xy {
            start[cell_of(q) + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; n];
        for (u, q) in xy.iter().enumerate() {
            let c = cell_of(q);
            items[fill[c] as usize] = u as u32;
            fill[c] += 1;
        }
        Some(Self {
            xy,
            lo,
            cell,
            nx,
            ny,
            start,
            items,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.xy.len()
    }

    /// Whether there are no points (never: `new` refuses that).
    pub fn is_empty(&self) -> bool {
        self.xy.is_empty()
    }

    /// Index of the point nearest to `p` in the horizontal plane (the
    /// lowest index among equally near ones). `p` must be finite.
    pub fn nearest(&self, p: Vec3) -> usize {
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let clamp = |v: f64, n: i64| (v.floor().max(0.0) as i64).min(n - 1);
        let cx = clamp((p.x - self.lo[0]) / self.cell, nx);
        let cy = clamp((p.y - self.lo[1]) / self.cell, ny);
        let mut best = (f64::INFINITY, usize::MAX);
        let visit = |ix: i64, iy: i64, best: &mut (f64, usize)| {
            let c = (iy * nx + ix) as usize;
            for &u in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                let q = self.xy[u as usize];
                let d = (q[0] - p.x).powi(2) + (q[1] - p.y).powi(2);
                let u = u as usize;
                if d < best.0 || (d == best.0 && u < best.1) {
                    *best = (d, u);
                }
            }
        };
        for r in 0..nx.max(ny) {
            let (x0, x1, y0, y1) = (cx - r, cx + r, cy - r, cy + r);
            for iy in y0.max(0)..=y1.min(ny - 1) {
                if iy == y0 || iy == y1 {
                    for ix in x0.max(0)..=x1.min(nx - 1) {
                        visit(ix, iy, &mut best);
                    }
                } else {
                    if x0 >= 0 {
                        visit(x0, iy, &mut best);
                    }
                    if x1 < nx {
                        visit(x1, iy, &mut best);
                    }
                }
            }
            // Cells not yet visited lie beyond one of the ring's four sides
            // (where the grid has cells there); none is nearer than that side.
            let mut bound = f64::INFINITY;
            let edge = |i: i64, k: usize| self.lo[k] + i as f64 * self.cell;
            if x0 > 0 {
                bound = bound.min((p.x - edge(x0, 0)).max(0.0));
            }
            if x1 < nx - 1 {
                bound = bound.min((edge(x1 + 1, 0) - p.x).max(0.0));
            }
            if y0 > 0 {
                bound = bound.min((p.y - edge(y0, 1)).max(0.0));
            }
            if y1 < ny - 1 {
                bound = bound.min((edge(y1 + 1, 1) - p.y).max(0.0));
            }
            if bound.is_infinite() || best.0 < bound * bound {
                break;
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(points: &[Vec3], p: Vec3) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (u, q) in points.iter().enumerate() {
            let d = (q.x - p.x).powi(2) + (q.y - p.y).powi(2);
            if d < best.0 {
                best = (d, u);
            }
        }
        best.1
    }

    #[test]
    fn matches_brute_force_on_awkward_layouts() {
        let v = |x: f64, y: f64| Vec3::new(x, y, 2.0);
        let layouts: Vec<Vec<Vec3>> = vec![
            vec![v(5.0, 5.0)],
            (0..50).map(|i| v(i as f64 * 0.2, 7.0)).collect(),
            (0..50).map(|i| v(3.0, i as f64 * 0.2)).collect(),
            vec![v(1.0, 1.0); 4],
            (0..12)
                .map(|u| v(100.0 + 0.5 * (u % 4) as f64, 200.0 + 0.5 * (u / 4) as f64))
                .collect(),
            vec![v(0.0, 0.0), v(1e5, 1e-3), v(-3.0, 4.0)],
        ];
        let queries = [
            v(0.0, 0.0),
            v(5.0, 5.0),
            v(250.0, 400.0),
            v(-1e6, 1e6),
            v(100.74, 200.99),
            v(3.1, 7.3),
            v(1e300, -1e300),
        ];
        for pts in &layouts {
            let idx = NearestIndex::new(pts).unwrap();
            assert!(idx.nx * idx.ny <= 3 * pts.len() + 1);
            for &q in &queries {
                assert_eq!(idx.nearest(q), brute(pts, q), "{pts:?} {q:?}");
            }
        }
        assert!(NearestIndex::new(&[]).is_none());
    }
}

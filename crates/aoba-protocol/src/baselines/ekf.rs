//! EKF beam tracker (FACTS §6). State `[Re g, Im g, u, u', u'']`: complex
//! path gain and spatial frequency `u = sin(zenith) sin(azimuth)` of the
//! dominant path with a constant-acceleration model (white jerk). At every
//! pilot the gain and the angle are re-initialised from a beamspace
//! maximum-likelihood angle estimate (a grid search over the probed beams,
//! standing in for the authors' MUSIC estimate: one snapshot has no
//! covariance to decompose), the filter is linearised there, and the
//! measurement is the complex pilot on each probed beam. Between pilots the
//! angle is extrapolated to each query instant and mapped to the beam with
//! the largest array gain.

use crate::aligner::{BeamPredictor, PredictionContext};
use crate::ranking::Ranking;
use crate::stage::Genie;
use aoba_channel::{Codebook, Ula};
use num_complex::Complex64;
use std::sync::Arc;

type M5 = [[f64; 5]; 5];

/// Settings of the tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EkfConfig {
    /// Alignment period T (s).
    pub period_s: f64,
    /// White-jerk spectral density of `u` (1/s^5).
    pub jerk_density: f64,
    /// Grid step of the angle search in `u`.
    pub grid_step: f64,
    /// The pilots are RSRP reports (real amplitudes, no phase): estimate the angle
    /// from magnitudes and give each pilot the phase the array response has there.
    pub magnitude_only: bool,
}

impl Default for EkfConfig {
    fn default() -> Self {
        Self {
            period_s: 0.1,
            jerk_density: 0.5,
            grid_step: 1.0 / 512.0,
            magnitude_only: false,
        }
    }
}

/// The EKF predictor. A clone shares the angle grid's beam responses (built once
/// by [`EkfPredictor::new`], 2/`grid_step` x Q complex responses) and starts from the
/// clone's tracking state: clone a fresh predictor to run one per trajectory.
#[derive(Clone)]
pub struct EkfPredictor {
    cfg: EkfConfig,
    spacing: f64,
    codebook: Codebook,
    grid: Arc<GridTable>,
    state: Option<([f64; 5], M5)>,
    last_period: Option<usize>,
}

/// The angle grid and every beam's response on it (read-only, shared by clones).
struct GridTable {
    /// Spatial frequencies `u` of the grid.
    u: Vec<f64>,
    /// `b_q(u)` for every grid point, `[grid][q]`.
    response: Vec<Complex64>,
    /// The beam with the largest array gain at each grid point.
    best: Vec<usize>,
    /// Every beam ranked by its array gain at each grid point, made the first
    /// time a tracker reads it (a pure function of the point, shared by every
    /// trajectory's tracker).
    ranked: Vec<std::sync::OnceLock<Ranking>>,
}

fn beam_response(codebook: &Codebook, spacing: f64, q: usize, u: f64) -> (Complex64, Complex64) {
    let k = 2.0 * std::f64::consts::PI * spacing;
    let (mut b, mut db) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
    for (m, f) in codebook.beam(q).iter().enumerate() {
        let a = Complex64::from_polar(1.0, k * m as f64 * u);
        b += f * a;
        db += f * a * Complex64::new(0.0, k * m as f64);
    }
    (b, db)
}

fn mat_mul(a: &M5, b: &M5) -> M5 {
    let mut c = [[0.0; 5]; 5];
    for i in 0..5 {
        for j in 0..5 {
            c[i][j] = (0..5).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn transpose(a: &M5) -> M5 {
    let mut t = [[0.0; 5]; 5];
    for i in 0..5 {
        for j in 0..5 {
            t[i][j] = a[j][i];
        }
    }
    t
}

/// Inverse of a symmetric positive definite 5x5 matrix (Gauss-Jordan with pivoting).
fn inverse(a: &M5) -> Option<M5> {
    let mut m = *a;
    let mut inv = [[0.0; 5]; 5];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..5 {
        let p = (c..5).max_by(|&x, &y| m[x][c].abs().total_cmp(&m[y][c].abs()))?;
        if m[p][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, p);
        inv.swap(c, p);
        let d = m[c][c];
        for j in 0..5 {
            m[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..5 {
            if r != c {
                let f = m[r][c];
                for j in 0..5 {
                    m[r][j] -= f * m[c][j];
                    inv[r][j] -= f * inv[c][j];
                }
            }
        }
    }
    Some(inv)
}

impl EkfPredictor {
    /// A tracker for `codebook` on `ula`.
    pub fn new(codebook: Codebook, ula: Ula, cfg: EkfConfig) -> Self {
        let n = (2.0 / cfg.grid_step).round() as usize;
        let grid: Vec<f64> = (0..n).map(|i| -1.0 + i as f64 * cfg.grid_step).collect();
        let q = codebook.beams();
        let mut table = Vec::with_capacity(n * q);
        let mut best_on_grid = Vec::with_capacity(n);
        for &u in &grid {
            let mut best = (0.0, 0);
            for b in 0..q {
                let (r, _) = beam_response(&codebook, ula.spacing_wavelengths, b, u);
                if r.norm_sqr() > best.0 {
                    best = (r.norm_sqr(), b);
                }
                table.push(r);
            }
            best_on_grid.push(best.1);
        }
        Self {
            cfg,
            spacing: ula.spacing_wavelengths,
            codebook,
            grid: Arc::new(GridTable {
                ranked: (0..grid.len())
                    .map(|_| std::sync::OnceLock::new())
                    .collect(),
                u: grid,
                response: table,
                best: best_on_grid,
            }),
            state: None,
            last_period: None,
        }
    }

    /// Grid index nearest to spatial frequency `u` (wrapped into `[-1, 1)`).
    fn grid_index(&self, u: f64) -> usize {
        let u = (u + 1.0).rem_euclid(2.0) - 1.0;
        ((u + 1.0) / self.cfg.grid_step).round() as usize % self.grid.u.len()
    }

    /// Beam with the largest array gain towards spatial frequency `u`.
    pub fn beam_for(&self, u: f64) -> usize {
        self.grid.best[self.grid_index(u)]
    }

    /// Every beam ranked by its array gain `|b_q(u)|^2` towards spatial frequency
    /// `u`, led by [`EkfPredictor::beam_for`].
    pub fn ranking_for(&self, u: f64) -> Ranking {
        let q = self.codebook.beams();
        let i = self.grid_index(u);
        self.grid.ranked[i]
            .get_or_init(|| {
                let gains: Vec<f32> = self.grid.response[i * q..(i + 1) * q]
                    .iter()
                    .map(|r| r.norm_sqr() as f32)
                    .collect();
                Ranking::from_scores(&gains).led_by(self.grid.best[i])
            })
            .clone()
    }

    /// Current estimate `(u, u', u'')`, if tracking.
    pub fn angle_state(&self) -> Option<(f64, f64, f64)> {
        self.state.map(|(x, _)| (x[2], x[3], x[4]))
    }

    /// Pilots with the phase the array response has at the magnitude-domain angle
    /// estimate: the `u` that maximises `(Σ |y_b| |b_b(u)|)^2 / Σ |b_b(u)|^2`, then
    /// `|y_b| b_b(u) / |b_b(u)|`.
    fn with_model_phase(&self, probed: &[usize], y: &[Complex64]) -> Vec<Complex64> {
        let q = self.codebook.beams();
        let mut best = (f64::NEG_INFINITY, 0usize);
        for i in 0..self.grid.u.len() {
            let row = &self.grid.response[i * q..(i + 1) * q];
            let (mut num, mut den) = (0.0, 0.0);
            for (&b, yv) in probed.iter().zip(y) {
                num += yv.norm() * row[b].norm();
                den += row[b].norm_sqr();
            }
            let score = num * num / den.max(1e-300);
            if score > best.0 {
                best = (score, i);
            }
        }
        let row = &self.grid.response[best.1 * q..(best.1 + 1) * q];
        probed
            .iter()
            .zip(y)
            .map(|(&b, yv)| {
                let r = row[b];
                if r.norm() > 0.0 {
                    r * (yv.norm() / r.norm())
                } else {
                    Complex64::new(yv.norm(), 0.0)
                }
            })
            .collect()
    }

    /// Beamspace ML estimate of `(u, g)` from pilots on `probed`.
    fn estimate(&self, probed: &[usize], y: &[Complex64]) -> (f64, Complex64) {
        let q = self.codebook.beams();
        let mut best = (f64::NEG_INFINITY, 0usize);
        for i in 0..self.grid.u.len() {
            let row = &self.grid.response[i * q..(i + 1) * q];
            let (mut num, mut den) = (Complex64::new(0.0, 0.0), 0.0);
            for (&b, yv) in probed.iter().zip(y) {
                num += yv * row[b].conj();
                den += row[b].norm_sqr();
            }
            let score = num.norm_sqr() / den.max(1e-300);
            if score > best.0 {
                best = (score, i);
            }
        }
        let u = self.grid.u[best.1];
        let row = &self.grid.response[best.1 * q..(best.1 + 1) * q];
        let (mut num, mut den) = (Complex64::new(0.0, 0.0), 0.0);
        for (&b, yv) in probed.iter().zip(y) {
            num += yv * row[b].conj();
            den += row[b].norm_sqr();
        }
        (u, num / den.max(1e-300))
    }

    fn transition(dt: f64) -> M5 {
        let mut f = [[0.0; 5]; 5];
        f[0][0] = 1.0;
        f[1][1] = 1.0;
        f[2][2] = 1.0;
        f[2][3] = dt;
        f[2][4] = 0.5 * dt * dt;
        f[3][3] = 1.0;
        f[3][4] = dt;
        f[4][4] = 1.0;
        f
    }

    /// One pilot: predict from the last pilot, re-initialise, update.
    pub fn update(
        &mut self,
        period: usize,
        probed: &[usize],
        pilots: &[Complex64],
        noise_variance: f64,
    ) {
        let (u_hat, g_hat) = self.estimate(probed, pilots);
        let big = 1e6 * g_hat.norm_sqr().max(1e-30);
        let (mut x, mut p) = match (self.state, self.last_period) {
            (Some((x, p)), Some(last)) => {
                let dt = (period - last) as f64 * self.cfg.period_s;
                let f = Self::transition(dt);
                let mut xp = [0.0; 5];
                for i in 0..5 {
                    xp[i] = (0..5).map(|k| f[i][k] * x[k]).sum();
                }
                let mut pp = mat_mul(&mat_mul(&f, &p), &transpose(&f));
                let q = self.cfg.jerk_density;
                let (d2, d3, d4, d5) = (dt * dt, dt.powi(3), dt.powi(4), dt.powi(5));
                let qm = [
                    [d5 / 20.0, d4 / 8.0, d3 / 6.0],
                    [d4 / 8.0, d3 / 3.0, d2 / 2.0],
                    [d3 / 6.0, d2 / 2.0, dt],
                ];
                for i in 0..3 {
                    for j in 0..3 {
                        pp[2 + i][2 + j] += q * qm[i][j];
                    }
                }
                (xp, pp)
            }
            _ => {
                let mut p0 = [[0.0; 5]; 5];
                p0[2][2] = 0.05f64.powi(2);
                p0[3][3] = 1.0;
                p0[4][4] = 10.0;
                ([g_hat.re, g_hat.im, u_hat, 0.0, 0.0], p0)
            }
        };
        // Re-initialise the gain (its phase turns by whole cycles per ms) and
        // linearise at the fresh angle estimate.
        x[0] = g_hat.re;
        x[1] = g_hat.im;
        p[0] = [0.0; 5];
        p[1] = [0.0; 5];
        for row in p.iter_mut() {
            row[0] = 0.0;
            row[1] = 0.0;
        }
        p[0][0] = big;
        p[1][1] = big;
        let lin = [g_hat.re, g_hat.im, u_hat, x[3], x[4]];
        let g = Complex64::new(lin[0], lin[1]);
        let r_inv = 2.0 / noise_variance.max(1e-30);
        // Information form: P+ = (P^-1 + H^T R^-1 H)^-1.
        let Some(p_inv) = inverse(&p) else {
            return;
        };
        let mut info = p_inv;
        let mut hty = [0.0; 5];
        for (&b, yv) in probed.iter().zip(pilots) {
            let (bq, dbq) = beam_response(&self.codebook, self.spacing, b, lin[2]);
            let h_pred = g * bq;
            let du = g * dbq;
            // Rows for Re and Im of y_q.
            let rows = [
                [bq.re, -bq.im, du.re, 0.0, 0.0],
                [bq.im, bq.re, du.im, 0.0, 0.0],
            ];
            let resid = [yv.re - h_pred.re, yv.im - h_pred.im];
            for (row, res) in rows.iter().zip(resid) {
                // innovation relative to x: res - H (x - lin)
                let hx: f64 = (0..5).map(|k| row[k] * (x[k] - lin[k])).sum();
                for i in 0..5 {
                    hty[i] += row[i] * r_inv * (res - hx);
                    for j in 0..5 {
                        info[i][j] += row[i] * r_inv * row[j];
                    }
                }
            }
        }
        let Some(p_new) = inverse(&info) else {
            return;
        };
        for i in 0..5 {
            x[i] += (0..5).map(|k| p_new[i][k] * hty[k]).sum::<f64>();
        }
        if x.iter().all(|v| v.is_finite()) {
            self.state = Some((x, p_new));
            self.last_period = Some(period);
        }
    }

    /// Spatial frequency extrapolated `dt` seconds after the last pilot.
    pub fn extrapolate(&self, dt: f64) -> Option<f64> {
        self.state
            .map(|(x, _)| x[2] + x[3] * dt + 0.5 * x[4] * dt * dt)
    }
}

impl BeamPredictor for EkfPredictor {
    fn name(&self) -> String {
        "EKF".into()
    }
    fn reset(&mut self) {
        self.state = None;
        self.last_period = None;
    }
    fn predict(&mut self, ctx: &PredictionContext, g: Option<&dyn Genie>) -> Vec<usize> {
        self.rank(ctx, g)
            .iter()
            .map(|r| r.best().expect("a full ranking"))
            .collect()
    }
    fn rank(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<Ranking> {
        let st = ctx.stages.last().expect("a stage");
        let y: Vec<Complex64> = st
            .pilots
            .iter()
            .map(|c| Complex64::new(c.re as f64, c.im as f64))
            .collect();
        let y = if self.cfg.magnitude_only {
            self.with_model_phase(&st.probed, &y)
        } else {
            y
        };
        self.update(st.period, &st.probed, &y, st.noise_variance);
        ctx.taus
            .iter()
            .map(|&tau| match self.extrapolate(tau * self.cfg.period_s) {
                Some(u) => self.ranking_for(u),
                None => Ranking::around(st.strongest_beam(), ctx.beams),
            })
            .collect()
    }
}

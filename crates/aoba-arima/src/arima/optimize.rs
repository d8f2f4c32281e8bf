//! Unconstrained L-BFGS-B minimiser with forward-difference gradients,
//! reproducing what `scipy.optimize.fmin_l_bfgs_b(approx_grad=True)` does
//! when statsmodels fits a SARIMAX model with `method='lbfgs'`: the L-BFGS-B
//! 3.0 iteration for problems without bounds (quasi-Newton direction,
//! Moré–Thuente line search `dcsrch`/`dcstep`, memory reset on line-search
//! failure) and scipy's 2-point finite differences with an absolute step.

/// Settings of the minimiser; the defaults are those statsmodels passes to
/// scipy (`m=10, factr=1e7, pgtol=1e-5, epsilon=1e-5, maxls=20`) and the
/// `maxiter=50` pmdarima passes to statsmodels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LbfgsbOptions {
    /// Number of stored correction pairs.
    pub m: usize,
    /// Relative reduction tolerance, in units of machine epsilon.
    pub factr: f64,
    /// Tolerance on the infinity norm of the gradient.
    pub pgtol: f64,
    /// Maximum number of iterations (accepted steps).
    pub maxiter: usize,
    /// Maximum number of function evaluations.
    pub maxfun: usize,
    /// Maximum number of line-search steps per iteration.
    pub maxls: usize,
    /// Absolute finite-difference step.
    pub epsilon: f64,
}

impl Default for LbfgsbOptions {
    fn default() -> Self {
        Self {
            m: 10,
            factr: 1e7,
            pgtol: 1e-5,
            maxiter: 50,
            maxfun: 15000,
            maxls: 20,
            epsilon: 1e-5,
        }
    }
}

/// How the minimiser stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Gradient infinity norm below `pgtol`.
    GradientTolerance,
    /// Relative reduction of the objective below `factr * eps`.
    RelativeReduction,
    /// Iteration or evaluation limit reached.
    Limit,
    /// The line search failed with an empty memory.
    AbnormalLineSearch,
}

/// Result of a minimisation.
#[derive(Debug, Clone)]
pub struct LbfgsbResult {
    /// Final point.
    pub x: Vec<f64>,
    /// Objective at `x`.
    pub f: f64,
    /// Number of accepted iterations.
    pub nit: usize,
    /// Number of objective evaluations (finite differences included).
    pub nfev: usize,
    /// Why the iteration stopped.
    pub reason: StopReason,
}

impl LbfgsbResult {
    /// Whether scipy would report `warnflag == 0`.
    pub fn converged(&self) -> bool {
        matches!(
            self.reason,
            StopReason::GradientTolerance | StopReason::RelativeReduction
        )
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Objective plus forward-difference gradient with scipy's step rule.
fn fun_and_grad<F: FnMut(&[f64]) -> f64>(
    fun: &mut F,
    x: &[f64],
    eps: f64,
    nfev: &mut usize,
) -> (f64, Vec<f64>) {
    let f0 = fun(x);
    *nfev += 1;
    let mut g = vec![0.0; x.len()];
    let mut x1 = x.to_vec();
    for i in 0..x.len() {
        let mut h = eps;
        if (x[i] + h) - x[i] == 0.0 {
            let sign = if x[i] >= 0.0 { 1.0 } else { -1.0 };
            h = f64::EPSILON.sqrt() * sign * x[i].abs().max(1.0);
        }
        x1[i] = x[i] + h;
        let dx = x1[i] - x[i];
        let f1 = fun(&x1);
        *nfev += 1;
        g[i] = (f1 - f0) / dx;
        x1[i] = x[i];
    }
    (f0, g)
}

/// Minimises `fun` from `x0`.
pub fn minimize<F: FnMut(&[f64]) -> f64>(
    mut fun: F,
    x0: &[f64],
    opts: &LbfgsbOptions,
) -> LbfgsbResult {
    let epsmch = f64::EPSILON;
    let tol = opts.factr * epsmch;
    let mut nfev = 0usize;
    let mut x = x0.to_vec();
    let (mut f, mut g) = fun_and_grad(&mut fun, &x, opts.epsilon, &mut nfev);
    let done = |x: Vec<f64>, f: f64, nit: usize, nfev: usize, reason: StopReason| LbfgsbResult {
        x,
        f,
        nit,
        nfev,
        reason,
    };
    let inf_norm = |g: &[f64]| g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if inf_norm(&g) <= opts.pgtol {
        return done(x, f, 0, nfev, StopReason::GradientTolerance);
    }
    let mut s_mem: Vec<Vec<f64>> = Vec::new();
    let mut y_mem: Vec<Vec<f64>> = Vec::new();
    let mut theta = 1.0;
    let mut iter = 0usize;
    let mut n_iterations = 0usize;
    loop {
        // ---- search direction: z = x + step, d = z - x
        let step: Vec<f64> = if s_mem.is_empty() {
            // generalized Cauchy point without bounds: x - g / theta
            let f1: f64 = -g.iter().map(|v| v * v).sum::<f64>();
            let f2 = -theta * f1;
            let dtm = -f1 / f2;
            g.iter().map(|v| dtm * -v).collect()
        } else {
            // quasi-Newton step -H g (two-loop recursion, H0 = I / theta)
            let k = s_mem.len();
            let mut qv: Vec<f64> = g.iter().map(|v| -v).collect();
            let mut alpha = vec![0.0; k];
            let rho: Vec<f64> = (0..k).map(|i| 1.0 / dot(&y_mem[i], &s_mem[i])).collect();
            for i in (0..k).rev() {
                alpha[i] = rho[i] * dot(&s_mem[i], &qv);
                for (qj, yj) in qv.iter_mut().zip(&y_mem[i]) {
                    *qj -= alpha[i] * yj;
                }
            }
            for v in qv.iter_mut() {
                *v /= theta;
            }
            for i in 0..k {
                let beta = rho[i] * dot(&y_mem[i], &qv);
                for (qj, sj) in qv.iter_mut().zip(&s_mem[i]) {
                    *qj += (alpha[i] - beta) * sj;
                }
            }
            qv
        };
        let z: Vec<f64> = x.iter().zip(&step).map(|(a, b)| a + b).collect();
        let d: Vec<f64> = z.iter().zip(&x).map(|(a, b)| a - b).collect();

        // ---- line search (lnsrlb)
        let dnorm = dot(&d, &d).sqrt();
        let stpmx = 1e10;
        let mut stp = if iter == 0 {
            (1.0 / dnorm).min(stpmx)
        } else {
            1.0
        };
        let t = x.clone();
        let r = g.clone();
        let fold = f;
        let mut gd = dot(&g, &d);
        let gdold = gd;
        let mut failed = gd >= 0.0 || !gd.is_finite();
        let mut ls = LineSearch::new();
        let mut ifun = 0usize;
        if !failed {
            loop {
                let status = ls.step(f, gd, &mut stp, 0.0, stpmx);
                if status != LsStatus::Fg {
                    break;
                }
                ifun += 1;
                let iback = ifun - 1;
                if iback >= opts.maxls {
                    failed = true;
                    break;
                }
                x = if stp == 1.0 {
                    z.clone()
                } else {
                    d.iter().zip(&t).map(|(di, ti)| stp * di + ti).collect()
                };
                let (fx, gx) = fun_and_grad(&mut fun, &x, opts.epsilon, &mut nfev);
                f = fx;
                g = gx;
                gd = dot(&g, &d);
            }
        }
        if failed {
            x = t;
            g = r;
            f = fold;
            if s_mem.is_empty() {
                return done(x, f, n_iterations, nfev, StopReason::AbnormalLineSearch);
            }
            s_mem.clear();
            y_mem.clear();
            theta = 1.0;
            continue;
        }
        iter += 1;
        n_iterations += 1;
        if n_iterations >= opts.maxiter || nfev > opts.maxfun {
            return done(x, f, n_iterations, nfev, StopReason::Limit);
        }
        if inf_norm(&g) <= opts.pgtol {
            return done(x, f, n_iterations, nfev, StopReason::GradientTolerance);
        }
        let ddum = fold.abs().max(f.abs()).max(1.0);
        if fold - f <= tol * ddum {
            return done(x, f, n_iterations, nfev, StopReason::RelativeReduction);
        }
        let yv: Vec<f64> = g.iter().zip(&r).map(|(a, b)| a - b).collect();
        let rr = dot(&yv, &yv);
        let (dr, ddum, sv) = if stp == 1.0 {
            (gd - gdold, -gdold, d.clone())
        } else {
            (
                (gd - gdold) * stp,
                -gdold * stp,
                d.iter().map(|v| stp * v).collect(),
            )
        };
        if dr <= epsmch * ddum {
            continue; // skip the update
        }
        if s_mem.len() == opts.m {
            s_mem.remove(0);
            y_mem.remove(0);
        }
        s_mem.push(sv);
        y_mem.push(yv);
        theta = rr / dr;
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LsStatus {
    Fg,
    Converged,
    Warning,
}

/// State of the Moré–Thuente line search (MINPACK-2 `dcsrch`).
struct LineSearch {
    started: bool,
    brackt: bool,
    stage: u8,
    ginit: f64,
    gtest: f64,
    gx: f64,
    gy: f64,
    finit: f64,
    fx: f64,
    fy: f64,
    stx: f64,
    sty: f64,
    stmin: f64,
    stmax: f64,
    width: f64,
    width1: f64,
}

const FTOL: f64 = 1e-3;
const GTOL: f64 = 0.9;
const XTOL: f64 = 0.1;

impl LineSearch {
    fn new() -> Self {
        Self {
            started: false,
            brackt: false,
            stage: 1,
            ginit: 0.0,
            gtest: 0.0,
            gx: 0.0,
            gy: 0.0,
            finit: 0.0,
            fx: 0.0,
            fy: 0.0,
            stx: 0.0,
            sty: 0.0,
            stmin: 0.0,
            stmax: 0.0,
            width: 0.0,
            width1: 0.0,
        }
    }

    fn step(&mut self, f: f64, g: f64, stp: &mut f64, stpmin: f64, stpmax: f64) -> LsStatus {
        const XTRAPL: f64 = 1.1;
        const XTRAPU: f64 = 4.0;
        if !self.started {
            self.started = true;
            self.brackt = false;
            self.stage = 1;
            self.finit = f;
            self.ginit = g;
            self.gtest = FTOL * self.ginit;
            self.width = stpmax - stpmin;
            self.width1 = self.width / 0.5;
            self.stx = 0.0;
            self.fx = self.finit;
            self.gx = self.ginit;
            self.sty = 0.0;
            self.fy = self.finit;
            self.gy = self.ginit;
            self.stmin = 0.0;
            self.stmax = *stp + XTRAPU * *stp;
            return LsStatus::Fg;
        }
        let ftest = self.finit + *stp * self.gtest;
        if self.stage == 1 && f <= ftest && g >= 0.0 {
            self.stage = 2;
        }
        let mut warn = false;
        if self.brackt && (*stp <= self.stmin || *stp >= self.stmax) {
            warn = true;
        }
        if self.brackt && self.stmax - self.stmin <= XTOL * self.stmax {
            warn = true;
        }
        if *stp == stpmax && f <= ftest && g <= self.gtest {
            warn = true;
        }
        if *stp == stpmin && (f > ftest || g >= self.gtest) {
            warn = true;
        }
        if f <= ftest && g.abs() <= GTOL * (-self.ginit) {
            return LsStatus::Converged;
        }
        if warn {
            return LsStatus::Warning;
        }
        if self.stage == 1 && f <= self.fx && f > ftest {
            let fm = f - *stp * self.gtest;
            let mut fxm = self.fx - self.stx * self.gtest;
            let mut fym = self.fy - self.sty * self.gtest;
            let gm = g - self.gtest;
            let mut gxm = self.gx - self.gtest;
            let mut gym = self.gy - self.gtest;
            dcstep(
                &mut self.stx,
                &mut fxm,
                &mut gxm,
                &mut self.sty,
                &mut fym,
                &mut gym,
                stp,
                fm,
                gm,
                &mut self.brackt,
                self.stmin,
                self.stmax,
            );
            self.fx = fxm + self.stx * self.gtest;
            self.fy = fym + self.sty * self.gtest;
            self.gx = gxm + self.gtest;
            self.gy = gym + self.gtest;
        } else {
            dcstep(
                &mut self.stx,
                &mut self.fx,
                &mut self.gx,
                &mut self.sty,
                &mut self.fy,
                &mut self.gy,
                stp,
                f,
                g,
                &mut self.brackt,
                self.stmin,
                self.stmax,
            );
        }
        if self.brackt {
            if (self.sty - self.stx).abs() >= 0.66 * self.width1 {
                *stp = self.stx + 0.5 * (self.sty - self.stx);
            }
            self.width1 = self.width;
            self.width = (self.sty - self.stx).abs();
        }
        if self.brackt {
            self.stmin = self.stx.min(self.sty);
            self.stmax = self.stx.max(self.sty);
        } else {
            self.stmin = *stp + XTRAPL * (*stp - self.stx);
            self.stmax = *stp + XTRAPU * (*stp - self.stx);
        }
        *stp = stp.max(stpmin);
        *stp = stp.min(stpmax);
        if self.brackt
            && (*stp <= self.stmin
                || *stp >= self.stmax
                || self.stmax - self.stmin <= XTOL * self.stmax)
        {
            *stp = self.stx;
        }
        LsStatus::Fg
    }
}

/// MINPACK-2 `dcstep`: safeguarded cubic/quadratic step of the line search.
#[allow(clippy::too_many_arguments)]
fn dcstep(
    stx: &mut f64,
    fx: &mut f64,
    dx: &mut f64,
    sty: &mut f64,
    fy: &mut f64,
    dy: &mut f64,
    stp: &mut f64,
    fp: f64,
    dp: f64,
    brackt: &mut bool,
    stpmin: f64,
    stpmax: f64,
) {
    let sgnd = dp * (*dx / dx.abs());
    let stpf;
    if fp > *fx {
        let theta = 3.0 * (*fx - fp) / (*stp - *stx) + *dx + dp;
        let s = theta.abs().max(dx.abs()).max(dp.abs());
        let mut gamma = s * ((theta / s).powi(2) - (*dx / s) * (dp / s)).sqrt();
        if *stp < *stx {
            gamma = -gamma;
        }
        let p = (gamma - *dx) + theta;
        let q = ((gamma - *dx) + gamma) + dp;
        let r = p / q;
        let stpc = *stx + r * (*stp - *stx);
        let stpq = *stx + ((*dx / ((*fx - fp) / (*stp - *stx) + *dx)) / 2.0) * (*stp - *stx);
        if (stpc - *stx).abs() < (stpq - *stx).abs() {
            stpf = stpc;
        } else {
            stpf = stpc + (stpq - stpc) / 2.0;
        }
        *brackt = true;
    } else if sgnd < 0.0 {
        let theta = 3.0 * (*fx - fp) / (*stp - *stx) + *dx + dp;
        let s = theta.abs().max(dx.abs()).max(dp.abs());
        let mut gamma = s * ((theta / s).powi(2) - (*dx / s) * (dp / s)).sqrt();
        if *stp > *stx {
            gamma = -gamma;
        }
        let p = (gamma - dp) + theta;
        let q = ((gamma - dp) + gamma) + *dx;
        let r = p / q;
        let stpc = *stp + r * (*stx - *stp);
        let stpq = *stp + (dp / (dp - *dx)) * (*stx - *stp);
        if (stpc - *stp).abs() > (stpq - *stp).abs() {
            stpf = stpc;
        } else {
            stpf = stpq;
        }
        *brackt = true;
    } else if dp.abs() < dx.abs() {
        let theta = 3.0 * (*fx - fp) / (*stp - *stx) + *dx + dp;
        let s = theta.abs().max(dx.abs()).max(dp.abs());
        let mut gamma = s * 0f64.max((theta / s).powi(2) - (*dx / s) * (dp / s)).sqrt();
        if *stp > *stx {
            gamma = -gamma;
        }
        let p = (gamma - dp) + theta;
        let q = (gamma + (*dx - dp)) + gamma;
        let r = p / q;
        let stpc = if r < 0.0 && gamma != 0.0 {
            *stp + r * (*stx - *stp)
        } else if *stp > *stx {
            stpmax
        } else {
            stpmin
        };
        let stpq = *stp + (dp / (dp - *dx)) * (*stx - *stp);
        if *brackt {
            let mut sf = if (stpc - *stp).abs() < (stpq - *stp).abs() {
                stpc
            } else {
                stpq
            };
            if *stp > *stx {
                sf = sf.min(*stp + 0.66 * (*sty - *stp));
            } else {
                sf = sf.max(*stp + 0.66 * (*sty - *stp));
            }
            stpf = sf;
        } else {
            let mut sf = if (stpc - *stp).abs() > (stpq - *stp).abs() {
                stpc
            } else {
                stpq
            };
            sf = sf.min(stpmax);
            sf = sf.max(stpmin);
            stpf = sf;
        }
    } else if *brackt {
        let theta = 3.0 * (fp - *fy) / (*sty - *stp) + *dy + dp;
        let s = theta.abs().max(dy.abs()).max(dp.abs());
        let mut gamma = s * ((theta / s).powi(2) - (*dy / s) * (dp / s)).sqrt();
        if *stp > *sty {
            gamma = -gamma;
        }
        let p = (gamma - dp) + theta;
        let q = ((gamma - dp) + gamma) + *dy;
        let r = p / q;
        stpf = *stp + r * (*sty - *stp);
    } else if *stp > *stx {
        stpf = stpmax;
    } else {
        stpf = stpmin;
    }
    if fp > *fx {
        *sty = *stp;
        *fy = fp;
        *dy = dp;
    } else {
        if sgnd < 0.0 {
            *sty = *stx;
            *fy = *fx;
            *dy = *dx;
        }
        *stx = *stp;
        *fx = fp;
        *dx = dp;
    }
    *stp = stpf;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rosenbrock_converges() {
        let rosen = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let opts = LbfgsbOptions {
            maxiter: 500,
            epsilon: 1e-8,
            ..Default::default()
        };
        let res = minimize(rosen, &[-1.2, 1.0], &opts);
        assert!((res.x[0] - 1.0).abs() < 1e-3, "{:?}", res);
        assert!((res.x[1] - 1.0).abs() < 2e-3, "{:?}", res);
    }
}

//! Autonomous neural ODE `ds/dt = f(s)` with `f = Linear -> tanh -> Linear`, and fixed-step
//! solvers (Euler, Heun, classical RK4) that integrate a state over chained query intervals.
//!
//! Time is measured in units of the alignment period `T` (query offsets are fractions of `T`).
//! [`integrate_queries`] starts from the state at offset 0 and visits the query offsets in
//! order: interval `k` runs from offset `k-1` (0 for the first) to offset `k`, and is split
//! into `sub_steps` equal solver steps. Each row of the batch has its own offsets.

use crate::burn_ref::act::tanh;
use crate::spec::OdeSolver;
use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// A vector field `f(s)` for `ds/dt = f(s)`; `s` is `[rows, state]`.
pub trait VectorField {
    /// Evaluates `f` row-wise.
    fn eval(&self, s: Tensor<2>) -> Tensor<2>;
}

/// A single `Linear` as a vector field: `f(s) = s W + b` (a linear ODE; used in tests).
impl VectorField for Linear {
    fn eval(&self, s: Tensor<2>) -> Tensor<2> {
        self.forward(s)
    }
}

/// Wraps a closure as a [`VectorField`].
pub struct FnField<F>(pub F);

impl<F: Fn(Tensor<2>) -> Tensor<2>> VectorField for FnField<F> {
    fn eval(&self, s: Tensor<2>) -> Tensor<2> {
        (self.0)(s)
    }
}

/// Configuration of an [`OdeFunc`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OdeFuncConfig {
    /// Size of the state `s`.
    pub state_size: usize,
    /// Width of the inner layer of `f`.
    pub hidden_size: usize,
}

impl OdeFuncConfig {
    /// Builds `f` on `device`.
    pub fn init(&self, device: &Device) -> OdeFunc {
        OdeFunc {
            inner: LinearConfig::new(self.state_size, self.hidden_size).init(device),
            outer: LinearConfig::new(self.hidden_size, self.state_size).init(device),
        }
    }
}

/// The learned derivative `f(s) = outer(tanh(inner(s)))`.
#[derive(Module, Debug)]
pub struct OdeFunc {
    /// First layer, `state -> hidden`.
    pub inner: Linear,
    /// Second layer, `hidden -> state`.
    pub outer: Linear,
}

impl VectorField for OdeFunc {
    fn eval(&self, s: Tensor<2>) -> Tensor<2> {
        self.outer.forward(tanh(self.inner.forward(s)))
    }
}

/// One solver step of size `h` (`[rows, 1]`, broadcast over the state).
pub fn solver_step<F: VectorField + ?Sized>(
    f: &F,
    solver: OdeSolver,
    s: Tensor<2>,
    h: Tensor<2>,
) -> Tensor<2> {
    match solver {
        OdeSolver::Euler => {
            let k1 = f.eval(s.clone());
            s + k1 * h
        }
        OdeSolver::Heun => {
            let k1 = f.eval(s.clone());
            let k2 = f.eval(s.clone() + k1.clone() * h.clone());
            s + (k1 + k2) * h.mul_scalar(0.5)
        }
        OdeSolver::Rk4 => {
            let half = h.clone().mul_scalar(0.5);
            let k1 = f.eval(s.clone());
            let k2 = f.eval(s.clone() + k1.clone() * half.clone());
            let k3 = f.eval(s.clone() + k2.clone() * half);
            let k4 = f.eval(s.clone() + k3.clone() * h.clone());
            let sum = k1 + k2.mul_scalar(2.0) + k3.mul_scalar(2.0) + k4;
            s + sum * h.div_scalar(6.0)
        }
    }
}

/// Integrates `s` over an interval of length `dt` (`[rows, 1]`) with `sub_steps` equal steps.
pub fn integrate_interval<F: VectorField + ?Sized>(
    f: &F,
    solver: OdeSolver,
    sub_steps: usize,
    mut s: Tensor<2>,
    dt: Tensor<2>,
) -> Tensor<2> {
    assert!(sub_steps > 0, "sub_steps must be > 0");
    let h = if sub_steps == 1 {
        dt
    } else {
        dt.div_scalar(sub_steps as f64)
    };
    for _ in 0..sub_steps {
        s = solver_step(f, solver, s, h.clone());
    }
    s
}

/// Interval lengths of chained queries: `offsets[:, k] - offsets[:, k-1]` (with offset 0
/// before the first). `offsets` is `[rows, K]`; so is the result.
pub fn chained_intervals(offsets: Tensor<2>) -> Tensor<2> {
    let [rows, k] = offsets.dims();
    if k <= 1 {
        return offsets;
    }
    let first = offsets.clone().narrow(1, 0, 1);
    let rest = offsets.clone().narrow(1, 1, k - 1) - offsets.narrow(1, 0, k - 1);
    let out = Tensor::cat(vec![first, rest], 1);
    debug_assert_eq!(out.dims(), [rows, k]);
    out
}

/// Integrates from `s0` (`[rows, state]`, the state at offset 0) through the query offsets
/// (`[rows, K]`, in order) and returns the state at each query, `[rows, K, state]`.
///
/// Offsets are expected to be non-decreasing per row; a decreasing pair integrates backwards.
pub fn integrate_queries<F: VectorField + ?Sized>(
    f: &F,
    solver: OdeSolver,
    sub_steps: usize,
    s0: Tensor<2>,
    offsets: Tensor<2>,
) -> Tensor<3> {
    let [rows, k] = offsets.dims();
    let [rows_s, _] = s0.dims();
    assert_eq!(
        rows, rows_s,
        "integrate_queries: offsets and state row counts differ"
    );
    let dts = chained_intervals(offsets);
    let mut s = s0;
    let mut outs = Vec::with_capacity(k);
    for q in 0..k {
        let dt = dts.clone().narrow(1, q, 1);
        s = integrate_interval(f, solver, sub_steps, s, dt);
        outs.push(s.clone());
    }
    Tensor::stack(outs, 1)
}

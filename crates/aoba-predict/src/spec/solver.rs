//! The fixed-step ODE solvers the ODE-LSTM integrates its state with.

use serde::{Deserialize, Serialize};

/// Fixed-step ODE solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum OdeSolver {
    /// Explicit Euler, global error O(h).
    #[default]
    Euler,
    /// Heun (explicit trapezoidal), global error O(h^2).
    Heun,
    /// Classical fourth-order Runge–Kutta, global error O(h^4).
    Rk4,
}

impl OdeSolver {
    /// Evaluations of `f` per solver step.
    pub fn evals_per_step(self) -> usize {
        match self {
            OdeSolver::Euler => 1,
            OdeSolver::Heun => 2,
            OdeSolver::Rk4 => 4,
        }
    }
}

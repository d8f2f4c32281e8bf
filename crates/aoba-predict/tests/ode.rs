//! Fixed-step solvers against the analytic solution of a linear ODE, in f64.
//!
//! `ds/dt = s W` with `W = [[-a, w], [-w, -a]]` (a hand-set `Linear`, no bias) has the
//! solution `s(t) = e^{-a t} (x0 cos wt - y0 sin wt, x0 sin wt + y0 cos wt)`. Queries are
//! chained and differ per row. Halving the step must divide the error by about 2^order.

use aoba_predict::burn::module::Param;
use aoba_predict::burn::nn::Linear;
use aoba_predict::burn::tensor::{DType, Device, Tensor, TensorData};
use aoba_predict::{chained_intervals, integrate_queries, FnField, OdeFuncConfig, OdeSolver};
use aoba_predict::{cpu_device, SeedRng};

const A: f64 = 0.5;
const W: f64 = 3.0;

fn field(device: &Device) -> Linear {
    let w = TensorData::new(vec![-A, W, -W, -A], [2, 2]);
    Linear {
        weight: Param::from_tensor(Tensor::from_data(w, (device, DType::F64))),
        bias: None,
    }
}

fn exact(x0: f64, y0: f64, t: f64) -> [f64; 2] {
    let e = (-A * t).exp();
    [
        e * (x0 * (W * t).cos() - y0 * (W * t).sin()),
        e * (x0 * (W * t).sin() + y0 * (W * t).cos()),
    ]
}

const S0: [[f64; 2]; 2] = [[1.0, 0.0], [0.3, -0.8]];
const OFFS: [[f64; 4]; 2] = [[0.2, 0.5, 0.9, 1.0], [0.1, 0.35, 0.6, 0.95]];

fn max_error(solver: OdeSolver, sub_steps: usize) -> f64 {
    let device = cpu_device();
    let f = field(&device);
    let s0 = Tensor::<2>::from_data(TensorData::new(S0.concat(), [2, 2]), (&device, DType::F64));
    let offs = Tensor::<2>::from_data(
        TensorData::new(OFFS.concat(), [2, 4]),
        (&device, DType::F64),
    );
    let out = integrate_queries(&f, solver, sub_steps, s0, offs); // [2, 4, 2]
    assert_eq!(out.dims(), [2, 4, 2]);
    let v = out.into_data().try_into_vec::<f64>().unwrap();
    let mut err: f64 = 0.0;
    for r in 0..2 {
        for q in 0..4 {
            let ex = exact(S0[r][0], S0[r][1], OFFS[r][q]);
            for c in 0..2 {
                err = err.max((v[(r * 4 + q) * 2 + c] - ex[c]).abs());
            }
        }
    }
    err
}

#[test]
fn solvers_converge_with_their_order() {
    for (solver, order, n0, tol) in [
        (OdeSolver::Euler, 1.0, 8, 2e-2),
        (OdeSolver::Heun, 2.0, 4, 5e-4),
        (OdeSolver::Rk4, 4.0, 2, 1e-6),
    ] {
        let e: Vec<f64> = (0..4).map(|i| max_error(solver, n0 << i)).collect();
        for i in 0..3 {
            let rate = (e[i] / e[i + 1]).log2();
            assert!(
                (rate - order).abs() < 0.35,
                "{solver:?}: errors {e:?}, observed order {rate:.2} at step {i}, expected {order}"
            );
        }
        assert!(e[3] < tol, "{solver:?}: finest error {} >= {tol}", e[3]);
    }
}

#[test]
fn higher_order_is_more_accurate_at_equal_steps() {
    let (eu, he, rk) = (
        max_error(OdeSolver::Euler, 8),
        max_error(OdeSolver::Heun, 8),
        max_error(OdeSolver::Rk4, 8),
    );
    assert!(
        eu > 10.0 * he && he > 10.0 * rk,
        "euler {eu}, heun {he}, rk4 {rk}"
    );
}

#[test]
fn zero_interval_leaves_the_state_and_intervals_chain() {
    let device = cpu_device();
    let offs = Tensor::<2>::from_data(
        TensorData::new(vec![0.2f32, 0.5, 0.5, 0.9], [1, 4]),
        &device,
    );
    let d = chained_intervals(offs.clone())
        .into_data()
        .try_into_vec::<f32>()
        .unwrap();
    for (a, b) in d.iter().zip([0.2f32, 0.3, 0.0, 0.4]) {
        assert!((a - b).abs() < 1e-6, "{d:?}");
    }
    // The MLP field: two equal offsets give two equal states.
    let f = aoba_predict::with_backend_seed(&device, 3, || {
        OdeFuncConfig {
            state_size: 3,
            hidden_size: 5,
        }
        .init(&device)
    });
    let mut rng = SeedRng::new(1);
    let s0 = Tensor::<2>::from_data(
        TensorData::new(
            (0..3).map(|_| rng.normal() as f32).collect::<Vec<_>>(),
            [1, 3],
        ),
        &device,
    );
    let out = integrate_queries(&f, OdeSolver::Rk4, 3, s0, offs)
        .into_data()
        .try_into_vec::<f32>()
        .unwrap();
    assert_eq!(out[3..6], out[6..9]);
    assert_ne!(out[0..3], out[3..6]);
}

#[test]
fn closure_field_exponential_decay() {
    // ds/dt = -s, s(0) = 1: s(1) = e^-1.
    let device = cpu_device();
    let f = FnField(|s: Tensor<2>| s.neg());
    let s0 = Tensor::<2>::from_data(TensorData::new(vec![1.0f64], [1, 1]), (&device, DType::F64));
    let offs = Tensor::<2>::from_data(TensorData::new(vec![1.0f64], [1, 1]), (&device, DType::F64));
    let out = integrate_queries(&f, OdeSolver::Rk4, 10, s0, offs)
        .into_data()
        .try_into_vec::<f64>()
        .unwrap();
    assert!((out[0] - (-1.0f64).exp()).abs() < 1e-6, "{}", out[0]);
}

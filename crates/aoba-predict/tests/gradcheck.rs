//! Autodiff gradients of a tiny ODE-LSTM (all layers: input BatchNorm, conv, BatchNorm,
//! LSTM cell, ODE function through Heun steps, head, loss) against central finite
//! differences, in f64 (this test binary configures the flex device's default float to F64).
//!
//! Tolerance: |analytic - numeric| <= 1e-6 + 1e-4 * |numeric| with eps = 1e-5.

use aoba_predict::burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use aoba_predict::burn::tensor::{Device, FloatDType, Int, Tensor, TensorData};
use aoba_predict::query_cross_entropy;
use aoba_predict::ExtractorConfig;
use aoba_predict::*;

struct Collect(Vec<(ParamId, usize, usize)>);
impl ModuleVisitor for Collect {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        self.0.push((p.id, p.val().shape().num_elements(), D));
    }
}

fn grad_of(
    gp: &aoba_predict::burn::optim::GradientsParams,
    id: ParamId,
    rank: usize,
) -> Option<Vec<f64>> {
    let v = |d: TensorData| d.try_into_vec::<f64>().unwrap();
    match rank {
        1 => gp.get::<1>(id).map(|g| v(g.into_data())),
        2 => gp.get::<2>(id).map(|g| v(g.into_data())),
        4 => gp.get::<4>(id).map(|g| v(g.into_data())),
        r => panic!("unexpected rank {r}"),
    }
}

struct Perturb {
    id: ParamId,
    index: usize,
    delta: f64,
}
impl ModuleMapper for Perturb {
    fn map_float<const D: usize>(&mut self, p: Param<Tensor<D>>) -> Param<Tensor<D>> {
        if p.id != self.id {
            return p;
        }
        let (index, delta) = (self.index, self.delta);
        p.map(|t| {
            let shape = t.shape();
            let mut v = vec![0.0f64; shape.num_elements()];
            v[index] = delta;
            let d = Tensor::<D>::from_data(TensorData::new(v, shape), &t.device());
            t + d
        })
    }
}

fn loss_of(model: &OdeLstm, x: &Tensor<4>, o: &Tensor<3>, y: &Tensor<3, Int>) -> Tensor<1> {
    query_cross_entropy(model.forward(x.clone(), o.clone()), y.clone())
}

#[test]
fn gradients_match_finite_differences() {
    let mut plain = Device::flex();
    plain
        .configure(FloatDType::F64)
        .expect("configure f64 before any tensor");
    let device = plain.autodiff();
    let mut cfg = OdeLstmConfig::new(ExtractorConfig::with_channels(5, vec![3]), 4)
        .with_solver(OdeSolver::Heun, 2)
        .with_dropout(0.0);
    cfg.ode_hidden_size = 3;
    let model = init_seeded(&cfg, &device, 11);

    let (b, p, k, n) = (3, 2, 2, 5);
    let mut rng = SeedRng::new(2);
    let x: Vec<f64> = (0..b * 2 * p * n).map(|_| rng.normal()).collect();
    let o: Vec<f64> = (0..b * p)
        .flat_map(|i| [0.2 + 0.1 * (i % 3) as f64, 0.7])
        .collect();
    let y: Vec<i64> = (0..b * p * k).map(|i| (i * 3 % n) as i64).collect();
    let x = Tensor::<4>::from_data(TensorData::new(x, [b, 2, p, n]), &device);
    let o = Tensor::<3>::from_data(TensorData::new(o, [b, p, k]), &device);
    let y = Tensor::<3, Int>::from_data(TensorData::new(y, [b, p, k]), &device);
    assert_eq!(x.dtype(), aoba_predict::burn::tensor::DType::F64);

    let loss = loss_of(&model, &x, &o, &y);
    let grads = loss.backward();
    let gp = aoba_predict::burn::optim::GradientsParams::from_grads(grads, &model);

    let mut params = Collect(Vec::new());
    model.visit(&mut params);
    // Trainable tensors only (BatchNorm running statistics get no gradient).
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for (pi, &(id, numel, rank)) in params.0.iter().enumerate() {
        let Some(g) = grad_of(&gp, id, rank) else {
            continue;
        };
        assert_eq!(g.len(), numel);
        // Check up to 3 elements of every parameter tensor.
        for j in 0..3.min(numel) {
            let index = (j * 7 + pi) % numel;
            let eps = 1e-5;
            let f = |delta: f64| {
                let m = model.clone().map(&mut Perturb { id, index, delta });
                loss_of(&m, &x, &o, &y).into_scalar::<f64>()
            };
            let numeric = (f(eps) - f(-eps)) / (2.0 * eps);
            let analytic = g[index];
            let err = (analytic - numeric).abs();
            worst = worst.max(err / (1e-6 + numeric.abs()));
            assert!(
                err <= 1e-6 + 1e-4 * numeric.abs(),
                "param #{pi} element {index}: analytic {analytic}, numeric {numeric}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} gradient elements checked");
    eprintln!("checked {checked} gradient elements, worst relative error {worst:.2e}");
}

//! Output shapes of both presets of both models, and consistency of the LSTM cell's
//! sequence path with single steps and of the last-period path with the full forward.

mod common;

use aoba_predict::burn::module::Module;
use aoba_predict::burn::tensor::{Device, Tensor, TensorData};
use aoba_predict::*;
use common::{max_abs_diff, random_batch};

fn random_inputs(
    device: &Device,
    b: usize,
    p: usize,
    k: usize,
    beams: usize,
    seed: u64,
) -> (Tensor<4>, Tensor<3>) {
    let (x, o, _) = random_batch(beams, b, p, k, seed).to_tensors(device);
    (x, o)
}

#[test]
fn presets_have_the_papers_sizes() {
    let t = OdeLstmConfig::tracking();
    assert_eq!(
        (
            t.extractor.num_beams,
            t.hidden_size,
            t.extractor.feature_size()
        ),
        (11, 64, 64)
    );
    assert_eq!(t.extractor.conv_channels, vec![32, 64]);
    assert_eq!(t.extractor.widths(), vec![4, 2]);
    assert_eq!(
        (t.solver, t.sub_steps, t.dropout),
        (OdeSolver::Euler, 3, 0.3)
    );
    let s = OdeLstmConfig::scanning();
    assert_eq!(
        (
            s.extractor.num_beams,
            s.hidden_size,
            s.extractor.feature_size()
        ),
        (64, 256, 256)
    );
    assert_eq!(s.extractor.conv_channels, vec![64, 256, 256]);
    assert_eq!(s.extractor.widths(), vec![22, 8, 3]);
    assert_eq!(LstmBaselineConfig::tracking().extractor.num_beams, 11);
    assert_eq!(LstmBaselineConfig::scanning().hidden_size, 256);
}

#[test]
fn ode_lstm_shapes_both_presets() {
    let device = cpu_device();
    for (cfg, beams) in [
        (OdeLstmConfig::tracking(), 11),
        (OdeLstmConfig::scanning(), 64),
    ] {
        let model = init_seeded(&cfg, &device, 1);
        let (x, o) = random_inputs(&device, 2, 3, 4, beams, 2);
        let y = model.forward(x.clone(), o);
        assert_eq!(y.dims(), [2, 3, 4, beams]);
        let last = model.forward_last_period(
            x,
            Tensor::from_data(
                TensorData::new(vec![0.1f32, 0.5, 0.9, 0.2, 0.3, 0.4], [2, 3]),
                &device,
            ),
        );
        assert_eq!(last.dims(), [2, 3, beams]);
    }
}

#[test]
fn baseline_shapes_both_presets() {
    let device = cpu_device();
    for (cfg, beams) in [
        (LstmBaselineConfig::tracking(), 11),
        (LstmBaselineConfig::scanning(), 64),
    ] {
        let model = init_seeded(&cfg, &device, 1);
        let (x, o) = random_inputs(&device, 2, 3, 4, beams, 3);
        let per_period = model.forward(x.clone());
        assert_eq!(per_period.dims(), [2, 3, beams]);
        let held = model.forward_queries(x, o);
        assert_eq!(held.dims(), [2, 3, 4, beams]);
        // The one output of a period is held for all its instants.
        let held = held.into_data().try_into_vec::<f32>().unwrap();
        let pp = per_period.into_data().try_into_vec::<f32>().unwrap();
        for bp in 0..6 {
            for k in 0..4 {
                let a = &held[(bp * 4 + k) * beams..(bp * 4 + k + 1) * beams];
                assert_eq!(a, &pp[bp * beams..(bp + 1) * beams]);
            }
        }
    }
}

#[test]
fn lstm_sequence_matches_single_steps() {
    let device = cpu_device();
    let cell = init_seeded_cell(&device);
    let mut rng = SeedRng::new(5);
    let xs: Vec<f32> = (0..3 * 4 * 6).map(|_| rng.normal() as f32).collect();
    let xs = Tensor::<3>::from_data(TensorData::new(xs, [3, 4, 6]), &device);
    let (seq, last) = cell.forward_sequence(xs.clone());
    let mut state = LstmState::zeros(3, 5, &device);
    for t in 0..4 {
        let x_t: Tensor<2> = xs.clone().narrow(1, t, 1).squeeze_dim(1);
        state = cell.forward(x_t, state);
        let seq_t: Tensor<2> = seq.clone().narrow(1, t, 1).squeeze_dim(1);
        let d = max_abs_diff(
            &seq_t.into_data().try_into_vec::<f32>().unwrap(),
            &state
                .hidden
                .clone()
                .into_data()
                .try_into_vec::<f32>()
                .unwrap(),
        );
        assert!(d < 1e-5, "step {t}: {d}");
    }
    let d = max_abs_diff(
        &last.cell.into_data().try_into_vec::<f32>().unwrap(),
        &state.cell.into_data().try_into_vec::<f32>().unwrap(),
    );
    assert!(d < 1e-5);
}

fn init_seeded_cell(device: &Device) -> LstmCell {
    aoba_predict::with_backend_seed(device, 9, || LstmCellConfig::new(6, 5).init(device))
}

#[test]
fn last_period_path_equals_full_forward() {
    let device = cpu_device();
    let model = init_seeded(&OdeLstmConfig::tracking(), &device, 4).valid();
    let (x, o) = random_inputs(&device, 2, 3, 5, 11, 6);
    let full = model.forward(x.clone(), o.clone()); // [2, 3, 5, 11]
    let last_o: Tensor<2> = o.narrow(1, 2, 1).squeeze_dim(1);
    let last = model.forward_last_period(x, last_o); // [2, 5, 11]
    let full_last: Tensor<3> = full.narrow(1, 2, 1).squeeze_dim(1);
    let d = max_abs_diff(
        &full_last.into_data().try_into_vec::<f32>().unwrap(),
        &last.into_data().try_into_vec::<f32>().unwrap(),
    );
    assert!(d < 1e-5, "{d}");
}

#[test]
fn ode_restarts_each_period_from_the_lstm_state() {
    // Changing the offsets of period 0 must not change the logits of period 1.
    let device = cpu_device();
    let model = init_seeded(&OdeLstmConfig::tracking(), &device, 8).valid();
    let (x, _) = random_inputs(&device, 1, 2, 3, 11, 7);
    let o1 = Tensor::<3>::from_data(
        TensorData::new(vec![0.1f32, 0.2, 0.3, 0.4, 0.5, 0.6], [1, 2, 3]),
        &device,
    );
    let o2 = Tensor::<3>::from_data(
        TensorData::new(vec![0.7f32, 0.8, 0.9, 0.4, 0.5, 0.6], [1, 2, 3]),
        &device,
    );
    let y1 = model
        .forward(x.clone(), o1)
        .into_data()
        .try_into_vec::<f32>()
        .unwrap();
    let y2 = model
        .forward(x, o2)
        .into_data()
        .try_into_vec::<f32>()
        .unwrap();
    assert_eq!(y1[33..], y2[33..]); // period 1 identical
    assert!(max_abs_diff(&y1[..33], &y2[..33]) > 1e-4); // period 0 moved with time
}

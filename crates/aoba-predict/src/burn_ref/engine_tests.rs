//! The engine against burn autodiff: loss, every parameter's gradient and the
//! BatchNorm running statistics after one training step, for every preset and solver,
//! on random weights and batches with dropout; and the same numbers on 1 and 2 threads.

use super::rng::with_backend_seed;
use super::NativeTrainable;
use crate::burn_ref::beam_model::{BeamModel, BeamModelConfig};
use crate::burn_ref::loss::query_cross_entropy;
use crate::engine::train::{BatchView, Mode};
use crate::rng::SeedRng;
use crate::spec::{OdeSolver, Pooling};
use crate::{HostBatch, LstmBaselineConfig, OdeLstmConfig};
use burn::module::Module;
use burn::tensor::Device;

/// A model of `cfg` whose initial weights are a function of `seed` (drawn from burn's
/// RNG under its lock, as `init_seeded` draws them).
fn seeded<C: BeamModelConfig>(cfg: &C, device: &Device, seed: u64) -> C::Model {
    with_backend_seed(device, seed, || {
        let m = cfg.init(device);
        m.to_net().expect("reading the weights initialises them");
        m
    })
}

/// Largest `|a - b|` over a tensor, relative to the tensor's largest `|b|`.
fn rel(a: &[f32], b: &[f32]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, &v| m.max(f64::from(v).abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (&x, &y)| m.max(f64::from(x - y).abs()));
    if scale < 1e-6 {
        diff
    } else {
        diff / scale
    }
}

/// One training step of `cfg` (its initial weights moved by N(0, 0.05^2) each, so that
/// the zero-initialised heads take part; 12 samples: two chunks) natively and in burn;
/// loss, every gradient and the running statistics must agree. (With moves of 0.2 the
/// scanning presets saturate and f32 rounding alone parts the two by up to 7e-4.)
fn check<C: BeamModelConfig>(cfg: &C, label: &str) {
    let device = Device::flex().autodiff();
    let model = seeded(cfg, &device, 5).train();
    let mut st = model.to_net().unwrap();
    let mut rng = SeedRng::new(9);
    for v in st.params.data.iter_mut() {
        *v += 0.05 * rng.normal() as f32;
    }
    // The bump's width: at its initial exp(9) and with the unit-variance beam positions
    // of a random batch (real ones lie in [0, 1]), f32 rounding of the centre alone moves
    // burn's and our gradients apart by 1e-4; a wider bump keeps the comparison about
    // the algebra.
    if let Some(b) = st.net.bump {
        let (o, _) = st.params.slots[b.log_kappa];
        st.params.data[o] = 2.0;
    }
    let model = model.with_net(&st);
    let hb = HostBatch::random(model.in_channels(), model.num_beams(), 12, 4, 3, 7);
    let seed = 77;
    let (x, o, y) = hb.to_tensors(&device);
    let logits = with_backend_seed(&device, seed, || model.forward_queries(x, o));
    let loss = query_cross_entropy(logits, y);
    let burn_loss = f64::from(loss.clone().into_scalar::<f32>());
    let want = model.grads_net(&loss.backward()).unwrap();
    let m = st.dropout_mask(seed, &BatchView::of(&hb));
    let out = st.step(&BatchView::of(&hb), Mode::Train(m.as_deref()));
    assert!(
        (out.loss - burn_loss).abs() <= 1e-5 * burn_loss.abs(),
        "{label}: loss {} vs burn {burn_loss}",
        out.loss
    );
    let got = out.grads.clone().unwrap();
    // Gradients that are zero but for rounding (a conv bias under BatchNorm, the bump
    // shift's bias, which cancels) are held to 1e-6 of the largest gradient instead.
    let global = want.iter().fold(0.0f64, |m, &v| m.max(f64::from(v).abs()));
    for (i, _) in st.params.slots.iter().enumerate() {
        let (a, b) = (st.params.of(&got, i), st.params.of(&want, i));
        let r = rel(a, b);
        let diff = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (&x, &y)| m.max(f64::from(x - y).abs()));
        assert!(
            r <= 1e-4 || diff <= 1e-6 * global,
            "{label}: tensor {i} ({} values) gradient off by {r:e}: {a:?} vs {b:?}",
            a.len()
        );
    }
    // Running statistics after the step, as burn's forward left them.
    st.update_running(&out.stats);
    let burn_running = model.to_net().unwrap().running;
    for (j, (a, b)) in st.running.iter().zip(&burn_running).enumerate() {
        assert!(rel(&a.mean, &b.mean) <= 1e-5, "{label}: running mean {j}");
        assert!(rel(&a.var, &b.var) <= 1e-5, "{label}: running var {j}");
    }
    // Evaluation mode: the loss of burn's validation-mode model.
    let valid = model.valid();
    let plain = Device::flex();
    let (x, o, y) = hb.to_tensors(&plain);
    let eval_loss =
        f64::from(query_cross_entropy(valid.forward_queries(x, o), y).into_scalar::<f32>());
    let mut st_eval = valid.to_net().unwrap();
    st_eval.running = burn_running;
    let ev = st_eval.step(&BatchView::of(&hb), Mode::Eval);
    assert!(
        (ev.loss - eval_loss).abs() <= 1e-5 * eval_loss.abs(),
        "{label}: eval loss {} vs burn {eval_loss}",
        ev.loss
    );
}

#[test]
fn ode_lstm_presets_and_solvers_match_burn_autodiff() {
    for solver in [OdeSolver::Euler, OdeSolver::Heun, OdeSolver::Rk4] {
        check(
            &OdeLstmConfig::tracking().with_solver(solver, 2),
            &format!("tracking {solver:?}"),
        );
        check(
            &OdeLstmConfig::tracking_refined().with_solver(solver, 2),
            &format!("tracking refined {solver:?}"),
        );
    }
    check(&OdeLstmConfig::scanning(), "scanning");
    check(&OdeLstmConfig::scanning_refined(), "scanning refined");
    let mut bare = OdeLstmConfig::tracking().with_solver(OdeSolver::Euler, 1);
    bare.extractor.input_norm = false;
    bare.extractor.conv_norm = false;
    bare.extractor.pooling = Pooling::Flatten { features: 16 };
    bare.pilot_skip = true;
    check(&bare, "no norms, flatten, skip, one sub-step");
    check(&OdeLstmConfig::tracking().with_dropout(0.0), "no dropout");
}

#[test]
fn lstm_baseline_presets_match_burn_autodiff() {
    check(&LstmBaselineConfig::tracking(), "lstm tracking");
    check(&LstmBaselineConfig::scanning(), "lstm scanning");
}

#[test]
fn one_and_two_threads_give_the_same_bits() {
    let device = Device::flex().autodiff();
    let model = seeded(&OdeLstmConfig::tracking_refined(), &device, 2).train();
    let st = model.to_net().unwrap();
    let hb = HostBatch::random(5, 11, 29, 5, 4, 3);
    let m = st.dropout_mask(4, &BatchView::of(&hb));
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| st.step(&BatchView::of(&hb), Mode::Train(m.as_deref())))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.loss.to_bits(), b.loss.to_bits());
    assert_eq!(a.grads, b.grads);
    assert_eq!(a.stats, b.stats);
}

#[test]
fn running_statistics_follow_burn_over_many_steps() {
    use burn::grad_clipping::GradientClipping;
    use burn::optim::{AdamConfig, GradientsParams};
    let device = Device::flex().autodiff();
    let cfg = OdeLstmConfig::tracking();
    let mut model = seeded(&cfg, &device, 5).train();
    let mut st = model.to_net().unwrap();
    let settings = crate::engine::train::AdamSettings {
        beta1: 0.9,
        beta2: 0.999,
        eps: 1e-8,
        clip: crate::engine::train::Clip::Norm(1.0),
    };
    let mut adam = crate::engine::train::Adam::new(settings, st.params.data.len());
    let mut optim = AdamConfig::new()
        .with_epsilon(settings.eps)
        .init()
        .with_grad_clipping(GradientClipping::Norm(1.0));
    for step in 0..20u64 {
        let hb = HostBatch::random(2, 11, 16, 3, 3, 100 + step);
        let (x, o, y) = hb.to_tensors(&device);
        let logits = with_backend_seed(&device, step, || model.forward_queries(x, o));
        let loss = query_cross_entropy(logits, y);
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(3e-3, model, grads);
        let m = st.dropout_mask(step, &BatchView::of(&hb));
        let out = st.step(&BatchView::of(&hb), Mode::Train(m.as_deref()));
        st.update_running(&out.stats);
        let mut g = out.grads.unwrap();
        adam.step(&mut st.params, &mut g, 3e-3);
    }
    // A conv bias under BatchNorm gets a gradient of rounding noise only, which Adam
    // scales to full-size steps: the two engines' biases wander apart (BatchNorm makes
    // the training outputs blind to them, so the losses agree). Everything else agrees.
    let burn = model.valid().to_net().unwrap();
    let noise: Vec<usize> = st
        .net
        .convs
        .iter()
        .filter(|c| c.bn.is_some())
        .filter_map(|c| c.b)
        .collect();
    for i in 0..st.params.slots.len() {
        if noise.contains(&i) {
            continue;
        }
        let r = rel(st.params.get(i), burn.params.get(i));
        assert!(r <= 1e-3, "tensor {i} after 20 steps: {r:e}");
    }
    for (j, (a, b)) in st.running.iter().zip(&burn.running).enumerate() {
        assert!(rel(&a.var, &b.var) <= 1e-5, "running var {j}");
    }
}

/// Every configuration the checks above cover, and the presets the crate has.
fn every_ode_lstm() -> Vec<OdeLstmConfig> {
    let mut all = Vec::new();
    for solver in [OdeSolver::Euler, OdeSolver::Heun, OdeSolver::Rk4] {
        all.push(OdeLstmConfig::tracking().with_solver(solver, 2));
        all.push(OdeLstmConfig::tracking_refined().with_solver(solver, 2));
    }
    all.push(OdeLstmConfig::scanning());
    all.push(OdeLstmConfig::scanning_refined());
    let mut bare = OdeLstmConfig::tracking().with_solver(OdeSolver::Euler, 1);
    bare.extractor.input_norm = false;
    bare.extractor.conv_norm = false;
    bare.extractor.pooling = Pooling::Flatten { features: 16 };
    bare.pilot_skip = true;
    all.push(bare);
    all.push(OdeLstmConfig::tracking().with_dropout(0.0));
    all
}

#[test]
fn native_initial_networks_are_burns_bit_for_bit() {
    let device = Device::flex();
    for seed in [0, 7] {
        for cfg in every_ode_lstm() {
            let burn = crate::init_seeded(&cfg, &device, seed).to_net().unwrap();
            assert!(
                crate::engine::train::init_native(&cfg, seed) == burn,
                "{cfg:?}, seed {seed}"
            );
        }
        for cfg in [
            LstmBaselineConfig::tracking(),
            LstmBaselineConfig::scanning(),
        ] {
            let burn = crate::init_seeded(&cfg, &device, seed).to_net().unwrap();
            assert!(
                crate::engine::train::init_native(&cfg, seed) == burn,
                "{cfg:?}, seed {seed}"
            );
        }
    }
}

#[test]
fn native_dropout_seeds_are_burns() {
    let device = Device::flex().autodiff();
    for seed in [0, 1, 99, u64::MAX] {
        let burn = with_backend_seed(&device, seed, || {
            crate::burn_ref::dropout::mask_seed(&device)
        });
        assert_eq!(
            crate::engine::train::dropout_seed(seed),
            burn,
            "seed {seed}"
        );
    }
}

/// A model of `cfg` with every weight and running statistic moved off its initial
/// value, as burn holds it and as the native engine does.
fn trained_looking<C: BeamModelConfig + crate::engine::train::NetConfig>(
    cfg: &C,
) -> (C::Model, crate::engine::train::NetState) {
    let model = crate::init_seeded(cfg, &Device::flex(), 3);
    let mut st = model.to_net().unwrap();
    let mut rng = SeedRng::new(4);
    for v in st.params.data.iter_mut() {
        *v += 0.1 * rng.normal() as f32;
    }
    for r in st.running.iter_mut() {
        for v in r.mean.iter_mut().chain(r.var.iter_mut()) {
            *v += rng.next_f32();
        }
    }
    (model.with_net(&st), st)
}

fn burnpack_round_trip<C: BeamModelConfig + crate::engine::train::NetConfig>(cfg: &C, label: &str) {
    use crate::burn_ref::files::{model_from_bytes, model_to_bytes};
    let (model, st) = trained_looking(cfg);
    let theirs = model_to_bytes(&model).unwrap();
    let mut read = crate::engine::train::init_native(cfg, 99);
    read.load_burnpack(theirs.clone()).unwrap();
    assert!(read == st, "{label}: the native reader of burn's file");
    let ours = st.to_burnpack().unwrap();
    assert_eq!(ours.len(), theirs.len(), "{label}: the same layout");
    // The same bytes as burn's own writer of the same tensors and ids.
    let tensors = st
        .burnpack_tensors()
        .into_iter()
        .map(|(name, shape, values, id)| {
            let bytes = burn_pack::Bytes::from_elems(values);
            burn_pack::Tensor::new(name, burn_pack::DType::F32, shape, Some(id), bytes)
        })
        .collect();
    let burn_pack_bytes = burn_pack::Writer::new(tensors)
        .into_bytes()
        .unwrap()
        .to_vec();
    assert!(ours == burn_pack_bytes, "{label}: burn-pack's bytes");
    let back = model_from_bytes(cfg.init(&Device::flex()), ours).unwrap();
    assert!(
        back.to_net().unwrap() == st,
        "{label}: burn's reader of ours"
    );
}

#[test]
fn burnpack_files_pass_between_burn_and_the_native_engine() {
    for cfg in every_ode_lstm() {
        burnpack_round_trip(&cfg, &format!("{cfg:?}"));
    }
    burnpack_round_trip(&LstmBaselineConfig::tracking(), "lstm tracking");
    burnpack_round_trip(&LstmBaselineConfig::scanning(), "lstm scanning");
}

#[test]
fn a_burnpack_file_of_another_network_or_with_nan_is_refused_by_name() {
    let load = |into: &OdeLstmConfig, bytes: Vec<u8>| {
        let mut st = crate::engine::train::init_native(into, 1);
        let before = st.clone();
        let e = st.load_burnpack(bytes).unwrap_err().to_string();
        assert!(st == before, "unchanged on error");
        e
    };
    let plain = OdeLstmConfig::tracking();
    let mut skip = plain.clone();
    skip.pilot_skip = true;
    let mut wide = plain.clone();
    wide.ode_hidden_size = 32;
    let of = |c: &OdeLstmConfig| {
        crate::engine::train::init_native(c, 2)
            .to_burnpack()
            .unwrap()
    };
    let e = load(&plain, of(&skip));
    assert!(e.contains("`skip.bias` is not part"), "{e}");
    let e = load(&skip, of(&plain));
    assert!(e.contains("`skip.weight` is missing"), "{e}");
    let e = load(&wide, of(&plain));
    assert!(
        e.contains("`ode.inner.weight` has shape [64, 64], the configuration needs [64, 32]"),
        "{e}"
    );
    let mut st = crate::engine::train::init_native(&plain, 2);
    let slot = st.net.head.w;
    st.params.get_mut(slot)[5] = f32::NAN;
    let e = load(&plain, st.to_burnpack().unwrap());
    assert!(e.contains("`head.weight` holds NaN at element 5"), "{e}");
    let e = load(&plain, b"not a model".to_vec());
    assert!(e.contains("not a burnpack file"), "{e}");
    let mut cut = of(&plain);
    cut.truncate(cut.len() - 8);
    let e = load(&plain, cut);
    assert!(e.contains("of the data section are not its"), "{e}");
    let mut other = of(&plain);
    other[4] = 2;
    let e = load(&plain, other);
    assert!(e.contains("container version 2"), "{e}");
}

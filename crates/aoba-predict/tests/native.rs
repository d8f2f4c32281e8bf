//! The native engine computes the same function as the burn model: same probabilities (to
//! float rounding) and the same beams, for both models, every solver, trained BatchNorm
//! statistics, on every instruction-set path this CPU has; and it rejects bad requests
//! like burn's.

mod common;

use aoba_predict::burn::tensor::Tensor;
use aoba_predict::*;
use common::random_batch;

/// A model after one short epoch on random data, so that the BatchNorm running statistics
/// and the weights are not their initial values.
fn trained<C: Trainable>(cfg: &C, beams: usize, seed: u64) -> C::Model {
    let c = channels_of(cfg);
    let hb = HostBatch::random(c, beams, 48, 4, 3, seed);
    let mut src =
        InMemorySource::new(hb.pilots, hb.pilots_shape, hb.offsets, hb.labels, 3, 16).unwrap();
    let tc = TrainConfig {
        epochs: 1,
        lr: 1e-2,
        seed,
        ..TrainConfig::default()
    };
    let mut t = Trainer::<C>::new(cfg, tc);
    t.fit(&mut src, None, &mut ()).unwrap();
    t.into_network().to_burn(&cpu_device())
}

/// Input channels of a configuration (read back from its serialised extractor).
fn channels_of<C: BeamModelConfig>(cfg: &C) -> usize {
    let v = serde_json::to_value(cfg).unwrap();
    v["extractor"]["in_channels"].as_u64().unwrap() as usize
}

/// Random pilots `[channels, P, beams]` shaped like real inputs: with the physics
/// encoding (5 channels) the position channel is the beam index over `beams - 1`,
/// the peak a value in [0, 1] per pilot and the drift a small one.
fn user_pilots(c: usize, beams: usize, pilots: usize, seed: u64) -> Vec<f32> {
    let mut x = HostBatch::random(c, beams, 1, pilots, 1, seed).pilots;
    if c == 5 {
        for p in 0..pilots {
            let row = |ch: usize| (ch * pilots + p) * beams..(ch * pilots + p + 1) * beams;
            let peak = x[row(3).start].abs().min(3.0) / 3.0;
            let drift = 0.1 * x[row(4).start];
            for (w, v) in x[row(2)].iter_mut().enumerate() {
                *v = w as f32 / (beams - 1) as f32;
            }
            x[row(3)].fill(peak);
            x[row(4)].fill(drift);
        }
    }
    x
}

fn check<C: Trainable>(cfg: &C, beams: usize, seed: u64)
where
    C::Model: ToNative,
{
    let c = channels_of(cfg);
    let device = cpu_device();
    let model = trained(cfg, beams, seed);
    let native = model.native().unwrap();
    let burn = SingleUserPredictor::new(model, &device);
    let offsets: Vec<f32> = (1..=99).map(|i| i as f32 / 100.0).collect();
    let mut engines = vec![("portable", native.clone().portable())];
    for (name, simd) in [("avx2", Simd::Avx2), ("avx512", Simd::Avx512)] {
        let mut n = native.clone();
        if n.set_simd(simd) {
            engines.push((name, n));
        }
    }
    for (engine, native) in engines {
        for (user, pilots) in [3, 6, 10].into_iter().enumerate() {
            let x = user_pilots(c, beams, pilots, seed * 10 + user as u64);
            let a = burn.predict(&x, pilots, &offsets).unwrap();
            let b = native.predict(&x, pilots, &offsets).unwrap();
            let mut worst = 0.0f32;
            for (ra, rb) in a.probabilities.iter().zip(&b.probabilities) {
                for (pa, pb) in ra.iter().zip(rb) {
                    worst = worst.max((pa - pb).abs());
                }
            }
            assert!(
                worst < 2e-5,
                "{cfg:?} ({engine}, {pilots} pilots): worst probability difference {worst}"
            );
            // Beams agree wherever the top two burn probabilities are not within rounding.
            for (q, row) in a.probabilities.iter().enumerate() {
                let mut s = row.clone();
                s.sort_by(|x, y| y.total_cmp(x));
                if s[0] - s[1] > 1e-4 {
                    assert_eq!(a.beams[q], b.beams[q], "instant {q}");
                }
            }
        }
    }
}

#[test]
fn native_matches_burn_for_the_presets() {
    check(&OdeLstmConfig::tracking(), 11, 1);
    check(&OdeLstmConfig::scanning(), 64, 2);
    check(&LstmBaselineConfig::tracking(), 11, 3);
    check(&LstmBaselineConfig::scanning(), 64, 4);
}

#[test]
fn native_matches_burn_for_the_refined_presets_and_each_refinement() {
    check(&OdeLstmConfig::tracking_refined(), 11, 5);
    check(&OdeLstmConfig::scanning_refined(), 64, 6);
    // Each change alone: the position-keeping extractor, the skip.
    let mut keep = OdeLstmConfig::tracking();
    keep.extractor = OdeLstmConfig::tracking_refined().extractor;
    keep.extractor.in_channels = 2;
    check(&keep, 11, 7);
    let skip = OdeLstmConfig {
        pilot_skip: true,
        ..OdeLstmConfig::tracking()
    };
    check(&skip, 11, 8);
    // The bump head alone on the authors' extractor (physics input, 5 channels).
    let mut bump = OdeLstmConfig {
        bump_head: true,
        ..OdeLstmConfig::tracking()
    };
    bump.extractor.in_channels = 5;
    check(&bump, 11, 9);
}

/// Anchored, the learned logits vanish at the pilot instant: however training moved
/// the head and the skip, the beam at offset 0 is the probed beam nearest the measured
/// peak (the prior's centre), while unanchored the trained head can move it.
#[test]
fn anchored_models_start_each_period_at_the_measured_peak() {
    let cfg = OdeLstmConfig::tracking_refined();
    assert!(cfg.anchored);
    let model = trained(&cfg, 11, 21);
    let tau0 = model
        .anchor
        .as_ref()
        .unwrap()
        .val()
        .into_data()
        .try_to_vec::<f32>()
        .unwrap()[0]
        .exp();
    assert!(tau0.is_finite() && tau0 > 0.0, "{tau0}");
    let native = model.native().unwrap();
    for user in 0..8u64 {
        let pilots = 4;
        let x = user_pilots(5, 11, pilots, 500 + user);
        let last = pilots - 1;
        let peak = x[(3 * pilots + last) * 11];
        let pos = &x[(2 * pilots + last) * 11..][..11];
        let nearest = (0..11)
            .min_by(|&a, &b| (pos[a] - peak).abs().total_cmp(&(pos[b] - peak).abs()))
            .unwrap();
        let p = native.predict(&x, pilots, &[0.0, 0.5]).unwrap();
        assert_eq!(
            p.beams[0], nearest,
            "user {user}: peak {peak}, positions {pos:?}"
        );
        // Exactly the prior at the pilot: the softmax of the (trained) bump alone.
        let b = model.bump.as_ref().unwrap();
        let scalar = |t: Tensor<1>| t.into_data().try_to_vec::<f32>().unwrap()[0];
        let kappa = scalar(b.log_kappa.val()).exp();
        let alpha = scalar(b.log_alpha.val()).exp();
        let logits: Vec<f32> = pos
            .iter()
            .map(|&q| -alpha * (1.0 + kappa * (q - peak) * (q - peak)).ln())
            .collect();
        let top = logits.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
        let z: f32 = logits.iter().map(|l| (l - top).exp()).sum();
        for (a, l) in p.probabilities[0].iter().zip(&logits) {
            let want = (l - top).exp() / z;
            assert!((a - want).abs() < 1e-5, "{:?}", p.probabilities[0]);
        }
    }
}

#[test]
fn native_matches_burn_for_every_solver_and_without_norms() {
    for (i, solver) in [OdeSolver::Euler, OdeSolver::Heun, OdeSolver::Rk4]
        .into_iter()
        .enumerate()
    {
        let cfg = OdeLstmConfig::new(ExtractorConfig::with_channels(11, vec![8, 16]), 16)
            .with_solver(solver, 1 + i);
        check(&cfg, 11, 10 + i as u64);
    }
    let mut ex = ExtractorConfig::with_channels(11, vec![8]);
    ex.input_norm = false;
    ex.conv_norm = false;
    check(&OdeLstmConfig::new(ex, 12), 11, 20);
}

#[test]
fn native_rejects_bad_requests() {
    let device = cpu_device();
    let native = init_seeded(&OdeLstmConfig::tracking(), &device, 1)
        .native()
        .unwrap();
    let x = random_batch(11, 1, 3, 1, 1);
    assert!(native.predict(&x.pilots, 3, &[0.5]).is_ok());
    assert!(native.predict(&x.pilots[1..], 3, &[0.5]).is_err());
    assert!(native.predict(&x.pilots, 3, &[]).is_err());
    assert!(native.predict(&x.pilots, 0, &[0.5]).is_err());
    assert!(native.predict(&x.pilots, 3, &[f32::NAN]).is_err());
    let mut bad = x.pilots.clone();
    bad[5] = f32::INFINITY;
    let err = native.predict(&bad, 3, &[0.5]).unwrap_err();
    assert!(err.to_string().contains("value 5"), "{err}");
}

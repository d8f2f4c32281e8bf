//! The native engine's batched inference (`UserPredictor::predict_batch`) gives each
//! user exactly what `NativeModel::predict` gives it alone, to the bit (probabilities
//! and beams), whoever shares the batch: for every preset, both models, every solver,
//! tracking and scanning sizes, on every instruction-set path this CPU has; and a
//! request that cannot be answered gets its own error while the others answer.

use aoba_predict::*;

/// Random pilots `[channels, P, beams]` shaped like real inputs (as in `tests/native.rs`):
/// with the physics encoding (5 channels) the position channel is the beam index over
/// `beams - 1`, the peak a value in [0, 1] per pilot and the drift a small one.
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

/// One request's data: window, pilots, offsets, the view's beams.
struct Owned {
    pilots: Vec<f32>,
    num_pilots: usize,
    offsets: Vec<f32>,
    view: Vec<usize>,
}

impl Owned {
    fn request(&self) -> WindowRequest<'_> {
        WindowRequest {
            pilots: &self.pilots,
            num_pilots: self.num_pilots,
            offsets: &self.offsets,
            view_beams: &self.view,
        }
    }
}

/// A mix of requests: groups sharing (pilots, offsets) of more users than a SIMD group
/// (8) and fewer, other offsets for the same pilots, other pilots for the same offsets,
/// a repeated window, offsets that differ only in the sign of a zero, one request
/// with a NaN pilot, one with no offset and one of a wrong length.
fn requests(c: usize, beams: usize, queries: usize, seed: u64) -> Vec<Owned> {
    let even: Vec<f32> = (1..=queries).map(|i| i as f32 / queries as f32).collect();
    let uneven: Vec<f32> = (1..=queries)
        .map(|i| (i as f32 / queries as f32).powf(1.5))
        .collect();
    let mut zero = even.clone();
    zero[0] = 0.0;
    let mut minus_zero = zero.clone();
    minus_zero[0] = -0.0;
    let mut out = Vec::new();
    let mut push = |num_pilots: usize, offsets: &[f32], s: u64| {
        out.push(Owned {
            pilots: user_pilots(c, beams, num_pilots, seed * 1000 + s),
            num_pilots,
            offsets: offsets.to_vec(),
            view: (0..num_pilots * beams).collect(),
        });
    };
    for s in 0..11 {
        push(3, &even, s);
        if s % 3 == 0 {
            push(3, &uneven, 100 + s);
            push(5, &even, 200 + s);
        }
    }
    push(1, &even, 300);
    push(4, &zero, 301);
    push(4, &minus_zero, 302);
    push(4, &zero, 303);
    // A repeat of the first window.
    let first = &out[0];
    let again = Owned {
        pilots: first.pilots.clone(),
        num_pilots: first.num_pilots,
        offsets: first.offsets.clone(),
        view: first.view.clone(),
    };
    out.insert(7, again);
    // Invalid: a NaN pilot, no offset, a window one value short.
    let mut nan = user_pilots(c, beams, 3, seed * 1000 + 400);
    nan[beams + 2] = f32::NAN;
    out.insert(
        4,
        Owned {
            pilots: nan,
            num_pilots: 3,
            offsets: even.clone(),
            view: (0..3 * beams).collect(),
        },
    );
    out.push(Owned {
        pilots: user_pilots(c, beams, 3, seed * 1000 + 401),
        num_pilots: 3,
        offsets: Vec::new(),
        view: (0..3 * beams).collect(),
    });
    let mut short = user_pilots(c, beams, 3, seed * 1000 + 402);
    short.pop();
    out.insert(
        9,
        Owned {
            pilots: short,
            num_pilots: 3,
            offsets: even,
            view: (0..3 * beams).collect(),
        },
    );
    out
}

/// `predict_batch` of the mix equals `predict` of each request alone, bit for bit, on
/// every instruction set of this CPU; returns how many requests were answered.
fn check(native: &NativeModel, what: &str, queries: usize, seed: u64) -> usize {
    let c = native.in_channels();
    let beams = native.num_beams();
    let owned = requests(c, beams, queries, seed);
    let reqs: Vec<WindowRequest<'_>> = owned.iter().map(Owned::request).collect();
    let mut answered = 0;
    for simd in [Simd::Portable, Simd::Avx2, Simd::Avx512] {
        let mut model = native.clone();
        if !model.set_simd(simd) {
            continue;
        }
        let batch = model.predict_batch(&reqs);
        // Through the trait object too, as the protocol holds it.
        let boxed: Box<dyn UserPredictor> = Box::new(model.clone());
        let through_box = boxed.predict_batch(&reqs);
        assert_eq!(batch.len(), reqs.len());
        answered = 0;
        for (i, (r, got)) in reqs.iter().zip(&batch).enumerate() {
            let alone = model.predict(r.pilots, r.num_pilots, r.offsets);
            let at = format!("{what}, {simd:?}, request {i} ({} pilots)", r.num_pilots);
            match (&alone, got) {
                (Ok(a), Ok(b)) => {
                    answered += 1;
                    assert_eq!(a.offsets, b.offsets, "{at}");
                    assert_eq!(a.beams, b.beams, "{at}: beams");
                    assert_eq!(a.probabilities.len(), b.probabilities.len(), "{at}");
                    for (q, (ra, rb)) in a.probabilities.iter().zip(&b.probabilities).enumerate() {
                        let bits = |r: &[f32]| r.iter().map(|p| p.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(ra), bits(rb), "{at}, query {q}: {ra:?} vs {rb:?}");
                    }
                }
                // By their messages (a NaN pilot's error holds a NaN).
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{at}"),
                _ => panic!("{at}: alone {alone:?}, in the batch {got:?}"),
            }
            assert_eq!(
                format!("{got:?}"),
                format!("{:?}", through_box[i]),
                "{at}: through Box<dyn UserPredictor>"
            );
        }
        // The invalid requests get their own errors.
        assert!(
            matches!(batch[4], Err(PredictError::NonFinitePilot { index, .. }) if index == beams + 2),
            "{what}: {:?}",
            batch[4]
        );
        assert!(
            matches!(batch[9], Err(PredictError::WindowLength { .. })),
            "{what}: {:?}",
            batch[9]
        );
        assert!(
            matches!(batch.last(), Some(Err(PredictError::Empty))),
            "{what}"
        );
        assert_eq!(
            answered,
            reqs.len() - 3,
            "{what}: every valid request answered"
        );
    }
    answered
}

fn native<C: NetConfig>(cfg: &C, seed: u64) -> NativeModel {
    Network::init(cfg, seed).unwrap().native().unwrap()
}

#[test]
fn batched_predictions_are_each_users_own_for_the_tracking_presets() {
    check(
        &native(&OdeLstmConfig::tracking(), 1),
        "ODE tracking",
        99,
        1,
    );
    check(
        &native(&LstmBaselineConfig::tracking(), 2),
        "LSTM tracking",
        99,
        2,
    );
    check(
        &native(&OdeLstmConfig::tracking_refined(), 3),
        "ODE tracking refined",
        99,
        3,
    );
}

#[test]
fn batched_predictions_are_each_users_own_for_the_scanning_presets() {
    // Fewer instants than an evaluation's 99: the arithmetic per instant is the same.
    check(&native(&OdeLstmConfig::scanning(), 4), "ODE scanning", 7, 4);
    check(
        &native(&LstmBaselineConfig::scanning(), 5),
        "LSTM scanning",
        7,
        5,
    );
    check(
        &native(&OdeLstmConfig::scanning_refined(), 6),
        "ODE scanning refined",
        7,
        6,
    );
}

#[test]
fn batched_predictions_are_each_users_own_for_every_solver_and_without_norms() {
    for (i, solver) in [OdeSolver::Euler, OdeSolver::Heun, OdeSolver::Rk4]
        .into_iter()
        .enumerate()
    {
        let cfg = OdeLstmConfig::new(ExtractorConfig::with_channels(11, vec![8, 16]), 16)
            .with_solver(solver, 1 + i);
        check(
            &native(&cfg, 10 + i as u64),
            &format!("{solver:?}"),
            30,
            10 + i as u64,
        );
    }
    let mut ex = ExtractorConfig::with_channels(11, vec![8]);
    ex.input_norm = false;
    ex.conv_norm = false;
    check(&native(&OdeLstmConfig::new(ex, 12), 20), "no norms", 30, 20);
    // The skip and the bump head alone, on the 5-channel physics input.
    let mut bump = OdeLstmConfig {
        bump_head: true,
        pilot_skip: true,
        ..OdeLstmConfig::tracking()
    };
    bump.extractor.in_channels = 5;
    check(&native(&bump, 21), "bump and skip", 30, 21);
}

/// A window whose values overflow the network gives that user `NonFiniteOutput`, in
/// the batch as alone, and the users beside it in its group still answer.
#[test]
fn a_non_finite_output_is_that_users_error_only() {
    let model = native(&OdeLstmConfig::tracking(), 30);
    let offsets = [0.25f32, 0.5, 1.0];
    let windows: Vec<Vec<f32>> = (0..5).map(|s| user_pilots(2, 11, 3, 3000 + s)).collect();
    let mut huge = windows[2].clone();
    huge.iter_mut().for_each(|v| *v = f32::MAX * v.signum());
    let view: Vec<usize> = (0..33).collect();
    let mut reqs: Vec<WindowRequest<'_>> = windows
        .iter()
        .map(|w| WindowRequest {
            pilots: w,
            num_pilots: 3,
            offsets: &offsets,
            view_beams: &view,
        })
        .collect();
    reqs[2].pilots = &huge;
    assert_eq!(
        model.predict(&huge, 3, &offsets),
        Err(PredictError::NonFiniteOutput)
    );
    let batch = model.predict_batch(&reqs);
    for (i, (r, got)) in reqs.iter().zip(&batch).enumerate() {
        if i == 2 {
            assert_eq!(got, &Err(PredictError::NonFiniteOutput));
        } else {
            assert_eq!(got, &model.predict(r.pilots, 3, &offsets), "user {i}");
            assert!(got.is_ok(), "user {i}: {got:?}");
        }
    }
    assert!(model.predict_batch(&[]).is_empty());
}

/// A quick look, not a test: users per second of the scanning-refined preset, one by
/// one against batches of 64 (`cargo test --release -p aoba-predict --test native_batch
/// -- --ignored --nocapture` on a quiet machine). Asserts only that the answers agree.
#[test]
#[ignore]
fn users_per_second_alone_and_in_batches() {
    let model = native(&OdeLstmConfig::scanning_refined(), 40);
    let offsets: Vec<f32> = (1..=99).map(|i| i as f32 / 100.0).collect();
    let windows: Vec<Vec<f32>> = (0..128).map(|s| user_pilots(5, 64, 3, 4000 + s)).collect();
    let view: Vec<usize> = (0..3 * 64).collect();
    let reqs: Vec<WindowRequest<'_>> = windows
        .iter()
        .map(|w| WindowRequest {
            pilots: w,
            num_pilots: 3,
            offsets: &offsets,
            view_beams: &view,
        })
        .collect();
    let start = std::time::Instant::now();
    let alone: Vec<_> = reqs
        .iter()
        .map(|r| model.predict(r.pilots, 3, &offsets))
        .collect();
    let t1 = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let batch = model.predict_batch(&reqs);
    let t64 = start.elapsed().as_secs_f64();
    println!(
        "{:?}: {:.0} users/s alone, {:.0} users/s in batches of 64",
        model.simd(),
        reqs.len() as f64 / t1,
        reqs.len() as f64 / t64
    );
    assert_eq!(alone, batch);
}

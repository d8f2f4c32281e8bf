//! The native training engine through `Trainer`: the same loss curve as burn over 50
//! steps from the same weights and batches, resume after a kill, a checkpoint that
//! resumes only on its own engine, and a natively trained model that saves, loads and
//! predicts as a burn model.

mod common;

use aoba_predict::*;
use common::{small_lstm, small_ode, synthetic, FailAt};

fn config(epochs: usize, engine: TrainEngine) -> TrainConfig {
    TrainConfig {
        epochs,
        lr: 3e-3,
        seed: 4,
        engine,
        ..TrainConfig::default()
    }
}

/// The loss of every batch of a run.
struct BatchLosses(Vec<f64>);

impl TrainObserver for BatchLosses {
    fn on_batch(&mut self, p: &BatchProgress) {
        self.0.push(p.batch_loss);
    }
}

#[cfg(feature = "burn")]
fn curve<C: Trainable>(cfg: &C, engine: TrainEngine) -> (Vec<f64>, Vec<EpochStats>) {
    let data = synthetic(160, 2, 4, 1);
    let val = synthetic(48, 2, 4, 2);
    let mut t = Trainer::<C>::new(cfg, config(5, engine));
    let mut seen = BatchLosses(Vec::new());
    t.fit(&mut data.source(16), Some(&mut val.source(48)), &mut seen)
        .unwrap();
    (seen.0, t.history().to_vec())
}

#[cfg(feature = "burn")]
fn same_curves<C: Trainable>(cfg: &C, label: &str) {
    let (burn, hb) = curve(cfg, TrainEngine::Burn);
    let (native, hn) = curve(cfg, TrainEngine::Native);
    assert_eq!(burn.len(), 50, "{label}: 50 steps");
    assert_eq!(native.len(), 50);
    for (i, (a, b)) in native.iter().zip(&burn).enumerate() {
        assert!(
            (a - b).abs() <= 1e-3 * b.abs(),
            "{label}: step {i}: native loss {a} vs burn {b}"
        );
    }
    for (a, b) in hn.iter().zip(&hb) {
        // Validation runs on the running statistics, and those follow the conv biases
        // under BatchNorm, whose gradients are rounding noise that Adam scales to full
        // steps, so the engines' biases wander apart while the training losses agree
        // (see `running_statistics_follow_burn_over_many_steps`): within 5e-3.
        let (va, vb) = (a.valid.unwrap().loss, b.valid.unwrap().loss);
        assert!(
            (va - vb).abs() <= 5e-3 * vb,
            "{label}: validation loss {va} vs {vb}"
        );
    }
    // The curve is a curve: training lowered the loss.
    assert!(
        native[49] < 0.8 * native[0],
        "{label}: {} -> {}",
        native[0],
        native[49]
    );
}

#[cfg(feature = "burn")]
#[test]
fn native_and_burn_give_the_same_loss_curve_over_50_steps() {
    same_curves(&small_ode(), "ode-lstm");
    same_curves(&small_lstm(), "one-step lstm");
}

#[test]
fn native_resume_after_a_kill_reproduces_the_uninterrupted_run() {
    let data = synthetic(96, 2, 3, 5);
    let val = synthetic(32, 2, 3, 6);
    let dir = std::env::temp_dir().join(format!("aoba-native-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (ck_a, ck_b) = (dir.join("a.ckpt"), dir.join("b.ckpt"));
    let cfg = config(4, TrainEngine::Native);
    let mut a = Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), cfg.clone(), &ck_a).unwrap();
    a.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
        .unwrap();
    let mut b = Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), cfg.clone(), &ck_b).unwrap();
    let err = b
        .fit(
            &mut FailAt::new(data.source(16), 2, 3),
            Some(&mut val.source(32)),
            &mut (),
        )
        .unwrap_err();
    assert!(matches!(err, TrainError::Source { epoch: 2, .. }), "{err}");
    drop(b);
    let mut b = Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), cfg.clone(), &ck_b).unwrap();
    assert_eq!(b.state().epochs_done, 2);
    b.fit(&mut data.source(16), Some(&mut val.source(32)), &mut ())
        .unwrap();
    let losses = |t: &Trainer<OdeLstmConfig>| -> Vec<(f64, f64)> {
        t.history()
            .iter()
            .map(|e| (e.train.loss, e.valid.unwrap().loss))
            .collect()
    };
    assert_eq!(losses(&a), losses(&b));
    // The same weights: the same predictions, bit for bit.
    let pilots: Vec<f32> = (0..2 * 3 * 11)
        .map(|i| ((i * 37) % 17) as f32 / 17.0)
        .collect();
    let predict = |t: Trainer<OdeLstmConfig>| {
        t.into_network()
            .native()
            .unwrap()
            .predict(&pilots, 3, &[0.2, 0.6])
            .unwrap()
            .probabilities
    };
    assert_eq!(predict(a), predict(b));

    // An unfinished native checkpoint does not resume on burn, naming the engine ...
    let ck_c = dir.join("c.ckpt");
    let mut c = Trainer::<OdeLstmConfig>::resume_or_new(
        &small_ode(),
        config(1, TrainEngine::Native),
        &ck_c,
    )
    .unwrap();
    c.fit(&mut data.source(16), None, &mut ()).unwrap();
    let err =
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), config(2, TrainEngine::Burn), &ck_c)
            .err()
            .expect("engine mismatch");
    let msg = err.to_string();
    assert!(msg.contains("engine") && msg.contains("native"), "{msg}");
    assert!(
        msg.contains("`--engine native`"),
        "the hint names the stored engine: {msg}"
    );
    // ... but a finished one is reused by either engine.
    let done =
        Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), config(1, TrainEngine::Burn), &ck_c)
            .unwrap();
    assert!(done.finished());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(feature = "burn")]
#[test]
fn a_natively_trained_model_saves_loads_and_predicts_as_burn() {
    let data = synthetic(64, 2, 3, 8);
    let device = cpu_device();
    let cfg = OdeLstmConfig::tracking_refined();
    let mut t = Trainer::<OdeLstmConfig>::new(&cfg, config(2, TrainEngine::Native));
    let mut src = data.source_channels(16, 5);
    t.fit(&mut src, None, &mut ()).unwrap();
    let net = t.into_network();
    let dir = std::env::temp_dir().join(format!("aoba-native-model-{}", std::process::id()));
    save_network(&net, &dir).unwrap();
    // burn reads the native folder ...
    let back: OdeLstm = load_model(&dir, &cfg, &device).unwrap();
    assert!(
        Network::from_burn(&back).unwrap() == net,
        "the same weights in burn"
    );
    let pilots: Vec<f32> = (0..5 * 3 * 11)
        .map(|i| ((i * 37) % 17) as f32 / 17.0)
        .collect();
    let offsets = [0.1f32, 0.5, 0.9];
    let a = SingleUserPredictor::new(back.clone(), &device)
        .predict(&pilots, 3, &offsets)
        .unwrap();
    let b = net.native().unwrap().predict(&pilots, 3, &offsets).unwrap();
    for (x, y) in a
        .probabilities
        .iter()
        .flatten()
        .zip(b.probabilities.iter().flatten())
    {
        assert!((x - y).abs() < 2e-5, "{x} vs {y}");
    }
    // ... and the native reader reads burn's.
    save_model(&back, &dir).unwrap();
    assert!(
        load_network(&dir, &cfg).unwrap() == net,
        "burn's folder read natively"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_batch_of_other_channels_is_an_error_not_a_misread() {
    let data = synthetic(32, 2, 3, 9);
    let mut t = Trainer::<OdeLstmConfig>::new(
        &OdeLstmConfig::tracking_refined(),
        config(1, TrainEngine::Native),
    );
    let err = t.fit(&mut data.source(16), None, &mut ()).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, TrainError::BadBatch { batch: 0, .. })
            && msg.contains("2 channels x 11 beams for a model of 5 channels x 11 beams"),
        "{msg}"
    );
    assert_eq!(t.state().epochs_done, 0);
}

#[test]
fn the_same_seed_gives_the_same_weights_on_1_and_2_threads() {
    let data = synthetic(80, 2, 3, 12);
    let pilots: Vec<f32> = (0..2 * 3 * 11)
        .map(|i| ((i * 29) % 13) as f32 / 13.0)
        .collect();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut t =
                    Trainer::<OdeLstmConfig>::new(&small_ode(), config(3, TrainEngine::Native));
                t.fit(&mut data.source(24), None, &mut ()).unwrap();
                let losses: Vec<f64> = t.history().iter().map(|e| e.train.loss).collect();
                let p = t
                    .into_network()
                    .native()
                    .unwrap()
                    .predict(&pilots, 3, &[0.3, 0.8])
                    .unwrap()
                    .probabilities;
                (losses, p)
            })
    };
    assert_eq!(run(1), run(2));
}

//! `TrainPrecision::Bf16` against FP32 on a small model: the same seed, data and
//! schedule, the validation accuracies close, the BF16 losses finite and falling; the
//! option refused where the engine or the CPU cannot honour it; the precision recorded
//! in the checkpoint; the same bits on 1 and 2 threads.

mod common;

use aoba_predict::*;
use common::{small_ode, synthetic};

fn config(precision: TrainPrecision) -> TrainConfig {
    TrainConfig {
        epochs: 6,
        lr: 3e-3,
        seed: 9,
        engine: TrainEngine::Native,
        precision,
        ..TrainConfig::default()
    }
}

/// Whether this CPU has AVX512_BF16 (else the option is refused, never emulated).
fn bf16_cpu() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512bf16")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Per epoch: training loss, validation accuracy.
fn run(precision: TrainPrecision) -> Vec<(f64, f64)> {
    let data = synthetic(320, 3, 4, 21);
    let val = synthetic(200, 3, 4, 22);
    let mut t = Trainer::<OdeLstmConfig>::new(&small_ode(), config(precision));
    t.fit(&mut data.source(16), Some(&mut val.source(50)), &mut ())
        .unwrap();
    t.history()
        .iter()
        .map(|e| (e.train.loss, e.valid.as_ref().expect("validation").accuracy))
        .collect()
}

/// Validation: 200 samples x 3 periods x 4 instants = 2400 queries. Two models of equal
/// quality scored on the same 2400 queries differ by sampling noise alone with a standard
/// deviation of at most sqrt(2 * 0.25 / 2400) = 0.0144 (independent errors, the worst
/// case p = 0.5); 0.04 is under 3 of them, so an FP32-quality BF16 run passes, and a
/// BF16 product that broke training (a chance-level 0.1 or a stalled model far below
/// FP32's accuracy) fails.
const ACCURACY_BOUND: f64 = 0.04;

#[test]
fn bf16_training_reaches_the_fp32_validation_accuracy() {
    if !bf16_cpu() {
        let data = synthetic(16, 3, 4, 21);
        let mut t = Trainer::<OdeLstmConfig>::new(&small_ode(), config(TrainPrecision::Bf16));
        let err = t.fit(&mut data.source(16), None, &mut ()).unwrap_err();
        assert!(err.to_string().contains("AVX512_BF16"), "{err}");
        return;
    }
    let fp32 = run(TrainPrecision::Fp32);
    let bf16 = run(TrainPrecision::Bf16);
    eprintln!("fp32 (loss, val acc) per epoch: {fp32:?}");
    eprintln!("bf16 (loss, val acc) per epoch: {bf16:?}");
    assert!(bf16.iter().all(|(l, a)| l.is_finite() && a.is_finite()));
    let (first, last) = (bf16[0].0, bf16[bf16.len() - 1].0);
    assert!(
        last < 0.7 * first,
        "bf16 loss {first} -> {last} did not fall"
    );
    let (fa, ba) = (fp32.last().unwrap().1, bf16.last().unwrap().1);
    assert!(fa > 0.5, "fp32 learned the task only to {fa}");
    assert!(
        (fa - ba).abs() <= ACCURACY_BOUND,
        "validation accuracy fp32 {fa} vs bf16 {ba}"
    );
    // BF16 products really were taken: the curves are not FP32's bits.
    assert_ne!(fp32, bf16);
}

#[test]
fn bf16_is_refused_on_burn_and_recorded_in_the_checkpoint() {
    let burn = TrainConfig {
        engine: TrainEngine::Burn,
        ..config(TrainPrecision::Bf16)
    };
    let err = burn.check_precision().unwrap_err().to_string();
    assert!(err.contains("option of the native engine"), "{err}");
    assert!(config(TrainPrecision::Fp32).check_precision().is_ok());
    // Files written before the option read as FP32.
    let mut json = serde_json::to_value(config(TrainPrecision::Bf16)).unwrap();
    assert_eq!(json["precision"], "bf16");
    json.as_object_mut().unwrap().remove("precision");
    let old: TrainConfig = serde_json::from_value(json).unwrap();
    assert_eq!(old.precision, TrainPrecision::Fp32);
    if !bf16_cpu() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("aoba-bf16-ck-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ck = dir.join("checkpoint.bin");
    let one = TrainConfig {
        epochs: 1,
        ..config(TrainPrecision::Bf16)
    };
    let data = synthetic(32, 3, 4, 23);
    let mut t = Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), one.clone(), &ck).unwrap();
    t.fit(&mut data.source(16), None, &mut ()).unwrap();
    // The checkpoint resumes at bf16, and an FP32 run refuses it, naming the field.
    let more = TrainConfig { epochs: 2, ..one };
    assert!(Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), more.clone(), &ck).is_ok());
    let fp32 = TrainConfig {
        precision: TrainPrecision::Fp32,
        ..more
    };
    let err = Trainer::<OdeLstmConfig>::resume_or_new(&small_ode(), fp32, &ck)
        .err()
        .expect("a precision mismatch")
        .to_string();
    assert!(err.contains("precision"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bf16_training_gives_the_same_weights_on_1_and_2_threads() {
    if !bf16_cpu() {
        return;
    }
    let data = synthetic(80, 3, 4, 24);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let cfg = TrainConfig {
                    epochs: 2,
                    ..config(TrainPrecision::Bf16)
                };
                let mut t = Trainer::<OdeLstmConfig>::new(&small_ode(), cfg);
                t.fit(&mut data.source(24), None, &mut ()).unwrap();
                let losses: Vec<u64> = t.history().iter().map(|e| e.train.loss.to_bits()).collect();
                let weights = t.into_network().to_bytes().unwrap();
                (losses, weights)
            })
    };
    assert_eq!(run(1), run(2));
}

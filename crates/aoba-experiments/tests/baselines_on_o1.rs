//! The baselines through the protocol on a small O1 test set: the oracle is
//! perfect, scanning every period costs overhead 1, the EKF beats holding
//! the last beam at speed, and tracking cuts the overhead to about S/Q.

use aoba_channel::{Codebook, Scene, TraceConfig, Tracer, Ula};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_experiments::{self as methods, evaluate};
use aoba_protocol::{AlignerConfig, SwitchingRule};
use std::sync::Arc;

#[test]
fn baselines_behave() {
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let mut spec = DatasetSpec::new(DatasetKind::Test, 20.0, 3);
    spec.trajectories = 24;
    let gen = DatasetGenerator::new(spec, tracer, scene.user_grid.clone().unwrap()).unwrap();
    let set = gen.generate(&|_| {}).unwrap();
    let cb: Codebook = gen.codebook().clone();
    let track = AlignerConfig {
        switching: SwitchingRule::None,
        ..AlignerConfig::default()
    };
    let scan = AlignerConfig {
        switching: SwitchingRule::AlwaysScan,
        ..AlignerConfig::default()
    };
    let oracle = evaluate(&methods::oracle(), &set, 1).unwrap();
    let every = evaluate(&methods::scan_every_period(), &set, 1).unwrap();
    let hold = evaluate(&methods::hold_last_beam(track.clone()), &set, 1).unwrap();
    let ekf = evaluate(
        &methods::ekf(cb.clone(), Ula::default(), 0.1, scan),
        &set,
        1,
    )
    .unwrap();
    let ekf_track = evaluate(&methods::ekf(cb, Ula::default(), 0.1, track), &set, 1).unwrap();
    for (n, m) in [
        ("oracle", &oracle),
        ("scan every T", &every),
        ("hold, track", &hold),
        ("EKF, scan", &ekf),
        ("EKF, track", &ekf_track),
    ] {
        eprintln!(
            "{n:<14} gain {:.3} acc {:.3} overhead {:.3} SE {:.2}",
            m.mean_gain(),
            m.accuracy(),
            m.overhead(),
            m.spectral_efficiency()
        );
    }
    assert!((oracle.mean_gain() - 1.0).abs() < 1e-12 && oracle.accuracy() == 1.0);
    assert_eq!(every.overhead(), 1.0);
    assert!((hold.overhead() - (64.0 + 9.0 * 11.0) / 640.0).abs() < 1e-12);
    assert!(every.mean_gain() > 0.5 && every.mean_gain() < 1.0);
    // Gain decays over the period when the beam is held.
    let per = every.gain_per_instant();
    assert!(per[0] > per[98], "{} vs {}", per[0], per[98]);
    assert!(
        ekf.mean_gain() > every.mean_gain(),
        "EKF {} vs hold {}",
        ekf.mean_gain(),
        every.mean_gain()
    );
}

//! The predictor inside the protocol: views of scan and tracking stages,
//! training samples made by running the protocol (shapes, labels in range,
//! no labels read), and a model driven by the `BeamAligner`.

use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bridge::{protocol_samples, PilotView, ProtocolPredictor};
use aoba_predict::{BatchSource, OdeLstmConfig, PredictorConfig, SeedRng, SingleUserPredictor};
use aoba_protocol::{
    candidate_set, AlignerConfig, BeamAligner, CandidateStrategy, Direction, Mode,
    SampleEnvironment, Stage,
};
use num_complex::Complex32;
use std::sync::Arc;

fn scan_stage(peak: usize) -> Stage {
    Stage {
        period: 0,
        mode: Mode::Scan,
        probed: (0..64).collect(),
        pilots: (0..64)
            .map(|b| Complex32::new(if b == peak { 2.0 } else { 0.1 }, 0.0))
            .collect(),
        noise_variance: 1e-3,
    }
}

#[test]
fn scan_stages_look_like_tracking_stages() {
    let uneven = CandidateStrategy::Uneven { j0: 2 };
    let view = PilotView::Tracking {
        beams: 11,
        strategy: uneven,
    };
    let (a, b) = (scan_stage(30), scan_stage(33));
    let (beams, re, _) = view.of(&b, Some(&a), 64).unwrap();
    assert_eq!(beams, candidate_set(uneven, 33, Direction::Up, 11, 64));
    assert_eq!(
        re[beams.iter().position(|&x| x == 33).unwrap()],
        1.0,
        "normalised to the strongest pilot"
    );
    // No previous stage: even coverage.
    assert_eq!(
        view.of(&b, None, 64).unwrap().0,
        (28..=38).collect::<Vec<_>>()
    );
    // A scanning view cannot use a tracking stage.
    let track = Stage {
        probed: beams.clone(),
        pilots: vec![Complex32::new(1.0, 0.0); 11],
        mode: Mode::Track,
        ..b.clone()
    };
    assert!(PilotView::Scanning { beams: 64 }
        .of(&track, None, 64)
        .is_none());
    let (w, last) = view.window(&[a, b, track], None, 64).unwrap();
    assert_eq!(w.len(), 2 * 3 * 11);
    assert_eq!(last, beams);
}

#[test]
fn protocol_samples_and_online_prediction() {
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let mut spec = DatasetSpec::new(DatasetKind::Train, 15.0, 4);
    spec.trajectories = 6;
    let set = DatasetGenerator::new(spec, tracer.clone(), scene.user_grid.clone().unwrap())
        .unwrap()
        .generate(&|_| {})
        .unwrap();
    let uneven = CandidateStrategy::Uneven { j0: 2 };
    let view = PilotView::Tracking {
        beams: 11,
        strategy: uneven,
    };
    let aligner = AlignerConfig::default();
    let mut src = protocol_samples(&set, view, &aligner, 4, 1).unwrap();
    assert_eq!(src.len(), 6);
    let mut rng = SeedRng::new(1);
    src.start_epoch(0, &mut rng);
    let b = src.next_batch().unwrap().unwrap();
    assert_eq!(b.pilots_shape, [4, 2, 10, 11]);
    assert_eq!(b.labels.len(), 4 * 10 * 9);
    assert!(b.labels.iter().all(|&l| (0..11).contains(&l)));
    assert!(b
        .pilots
        .iter()
        .all(|v| v.is_finite() && v.abs() <= 1.0 + 1e-6));
    // An (untrained) model inside the aligner returns valid beams for every instant.
    let device = aoba_predict::cpu_device();
    let model = OdeLstmConfig::tracking().init(&device);
    let mut pred = ProtocolPredictor::new(
        SingleUserPredictor::new(model, &device),
        view,
        10,
        "ode-lstm",
    );
    let mut env = SampleEnvironment::new(&set.samples[0], 0);
    let run = BeamAligner::new(aligner, &mut pred)
        .run(&mut env, None)
        .unwrap();
    assert_eq!(run.periods.len(), 10);
    for p in &run.periods {
        assert_eq!(p.beams.len(), 9);
        assert!(p
            .beams
            .iter()
            .all(|b| p.probed.contains(b) || p.mode == Mode::Scan));
    }
    assert_eq!(pred.probabilities().len(), 10);
}

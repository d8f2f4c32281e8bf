//! The predictor inside the protocol: views of scan and tracking stages,
//! training samples made by running the protocol (shapes, labels in range,
//! no labels read), and a model driven by the `BeamAligner`.

use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bridge::{protocol_samples, PilotEncoding, PilotView, ProtocolPredictor};
use aoba_predict::{BatchSource, BeamModelConfig, OdeLstmConfig, SeedRng, SingleUserPredictor};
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
    let view = PilotView::tracking(11, uneven);
    let (a, b) = (scan_stage(30), scan_stage(33));
    let (beams, channels) = view.of(&b, Some(&a), 64).unwrap();
    let re = &channels[0];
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
    assert!(PilotView::scanning(64).of(&track, None, 64).is_none());
    let (w, seen) = view.window(&[a, b, track], None, 64).unwrap();
    assert_eq!(w.len(), 2 * 3 * 11);
    assert_eq!(seen.len(), 3 * 11);
    assert_eq!(seen[2 * 11..], beams[..]);
}

/// A two-path stage with complex pilots on every beam.
fn rich_stage(rotation: f32) -> Stage {
    let rot = Complex32::from_polar(1.0, rotation);
    Stage {
        pilots: (0..64)
            .map(|b| {
                let x = b as f32;
                Complex32::new(
                    (x * 0.3).cos() / (1.0 + (x - 40.0).abs()),
                    (x * 0.7).sin() * 0.2,
                ) * rot
            })
            .collect(),
        ..scan_stage(40)
    }
}

#[test]
fn phase_free_encoding_is_invariant_to_a_common_phase() {
    for view in [
        PilotView::scanning(64).with_encoding(PilotEncoding::Power),
        PilotView::tracking(11, CandidateStrategy::Even).with_encoding(PilotEncoding::Power),
    ] {
        assert_eq!(view.channels(), 3);
        let (w0, b0) = view
            .window(&[rich_stage(0.0), rich_stage(0.3)], None, 64)
            .unwrap();
        let (w1, b1) = view
            .window(&[rich_stage(2.1), rich_stage(-1.0)], None, 64)
            .unwrap();
        assert_eq!(b0, b1);
        assert_eq!(
            w0.len(),
            3 * 2 * view.beams(),
            "[3 channels, 2 pilots, beams]"
        );
        for (x, y) in w0.iter().zip(&w1) {
            assert!((x - y).abs() < 1e-5, "{x} vs {y}");
        }
        // Channels: magnitude in [0, 1] with a 1 at the strongest, dB in [0, 1],
        // the global beam position.
        let n = view.beams();
        let (mag, db, pos) = (&w0[..2 * n], &w0[2 * n..4 * n], &w0[4 * n..]);
        assert!(mag.iter().all(|&m| (0.0..=1.0 + 1e-6).contains(&m)));
        assert!(mag[n..].iter().any(|&m| (m - 1.0).abs() < 1e-6));
        assert!(db.iter().all(|&d| (0.0..=1.0 + 1e-6).contains(&d)));
        let (beams, _) = view.of(&rich_stage(0.0), None, 64).unwrap();
        for (i, &b) in beams.iter().enumerate() {
            assert!((pos[n + i] - b as f32 / 63.0).abs() < 1e-6);
        }
    }
    // The authors' encoding is not invariant: the phase rotates the real parts.
    let v = PilotView::scanning(64);
    let (a, _) = v.window(&[rich_stage(0.0)], None, 64).unwrap();
    let (b, _) = v.window(&[rich_stage(1.0)], None, 64).unwrap();
    assert!(a.iter().zip(&b).any(|(x, y)| (x - y).abs() > 1e-2));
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
    let view = PilotView::tracking(11, uneven);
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

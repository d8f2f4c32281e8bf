//! `WindowSamples` (what Python's `aoba.samples` returns) against what the trainer
//! trains on: the batches of `protocol_samples`, and a copy of the code that built
//! them before both came from `WindowSamples`; its labels, best beams and gains
//! against the data set.

use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_predict::bridge::{
    protocol_samples, ModelKind, ModelRecipe, PilotView, Preset, WindowSamples,
};
use aoba_predict::{candidate_label, BatchSource, SeedRng};
use aoba_protocol::{
    AlignerConfig, BeamAligner, BeamPredictor, Genie, PredictionContext, SampleEnvironment, Stage,
    SwitchingRule, PAPER_SCAN_EVERY,
};
use std::sync::Arc;

fn train_set(trajectories: usize) -> Dataset {
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let mut spec = DatasetSpec::new(DatasetKind::Train, 15.0, 4);
    spec.trajectories = trajectories;
    DatasetGenerator::new(spec, tracer, scene.user_grid.clone().unwrap())
        .unwrap()
        .generate(&|_| {})
        .unwrap()
}

/// Holds the strongest beam and keeps the stages it was shown.
struct Recorder(Vec<Stage>);

impl BeamPredictor for Recorder {
    fn name(&self) -> String {
        "recorder".into()
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        self.0 = ctx.stages.to_vec();
        vec![ctx.stages.last().unwrap().strongest_beam(); ctx.taus.len()]
    }
}

/// The pilots, offsets and labels `protocol_samples` built before `WindowSamples`
/// (its code as it was, one trajectory after another).
fn reference(
    set: &Dataset,
    view: PilotView,
    aligner: &AlignerConfig,
    seed: u64,
) -> (Vec<f32>, Vec<f32>, Vec<i64>) {
    let (q, k) = (set.spec.beams, set.spec.queries.count());
    let (mut pilots, mut offsets, mut labels) = (Vec::new(), Vec::new(), Vec::new());
    for s in &set.samples {
        let mut cfg = aligner.clone();
        cfg.genie_candidates = false;
        cfg.switching = match view {
            PilotView::Scanning { .. } => SwitchingRule::AlwaysScan,
            PilotView::Tracking { .. } if s.index % 2 == 1 => SwitchingRule::None,
            PilotView::Tracking { .. } => match cfg.switching {
                SwitchingRule::Adaptive { .. } | SwitchingRule::AlwaysScan => {
                    SwitchingRule::Periodic {
                        every: PAPER_SCAN_EVERY,
                    }
                }
                r => r,
            },
        };
        let mut rec = Recorder(Vec::new());
        let mut env = SampleEnvironment::new(s, seed);
        BeamAligner::new(cfg, &mut rec).run(&mut env, None).unwrap();
        let (p, _) = view.window(&rec.0, None, q).unwrap();
        pilots.extend(p);
        for (p, st) in rec.0.iter().enumerate() {
            let prev = if p == 0 { None } else { Some(&rec.0[p - 1]) };
            let (beams, _) = view.of(st, prev, q).unwrap();
            for i in 1..=k {
                offsets.push(s.tau[s.at(p, i)] as f32);
                let best = s.best_beam[s.at(p, i)] as usize;
                labels.push(candidate_label(&beams, best).unwrap() as i64);
            }
        }
    }
    (pilots, offsets, labels)
}

/// Every batch of one unshuffled pass, concatenated.
fn batches(src: aoba_predict::InMemorySource) -> (Vec<f32>, Vec<f32>, Vec<i64>) {
    let mut src = src.with_shuffle(false);
    src.start_epoch(0, &mut SeedRng::new(0));
    let (mut pilots, mut offsets, mut labels) = (Vec::new(), Vec::new(), Vec::new());
    while let Some(b) = src.next_batch().unwrap() {
        pilots.extend(b.pilots);
        offsets.extend(b.offsets);
        labels.extend(b.labels);
    }
    (pilots, offsets, labels)
}

#[test]
fn window_samples_are_what_the_trainer_trains_on() {
    let set = train_set(5);
    for kind in [ModelKind::Track, ModelKind::Scan] {
        let recipe = ModelRecipe::new(kind, Preset::Paper);
        let (view, aligner) = (recipe.view(), recipe.aligner());
        let w = WindowSamples::of(&set, view, &aligner, 3).unwrap();
        let trained = batches(protocol_samples(&set, view, &aligner, 2, 3).unwrap());
        assert_eq!(
            (w.pilots.clone(), w.taus.clone(), w.labels.clone()),
            trained,
            "{kind}: the trainer's batches are the samples"
        );
        assert_eq!(
            reference(&set, view, &aligner, 3),
            trained,
            "{kind}: the trainer gets what it got before the refactor"
        );
        // The pilots are the data set's; the seed draws only the data-power
        // measurements, which none of these switching rules reads.
        let other_seed = WindowSamples::of(&set, view, &aligner, 4).unwrap();
        assert_eq!(other_seed, w);
    }
}

#[test]
fn labels_best_beams_and_gains_follow_the_set() {
    let set = train_set(4);
    let recipe = ModelRecipe::new(ModelKind::Track, Preset::Paper);
    let w = WindowSamples::of(&set, recipe.view(), &recipe.aligner(), 1).unwrap();
    let [n, c, p, s] = w.shape;
    let k = w.queries;
    assert_eq!([n, c, p, s, k], [4, 2, 10, 11, 9]);
    assert_eq!(w.len(), 4);
    assert_eq!(w.trajectories, vec![0, 1, 2, 3]);
    assert_eq!(
        w.switching,
        vec![
            SwitchingRule::Periodic { every: 4 },
            SwitchingRule::None,
            SwitchingRule::Periodic { every: 4 },
            SwitchingRule::None,
        ],
        "odd trajectories only track"
    );
    assert_eq!(w.window_beams.len(), n * p * s);
    assert_eq!(w.gains.len(), n * p * k * s);
    let mut outside = 0;
    for (t, sample) in set.samples.iter().enumerate() {
        for period in 0..p {
            let beams = &w.window_beams[(t * p + period) * s..(t * p + period + 1) * s];
            for q in 0..k {
                let at = (t * p + period) * k + q;
                let best = sample.best_beam[sample.at(period, q + 1)] as usize;
                assert_eq!(w.best_beams[at], best);
                assert_eq!(w.taus[at], sample.tau[sample.at(period, q + 1)] as f32);
                let label = w.labels[at] as usize;
                assert_eq!(Some(label), candidate_label(beams, best));
                let gains = &w.gains[at * s..(at + 1) * s];
                for (j, &b) in beams.iter().enumerate() {
                    let g = sample.normalized_gain(period, q + 1, b) as f32;
                    assert_eq!(gains[j], g, "gain of beam {b}");
                }
                if beams[label] == best {
                    assert_eq!(gains[label], 1.0, "the best beam has gain 1");
                } else {
                    outside += 1;
                    assert!(gains.iter().all(|&g| g < 1.0));
                }
            }
        }
    }
    assert!(outside < n * p * k / 2, "most best beams lie in the window");
}

#[test]
fn a_scanning_view_labels_the_best_beam_itself() {
    let set = train_set(2);
    let recipe = ModelRecipe::new(ModelKind::Scan, Preset::Paper);
    let w = WindowSamples::of(&set, recipe.view(), &recipe.aligner(), 1).unwrap();
    assert_eq!(w.shape, [2, 2, 10, 64]);
    assert_eq!(w.switching, vec![SwitchingRule::AlwaysScan; 2]);
    let all: Vec<usize> = (0..64).collect();
    assert!(w.window_beams.chunks(64).all(|row| row == all.as_slice()));
    let labels: Vec<usize> = w.labels.iter().map(|&l| l as usize).collect();
    assert_eq!(labels, w.best_beams);
}

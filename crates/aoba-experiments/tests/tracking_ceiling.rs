//! The tracking ceiling (the truly best probed beam in AOBA's measured windows) is
//! an upper bound of every predictor that uses a beam its window probed, at every
//! query instant: holding the strongest measured beam, and choosing a probed beam
//! at random (whose choices can set the tracked direction, and so the window, as a
//! learned tracker's do). The same oracle in windows centred on the true best beam
//! (the authors' candidates) probes other windows: holding the measured beam beats
//! it just after the pilot, so it is no bound (the report's "genie-window oracle").

use aoba_channel::{Scene, TraceConfig, Tracer};
use aoba_dataset::{DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_experiments::{self as methods, evaluate, Method};
use aoba_protocol::{AlignerConfig, BeamPredictor, Genie, PredictionContext, SwitchingRule};
use std::sync::Arc;

/// Picks one of the probed beams of the period at every instant, from a fixed
/// pseudo-random sequence.
struct RandomProbed(u64);

impl BeamPredictor for RandomProbed {
    fn name(&self) -> String {
        "random probed beam".into()
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        let probed = &ctx.stages.last().expect("a stage").probed;
        ctx.taus
            .iter()
            .map(|_| {
                self.0 = self
                    .0
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                probed[(self.0 >> 33) as usize % probed.len()]
            })
            .collect()
    }
}

#[test]
fn the_tracking_ceiling_bounds_every_in_window_row_at_every_instant() {
    let scene = Arc::new(Scene::preset("o1").unwrap());
    let tracer = Arc::new(Tracer::new(scene.clone(), 1, TraceConfig::default()).unwrap());
    let track = AlignerConfig {
        switching: SwitchingRule::None,
        ..AlignerConfig::default()
    };
    for (speed, seed) in [(10.0, 5), (30.0, 6)] {
        let mut spec = DatasetSpec::new(DatasetKind::Test, speed, seed);
        spec.trajectories = 16;
        let gen =
            DatasetGenerator::new(spec, tracer.clone(), scene.user_grid.clone().unwrap()).unwrap();
        let set = gen.generate(&|_| {}).unwrap();
        let ceiling = evaluate(&methods::window_oracle(track.clone()), &set, 1).unwrap();
        let hold = evaluate(&methods::hold_last_beam(track.clone()), &set, 1).unwrap();
        let random = Method::new(
            "random probed beam",
            Arc::new(|| Box::new(RandomProbed(7))),
            track.clone(),
        );
        let random = evaluate(&random, &set, 1).unwrap();
        let top = ceiling.gain_per_instant();
        for (name, m) in [("hold", &hold), ("random probed beam", &random)] {
            for (k, (c, r)) in top.iter().zip(m.gain_per_instant()).enumerate() {
                assert!(
                    *c >= r - 1e-12,
                    "{speed} m/s: {name} {r} above the ceiling {c} at instant {k}"
                );
            }
        }
        if speed == 10.0 {
            let genie = AlignerConfig {
                genie_candidates: true,
                ..track.clone()
            };
            let genie = evaluate(&methods::window_oracle(genie), &set, 1).unwrap();
            let (g, h) = (genie.gain_per_instant()[0], hold.gain_per_instant()[0]);
            assert!(
                g < h,
                "the genie-window oracle {g} bounds hold {h} at the first instant"
            );
        }
        // A bound that is not trivially the oracle's: below 1 somewhere.
        assert!(ceiling.mean_gain() < 1.0, "{}", ceiling.mean_gain());
        assert!(random.mean_gain() < ceiling.mean_gain());
    }
}

//! Constant-velocity beam drift: the fractional power peak of the latest stage
//! ([`Stage::fractional_peak`]) carried along at the drift measured between the
//! last two stages, rounded to the nearest beam at every query instant. A
//! classical tracker with no learned part; the bump head of the learned model
//! starts from the same prior.

use crate::aligner::{BeamPredictor, PredictionContext};
use crate::ranking::Ranking;
use crate::stage::{Genie, Stage};

/// The constant-velocity drift tracker.
#[derive(Debug, Clone, Default)]
pub struct DriftTracker;

/// Beam (fractional) at `tau` periods after the pilot of `last`, given the stage
/// before it.
pub fn drifted_beam(last: &Stage, previous: Option<&Stage>, tau: f64) -> f64 {
    let peak = last.fractional_peak() as f64;
    let drift = previous.map_or(0.0, |p| peak - p.fractional_peak() as f64);
    peak + drift * tau
}

impl BeamPredictor for DriftTracker {
    fn name(&self) -> String {
        "constant-velocity drift".into()
    }
    fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
        let n = ctx.stages.len();
        let last = &ctx.stages[n - 1];
        let previous = n.checked_sub(2).map(|i| &ctx.stages[i]);
        let top = ctx.beams.saturating_sub(1) as f64;
        ctx.taus
            .iter()
            .map(|&t| drifted_beam(last, previous, t).round().clamp(0.0, top) as usize)
            .collect()
    }
    /// Every beam by its distance to the drifted fractional peak.
    fn rank(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<Ranking> {
        let n = ctx.stages.len();
        let last = &ctx.stages[n - 1];
        let previous = n.checked_sub(2).map(|i| &ctx.stages[i]);
        ctx.taus
            .iter()
            .map(|&t| Ranking::by_distance(drifted_beam(last, previous, t), ctx.beams))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stage::Mode;
    use num_complex::Complex32;

    /// A scan whose pilots follow |sinc| around a path at fractional beam `at`.
    fn scan(at: f32) -> Stage {
        Stage {
            period: 0,
            mode: Mode::Scan,
            probed: (0..64).collect(),
            pilots: (0..64)
                .map(|b| {
                    let x = b as f32 - at;
                    let s = if x.abs() < 1e-6 {
                        1.0
                    } else {
                        (std::f32::consts::PI * x).sin() / (std::f32::consts::PI * x)
                    };
                    Complex32::new(s.abs(), 0.0)
                })
                .collect(),
            noise_variance: 1e-6,
        }
    }

    #[test]
    fn sinc_peaks_are_located_exactly_and_carried_along() {
        for at in [10.0f32, 10.3, 20.7, 31.5] {
            assert!((scan(at).fractional_peak() - at).abs() < 1e-3, "{at}");
        }
        let (a, b) = (scan(20.2), scan(22.6));
        assert!((drifted_beam(&b, Some(&a), 0.5) - 23.8).abs() < 1e-3);
        assert!((drifted_beam(&b, None, 0.5) - 22.6).abs() < 1e-3);
        let stages = [a, b];
        let ctx = PredictionContext {
            stages: &stages,
            taus: &[0.01, 0.5, 0.99],
            beams: 64,
        };
        assert_eq!(DriftTracker.predict(&ctx, None), vec![23, 24, 25]);
    }
}

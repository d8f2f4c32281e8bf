//! The candidate beams of a tracking stage: a window of S beams around a
//! centre, leaning in the direction of motion. The centre is the strongest
//! measured beam of the last stage or the last predicted beam
//! ([`CentreRule`]), the direction the tracked one; in the genie ablation
//! both come from the true best beams of the last pilots.

use super::{AlignerConfig, CentreRule, DirectionTracker, PeriodRecord};
use crate::candidates::{candidate_set, Direction};
use crate::stage::{Genie, Stage};

impl AlignerConfig {
    /// The candidate set of tracking stage `n` in a codebook of `q` beams,
    /// after `stages` and `periods` (`genie`: `Some` for genie candidates).
    pub(super) fn tracking_candidates(
        &self,
        n: usize,
        genie: Option<&dyn Genie>,
        stages: &[Stage],
        periods: &[PeriodRecord],
        direction: DirectionTracker,
        q: usize,
    ) -> Vec<usize> {
        let (centre, dir) = match genie {
            Some(g) => genie_centre(g, n, direction),
            None => (
                measured_centre(self.centre, stages, periods),
                direction.current(),
            ),
        };
        candidate_set(self.strategy, centre, dir, self.tracking_beams.min(q), q)
    }
}

/// The true best beam at the last pilot, and the way it moved since the one
/// before (the tracked direction where it did not move).
fn genie_centre(g: &dyn Genie, n: usize, direction: DirectionTracker) -> (usize, Direction) {
    let c = g.best_beam(n - 1, None);
    let prev = if n >= 2 { g.best_beam(n - 2, None) } else { c };
    (c, direction.or_move(prev, c))
}

/// The centre `rule` picks from the last stage and the last period.
fn measured_centre(rule: CentreRule, stages: &[Stage], periods: &[PeriodRecord]) -> usize {
    let last = stages.last().expect("stage 0 is a scan");
    match rule {
        CentreRule::MeasuredStrongest => last.strongest_beam(),
        CentreRule::LastPredicted => *periods
            .last()
            .and_then(|p| p.beams.last())
            .unwrap_or(&last.strongest_beam()),
    }
}

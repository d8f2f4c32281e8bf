//! The candidate beams of a tracking stage: a window of S beams around a
//! centre, leaning in the direction of motion. The centre is the strongest
//! measured beam of the last stage, that beam led ahead by fast motion, or the
//! last predicted beam ([`CentreRule`]); the window then shifts to keep the
//! other strong paths of the last stage ([`AlignerConfig::keep_paths_db`]). In
//! the genie ablation centre and direction come from the true best beams of the
//! last pilots.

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
        let s = self.tracking_beams.min(q);
        if let Some(g) = genie {
            let (centre, dir) = genie_centre(g, n, direction);
            return candidate_set(self.strategy, centre, dir, s, q);
        }
        let last = stages.last().expect("stage 0 is a scan");
        let set = match self.centre {
            CentreRule::MeasuredStrongest => candidate_set(
                self.strategy,
                last.strongest_beam(),
                direction.current(),
                s,
                q,
            ),
            CentreRule::LastPredicted => {
                let centre = periods
                    .last()
                    .and_then(|p| p.beams.last().copied())
                    .unwrap_or(last.strongest_beam());
                candidate_set(self.strategy, centre, direction.current(), s, q)
            }
            CentreRule::Lead => self.led_window(stages, direction, s, q),
        };
        keep_strong_paths(set, last, self.keep_paths_db)
    }

    /// The window of [`CentreRule::Lead`]: the strongest measured beam, leaning
    /// the way of the measured drift (the tracked direction below [`STILL_DRIFT`]),
    /// moved on by the part of twice the drift its front does not reach.
    fn led_window(
        &self,
        stages: &[Stage],
        direction: DirectionTracker,
        s: usize,
        q: usize,
    ) -> Vec<usize> {
        let last = stages.last().expect("stage 0 is a scan");
        let centre = last.strongest_beam();
        let drift = measured_drift(stages, q);
        let dir = if drift >= STILL_DRIFT {
            Direction::Up
        } else if drift <= -STILL_DRIFT {
            Direction::Down
        } else {
            direction.current()
        };
        let set = candidate_set(self.strategy, centre, dir, s, q);
        let front = match dir {
            Direction::Up => set[set.len() - 1].saturating_sub(centre),
            Direction::Down => centre.saturating_sub(set[0]),
            Direction::Unknown => return set,
        } as f32;
        let lead = (2.0 * drift.abs() - front).max(0.0).round() as usize;
        if lead == 0 {
            return set;
        }
        let moved = match dir {
            Direction::Up => (centre + lead).min(q - 1),
            _ => centre.saturating_sub(lead),
        };
        candidate_set(self.strategy, moved, dir, s, q)
    }
}

/// Drift (beams per period) below which the led window keeps the tracked direction.
const STILL_DRIFT: f32 = 1.0;

/// The change of the fractional power peak between the last two stages (one
/// period apart; 0 otherwise), bounded by a quarter of the `q` beams, so that
/// a jump of the strongest path cannot throw the window across the codebook.
fn measured_drift(stages: &[Stage], q: usize) -> f32 {
    match stages {
        [.., prev, last] if last.period == prev.period + 1 => {
            let bound = (q / 4).max(1) as f32;
            (last.fractional_peak() - prev.fractional_peak()).clamp(-bound, bound)
        }
        _ => 0.0,
    }
}

/// The contiguous window `set`, shifted so that it also holds the beams of
/// `last` measured within `keep_db` dB of the strongest (strongest first, as
/// many as its span holds), as little as that needs; a window with gaps
/// (interleaved) is left as it is.
fn keep_strong_paths(set: Vec<usize>, last: &Stage, keep_db: f64) -> Vec<usize> {
    let s = set.len();
    if keep_db <= 0.0 || s < 2 || set.windows(2).any(|w| w[1] != w[0] + 1) {
        return set;
    }
    let top = last.strongest_power();
    let floor = top * 10f64.powf(-keep_db / 10.0);
    let mut strong: Vec<(f64, usize)> = last
        .probed
        .iter()
        .zip(&last.pilots)
        .map(|(&b, y)| (y.norm_sqr() as f64, b))
        .filter(|&(p, _)| p >= floor)
        .collect();
    strong.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let Some(&(_, first)) = strong.first() else {
        return set;
    };
    let (mut lo, mut hi) = (first, first);
    for &(_, b) in &strong[1..] {
        if hi.max(b) - lo.min(b) < s {
            (lo, hi) = (lo.min(b), hi.max(b));
        }
    }
    // The window `start..start + s` holds lo..=hi when hi + 1 - s <= start <= lo
    // (a range, since hi - lo < s). Moved up, it ends at hi + 1; moved down, it
    // starts at lo: inside the codebook either way.
    let start = set[0].clamp((hi + 1).saturating_sub(s), lo);
    (start..start + s).collect()
}

/// The true best beam at the last pilot, and the way it moved since the one
/// before (the tracked direction where it did not move).
fn genie_centre(g: &dyn Genie, n: usize, direction: DirectionTracker) -> (usize, Direction) {
    let c = g.best_beam(n - 1, None);
    let prev = if n >= 2 { g.best_beam(n - 2, None) } else { c };
    (c, direction.or_move(prev, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::candidates::CandidateStrategy;
    use crate::stage::Mode;
    use num_complex::Complex32;

    /// A stage of period `n` probing `probed` with power `power(beam)`.
    fn stage(n: usize, probed: Vec<usize>, power: impl Fn(usize) -> f32) -> Stage {
        let pilots = probed
            .iter()
            .map(|&b| Complex32::new(power(b).sqrt(), 0.0))
            .collect();
        Stage {
            period: n,
            mode: Mode::Scan,
            probed,
            pilots,
            noise_variance: 1e-9,
        }
    }

    /// One path under sinc-shaped beams at fractional beam `at` (power).
    fn path(at: f32) -> impl Fn(usize) -> f32 {
        move |b| {
            let x = std::f32::consts::PI * (b as f32 - at);
            if x.abs() < 1e-6 {
                1.0
            } else {
                (x.sin() / x).powi(2)
            }
        }
    }

    fn uneven() -> AlignerConfig {
        AlignerConfig::default()
    }

    #[test]
    fn another_strong_path_stays_in_the_window() {
        // Paths at beams 3 and 7 (-0.5 dB); the strongest is 7 and the beam moved
        // up to it, so the paper's window (2 behind, 8 ahead) drops beam 3.
        let two = |b: usize| match b {
            3 => 0.9,
            7 => 1.0,
            _ => 0.001,
        };
        let last = stage(4, (0..64).collect(), two);
        let paper = candidate_set(
            CandidateStrategy::Uneven { j0: 2 },
            7,
            Direction::Up,
            11,
            64,
        );
        assert_eq!(paper, (5..=15).collect::<Vec<_>>());
        assert_eq!(
            keep_strong_paths(paper.clone(), &last, 3.0),
            (3..=13).collect::<Vec<_>>()
        );
        // 0 dB keeps the paper's window, and so does a weak second path.
        assert_eq!(keep_strong_paths(paper.clone(), &last, 0.0), paper);
        let weak = stage(4, (0..64).collect(), |b| {
            if b == 7 {
                1.0
            } else if b == 3 {
                0.3
            } else {
                0.0
            }
        });
        assert_eq!(keep_strong_paths(paper.clone(), &weak, 3.0), paper);
        // Above the window, kept by moving it up; too far to fit, left out.
        let above = stage(4, (0..64).collect(), |b| match b {
            20 => 0.8,
            12 => 1.0,
            40 => 0.95,
            _ => 0.0,
        });
        let down = candidate_set(
            CandidateStrategy::Uneven { j0: 2 },
            12,
            Direction::Down,
            11,
            64,
        );
        assert_eq!(down, (4..=14).collect::<Vec<_>>());
        assert_eq!(
            keep_strong_paths(down, &above, 3.0),
            (10..=20).collect::<Vec<_>>()
        );
        // An interleaved window has gaps and is left as it is.
        let gaps: Vec<usize> = (7..=27).step_by(2).collect();
        assert_eq!(keep_strong_paths(gaps.clone(), &last, 3.0), gaps);
    }

    #[test]
    fn a_fast_beam_leads_the_window_by_what_its_front_misses() {
        let cfg = uneven();
        let none = DirectionTracker::default();
        // 16 -> 22 (drift 6): by the end of the period the beam is near 34, the
        // window reaches 8 ahead of 22, so it moves on by 2 * 6 - 8 = 4.
        let stages = [
            stage(7, (0..64).collect(), path(16.0)),
            stage(8, (0..64).collect(), path(22.0)),
        ];
        assert_eq!(
            cfg.led_window(&stages, none, 11, 64),
            (24..=34).collect::<Vec<_>>()
        );
        // Slow (drift 3): the paper's window.
        let slow = [
            stage(7, (0..64).collect(), path(19.0)),
            stage(8, (0..64).collect(), path(22.0)),
        ];
        assert_eq!(
            cfg.led_window(&slow, none, 11, 64),
            (20..=30).collect::<Vec<_>>()
        );
        // Moving down fast (drift -7: 2 * 7 - 8 = 6 on from 33), and a drift only
        // from two stages a period apart.
        let down = [
            stage(7, (0..64).collect(), path(40.0)),
            stage(8, (0..64).collect(), path(33.0)),
        ];
        assert_eq!(
            cfg.led_window(&down, none, 11, 64),
            (19..=29).collect::<Vec<_>>()
        );
        let gap = [
            stage(6, (0..64).collect(), path(40.0)),
            stage(8, (0..64).collect(), path(33.0)),
        ];
        assert_eq!(
            cfg.led_window(&gap, none, 11, 64),
            (28..=38).collect::<Vec<_>>()
        );
        // Near the top edge the window cannot move past the codebook.
        let edge = [
            stage(7, (0..64).collect(), path(52.0)),
            stage(8, (0..64).collect(), path(59.0)),
        ];
        assert_eq!(
            cfg.led_window(&edge, none, 11, 64),
            (53..=63).collect::<Vec<_>>()
        );
    }

    #[test]
    fn centre_rules_parse_and_print_their_names() {
        for r in [
            CentreRule::MeasuredStrongest,
            CentreRule::LastPredicted,
            CentreRule::Lead,
        ] {
            assert_eq!(r.to_string().parse::<CentreRule>(), Ok(r));
        }
        assert!("middle"
            .parse::<CentreRule>()
            .unwrap_err()
            .contains("`middle`"));
    }
}

//! Candidate sets for the tracking mode (FACTS §5): even, uneven (J0 beams
//! reserved on the far side of the motion) and interleaved (steps of 2 on
//! the moving side), all clamped at the codebook edges by shifting the
//! window inside `0..Q`.

use serde::{Deserialize, Serialize};

/// Which way the best-beam index is moving.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Direction {
    /// Index increasing.
    Up,
    /// Index decreasing.
    Down,
    /// Not known yet (treated as even coverage).
    #[default]
    Unknown,
}

impl Direction {
    /// Direction of a change from `from` to `to` (`Unknown` when equal).
    pub fn of_change(from: usize, to: usize) -> Self {
        match to.cmp(&from) {
            std::cmp::Ordering::Greater => Self::Up,
            std::cmp::Ordering::Less => Self::Down,
            std::cmp::Ordering::Equal => Self::Unknown,
        }
    }
}

/// A candidate-selection strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CandidateStrategy {
    /// `c - (S-1)/2 .. c + S/2`.
    Even,
    /// `j0` beams behind the centre, `S - j0 - 1` ahead in the direction of motion.
    Uneven {
        /// Beams reserved on the far side (J0 >= 1; the paper uses 2).
        j0: usize,
    },
    /// The centre and `S - 1` beams at steps of 2 ahead in the direction of motion.
    Interleaved,
}

/// The paper's number of tracking beams S (FACTS §5): the candidates probed in a
/// tracking period.
pub const PAPER_TRACKING_BEAMS: usize = 11;

/// The paper's candidate strategy: uneven with J0 = 2 beams behind the motion.
pub const PAPER_STRATEGY: CandidateStrategy = CandidateStrategy::Uneven { j0: 2 };

impl std::str::FromStr for CandidateStrategy {
    type Err = String;

    /// `even`, `uneven` (the paper's J0 = 2, [`PAPER_STRATEGY`]) or `interleaved`.
    fn from_str(name: &str) -> Result<Self, String> {
        Ok(match name {
            "even" => Self::Even,
            "uneven" => PAPER_STRATEGY,
            "interleaved" => Self::Interleaved,
            other => {
                return Err(format!(
                    "strategy `{other}`: expected even, uneven or interleaved"
                ))
            }
        })
    }
}

impl std::fmt::Display for CandidateStrategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Even => write!(f, "even"),
            Self::Uneven { j0 } => write!(f, "uneven(J0={j0})"),
            Self::Interleaved => write!(f, "interleaved"),
        }
    }
}

/// The candidate set of `s` beams around centre `c` in a codebook of `q` beams,
/// sorted ascending. Panics if `s > q` for the contiguous strategies.
pub fn candidate_set(
    strategy: CandidateStrategy,
    c: usize,
    dir: Direction,
    s: usize,
    q: usize,
) -> Vec<usize> {
    assert!(s >= 1 && q >= 1 && c < q, "centre {c} outside 0..{q}");
    let s = s.min(q);
    // (offset of the first beam from c, step) in the "up" orientation.
    let (behind, step) = match (strategy, dir) {
        (CandidateStrategy::Even, _) | (_, Direction::Unknown) => ((s - 1) / 2, 1),
        (CandidateStrategy::Uneven { j0 }, _) => (j0.min(s - 1), 1),
        (CandidateStrategy::Interleaved, _) => (0, 2),
    };
    let step = if (s - 1) * step >= q { 1 } else { step };
    let span = (s - 1) * step;
    // Offsets relative to c, mirrored for Down.
    let first: i64 = match dir {
        Direction::Down if !matches!(strategy, CandidateStrategy::Even) => {
            -(span as i64) + behind as i64 * step as i64
        }
        _ => -(behind as i64 * step as i64),
    };
    let lo = (c as i64 + first).clamp(0, (q - 1 - span) as i64) as usize;
    (0..s).map(|k| lo + k * step).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use CandidateStrategy::*;

    #[test]
    fn even_uneven_interleaved_in_the_middle() {
        assert_eq!(
            candidate_set(Even, 30, Direction::Up, 11, 64),
            (25..=35).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Uneven { j0: 2 }, 30, Direction::Up, 11, 64),
            (28..=38).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Uneven { j0: 2 }, 30, Direction::Down, 11, 64),
            (22..=32).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Uneven { j0: 2 }, 30, Direction::Unknown, 11, 64),
            (25..=35).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Interleaved, 30, Direction::Up, 11, 64),
            (30..=50).step_by(2).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Interleaved, 30, Direction::Down, 11, 64),
            (10..=30).step_by(2).collect::<Vec<_>>()
        );
    }

    #[test]
    fn clamped_at_the_edges_by_shifting() {
        assert_eq!(
            candidate_set(Even, 2, Direction::Up, 11, 64),
            (0..=10).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Even, 62, Direction::Up, 11, 64),
            (53..=63).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Uneven { j0: 2 }, 60, Direction::Up, 11, 64),
            (53..=63).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Uneven { j0: 2 }, 1, Direction::Down, 11, 64),
            (0..=10).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Interleaved, 55, Direction::Up, 11, 64),
            (43..=63).step_by(2).collect::<Vec<_>>()
        );
        assert_eq!(
            candidate_set(Interleaved, 3, Direction::Down, 11, 64),
            (0..=20).step_by(2).collect::<Vec<_>>()
        );
        for c in 0..64 {
            for st in [Even, Uneven { j0: 2 }, Interleaved] {
                for d in [Direction::Up, Direction::Down, Direction::Unknown] {
                    let set = candidate_set(st, c, d, 11, 64);
                    assert_eq!(set.len(), 11);
                    assert!(set.iter().all(|&b| b < 64));
                    assert!(set.windows(2).all(|w| w[1] > w[0]));
                    // The centre is always probed unless it had to be shifted out
                    // (never happens: windows are shifted, not cut).
                    assert!(
                        set.contains(&c) || st == Interleaved,
                        "{st} {c} {d:?} {set:?}"
                    );
                }
            }
        }
        // Whole codebook when S = Q.
        assert_eq!(
            candidate_set(Even, 5, Direction::Up, 8, 8),
            (0..8).collect::<Vec<_>>()
        );
    }
}

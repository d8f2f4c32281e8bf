//! The direction of motion the tracking candidates lean towards, tracked over
//! a run: set by a move of the strongest measured beam between consecutive
//! stages and, while none is known, by the move of the predicted beam over a
//! period.

use crate::candidates::Direction;

/// The tracked direction of motion of the best beam (unknown at the start).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct DirectionTracker(Direction);

impl DirectionTracker {
    /// The direction known so far.
    pub(super) fn current(self) -> Direction {
        self.0
    }

    /// The strongest measured beam moved from `from` (the last stage) to `to`
    /// (this one): a move sets the direction.
    pub(super) fn measured(&mut self, from: usize, to: usize) {
        let d = Direction::of_change(from, to);
        if d != Direction::Unknown {
            self.0 = d;
        }
    }

    /// The predicted beam moved from `from` (the first query instant) to `to`
    /// (the last): a move sets the direction only while none is known.
    pub(super) fn predicted(&mut self, from: usize, to: usize) {
        let d = Direction::of_change(from, to);
        if d != Direction::Unknown && self.0 == Direction::Unknown {
            self.0 = d;
        }
    }

    /// The direction of a known move `from -> to` (the genie's true best
    /// beams), or the tracked one where the beam did not move; the tracked
    /// direction itself is left as it is.
    pub(super) fn or_move(self, from: usize, to: usize) -> Direction {
        match Direction::of_change(from, to) {
            Direction::Unknown => self.0,
            d => d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measured_moves_set_it_predicted_ones_only_fill_it_in() {
        let mut t = DirectionTracker::default();
        assert_eq!(t.current(), Direction::Unknown);
        t.measured(5, 5);
        assert_eq!(t.current(), Direction::Unknown, "no move, no direction");
        t.predicted(5, 3);
        assert_eq!(t.current(), Direction::Down, "a prediction fills it in");
        t.predicted(3, 9);
        assert_eq!(t.current(), Direction::Down, "but does not override it");
        t.measured(3, 9);
        assert_eq!(t.current(), Direction::Up, "a measured move does");
        t.measured(9, 9);
        assert_eq!(t.current(), Direction::Up, "and a still beam keeps it");
    }

    #[test]
    fn a_known_move_wins_over_the_tracked_direction_without_changing_it() {
        let mut t = DirectionTracker::default();
        t.measured(4, 6);
        assert_eq!(t.or_move(8, 2), Direction::Down);
        assert_eq!(t.or_move(8, 8), Direction::Up);
        assert_eq!(t.current(), Direction::Up);
    }
}

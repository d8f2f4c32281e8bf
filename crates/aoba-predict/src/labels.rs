//! Candidate-relative labels.
//!
//! In tracking mode the model sees S probed beams (a candidate set of global codebook
//! indices) and predicts an index into that set. Training labels are the position of the
//! true best beam in the set, or — when the true beam is outside the set — the position of
//! the candidate nearest to it (in codebook index distance `|c - best|`).
//!
//! Tie rule: among equally near candidates (or repeated entries), the one that comes first
//! in the slice wins. For an ascending candidate set that is the lower beam index. This is
//! what the authors' `argmin` over `|candidates - best|` does.

/// Position in `candidates` of the true best global beam, or of the candidate nearest to it
/// (ties: first in slice order). `None` for an empty candidate set.
pub fn candidate_label(candidates: &[usize], best_beam: usize) -> Option<usize> {
    candidates
        .iter()
        .enumerate()
        .min_by_key(|&(pos, &c)| (c.abs_diff(best_beam), pos))
        .map(|(pos, _)| pos)
}

/// Whether the true best beam is in the candidate set (the label is exact, not nearest).
pub fn label_is_exact(candidates: &[usize], best_beam: usize) -> bool {
    candidates.contains(&best_beam)
}

/// The global beam a predicted candidate index stands for. `None` if out of range.
pub fn candidate_to_global(candidates: &[usize], index: usize) -> Option<usize> {
    candidates.get(index).copied()
}

/// Labels for one period: the candidate position of each query instant's best beam.
///
/// Panics if `candidates` is empty.
pub fn period_labels(candidates: &[usize], best_beams: &[usize]) -> Vec<i64> {
    best_beams
        .iter()
        .map(|&b| candidate_label(candidates, b).expect("empty candidate set") as i64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_nearest_and_ties() {
        let cands: Vec<usize> = (20..31).collect(); // 20..=30
        assert_eq!(candidate_label(&cands, 20), Some(0));
        assert_eq!(candidate_label(&cands, 25), Some(5));
        assert_eq!(candidate_label(&cands, 30), Some(10));
        assert_eq!(candidate_label(&cands, 40), Some(10)); // above: nearest is the top
        assert_eq!(candidate_label(&cands, 3), Some(0)); // below: nearest is the bottom
                                                         // Interleaved set: 10, 12, 14 -> 11 is equally near 10 and 12: first wins.
        assert_eq!(candidate_label(&[10, 12, 14], 11), Some(0));
        assert_eq!(candidate_label(&[14, 12, 10], 11), Some(1)); // slice order, not value
        assert_eq!(candidate_label(&[5, 7, 5], 5), Some(0)); // duplicates: first
        assert_eq!(candidate_label(&[], 5), None);
        assert!(label_is_exact(&cands, 25) && !label_is_exact(&cands, 40));
    }

    #[test]
    fn back_to_global() {
        let cands = [8, 9, 10, 11];
        for (i, &c) in cands.iter().enumerate() {
            assert_eq!(candidate_to_global(&cands, i), Some(c));
            assert_eq!(candidate_label(&cands, c), Some(i));
        }
        assert_eq!(candidate_to_global(&cands, 4), None);
        assert_eq!(period_labels(&cands, &[9, 2, 40]), vec![1, 0, 3]);
    }
}

//! What a model sees of an alignment stage. The scanning model sees all Q
//! pilots of a scan. The tracking model sees S pilots: those of a tracking
//! stage, or, for a scan stage, the candidate set its strategy would pick
//! around the scan's strongest beam (direction from the previous stage), so
//! scans and tracking stages look alike to it.
//! Each stage's pilots are divided by their largest magnitude (the model
//! learns beam patterns, not path loss; the scaling is causal).

use aoba_protocol::{candidate_set, CandidateStrategy, Direction, Stage};
use serde::{Deserialize, Serialize};

/// The beams a model takes from each stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PilotView {
    /// All Q beams (only scan stages).
    Scanning {
        /// Codebook size Q.
        beams: usize,
    },
    /// S candidate beams.
    Tracking {
        /// Candidate beams S.
        beams: usize,
        /// The candidate strategy the model is trained for.
        strategy: CandidateStrategy,
    },
}

impl PilotView {
    /// Number of beams the model takes per stage.
    pub fn beams(&self) -> usize {
        match self {
            Self::Scanning { beams } | Self::Tracking { beams, .. } => *beams,
        }
    }

    /// The (global beam, pilot re, pilot im) the model sees of `stage`
    /// (`previous` is the stage before it, if any), or `None` when the stage
    /// cannot give this view (a tracking stage to a scanning model).
    pub fn of(
        &self,
        stage: &Stage,
        previous: Option<&Stage>,
        codebook_beams: usize,
    ) -> Option<(Vec<usize>, Vec<f32>, Vec<f32>)> {
        let n = self.beams();
        let idx: Vec<usize> = match self {
            _ if stage.probed.len() == n => (0..n).collect(),
            Self::Tracking { strategy, .. } if stage.probed.len() == codebook_beams => {
                let c = stage.strongest_beam();
                let dir = previous.map_or(Direction::Unknown, |p| {
                    Direction::of_change(p.strongest_beam(), c)
                });
                // Indices into a full scan are the beam numbers themselves.
                candidate_set(*strategy, c, dir, n, codebook_beams)
            }
            _ => return None,
        };
        let beams: Vec<usize> = idx.iter().map(|&i| stage.probed[i]).collect();
        let scale = idx
            .iter()
            .map(|&i| stage.pilots[i].norm())
            .fold(0.0f32, f32::max);
        let s = if scale > 0.0 { 1.0 / scale } else { 1.0 };
        let re = idx.iter().map(|&i| stage.pilots[i].re * s).collect();
        let im = idx.iter().map(|&i| stage.pilots[i].im * s).collect();
        Some((beams, re, im))
    }

    /// Model input `[2, P, beams]` (all real parts, then all imaginary parts)
    /// of `stages`, and the global beams of the last stage's view; `before`
    /// is the stage preceding the window, if any.
    pub fn window(
        &self,
        stages: &[Stage],
        before: Option<&Stage>,
        codebook_beams: usize,
    ) -> Option<(Vec<f32>, Vec<usize>)> {
        let n = self.beams();
        let p = stages.len();
        let mut out = vec![0.0f32; 2 * p * n];
        let mut last = Vec::new();
        for (j, st) in stages.iter().enumerate() {
            let prev = if j == 0 { before } else { Some(&stages[j - 1]) };
            let (beams, re, im) = self.of(st, prev, codebook_beams)?;
            out[j * n..(j + 1) * n].copy_from_slice(&re);
            out[(p + j) * n..(p + j + 1) * n].copy_from_slice(&im);
            last = beams;
        }
        Some((out, last))
    }
}

//! What a model sees of an alignment stage. The scanning model sees all Q
//! pilots of a scan. The tracking model sees S pilots: those of a tracking
//! stage, or, for a scan stage, the candidate set its strategy would pick
//! around the scan's strongest beam (direction from the previous stage), so
//! scans and tracking stages look alike to it.
//! Each stage's pilots are divided by their largest magnitude (the model
//! learns beam patterns, not path loss; the scaling is causal).
//!
//! Two encodings of a stage ([`PilotEncoding`]): the authors' real and imaginary
//! parts, or a phase-free one (magnitude, power in dB below the strongest pilot,
//! and the global beam index of each column). The channel's common phase turns a
//! full cycle per wavelength of path-length change, so it carries no beam
//! information; the phase-free encoding removes it and tells a tracking model
//! where in the codebook its window lies.

use aoba_protocol::{candidate_set, CandidateStrategy, Direction, Stage};
use serde::{Deserialize, Serialize};

/// How a stage's pilots become model input channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PilotEncoding {
    /// Two channels: real and imaginary part over the largest magnitude (the authors').
    #[default]
    ReIm,
    /// Three phase-free channels: magnitude over the largest magnitude; power in dB
    /// below the strongest pilot, `1 + dB / 40` clipped at 0; global beam index over
    /// `Q - 1`. A common phase rotation of the stage leaves it unchanged.
    Power,
    /// The three [`PilotEncoding::Power`] channels and two physical ones, the same
    /// on every beam of the stage: the fractional beam of the power peak
    /// ([`Stage::fractional_peak`]) over `Q - 1`, and its change since the previous stage in
    /// the same unit times the bump head's drift gain (0 without one). Also phase-free.
    Physics,
}

impl std::str::FromStr for PilotEncoding {
    type Err = String;

    /// `re-im`, `power` or `physics`.
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "re-im" => Ok(Self::ReIm),
            "power" => Ok(Self::Power),
            "physics" => Ok(Self::Physics),
            other => Err(format!(
                "encoding `{other}`: expected re-im, power or physics"
            )),
        }
    }
}

impl PilotEncoding {
    /// Input channels of this encoding.
    pub fn channels(&self) -> usize {
        match self {
            Self::ReIm => 2,
            Self::Power => 3,
            Self::Physics => 5,
        }
    }
}

/// Floor of the dB channel of [`PilotEncoding::Power`]: 40 dB below the strongest pilot.
const POWER_FLOOR_DB: f32 = 40.0;

/// The beams a model takes from each stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PilotView {
    /// All Q beams (only scan stages).
    Scanning {
        /// Codebook size Q.
        beams: usize,
        /// Input encoding (absent in older files: the authors' real/imaginary parts).
        #[serde(default)]
        encoding: PilotEncoding,
    },
    /// S candidate beams.
    Tracking {
        /// Candidate beams S.
        beams: usize,
        /// The candidate strategy the model is trained for.
        strategy: CandidateStrategy,
        /// Input encoding (absent in older files: the authors' real/imaginary parts).
        #[serde(default)]
        encoding: PilotEncoding,
    },
}

impl PilotView {
    /// The authors' all-beam view (real and imaginary parts).
    pub fn scanning(beams: usize) -> Self {
        Self::Scanning {
            beams,
            encoding: PilotEncoding::ReIm,
        }
    }

    /// The authors' tracking view (real and imaginary parts).
    pub fn tracking(beams: usize, strategy: CandidateStrategy) -> Self {
        Self::Tracking {
            beams,
            strategy,
            encoding: PilotEncoding::ReIm,
        }
    }

    /// The same view with another encoding.
    pub fn with_encoding(mut self, e: PilotEncoding) -> Self {
        match &mut self {
            Self::Scanning { encoding, .. } | Self::Tracking { encoding, .. } => *encoding = e,
        }
        self
    }

    /// Number of beams the model takes per stage.
    pub fn beams(&self) -> usize {
        match self {
            Self::Scanning { beams, .. } | Self::Tracking { beams, .. } => *beams,
        }
    }

    /// The input encoding.
    pub fn encoding(&self) -> PilotEncoding {
        match self {
            Self::Scanning { encoding, .. } | Self::Tracking { encoding, .. } => *encoding,
        }
    }

    /// Input channels per beam (2 or 3, see [`PilotEncoding`]).
    pub fn channels(&self) -> usize {
        self.encoding().channels()
    }

    /// The global beams the model sees of `stage` and their input channels
    /// (`channels()` rows of `beams()` values; `previous` is the stage before it,
    /// if any), or `None` when the stage cannot give this view (a tracking stage
    /// to a scanning model).
    pub fn of(
        &self,
        stage: &Stage,
        previous: Option<&Stage>,
        codebook_beams: usize,
    ) -> Option<(Vec<usize>, Vec<Vec<f32>>)> {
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
        let channels = match self.encoding() {
            PilotEncoding::ReIm => vec![
                idx.iter().map(|&i| stage.pilots[i].re * s).collect(),
                idx.iter().map(|&i| stage.pilots[i].im * s).collect(),
            ],
            PilotEncoding::Power | PilotEncoding::Physics => {
                let mag: Vec<f32> = idx.iter().map(|&i| stage.pilots[i].norm() * s).collect();
                let db = mag
                    .iter()
                    .map(|&m| {
                        let db = 20.0 * m.max(1e-30).log10();
                        (1.0 + db / POWER_FLOOR_DB).max(0.0)
                    })
                    .collect();
                let span = codebook_beams.saturating_sub(1).max(1) as f32;
                let pos = beams.iter().map(|&b| b as f32 / span).collect();
                if self.encoding() == PilotEncoding::Power {
                    vec![mag, db, pos]
                } else {
                    let peak = stage.fractional_peak() / span;
                    let drift = previous.map_or(0.0, |p| {
                        crate::spec::bump::DRIFT_GAIN * (peak - p.fractional_peak() / span)
                    });
                    vec![mag, db, pos, vec![peak; n], vec![drift; n]]
                }
            }
        };
        Some((beams, channels))
    }

    /// Model input `[channels, P, beams]` (channel by channel, each pilot by
    /// pilot) of `stages`, and the global beams of every stage's view
    /// (`[P, beams]` row-major: the last `beams()` are the last stage's);
    /// `before` is the stage preceding the window, if any.
    pub fn window(
        &self,
        stages: &[Stage],
        before: Option<&Stage>,
        codebook_beams: usize,
    ) -> Option<(Vec<f32>, Vec<usize>)> {
        let n = self.beams();
        let p = stages.len();
        let mut out = vec![0.0f32; self.channels() * p * n];
        let mut seen = Vec::with_capacity(p * n);
        for (j, st) in stages.iter().enumerate() {
            let prev = if j == 0 { before } else { Some(&stages[j - 1]) };
            let (beams, channels) = self.of(st, prev, codebook_beams)?;
            if beams.len() != n {
                return None;
            }
            for (c, values) in channels.iter().enumerate() {
                out[(c * p + j) * n..(c * p + j + 1) * n].copy_from_slice(values);
            }
            seen.extend(beams);
        }
        Some((out, seen))
    }
}

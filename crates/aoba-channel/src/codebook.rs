//! DFT codebooks (the paper's `q/Q` form and the phase-centred form of the
//! authors' code), noise-free beam gains `|h^T f_q|^2` and the best beam.

use crate::error::{ChannelError, Result};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which DFT codebook.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CodebookKind {
    /// `f_q[m] = exp(-j m psi_q) / sqrt(M)`, `psi_q = -pi + 2 pi (q + 0.5) / Q`:
    /// beam index grows monotonically with `sin(azimuth)`.
    #[default]
    Centered,
    /// The paper's `f_q[m] = exp(j 2 pi m q / Q) / sqrt(M)`.
    Paper,
}

impl std::str::FromStr for CodebookKind {
    type Err = ChannelError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "centered" | "centred" => Ok(Self::Centered),
            "paper" => Ok(Self::Paper),
            _ => Err(ChannelError::param(
                "codebook",
                s,
                "expected `centered` or `paper`",
            )),
        }
    }
}

impl std::fmt::Display for CodebookKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Centered => "centered",
            Self::Paper => "paper",
        })
    }
}

/// Most beams of a codebook.
pub const MAX_BEAMS: usize = 65_535;
/// Most antennas of an array.
pub const MAX_ELEMENTS: usize = 65_535;
/// Most weights (beams x elements) of a codebook: 256 MiB of complex numbers.
pub const MAX_WEIGHTS: usize = 1 << 24;

/// A codebook of Q beams for an M-element array, stored row-major `[Q][M]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Codebook {
    kind: CodebookKind,
    beams: usize,
    elements: usize,
    weights: Vec<Complex64>,
}

impl Codebook {
    /// A DFT codebook with `beams` beams for `elements` antennas.
    pub fn dft(kind: CodebookKind, beams: usize, elements: usize) -> Result<Codebook> {
        if beams == 0 {
            return Err(ChannelError::param("beams", beams, "must be positive"));
        }
        if elements == 0 {
            return Err(ChannelError::param(
                "elements",
                elements,
                "must be positive",
            ));
        }
        if beams > MAX_BEAMS {
            return Err(ChannelError::param(
                "beams",
                beams,
                format!("at most {MAX_BEAMS}"),
            ));
        }
        if elements > MAX_ELEMENTS {
            return Err(ChannelError::param(
                "elements",
                elements,
                format!("at most {MAX_ELEMENTS}"),
            ));
        }
        if beams * elements > MAX_WEIGHTS {
            return Err(ChannelError::param(
                "beams x elements",
                format!("{beams} x {elements}"),
                format!("at most {MAX_WEIGHTS} weights"),
            ));
        }
        let norm = 1.0 / (elements as f64).sqrt();
        let mut weights = Vec::with_capacity(beams * elements);
        for q in 0..beams {
            let step = match kind {
                CodebookKind::Paper => 2.0 * PI * q as f64 / beams as f64,
                CodebookKind::Centered => -(-PI + 2.0 * PI * (q as f64 + 0.5) / beams as f64),
            };
            for m in 0..elements {
                weights.push(Complex64::from_polar(norm, step * m as f64));
            }
        }
        Ok(Codebook {
            kind,
            beams,
            elements,
            weights,
        })
    }

    /// Which form.
    pub fn kind(&self) -> CodebookKind {
        self.kind
    }
    /// Number of beams Q.
    pub fn beams(&self) -> usize {
        self.beams
    }
    /// Number of antennas M.
    pub fn elements(&self) -> usize {
        self.elements
    }
    /// Weights of beam `q`.
    pub fn beam(&self, q: usize) -> &[Complex64] {
        &self.weights[q * self.elements..(q + 1) * self.elements]
    }

    /// Noise-free beamformed response `h^T f_q` for every beam.
    pub fn responses(&self, h: &[Complex64]) -> Vec<Complex64> {
        assert_eq!(
            h.len(),
            self.elements,
            "channel length must equal the array size"
        );
        (0..self.beams)
            .map(|q| self.beam(q).iter().zip(h).map(|(f, h)| f * h).sum())
            .collect()
    }

    /// Noise-free beam gains `|h^T f_q|^2`.
    pub fn gains(&self, h: &[Complex64]) -> Vec<f64> {
        self.responses(h).iter().map(|r| r.norm_sqr()).collect()
    }
}

/// Index of the largest gain (the first one on ties).
pub fn best_beam(gains: &[f64]) -> usize {
    let mut best = 0;
    for (i, g) in gains.iter().enumerate() {
        if *g > gains[best] {
            best = i;
        }
    }
    best
}

/// Gains divided by their maximum (all zeros stay zeros).
pub fn normalized(gains: &[f64]) -> Vec<f64> {
    let m = gains.iter().cloned().fold(0.0, f64::max);
    if m > 0.0 {
        gains.iter().map(|g| g / m).collect()
    } else {
        gains.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::array::Ula;

    #[test]
    fn beams_are_orthonormal() {
        for kind in [CodebookKind::Centered, CodebookKind::Paper] {
            let cb = Codebook::dft(kind, 64, 64).unwrap();
            for (a, b) in [(0, 0), (3, 3), (0, 1), (5, 40)] {
                let ip: Complex64 = cb
                    .beam(a)
                    .iter()
                    .zip(cb.beam(b))
                    .map(|(x, y)| x * y.conj())
                    .sum();
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((ip.norm() - want).abs() < 1e-9, "{kind} {a} {b}");
            }
        }
    }

    #[test]
    fn centred_beam_points_where_expected() {
        // Beam q peaks at sin(az) = -1 + (2q + 1) / Q on the horizon.
        let ula = Ula::default();
        let cb = Codebook::dft(CodebookKind::Centered, 64, 64).unwrap();
        for q in [0usize, 10, 31, 32, 63] {
            let s = -1.0 + (2.0 * q as f64 + 1.0) / 64.0;
            let h = ula.steering(s.asin().to_degrees(), 90.0);
            let g = cb.gains(&h);
            assert_eq!(best_beam(&g), q);
            assert!((g[q] - 64.0).abs() < 1e-6, "full array gain M");
        }
        // The paper's codebook: beam 0 is broadside.
        let cb = Codebook::dft(CodebookKind::Paper, 64, 64).unwrap();
        assert_eq!(best_beam(&cb.gains(&ula.steering(0.0, 90.0))), 0);
    }
}

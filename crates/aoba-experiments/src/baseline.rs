//! The classical baselines a user picks by name (`aoba predict --baseline`,
//! `aoba evaluate --baseline`), made into [`Method`]s on the array, codebook
//! and period of a data set.

use crate::methods::{self, Method};
use anyhow::Result;
use aoba_channel::{Codebook, Ula};
use aoba_dataset::DatasetSpec;
use aoba_protocol::AlignerConfig;
use aoba_protocol::WindowOracle;
use std::sync::Arc;

/// A classical baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Baseline {
    /// Hold the strongest probed beam of the last stage.
    Hold,
    /// The EKF angle tracker on the probed beams.
    Ekf,
    /// ARIMA on the series of strongest probed beams.
    Arima,
    /// The fractional power peak carried along at the measured drift.
    Drift,
    /// The truly best probed beam (genie; with genie-centred windows it is the
    /// ceiling of the tracking design).
    WindowOracle,
}

impl std::str::FromStr for Baseline {
    type Err = String;

    /// `hold`, `ekf`, `arima`, `drift` or `window-oracle` (also spelled
    /// `window_oracle`, as in Python).
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "hold" => Ok(Self::Hold),
            "ekf" => Ok(Self::Ekf),
            "arima" => Ok(Self::Arima),
            "drift" => Ok(Self::Drift),
            "window-oracle" | "window_oracle" => Ok(Self::WindowOracle),
            other => Err(format!(
                "baseline `{other}`: expected hold, ekf, arima, drift or window-oracle"
            )),
        }
    }
}

impl Baseline {
    /// The protocol the baseline runs under unless told otherwise: the
    /// default one, with genie-centred windows for the window oracle.
    pub fn default_aligner(self) -> AlignerConfig {
        AlignerConfig {
            genie_candidates: self == Self::WindowOracle,
            ..AlignerConfig::default()
        }
    }

    /// The baseline as a method under `aligner`, on the array, codebook and
    /// period T of `spec`.
    pub fn method(self, spec: &DatasetSpec, aligner: AlignerConfig) -> Result<Method> {
        let cb = Codebook::dft(spec.codebook, spec.beams, spec.elements)?;
        let ula = Ula {
            elements: spec.elements,
            spacing_wavelengths: spec.spacing_wavelengths,
        };
        Ok(match self {
            Self::Hold => methods::hold_last_beam(aligner),
            Self::Ekf => methods::ekf(cb, ula, spec.period_s, aligner),
            Self::Arima => methods::arima(aligner),
            Self::Drift => methods::drift(aligner),
            Self::WindowOracle => Method::new(
                "window oracle (genie)",
                Arc::new(|| Box::new(WindowOracle)),
                aligner,
            ),
        })
    }
}

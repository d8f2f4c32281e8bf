//! The methods compared: a predictor (made fresh per trajectory and thread)
//! paired with an aligner configuration, and whether it reads ground truth.

use aoba_channel::{Codebook, Ula};
use aoba_protocol::{AlignError, AlignerConfig, BeamPredictor, PilotReport, SwitchingRule};
use aoba_protocol::{ArimaPredictor, DriftTracker, HoldLastBeam, Oracle, WindowOracle};
use aoba_protocol::{EkfConfig, EkfPredictor};
use std::sync::Arc;

/// Makes a fresh predictor.
pub type Factory = Arc<dyn Fn() -> Box<dyn BeamPredictor> + Send + Sync>;

/// One method of a comparison.
#[derive(Clone)]
pub struct Method {
    /// Name in tables and plots.
    pub name: String,
    /// Predictor factory.
    pub factory: Factory,
    /// Protocol settings.
    pub aligner: AlignerConfig,
}

impl Method {
    /// A method from its parts.
    pub fn new(name: impl Into<String>, factory: Factory, aligner: AlignerConfig) -> Self {
        Self {
            name: name.into(),
            factory,
            aligner,
        }
    }
    /// Checks, before any run, that the protocol settings are in range and that
    /// the predictor can run under them on a codebook of `beams` beams as it was
    /// made (a model under the tracking count it was trained for): the error
    /// says why and what would work.
    pub fn check(&self, beams: usize) -> Result<(), AlignError> {
        self.aligner.validate()?;
        let probe = (self.factory)();
        match probe.unfit(&self.aligner, beams) {
            Some(message) => Err(AlignError::Unfit {
                name: probe.name(),
                message,
            }),
            None => Ok(()),
        }
    }
    /// True when running it reads ground truth (oracle or genie ablation).
    pub fn uses_genie(&self) -> bool {
        self.aligner.needs_genie() || (self.factory)().needs_genie()
    }
}

/// Always scan, hold the strongest measured beam (no prediction).
pub fn scan_every_period() -> Method {
    Method::new(
        "scan every T (no prediction)",
        Arc::new(|| Box::new(HoldLastBeam)),
        AlignerConfig {
            switching: SwitchingRule::AlwaysScan,
            ..AlignerConfig::default()
        },
    )
}

/// Hold the last measured beam, with the given protocol.
pub fn hold_last_beam(aligner: AlignerConfig) -> Method {
    Method::new(
        "hold last beam",
        Arc::new(|| Box::new(HoldLastBeam)),
        aligner,
    )
}

/// The oracle.
pub fn oracle() -> Method {
    Method::new(
        "oracle (genie)",
        Arc::new(|| Box::new(Oracle)),
        AlignerConfig {
            switching: SwitchingRule::AlwaysScan,
            ..AlignerConfig::default()
        },
    )
}

/// The window oracle (genie): the truly best beam among those probed, with the given
/// protocol (with `genie_candidates`, the ceiling of a tracking design).
pub fn window_oracle(aligner: AlignerConfig) -> Method {
    Method::new(
        "window oracle (genie, track)",
        Arc::new(|| Box::new(WindowOracle)),
        aligner,
    )
}

/// The EKF tracker with the given protocol (on RSRP reports, its magnitude-only variant).
pub fn ekf(codebook: Codebook, ula: Ula, period_s: f64, aligner: AlignerConfig) -> Method {
    let cfg = EkfConfig {
        period_s,
        magnitude_only: matches!(aligner.report, PilotReport::Rsrp { .. }),
        ..EkfConfig::default()
    };
    // One grid table for every trajectory's tracker (building it is 2/grid_step x Q x N
    // complex exponentials, once per run instead of once per trajectory).
    let fresh = EkfPredictor::new(codebook, ula, cfg);
    Method::new("EKF", Arc::new(move || Box::new(fresh.clone())), aligner)
}

/// The constant-velocity drift tracker with the given protocol.
pub fn drift(aligner: AlignerConfig) -> Method {
    Method::new(
        "constant-velocity drift",
        Arc::new(|| Box::new(DriftTracker)),
        aligner,
    )
}

/// The ARIMA baseline with the given protocol. Every trajectory's predictor
/// shares one table of the forecasts fitted so far (a fit is a pure function
/// of its series, so a series is fitted once per method).
pub fn arima(aligner: AlignerConfig) -> Method {
    let shared = ArimaPredictor::default();
    Method::new("ARIMA", Arc::new(move || Box::new(shared.clone())), aligner)
}

#[cfg(test)]
mod tests {
    use super::*;
    use aoba_protocol::{Genie, PredictionContext};

    /// A predictor made for 7 tracking beams only.
    struct SevenOnly;

    impl BeamPredictor for SevenOnly {
        fn name(&self) -> String {
            "seven".into()
        }
        fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
            vec![0; ctx.taus.len()]
        }
        fn unfit(&self, config: &AlignerConfig, _: usize) -> Option<String> {
            (config.tracking_beams != 7).then(|| "made for 7 tracking beams".to_string())
        }
    }

    #[test]
    fn check_refuses_a_predictor_that_cannot_run_under_the_protocol() {
        let m = |s| {
            Method::new(
                "seven",
                Arc::new(|| Box::new(SevenOnly)),
                AlignerConfig {
                    tracking_beams: s,
                    ..AlignerConfig::default()
                },
            )
        };
        let e = m(11).check(64).unwrap_err();
        assert!(
            matches!(&e, AlignError::Unfit { name, .. } if name == "seven"),
            "{e}"
        );
        assert!(e.to_string().contains("made for 7 tracking beams"), "{e}");
        m(7).check(64).unwrap();
        // Out-of-range settings are refused first.
        assert!(matches!(
            m(0).check(64),
            Err(AlignError::InvalidConfig { .. })
        ));
    }
}

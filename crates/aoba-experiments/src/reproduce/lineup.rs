//! The methods `reproduce` compares: the 1 s line-up of Fig. 5 (full scanning
//! every period against tracking at the same overhead as AOBA), the candidate
//! strategies of Fig. 4, and the switching rules of the 4 s runs (Fig. 6,
//! Table II).

use super::config::ReproduceConfig;
use super::models::LearnedModels;
use crate::methods::{self, Method};
use anyhow::Result;
use aoba_channel::{Codebook, Ula};
use aoba_dataset::{DatasetKind, DatasetSpec};
use aoba_protocol::{AlignerConfig, CandidateStrategy, GainSource, PilotReport, SwitchingRule};

/// The uneven candidate strategy (J0 = 2) of AOBA's tracking.
pub(super) const UNEVEN: CandidateStrategy = CandidateStrategy::Uneven { j0: 2 };

/// What the classical baselines need to know of the array, the codebook and
/// the period, taken from the data-set spec every test set of `reproduce` has.
pub(super) struct Lineup<'a> {
    cfg: &'a ReproduceConfig,
    models: &'a dyn LearnedModels,
    spec: DatasetSpec,
    codebook: Codebook,
    ula: Ula,
}

fn named(mut m: Method, name: impl Into<String>) -> Method {
    m.name = name.into();
    m
}

impl<'a> Lineup<'a> {
    /// The line-up of `cfg` and `models`, on the array and codebook of the
    /// default test-set spec.
    pub(super) fn new(cfg: &'a ReproduceConfig, models: &'a dyn LearnedModels) -> Result<Self> {
        let spec = DatasetSpec::new(DatasetKind::Test, 10.0, 0);
        let codebook = Codebook::dft(spec.codebook, spec.beams, spec.elements)?;
        let ula = Ula {
            elements: spec.elements,
            spacing_wavelengths: spec.spacing_wavelengths,
        };
        Ok(Self {
            cfg,
            models,
            spec,
            codebook,
            ula,
        })
    }

    /// The protocol with `switching` and the run's S tracking beams.
    pub(super) fn aligner(&self, switching: SwitchingRule) -> AlignerConfig {
        AlignerConfig {
            switching,
            tracking_beams: self.cfg.tracking_beams,
            ..AlignerConfig::default()
        }
    }

    /// Tracking only: the first period scans.
    pub(super) fn track(&self) -> AlignerConfig {
        self.aligner(SwitchingRule::None)
    }

    /// A full scan every period.
    fn scan(&self) -> AlignerConfig {
        self.aligner(SwitchingRule::AlwaysScan)
    }

    /// The EKF under `aligner`, tracking at the period T of the spec.
    fn ekf(&self, aligner: AlignerConfig) -> Method {
        methods::ekf(self.codebook.clone(), self.ula, self.spec.period_s, aligner)
    }

    /// The methods of the 1 s comparison (Fig. 5, 7 and the KPI table).
    pub(super) fn one_second(&self) -> Vec<Method> {
        let models = self.models;
        let (scan, track) = (self.scan(), self.track());
        let mut one_s: Vec<Method> = vec![methods::oracle()];
        // Full scanning every period.
        if let Some(f) = models.scanning() {
            one_s.push(Method::new("ODE-LSTM (scan every T)", f, scan.clone()));
        }
        if let Some(f) = models.tracking(UNEVEN) {
            one_s.push(Method::new(
                "AOBA ODE-LSTM (track, uneven)",
                f,
                track.clone(),
            ));
        }
        if let Some(f) = models.paper_tracking() {
            one_s.push(Method::new(
                "AOBA ODE-LSTM, paper design (track, uneven)",
                f,
                track.clone(),
            ));
        }
        if let Some(f) = models.lstm() {
            one_s.push(Method::new("LSTM (scan every T)", f, scan.clone()));
        }
        one_s.push(named(methods::arima(scan.clone()), "ARIMA (scan every T)"));
        one_s.push(named(self.ekf(scan.clone()), "EKF (scan every T)"));
        one_s.push(methods::scan_every_period());
        one_s.push(named(
            methods::drift(scan.clone()),
            "constant-velocity drift (scan every T)",
        ));
        // The same overhead as AOBA: the same measured candidate windows (uneven) and no
        // scan after the first (FACTS §6, the authors' `few_beam` baselines).
        if let Some(f) = models.lstm_tracking() {
            one_s.push(Method::new("LSTM (track, uneven)", f, track.clone()));
        }
        one_s.push(named(self.ekf(track.clone()), "EKF (track, uneven)"));
        one_s.push(named(
            methods::arima(track.clone()),
            "ARIMA (track, uneven)",
        ));
        one_s.push(named(
            methods::hold_last_beam(track.clone()),
            "hold (track, uneven)",
        ));
        one_s.push(named(
            methods::drift(track.clone()),
            "constant-velocity drift (track, uneven)",
        ));
        // The paper's windows (centred on the strongest measured beam, no other path
        // kept), for the learned tracker and the EKF: what the window rule adds.
        let paper = track.clone().with_paper_windows();
        if let Some(f) = models.tracking(UNEVEN) {
            one_s.push(Method::new(
                "AOBA ODE-LSTM (track, uneven, paper windows)",
                f,
                paper.clone(),
            ));
        }
        one_s.push(named(self.ekf(paper), "EKF (track, uneven, paper windows)"));
        // The same tracking rows fed 7-bit L1-RSRP reports instead of complex pilots.
        if let Some(rsrp) = PilotReport::rsrp_for(&self.spec.noise) {
            let reported = AlignerConfig {
                report: rsrp,
                ..track.clone()
            };
            if let Some(f) = models.tracking(UNEVEN) {
                one_s.push(Method::new(
                    "AOBA ODE-LSTM (track, uneven, RSRP reports)",
                    f,
                    reported.clone(),
                ));
            }
            one_s.push(named(
                self.ekf(reported.clone()),
                "EKF (track, uneven, RSRP reports)",
            ));
            one_s.push(named(
                methods::drift(reported),
                "constant-velocity drift (track, uneven, RSRP reports)",
            ));
        }
        // The ceiling of the tracking design: windows centred on the true best beam,
        // the best beam inside the window at every instant.
        one_s.push(methods::window_oracle(AlignerConfig {
            genie_candidates: true,
            ..track
        }));
        one_s
    }

    /// The tracking model of candidate strategy `st` (Fig. 4), when there is one.
    pub(super) fn candidates(&self, st: CandidateStrategy) -> Option<Method> {
        let f = self.models.tracking(st)?;
        Some(Method::new(
            format!("{st}"),
            f,
            AlignerConfig {
                strategy: st,
                ..self.track()
            },
        ))
    }

    /// The switching rules of the 4 s runs (Fig. 6, Table II): AOBA's tracker
    /// under each rule (the EKF when there is no tracking model), then full scanning.
    pub(super) fn long(&self) -> Vec<Method> {
        let models = self.models;
        let periodic = SwitchingRule::Periodic {
            every: self.cfg.periodic_every,
        };
        let mut rules: Vec<Method> = Vec::new();
        let tracker = models.tracking(UNEVEN);
        let with = |name: &str, sw: SwitchingRule| -> Method {
            match &tracker {
                Some(f) => Method::new(format!("AOBA {name}"), f.clone(), self.aligner(sw)),
                None => named(self.ekf(self.aligner(sw)), format!("EKF {name}")),
            }
        };
        rules.push(with("track only", SwitchingRule::None));
        rules.push(with("periodic", periodic));
        let mut paper = with("periodic, paper windows", periodic);
        paper.aligner = paper.aligner.with_paper_windows();
        rules.push(paper);
        for (name, rule) in triggered_rules() {
            rules.push(with(&name, rule));
        }
        rules.push(with(
            "adaptive (measured gain)",
            SwitchingRule::Adaptive {
                gain: GainSource::Measured,
            },
        ));
        rules.push(with(
            "adaptive (genie gain)",
            SwitchingRule::Adaptive {
                gain: GainSource::Genie,
            },
        ));
        // The authors' code: candidates centred on the true best beam (ablation).
        let mut genie_centre = with("periodic, genie candidates", periodic);
        genie_centre.aligner.genie_candidates = true;
        rules.push(genie_centre);
        if let Some(f) = models.scanning() {
            rules.push(Method::new("ODE-LSTM scan every T", f, self.scan()));
        }
        rules.push(methods::scan_every_period());
        rules
    }
}

/// The realisable triggered rules `reproduce` compares (gain against overhead).
pub fn triggered_rules() -> Vec<(String, SwitchingRule)> {
    let mut out = Vec::new();
    for (drop_db, edge, max_track) in [
        (3.0, true, 0),
        (3.0, true, 7),
        (6.0, true, 7),
        (3.0, false, 7),
    ] {
        let rule = SwitchingRule::Triggered {
            drop_db,
            edge,
            max_track,
        };
        out.push((format!("{rule}"), rule));
    }
    out
}

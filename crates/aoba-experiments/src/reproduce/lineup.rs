//! The methods `reproduce` compares: the 1 s line-up of Fig. 5 (full scanning
//! every period against tracking at the same overhead as AOBA), the candidate
//! strategies of Fig. 4, and the switching rules of the 4 s runs (Fig. 6,
//! Table II).

use super::config::ReproduceConfig;
use super::models::LearnedModels;
use crate::methods::{self, Factory, Method};
use anyhow::{bail, Result};
use aoba_channel::{Codebook, Ula};
use aoba_dataset::{DatasetKind, DatasetSpec};
use aoba_protocol::{AlignerConfig, CandidateStrategy, GainSource, PilotReport, SwitchingRule};

/// AOBA's candidate strategy, the paper's: uneven with J0 = 2.
pub(super) const UNEVEN: CandidateStrategy = aoba_protocol::PAPER_STRATEGY;

/// A row of a line-up: a classical method, or a learned one as trained with
/// each seed (the same name and protocol, one factory per seed).
#[derive(Clone)]
pub(super) struct Row {
    /// The method of each seed; a classical row has one.
    pub(super) seeds: Vec<Method>,
    /// Whether the predictor is learned (depends on the training seed).
    pub(super) learned: bool,
}

impl Row {
    /// A method that does not depend on the training seed.
    pub(super) fn classical(m: Method) -> Self {
        Self {
            seeds: vec![m],
            learned: false,
        }
    }
    /// The method of seed 0 (the name, the protocol).
    pub(super) fn method(&self) -> &Method {
        &self.seeds[0]
    }
    /// This row with `f` applied to the protocol of every seed.
    fn with_aligner(mut self, f: impl Fn(&mut AlignerConfig)) -> Self {
        for m in &mut self.seeds {
            f(&mut m.aligner);
        }
        self
    }
}

/// Which models a provider offers, in a fixed order, to check that every seed
/// offers the same.
fn offered(m: &dyn LearnedModels) -> [bool; 8] {
    [
        m.tracking(CandidateStrategy::Even).is_some(),
        m.tracking(UNEVEN).is_some(),
        m.tracking(CandidateStrategy::Interleaved).is_some(),
        m.scanning().is_some(),
        m.lstm().is_some(),
        m.lstm_tracking().is_some(),
        m.paper_tracking().is_some(),
        m.transfer_tracking().is_some(),
    ]
}

/// What the classical baselines need to know of the array, the codebook and
/// the period, taken from the data-set spec every test set of `reproduce` has.
pub(super) struct Lineup<'a> {
    cfg: &'a ReproduceConfig,
    /// The models of each training seed (seed 0 first).
    models: Vec<&'a dyn LearnedModels>,
    spec: DatasetSpec,
    codebook: Codebook,
    ula: Ula,
    /// The window oracle's one factory, shared by the 1 s tracking ceiling and Fig. 4's,
    /// so that the uneven one is recognised as the same run and not evaluated twice.
    window_oracle: Factory,
}

/// The best probed beam of AOBA's own (measured) windows at every instant.
pub(super) const TRACKING_CEILING: &str = "tracking ceiling (genie)";

fn named(mut m: Method, name: impl Into<String>) -> Method {
    m.name = name.into();
    m
}

impl<'a> Lineup<'a> {
    /// The line-up of `cfg` and `models`, on the array and codebook of the
    /// default test-set spec.
    pub(super) fn new(cfg: &'a ReproduceConfig, models: &'a dyn LearnedModels) -> Result<Self> {
        if let Some(s) = models.tracking_beams() {
            if s != cfg.tracking_beams {
                bail!(
                    "the learned tracking models were trained on S = {s} beams but this run \
                     tracks with S = {}: train them for S = {} (TrainPlan::for_run) or run \
                     with tracking_beams = {s}",
                    cfg.tracking_beams,
                    cfg.tracking_beams
                );
            }
        }
        let mut seeds = vec![models];
        for k in 1..models.seeds() {
            let Some(m) = models.seed(k) else {
                bail!(
                    "the learned models claim {} seeds but have no seed {k}",
                    models.seeds()
                );
            };
            if offered(m) != offered(models) {
                bail!("the learned models of seed {k} are not the same models as seed 0's");
            }
            seeds.push(m);
        }
        let models = seeds;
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
            window_oracle: methods::window_oracle(AlignerConfig::default()).factory,
        })
    }

    /// The learned row `name` under `aligner`, of the factory `pick` takes from
    /// each seed's models; `None` when seed 0 offers none.
    fn learned(
        &self,
        name: impl Into<String>,
        pick: impl Fn(&dyn LearnedModels) -> Option<Factory>,
        aligner: &AlignerConfig,
    ) -> Option<Row> {
        let name = name.into();
        pick(self.models[0])?;
        Some(Row {
            seeds: self
                .models
                .iter()
                .filter_map(|&m| pick(m))
                .map(|f| Method::new(name.clone(), f, aligner.clone()))
                .collect(),
            learned: true,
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
    pub(super) fn one_second(&self) -> Vec<Row> {
        let (scan, track) = (self.scan(), self.track());
        let c = Row::classical;
        let mut one_s: Vec<Row> = vec![c(methods::oracle())];
        // Full scanning every period.
        one_s.extend(self.learned("ODE-LSTM (scan every T)", |m| m.scanning(), &scan));
        one_s.extend(self.learned(
            "AOBA ODE-LSTM (track, uneven)",
            |m| m.tracking(UNEVEN),
            &track,
        ));
        if let Some((label, _)) = self.models[0].transfer_tracking() {
            one_s.extend(self.learned(
                format!("AOBA ODE-LSTM (track, uneven, trained on {label})"),
                |m| m.transfer_tracking().map(|t| t.1),
                &track,
            ));
        }
        one_s.extend(self.learned(
            "AOBA ODE-LSTM, paper design (track, uneven)",
            |m| m.paper_tracking(),
            &track,
        ));
        one_s.extend(self.learned("LSTM (scan every T)", |m| m.lstm(), &scan));
        one_s.push(c(named(
            methods::arima(scan.clone()),
            "ARIMA (scan every T)",
        )));
        one_s.push(c(named(self.ekf(scan.clone()), "EKF (scan every T)")));
        one_s.push(c(methods::scan_every_period()));
        one_s.push(c(named(
            methods::drift(scan.clone()),
            "constant-velocity drift (scan every T)",
        )));
        // The same overhead as AOBA: the same measured candidate windows (uneven) and no
        // scan after the first (FACTS §6, the authors' `few_beam` baselines).
        one_s.extend(self.learned("LSTM (track, uneven)", |m| m.lstm_tracking(), &track));
        one_s.push(c(named(self.ekf(track.clone()), "EKF (track, uneven)")));
        one_s.push(c(named(
            methods::arima(track.clone()),
            "ARIMA (track, uneven)",
        )));
        one_s.push(c(named(
            methods::hold_last_beam(track.clone()),
            "hold (track, uneven)",
        )));
        one_s.push(c(named(
            methods::drift(track.clone()),
            "constant-velocity drift (track, uneven)",
        )));
        // The paper's windows (centred on the strongest measured beam, no other path
        // kept), for the learned tracker and the EKF: what the window rule adds.
        let paper = track.clone().with_paper_windows();
        one_s.extend(self.learned(
            "AOBA ODE-LSTM (track, uneven, paper windows)",
            |m| m.tracking(UNEVEN),
            &paper,
        ));
        one_s.push(c(named(
            self.ekf(paper),
            "EKF (track, uneven, paper windows)",
        )));
        // The same tracking rows fed 7-bit L1-RSRP reports instead of complex pilots.
        if let Some(rsrp) = PilotReport::rsrp_for(&self.spec.noise) {
            let reported = AlignerConfig {
                report: rsrp,
                ..track.clone()
            };
            one_s.extend(self.learned(
                "AOBA ODE-LSTM (track, uneven, RSRP reports)",
                |m| m.tracking(UNEVEN),
                &reported,
            ));
            one_s.push(c(named(
                self.ekf(reported.clone()),
                "EKF (track, uneven, RSRP reports)",
            )));
            one_s.push(c(named(
                methods::drift(reported),
                "constant-velocity drift (track, uneven, RSRP reports)",
            )));
        }
        // The ceiling of every predictor that uses a beam AOBA's windows probed: the
        // truly best of them at every instant, in the windows chosen from measurements.
        one_s.push(c(Method::new(
            TRACKING_CEILING,
            self.window_oracle.clone(),
            track.clone(),
        )));
        // The same in windows centred on the true best beam (the authors' candidates):
        // not a bound of the realisable rows, whose windows it does not probe.
        one_s.push(c(named(
            methods::window_oracle(AlignerConfig {
                genie_candidates: true,
                ..track
            }),
            "genie-window oracle (genie)",
        )));
        one_s
    }

    /// The tracking model of candidate strategy `st` (Fig. 4), when there is one.
    pub(super) fn candidates(&self, st: CandidateStrategy) -> Option<Row> {
        let aligner = AlignerConfig {
            strategy: st,
            ..self.track()
        };
        self.learned(format!("{st}"), |m| m.tracking(st), &aligner)
    }

    /// The tracking ceiling of candidate strategy `st` (Fig. 4's windows): how often
    /// its window holds the true best beam, which bounds the strategy's accuracy.
    pub(super) fn ceiling(&self, st: CandidateStrategy) -> Row {
        let aligner = AlignerConfig {
            strategy: st,
            ..self.track()
        };
        Row::classical(Method::new(
            format!("tracking ceiling ({st})"),
            self.window_oracle.clone(),
            aligner,
        ))
    }

    /// The switching rules of the 4 s runs (Fig. 6, Table II): AOBA's tracker
    /// under each rule (the EKF when there is no tracking model), then full scanning.
    pub(super) fn long(&self) -> Vec<Row> {
        let periodic = SwitchingRule::Periodic {
            every: self.cfg.periodic_every,
        };
        let mut rules: Vec<Row> = Vec::new();
        let with = |name: &str, sw: SwitchingRule| -> Row {
            let aligner = self.aligner(sw);
            self.learned(format!("AOBA {name}"), |m| m.tracking(UNEVEN), &aligner)
                .unwrap_or_else(|| {
                    Row::classical(named(self.ekf(aligner.clone()), format!("EKF {name}")))
                })
        };
        rules.push(with("track only", SwitchingRule::None));
        rules.push(with("periodic", periodic));
        rules.push(
            with("periodic, paper windows", periodic)
                .with_aligner(|a| *a = a.clone().with_paper_windows()),
        );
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
        rules.push(
            with("periodic, genie candidates", periodic)
                .with_aligner(|a| a.genie_candidates = true),
        );
        rules.extend(self.learned("ODE-LSTM (scan every T)", |m| m.scanning(), &self.scan()));
        rules.push(Row::classical(methods::scan_every_period()));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::models::NoModels;
    use std::sync::Arc;

    /// Every tracking model and the all-beam ODE-LSTM, one factory for all.
    struct One(Factory, bool);
    impl LearnedModels for One {
        fn tracking(&self, _: CandidateStrategy) -> Option<Factory> {
            Some(self.0.clone())
        }
        fn scanning(&self) -> Option<Factory> {
            Some(self.0.clone())
        }
        fn lstm(&self) -> Option<Factory> {
            self.1.then(|| self.0.clone())
        }
        fn describe(&self) -> Vec<String> {
            vec![]
        }
    }

    /// `One` trained with three seeds; `odd` offers one more model in seed 2.
    struct Three(Vec<One>);
    impl Three {
        fn new(odd: bool) -> Self {
            Self(
                (0..3)
                    .map(|k| One(methods::oracle().factory, odd && k == 2))
                    .collect(),
            )
        }
    }
    impl LearnedModels for Three {
        fn tracking(&self, s: CandidateStrategy) -> Option<Factory> {
            self.0[0].tracking(s)
        }
        fn scanning(&self) -> Option<Factory> {
            self.0[0].scanning()
        }
        fn lstm(&self) -> Option<Factory> {
            self.0[0].lstm()
        }
        fn describe(&self) -> Vec<String> {
            vec![]
        }
        fn seeds(&self) -> usize {
            3
        }
        fn seed(&self, k: usize) -> Option<&dyn LearnedModels> {
            (k > 0).then(|| self.0.get(k).map(|m| m as &dyn LearnedModels))?
        }
    }

    #[test]
    fn learned_rows_have_a_method_per_seed_and_classical_rows_one() {
        let cfg = ReproduceConfig::quick();
        let models = Three::new(false);
        let lineup = Lineup::new(&cfg, &models).unwrap();
        let rows = lineup.one_second();
        let learned: Vec<&Row> = rows.iter().filter(|r| r.learned).collect();
        assert!(learned
            .iter()
            .any(|r| r.method().name == "AOBA ODE-LSTM (track, uneven)"));
        for r in &learned {
            assert_eq!(r.seeds.len(), 3, "{}", r.method().name);
            // Each seed its own factory, one name and protocol.
            assert!(!Arc::ptr_eq(&r.seeds[0].factory, &r.seeds[1].factory));
            assert!(r
                .seeds
                .iter()
                .all(|m| m.name == r.method().name && m.aligner == r.method().aligner));
        }
        assert!(rows
            .iter()
            .filter(|r| !r.learned)
            .all(|r| r.seeds.len() == 1));
        let long = lineup.long();
        let paper = long
            .iter()
            .find(|r| r.method().name == "AOBA periodic, paper windows")
            .unwrap();
        assert_eq!(paper.seeds.len(), 3);
        assert!(paper
            .seeds
            .iter()
            .all(|m| m.aligner == paper.method().aligner));
        assert_eq!(lineup.candidates(UNEVEN).unwrap().seeds.len(), 3);
        // Without models: only classical rows, and the 4 s rules run on the EKF.
        let none = Lineup::new(&cfg, &NoModels).unwrap();
        assert!(none.one_second().iter().all(|r| !r.learned));
        assert_eq!(none.long()[0].method().name, "EKF track only");
    }

    /// Models trained on S = 9 beams.
    struct NineBeams(Three);
    impl LearnedModels for NineBeams {
        fn tracking(&self, s: CandidateStrategy) -> Option<Factory> {
            self.0.tracking(s)
        }
        fn scanning(&self) -> Option<Factory> {
            None
        }
        fn lstm(&self) -> Option<Factory> {
            None
        }
        fn tracking_beams(&self) -> Option<usize> {
            Some(9)
        }
        fn describe(&self) -> Vec<String> {
            vec![]
        }
    }

    #[test]
    fn models_of_another_tracking_size_are_refused() {
        let mut cfg = ReproduceConfig::quick();
        let models = NineBeams(Three::new(false));
        let e = Lineup::new(&cfg, &models).err().unwrap().to_string();
        assert!(e.contains("S = 9") && e.contains("S = 11"), "{e}");
        cfg.tracking_beams = 9;
        assert!(Lineup::new(&cfg, &models).is_ok());
    }

    #[test]
    fn seeds_that_offer_other_models_are_an_error() {
        let cfg = ReproduceConfig::quick();
        let e = Lineup::new(&cfg, &Three::new(true)).err().unwrap();
        assert!(e.to_string().contains("seed 2"), "{e}");
    }
}

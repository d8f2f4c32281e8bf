//! Protocol tests on a synthetic single-path channel whose spatial frequency
//! moves linearly: overhead accounting, the EKF, switching through the
//! aligner, and that ground truth is only read by genie configurations.

use aoba_channel::{Codebook, CodebookKind, Ula};
use aoba_protocol::*;
use aoba_protocol::{EkfConfig, EkfPredictor};
use aoba_protocol::{HoldLastBeam, Oracle};
use num_complex::{Complex32, Complex64};
use std::cell::Cell;
use std::rc::Rc;

/// One path with `u(t) = u0 + rate t`, 10 periods of 100 ms, 99 instants each.
struct Truth {
    cb: Codebook,
    u0: f64,
    rate: f64,
    periods: usize,
    /// Scale the gain at the last instant of these periods (to trigger switching).
    fade: Vec<usize>,
    genie_calls: Cell<usize>,
}

/// The observable side of [`Truth`].
struct Linear {
    t: Rc<Truth>,
}

impl std::ops::Deref for Linear {
    type Target = Truth;
    fn deref(&self) -> &Truth {
        &self.t
    }
}

impl Linear {
    fn new(u0: f64, rate: f64) -> Self {
        Self::with_fade(u0, rate, vec![])
    }
    fn with_fade(u0: f64, rate: f64, fade: Vec<usize>) -> Self {
        Linear {
            t: Rc::new(Truth {
                cb: Codebook::dft(CodebookKind::Centered, 64, 64).unwrap(),
                u0,
                rate,
                periods: 10,
                fade,
                genie_calls: Cell::new(0),
            }),
        }
    }
}

impl Truth {
    fn u(&self, n: usize, tau: f64) -> f64 {
        self.u0 + self.rate * (n as f64 + tau) * 0.1
    }
    fn gains(&self, u: f64) -> Vec<f64> {
        let h = Ula::default().steering(u.asin().to_degrees(), 90.0);
        self.cb.gains(&h)
    }
    fn tau(k: usize) -> f64 {
        (k + 1) as f64 / 100.0
    }
}

impl Environment for Linear {
    fn periods(&self) -> usize {
        self.periods
    }
    fn beams(&self) -> usize {
        64
    }
    fn query_taus(&self, _: usize) -> Vec<f64> {
        (0..99).map(Truth::tau).collect()
    }
    fn pilots(&mut self, n: usize, probed: &[usize]) -> Vec<Complex32> {
        let h = Ula::default().steering(self.u(n, 0.0).asin().to_degrees(), 90.0);
        // A fixed pilot phase when the user stands still (f32 rounding then repeats exactly).
        let step = if self.rate == 0.0 { 0.0 } else { 0.3 };
        let g = Complex64::from_polar(1e-4, step * n as f64);
        let r = self.cb.responses(&h);
        probed
            .iter()
            .map(|&b| {
                let v = g * r[b];
                Complex32::new(v.re as f32, v.im as f32)
            })
            .collect()
    }
    fn noise_variance(&self, _: usize) -> f64 {
        1e-14
    }
    fn data_power(&mut self, n: usize, k: usize, beam: usize) -> f64 {
        let scale = if self.fade.contains(&n) { 0.01 } else { 1.0 };
        1e-8 * self.gains(self.u(n, Truth::tau(k)))[beam] * scale
    }
}

impl Genie for Truth {
    fn best_beam(&self, n: usize, k: Option<usize>) -> usize {
        self.genie_calls.set(self.genie_calls.get() + 1);
        let tau = k.map_or(0.0, Truth::tau);
        aoba_channel::best_beam(&self.gains(self.u(n, tau)))
    }
    fn normalized_gain(&self, n: usize, k: usize, beam: usize) -> f64 {
        self.genie_calls.set(self.genie_calls.get() + 1);
        let g = self.gains(self.u(n, Truth::tau(k)));
        g[beam] / g.iter().cloned().fold(0.0, f64::max)
    }
    fn spectral_efficiency(&self, n: usize, k: usize, beam: usize) -> f64 {
        (1.0 + self.gains(self.u(n, Truth::tau(k)))[beam] * 1e-8 / 1e-14).log2()
    }
}

fn run(
    cfg: AlignerConfig,
    pred: &mut dyn BeamPredictor,
    env: &mut Linear,
    genie: bool,
) -> Result<RunRecord, AlignError> {
    let truth = env.t.clone();
    let g: Option<&dyn Genie> = if genie { Some(&*truth) } else { None };
    BeamAligner::new(cfg, pred).run(env, g)
}

#[test]
fn overhead_accounting() {
    let mut env = Linear::new(-0.2, 0.3);
    let track = AlignerConfig {
        switching: SwitchingRule::None,
        ..AlignerConfig::default()
    };
    let r = run(track, &mut HoldLastBeam, &mut env, false).unwrap();
    // First stage scans (nothing known yet), the rest track with S = 11.
    assert_eq!(r.scans(), 1);
    assert!((r.overhead() - (64.0 + 9.0 * 11.0) / 640.0).abs() < 1e-12);
    assert!((r.overhead_after_acquisition() - 11.0 / 64.0).abs() < 1e-12);
    let scan = AlignerConfig {
        switching: SwitchingRule::AlwaysScan,
        ..AlignerConfig::default()
    };
    assert_eq!(
        run(scan, &mut HoldLastBeam, &mut env, false)
            .unwrap()
            .overhead(),
        1.0
    );
    let periodic = AlignerConfig {
        switching: SwitchingRule::Periodic { every: 4 },
        ..AlignerConfig::default()
    };
    let r = run(periodic, &mut HoldLastBeam, &mut env, false).unwrap();
    let modes: Vec<Mode> = r.periods.iter().map(|p| p.mode).collect();
    assert_eq!(r.scans(), 3, "{modes:?}");
    assert!((r.overhead() - (3.0 * 64.0 + 7.0 * 11.0) / 640.0).abs() < 1e-12);
}

#[test]
fn ekf_tracks_a_linearly_moving_angle() {
    let mut env = Linear::new(-0.6, 1.0); // u sweeps -0.6 .. +0.4 in 1 s: ~3 beams per period
    let cb = Codebook::dft(CodebookKind::Centered, 64, 64).unwrap();
    let mut ekf = EkfPredictor::new(cb, Ula::default(), EkfConfig::default());
    let cfg = AlignerConfig {
        switching: SwitchingRule::AlwaysScan,
        ..AlignerConfig::default()
    };
    let r = BeamAligner::new(cfg.clone(), &mut ekf)
        .run(&mut env, None)
        .unwrap();
    let (_, rate, _) = ekf.angle_state().unwrap();
    assert!((rate - 1.0).abs() < 0.05, "estimated rate {rate}");
    let mut m = Metrics::default();
    m.add(&r, &*env.t);
    // After two pilots the rate is known: the EKF follows the sweep.
    let mut late = Metrics::default();
    let tail = RunRecord {
        periods: r.periods[3..].to_vec(),
        ..r.clone()
    };
    late.add(
        &RunRecord {
            codebook_beams: 64,
            used_genie: false,
            periods: tail.periods.clone(),
        },
        &Shifted(&env.t, 3),
    );
    assert!(
        late.accuracy() > 0.9,
        "EKF accuracy after warm-up {}",
        late.accuracy()
    );
    // Holding the last beam loses against it on a moving angle.
    let mut hold = Metrics::default();
    hold.add(
        &BeamAligner::new(cfg, &mut HoldLastBeam)
            .run(&mut env, None)
            .unwrap(),
        &*env.t,
    );
    assert!(
        m.mean_gain() > hold.mean_gain(),
        "ekf {} hold {}",
        m.mean_gain(),
        hold.mean_gain()
    );
}

/// A genie over periods shifted by `.1`.
struct Shifted<'a>(&'a Truth, usize);
impl Genie for Shifted<'_> {
    fn best_beam(&self, n: usize, k: Option<usize>) -> usize {
        self.0.best_beam(n + self.1, k)
    }
    fn normalized_gain(&self, n: usize, k: usize, b: usize) -> f64 {
        self.0.normalized_gain(n + self.1, k, b)
    }
    fn spectral_efficiency(&self, n: usize, k: usize, b: usize) -> f64 {
        self.0.spectral_efficiency(n + self.1, k, b)
    }
}

#[test]
fn adaptive_switching_scans_after_a_fade() {
    // A user standing still: the measured gain is flat until the fade.
    let mut env = Linear::with_fade(0.1, 0.0, vec![4]);
    let cfg = AlignerConfig {
        switching: SwitchingRule::Adaptive {
            gain: GainSource::Measured,
        },
        ..AlignerConfig::default()
    };
    let r = run(cfg, &mut HoldLastBeam, &mut env, false).unwrap();
    let modes: Vec<Mode> = r.periods.iter().map(|p| p.mode).collect();
    assert_eq!(modes[0], Mode::Scan);
    assert_eq!(
        modes[5],
        Mode::Scan,
        "the fade at the end of period 4 triggers a scan: {modes:?}"
    );
    assert!(modes[1..5].iter().all(|&m| m == Mode::Track), "{modes:?}");
    assert_eq!(env.genie_calls.get(), 0);
}

#[test]
fn ground_truth_is_read_only_by_genie_configurations() {
    let mut env = Linear::new(-0.3, 0.5);
    // Realisable configurations never consult the genie, even when one is handed over.
    for switching in [
        SwitchingRule::None,
        SwitchingRule::Periodic { every: 4 },
        SwitchingRule::Adaptive {
            gain: GainSource::Measured,
        },
    ] {
        let cfg = AlignerConfig {
            switching,
            ..AlignerConfig::default()
        };
        let r = run(cfg, &mut HoldLastBeam, &mut env, true).unwrap();
        assert!(!r.used_genie);
        assert_eq!(env.genie_calls.get(), 0, "{switching}");
    }
    // Genie ablations refuse to run without one, and read it when given.
    for cfg in [
        AlignerConfig {
            genie_candidates: true,
            ..AlignerConfig::default()
        },
        AlignerConfig {
            switching: SwitchingRule::Adaptive {
                gain: GainSource::Genie,
            },
            ..AlignerConfig::default()
        },
    ] {
        let e = run(cfg.clone(), &mut HoldLastBeam, &mut env, false).unwrap_err();
        assert!(matches!(e, AlignError::GenieRequired(_)), "{e}");
        let r = run(cfg, &mut HoldLastBeam, &mut env, true).unwrap();
        assert!(r.used_genie && env.genie_calls.get() > 0);
        env.genie_calls.set(0);
    }
    assert!(matches!(
        run(AlignerConfig::default(), &mut Oracle, &mut env, false),
        Err(AlignError::GenieRequired(_))
    ));
    let r = run(AlignerConfig::default(), &mut Oracle, &mut env, true).unwrap();
    let mut m = Metrics::default();
    m.add(&r, &*env.t);
    assert_eq!(m.accuracy(), 1.0);
    assert!((m.mean_gain() - 1.0).abs() < 1e-12);
}

/// Every predictor's ranking leads with the beam the protocol uses, holds at most
/// TOP_K distinct beams per instant, and the KPIs agree with the existing metrics:
/// Top-1 equals the top-1 accuracy, Top-K grows with K, the oracle scores 1 on all.
#[test]
fn rankings_lead_with_the_beam_used_and_kpis_agree_with_the_metrics() {
    use aoba_protocol::{ArimaPredictor, DriftTracker, WindowOracle};
    let cb = Codebook::dft(CodebookKind::Centered, 64, 64).unwrap();
    let cfg = AlignerConfig::default();
    let mut preds: Vec<(Box<dyn BeamPredictor>, bool)> = vec![
        (Box::new(HoldLastBeam), false),
        (
            Box::new(EkfPredictor::new(cb, Ula::default(), EkfConfig::default())),
            false,
        ),
        (Box::new(ArimaPredictor::default()), false),
        (Box::new(DriftTracker), false),
        (Box::new(Oracle), true),
        (Box::new(WindowOracle), true),
    ];
    for (p, genie) in preds.iter_mut() {
        let mut env = Linear::new(-0.6, 1.0);
        let r = run(cfg.clone(), p.as_mut(), &mut env, *genie).unwrap();
        for per in &r.periods {
            assert_eq!(per.ranked.len(), per.beams.len());
            for (rk, &b) in per.ranked.iter().zip(&per.beams) {
                assert_eq!(rk.len(), TOP_K, "{}", p.name());
                assert_eq!(rk[0], b, "{}", p.name());
                let mut u = rk.clone();
                u.sort();
                u.dedup();
                assert_eq!(u.len(), TOP_K, "{}: {rk:?}", p.name());
            }
        }
        let mut m = Metrics::default();
        m.add(&r, &*env.t);
        let k = m.kpis();
        assert_eq!(k.count, m.total);
        assert!(
            (k.top_k_accuracy(1) - m.accuracy()).abs() < 1e-12,
            "{}",
            p.name()
        );
        for j in 2..=TOP_K {
            assert!(k.top_k_accuracy(j) >= k.top_k_accuracy(j - 1));
        }
        assert!(k.dba_score() >= 0.0 && k.dba_score() <= 1.0);
        assert!((m.overhead_reduction() - (1.0 - m.overhead())).abs() < 1e-15);
        assert_eq!(m.power_differences.count() as usize, m.total);
        if p.name().starts_with("oracle") {
            assert_eq!(k.top_k_accuracy(1), 1.0);
            assert_eq!(k.within_margin_accuracy(), 1.0);
            assert_eq!(k.dba_score(), 1.0);
            assert_eq!(k.mean_power_difference_db(), 0.0);
        }
    }
}

/// The EKF ranks every beam by its array gain towards the extrapolated angle: the
/// neighbours of the chosen beam come next, and Top-3 beats Top-1 on a moving user.
#[test]
fn ekf_ranking_is_a_full_order_by_array_gain() {
    let cb = Codebook::dft(CodebookKind::Centered, 64, 64).unwrap();
    let mut ekf = EkfPredictor::new(cb, Ula::default(), EkfConfig::default());
    let mut env = Linear::new(-0.6, 1.0);
    let cfg = AlignerConfig {
        switching: SwitchingRule::AlwaysScan,
        ..AlignerConfig::default()
    };
    let r = run(cfg, &mut ekf, &mut env, false).unwrap();
    let ranking = ekf.ranking_for(0.1);
    assert!(ranking.is_permutation_of(64));
    let s = ranking.scores();
    assert!(s.windows(2).skip(1).all(|w| w[0] >= w[1]), "{s:?}");
    let top = ranking.best().unwrap();
    assert!(ranking.top(3)[1..].iter().all(|&b| b.abs_diff(top) == 1));
    let mut m = Metrics::default();
    m.add(&r, &*env.t);
    assert!(m.kpis().top_k_accuracy(3) > m.kpis().top_k_accuracy(1));
}

/// RSRP reports reach the predictors as real amplitudes, quantised to 1 dB.
#[test]
fn rsrp_reports_replace_the_pilots_in_the_stages() {
    struct Spy(Vec<Stage>);
    impl BeamPredictor for Spy {
        fn name(&self) -> String {
            "spy".into()
        }
        fn predict(&mut self, ctx: &PredictionContext, _: Option<&dyn Genie>) -> Vec<usize> {
            self.0 = ctx.stages.to_vec();
            vec![ctx.stages.last().unwrap().strongest_beam(); ctx.taus.len()]
        }
    }
    let offset = 30.0 - 10.0 * 400f64.log10();
    let cfg = AlignerConfig {
        report: PilotReport::Rsrp {
            tx_power_dbm: 30.0,
            resource_elements: 400.0,
        },
        ..AlignerConfig::default()
    };
    let mut spy = Spy(Vec::new());
    let mut env = Linear::new(-0.2, 0.3);
    run(cfg, &mut spy, &mut env, false).unwrap();
    let mut complex = Spy(Vec::new());
    run(AlignerConfig::default(), &mut complex, &mut env, false).unwrap();
    for (a, b) in spy.0.iter().zip(&complex.0) {
        assert_eq!(a.probed, b.probed);
        for (ya, yb) in a.pilots.iter().zip(&b.pilots) {
            assert_eq!(ya.im, 0.0);
            let da = 10.0 * (ya.norm_sqr() as f64).log10() + offset;
            let db = (10.0 * (yb.norm_sqr() as f64).log10() + offset).clamp(-140.0, -44.0);
            assert!((da - da.round()).abs() < 1e-3, "{da}");
            assert!((da - db).abs() <= 0.5 + 1e-3, "{da} vs {db}");
        }
    }
}

/// On RSRP reports (no phase) the EKF's complex measurement model is wrong; its
/// magnitude-only variant rebuilds the phases from the array response at the
/// magnitude-domain angle estimate and recovers most of the tracking.
#[test]
fn magnitude_only_ekf_tracks_on_rsrp_reports() {
    let cb = Codebook::dft(CodebookKind::Centered, 64, 64).unwrap();
    let cfg = AlignerConfig {
        switching: SwitchingRule::AlwaysScan,
        report: PilotReport::Rsrp {
            tx_power_dbm: 30.0,
            resource_elements: 1.0,
        },
        ..AlignerConfig::default()
    };
    let accuracy = |magnitude_only: bool, report: PilotReport| {
        let mut env = Linear::new(-0.6, 1.0);
        let mut ekf = EkfPredictor::new(
            cb.clone(),
            Ula::default(),
            EkfConfig {
                magnitude_only,
                ..EkfConfig::default()
            },
        );
        let cfg = AlignerConfig {
            report,
            ..cfg.clone()
        };
        let r = run(cfg, &mut ekf, &mut env, false).unwrap();
        let mut m = Metrics::default();
        m.add(&r, &*env.t);
        m.accuracy()
    };
    let rsrp = cfg.report;
    let reference = accuracy(false, PilotReport::Complex);
    let complex = accuracy(false, rsrp);
    let magnitude = accuracy(true, rsrp);
    // Measured: 0.88 on complex pilots, 0.18 for the complex model on reports, 0.66
    // for the magnitude-only variant (1 dB steps blur the fine angle, so it stays below).
    assert!(reference > 0.8, "{reference}");
    assert!(complex < 0.4, "{complex}");
    assert!(
        magnitude > 0.6 && magnitude > complex + 0.3,
        "{magnitude} vs {complex}"
    );
}

#[test]
fn aligner_settings_out_of_range_name_field_value_and_range() {
    assert!(AlignerConfig::default().validate().is_ok());
    let cases = [
        (
            AlignerConfig {
                switching: SwitchingRule::Periodic { every: 0 },
                ..AlignerConfig::default()
            },
            "`switching.every` = 0: allowed >= 1",
        ),
        (
            AlignerConfig {
                tracking_beams: 0,
                ..AlignerConfig::default()
            },
            "`tracking_beams` = 0: allowed >= 1",
        ),
        (
            AlignerConfig {
                strategy: CandidateStrategy::Uneven { j0: 11 },
                ..AlignerConfig::default()
            },
            "`strategy.j0` = 11: allowed 1..=10",
        ),
        (
            AlignerConfig {
                switching: SwitchingRule::Triggered {
                    drop_db: f64::NAN,
                    edge: false,
                    max_track: 0,
                },
                ..AlignerConfig::default()
            },
            "`switching.drop_db` = NaN",
        ),
    ];
    for (config, needle) in cases {
        let err = config.validate().unwrap_err();
        assert!(
            matches!(err, AlignError::InvalidConfig { .. }),
            "{needle}: {err}"
        );
        assert!(err.to_string().contains(needle), "{err}");
    }
    let bad_report = AlignerConfig {
        report: PilotReport::Rsrp {
            tx_power_dbm: f64::NAN,
            resource_elements: 400.0,
        },
        ..AlignerConfig::default()
    };
    let e = bad_report.validate().unwrap_err().to_string();
    assert!(e.contains("report.tx_power_dbm"), "{e}");
    let bad_report = AlignerConfig {
        report: PilotReport::Rsrp {
            tx_power_dbm: 30.0,
            resource_elements: 0.0,
        },
        ..AlignerConfig::default()
    };
    let e = bad_report.validate().unwrap_err().to_string();
    assert!(e.contains("report.resource_elements"), "{e}");
}

#[test]
fn lockstep_runs_give_every_trajectory_its_per_user_record() {
    // Users at different rates, one with fades and one shorter than the rest, under
    // every switching rule and with the genie ablations: the lockstep aligner must give
    // each the record BeamAligner gives it alone, whatever shares its batch.
    let users = || -> Vec<Linear> {
        let mut v = vec![
            Linear::new(0.1, 0.9),
            Linear::with_fade(-0.3, -1.4, vec![2, 5]),
            Linear::new(0.5, 0.0),
        ];
        let mut short = Linear::new(-0.6, 0.4);
        Rc::get_mut(&mut short.t).unwrap().periods = 6;
        v.push(short);
        v
    };
    let rules = [
        SwitchingRule::Periodic { every: 3 },
        SwitchingRule::AlwaysScan,
        SwitchingRule::None,
        SwitchingRule::Adaptive {
            gain: GainSource::Measured,
        },
        SwitchingRule::Adaptive {
            gain: GainSource::Genie,
        },
        SwitchingRule::Triggered {
            drop_db: 3.0,
            edge: true,
            max_track: 4,
        },
    ];
    let cb = Codebook::dft(CodebookKind::Centered, 64, 64).unwrap();
    let ekf = EkfPredictor::new(cb, Ula::default(), EkfConfig::default());
    type Make = Box<dyn Fn() -> Box<dyn BeamPredictor>>;
    let makers: Vec<(&str, Make)> = vec![
        ("hold", Box::new(|| Box::new(HoldLastBeam))),
        ("drift", Box::new(|| Box::new(DriftTracker))),
        ("oracle", Box::new(|| Box::new(Oracle))),
        ("ekf", Box::new(move || Box::new(ekf.clone()))),
    ];
    let mut compared = 0;
    for rule in rules {
        for genie_candidates in [false, true] {
            let cfg = AlignerConfig {
                switching: rule,
                genie_candidates,
                ..AlignerConfig::default()
            };
            for (name, make) in &makers {
                // The EKF is slow in the test profile: two rules are enough for it.
                let ekf_rule = matches!(
                    rule,
                    SwitchingRule::Periodic { .. } | SwitchingRule::Triggered { .. }
                );
                if (*name == "ekf" && (!ekf_rule || genie_candidates))
                    || (*name == "oracle" && genie_candidates)
                {
                    continue;
                }
                let genie = cfg.needs_genie() || make().needs_genie();
                let alone: Vec<RunRecord> = users()
                    .iter_mut()
                    .map(|env| run(cfg.clone(), make().as_mut(), env, genie).unwrap())
                    .collect();
                let mut envs = users();
                let truths: Vec<Rc<Truth>> = envs.iter().map(|e| e.t.clone()).collect();
                let genies: Vec<&dyn Genie> = truths.iter().map(|t| &**t as &dyn Genie).collect();
                let mut batched = PerUser::new(make);
                let together = LockstepAligner::new(cfg.clone(), &mut batched)
                    .run(&mut envs, if genie { &genies } else { &[] })
                    .unwrap();
                // Debug text, not ==: the switching gain is NaN under most rules.
                assert_eq!(
                    format!("{together:?}"),
                    format!("{alone:?}"),
                    "{name} under {rule:?}, genie {genie_candidates}"
                );
                assert_eq!(together[3].periods.len(), 6);
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 32);
}

#[test]
fn a_lockstep_run_without_the_genies_it_needs_is_refused() {
    let mut envs = vec![Linear::new(0.1, 0.9)];
    let mut oracle = PerUser::new(|| Box::new(Oracle) as Box<dyn BeamPredictor>);
    let err = LockstepAligner::new(AlignerConfig::default(), &mut oracle)
        .run(&mut envs, &[])
        .unwrap_err();
    assert!(matches!(err, AlignError::GenieRequired(_)), "{err}");
}

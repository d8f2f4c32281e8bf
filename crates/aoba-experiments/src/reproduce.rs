//! `reproduce`: the paper's experiments in one job. Builds the test sets
//! (1 s and 4 s per speed), takes the learned predictors from a
//! [`LearnedModels`] provider, runs every method on the same trajectories
//! through the protocol, and writes figures (PNG + SVG), the numbers behind
//! them (CSV), `results.json` and `report.md` into the output folder.
//! Finished steps are cached in `OUT/cache` so an interrupted run resumes.

use crate::cache_key::cache_key;
use crate::evaluate::evaluate;
use crate::kpis::{bpd_cdf, legend, KpiSummary};
use crate::methods::{self, Factory, Method};
use crate::output::{write_atomic, write_csv};
use crate::plot::{line_chart, Chart, Series};
use anyhow::{Context, Result};
use aoba_channel::{Codebook, PathSource, Ula};
use aoba_dataset::npz::{read_npz, write_npz};
use aoba_dataset::{Dataset, DatasetGenerator, DatasetKind, DatasetSpec};
use aoba_protocol::{
    AlignerConfig, CandidateStrategy, GainSource, Metrics, PilotReport, SwitchingRule,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Sizes and settings of a reproduce run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReproduceConfig {
    /// `quick` or `full`.
    pub scale: String,
    /// Speeds (m/s).
    pub speeds_mps: Vec<f64>,
    /// Test trajectories (1 s) per speed.
    pub test_trajectories: usize,
    /// Long trajectories (4 s) per speed.
    pub long_trajectories: usize,
    /// The speed of the per-instant figures (Fig. 5a, 6a).
    pub focus_speed_mps: f64,
    /// Base seed; every set and model derives its seed from it.
    pub seed: u64,
    /// Tracking beams S.
    pub tracking_beams: usize,
    /// Periodic switching: a scan every this many periods.
    pub periodic_every: usize,
}

impl ReproduceConfig {
    /// Reduced sizes that finish in minutes on 2 cores.
    pub fn quick() -> Self {
        Self {
            scale: "quick".into(),
            speeds_mps: vec![5.0, 10.0, 15.0, 20.0, 25.0, 30.0],
            test_trajectories: 48,
            long_trajectories: 16,
            focus_speed_mps: 10.0,
            seed: 2024,
            tracking_beams: 11,
            periodic_every: 4,
        }
    }
    /// The paper's scale (2,560 test trajectories per speed).
    pub fn full() -> Self {
        Self {
            scale: "full".into(),
            test_trajectories: 2560,
            long_trajectories: 512,
            ..Self::quick()
        }
    }
}

/// Learned predictors, trained or loaded by the caller.
pub trait LearnedModels: Sync {
    /// ODE-LSTM on S tracking beams trained for `strategy`.
    fn tracking(&self, strategy: CandidateStrategy) -> Option<Factory>;
    /// ODE-LSTM on all Q beams (full scanning every period).
    fn scanning(&self) -> Option<Factory>;
    /// One-step LSTM baseline (full scanning).
    fn lstm(&self) -> Option<Factory>;
    /// One-step LSTM on the S tracking beams (uneven), the same-overhead baseline.
    fn lstm_tracking(&self) -> Option<Factory> {
        None
    }
    /// One line per model: what it is and how it was trained.
    fn describe(&self) -> Vec<String>;
}

/// No learned models: only the classical baselines run.
pub struct NoModels;

impl LearnedModels for NoModels {
    fn tracking(&self, _: CandidateStrategy) -> Option<Factory> {
        None
    }
    fn scanning(&self) -> Option<Factory> {
        None
    }
    fn lstm(&self) -> Option<Factory> {
        None
    }
    fn describe(&self) -> Vec<String> {
        vec!["no learned models".into()]
    }
}

/// One row of `results.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ResultRow {
    /// Experiment (`1s`, `4s`).
    pub experiment: String,
    /// Method name.
    pub method: String,
    /// Speed (m/s).
    pub speed_mps: f64,
    /// Mean normalised gain.
    pub mean_gain: f64,
    /// Top-1 accuracy.
    pub accuracy: f64,
    /// Training overhead (1 = full scan every T).
    pub overhead: f64,
    /// Spectral efficiency (bit/s/Hz).
    pub spectral_efficiency: f64,
    /// Reads ground truth (oracle or genie ablation).
    pub genie: bool,
    /// The industry KPIs (Top-K, Top-1 within 1 dB, beam-power difference, DBA, RS
    /// overhead reduction).
    #[serde(flatten)]
    pub kpis: KpiSummary,
}

/// Where channels come from and who the users are.
pub struct Setting {
    /// Path source.
    pub source: Arc<dyn PathSource>,
    /// User grid.
    pub grid: aoba_channel::scene::UserGrid,
    /// Description for the report.
    pub description: String,
}

fn set_seed(cfg: &ReproduceConfig, kind: DatasetKind, speed: f64) -> u64 {
    cfg.seed * 1000 + (speed * 10.0) as u64 + if kind == DatasetKind::Long { 500 } else { 0 }
}

/// Where [`test_set`] caches the set of `spec` in `cache`: the file name carries
/// the [`cache_key`] of the setting and spec, so a set made from another source
/// (scene, base station, DeepMIMO folder) or spec is never reused.
pub fn test_set_path(setting: &Setting, spec: &DatasetSpec, cache: &Path) -> PathBuf {
    cache.join(format!(
        "{}_{}mps_{}_{}.npz",
        spec.kind,
        spec.speeds_mps.first().copied().unwrap_or(f64::NAN),
        spec.trajectories,
        cache_key(setting, spec)
    ))
}

/// A test set: loaded from the cache or generated and cached.
pub fn test_set(
    setting: &Setting,
    cfg: &ReproduceConfig,
    kind: DatasetKind,
    speed: f64,
    cache: &Path,
) -> Result<Dataset> {
    let mut spec = DatasetSpec::new(kind, speed, set_seed(cfg, kind, speed));
    spec.trajectories = if kind == DatasetKind::Long {
        cfg.long_trajectories
    } else {
        cfg.test_trajectories
    };
    let path = test_set_path(setting, &spec, cache);
    if let Ok(d) = read_npz(&path) {
        if d.spec == spec {
            return Ok(d);
        }
    }
    let gen = DatasetGenerator::new(spec, setting.source.clone(), setting.grid.clone())?;
    let d = gen.generate(&|_| {})?;
    write_npz(&d, &path, false)?;
    Ok(d)
}

struct Run<'a> {
    cfg: &'a ReproduceConfig,
    out: &'a Path,
    results: Vec<ResultRow>,
    log: &'a (dyn Fn(&str) + Sync),
}

impl Run<'_> {
    fn eval(&mut self, exp: &str, m: &Method, set: &Dataset, speed: f64) -> Result<Metrics> {
        let metrics = evaluate(m, set, self.cfg.seed)
            .with_context(|| format!("{} at {speed} m/s", m.name))?;
        (self.log)(&format!(
            "  {exp} {speed:>4} m/s  {:<34} gain {:.3}  acc {:.3}  overhead {:.3}",
            m.name,
            metrics.mean_gain(),
            metrics.accuracy(),
            metrics.overhead()
        ));
        self.results.push(ResultRow {
            experiment: exp.into(),
            method: m.name.clone(),
            speed_mps: speed,
            mean_gain: metrics.mean_gain(),
            accuracy: metrics.accuracy(),
            overhead: metrics.overhead(),
            spectral_efficiency: metrics.spectral_efficiency(),
            genie: m.uses_genie(),
            kpis: KpiSummary::of(&metrics),
        });
        Ok(metrics)
    }
}

fn aligner(switching: SwitchingRule, cfg: &ReproduceConfig) -> AlignerConfig {
    AlignerConfig {
        switching,
        tracking_beams: cfg.tracking_beams,
        ..AlignerConfig::default()
    }
}

fn named(mut m: Method, name: impl Into<String>) -> Method {
    m.name = name.into();
    m
}

/// What `reproduce` produced.
pub struct ReproduceOutput {
    /// All result rows.
    pub results: Vec<ResultRow>,
    /// The report's path.
    pub report: PathBuf,
}

/// Run the experiments.
pub fn reproduce(
    setting: &Setting,
    models: &dyn LearnedModels,
    cfg: &ReproduceConfig,
    out: &Path,
    log: &(dyn Fn(&str) + Sync),
) -> Result<ReproduceOutput> {
    let cache = out.join("cache");
    std::fs::create_dir_all(&cache).with_context(|| format!("creating {}", cache.display()))?;
    let spec0 = DatasetSpec::new(DatasetKind::Test, 10.0, 0);
    let cb = Codebook::dft(spec0.codebook, spec0.beams, spec0.elements)?;
    let ula = Ula {
        elements: spec0.elements,
        spacing_wavelengths: spec0.spacing_wavelengths,
    };
    let mut run = Run {
        cfg,
        out,
        results: Vec::new(),
        log,
    };
    let periodic = SwitchingRule::Periodic {
        every: cfg.periodic_every,
    };
    let uneven = CandidateStrategy::Uneven { j0: 2 };

    // Methods of the 1 s comparison (Fig. 5): full scanning every period.
    let scan = aligner(SwitchingRule::AlwaysScan, cfg);
    let track = aligner(SwitchingRule::None, cfg);
    let mut one_s: Vec<Method> = vec![methods::oracle()];
    if let Some(f) = models.scanning() {
        one_s.push(Method::new("ODE-LSTM (scan every T)", f, scan.clone()));
    }
    if let Some(f) = models.tracking(uneven) {
        one_s.push(Method::new(
            "AOBA ODE-LSTM (track, uneven)",
            f,
            track.clone(),
        ));
    }
    if let Some(f) = models.lstm() {
        one_s.push(Method::new("LSTM (scan every T)", f, scan.clone()));
    }
    one_s.push(named(methods::arima(scan.clone()), "ARIMA (scan every T)"));
    one_s.push(named(
        methods::ekf(cb.clone(), ula, 0.1, scan.clone()),
        "EKF (scan every T)",
    ));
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
    one_s.push(named(
        methods::ekf(cb.clone(), ula, 0.1, track.clone()),
        "EKF (track, uneven)",
    ));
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
    // The same tracking rows fed 7-bit L1-RSRP reports instead of complex pilots.
    if let Some(rsrp) = PilotReport::rsrp_for(&spec0.noise) {
        let reported = AlignerConfig {
            report: rsrp,
            ..track.clone()
        };
        if let Some(f) = models.tracking(uneven) {
            one_s.push(Method::new(
                "AOBA ODE-LSTM (track, uneven, RSRP reports)",
                f,
                reported.clone(),
            ));
        }
        one_s.push(named(
            methods::ekf(cb.clone(), ula, 0.1, reported.clone()),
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
        ..track.clone()
    }));

    let mut per_tau: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut by_speed: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut fig4: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut cdfs: Vec<Series> = Vec::new();
    for &v in &cfg.speeds_mps {
        log(&format!("1 s test set at {v} m/s"));
        let set = test_set(setting, cfg, DatasetKind::Test, v, &cache)?;
        for m in &one_s {
            let metrics = run.eval("1s", m, &set, v)?;
            by_speed
                .entry(m.name.clone())
                .or_default()
                .push((v, metrics.mean_gain()));
            if v == cfg.focus_speed_mps {
                per_tau.insert(m.name.clone(), metrics.gain_per_instant());
                cdfs.push(Series {
                    label: m.name.clone(),
                    points: bpd_cdf(&metrics, 0.1, 20.0),
                });
            }
        }
        for st in [
            CandidateStrategy::Even,
            uneven,
            CandidateStrategy::Interleaved,
        ] {
            if let Some(f) = models.tracking(st) {
                let m = Method::new(
                    format!("{st}"),
                    f,
                    AlignerConfig {
                        strategy: st,
                        ..track.clone()
                    },
                );
                let metrics = run.eval("fig4", &m, &set, v)?;
                fig4.entry(format!("{st}"))
                    .or_default()
                    .push((v, metrics.accuracy()));
            }
        }
    }

    // 4 s with mode switching (Fig. 6, Table II).
    let mut rules: Vec<Method> = Vec::new();
    let tracker = models.tracking(uneven);
    let with = |name: &str, sw: SwitchingRule| -> Method {
        match &tracker {
            Some(f) => Method::new(format!("AOBA {name}"), f.clone(), aligner(sw, cfg)),
            None => named(
                methods::ekf(cb.clone(), ula, 0.1, aligner(sw, cfg)),
                format!("EKF {name}"),
            ),
        }
    };
    rules.push(with("track only", SwitchingRule::None));
    rules.push(with("periodic", periodic));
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
        rules.push(Method::new("ODE-LSTM scan every T", f, scan.clone()));
    }
    rules.push(methods::scan_every_period());
    let mut long_per_instant: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut long_by_speed: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut overhead: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for &v in &cfg.speeds_mps {
        log(&format!("4 s set at {v} m/s"));
        let set = test_set(setting, cfg, DatasetKind::Long, v, &cache)?;
        for m in &rules {
            let metrics = run.eval("4s", m, &set, v)?;
            long_by_speed
                .entry(m.name.clone())
                .or_default()
                .push((v, metrics.mean_gain()));
            overhead
                .entry(m.name.clone())
                .or_default()
                .push((v, metrics.overhead()));
            if v == cfg.focus_speed_mps {
                long_per_instant
                    .insert(m.name.clone(), per_period_gain(&m.clone(), &set, cfg.seed)?);
            }
        }
    }

    // Figures and tables.
    let figs = out.join("figures");
    std::fs::create_dir_all(&figs)?;
    let to_series = |m: &BTreeMap<String, Vec<(f64, f64)>>| -> Vec<Series> {
        m.iter()
            .map(|(k, v)| Series {
                label: k.clone(),
                points: v.clone(),
            })
            .collect()
    };
    let tau_series: Vec<Series> = per_tau
        .iter()
        .map(|(k, v)| Series {
            label: k.clone(),
            points: v
                .iter()
                .enumerate()
                .map(|(i, g)| ((i + 1) as f64 / 100.0, *g))
                .collect(),
        })
        .collect();
    let gain = "normalised beamforming gain";
    let mut figures = Vec::new();
    if !fig4.is_empty() {
        figures.push(figure(
            &figs,
            "fig4_candidates_vs_speed",
            "Fig. 4: top-1 accuracy of candidate strategies vs speed (tracking, S = 11)",
            ("speed (m/s)", "speed_mps"),
            "top-1 accuracy",
            &to_series(&fig4),
        )?);
    }
    figures.push(figure(
        &figs,
        "fig5a_gain_vs_tau",
        &format!(
            "Fig. 5a: normalised gain vs tau, 1 s, {} m/s",
            cfg.focus_speed_mps
        ),
        ("tau (fraction of T)", "tau"),
        gain,
        &tau_series,
    )?);
    figures.push(figure(
        &figs,
        "fig5b_gain_vs_speed",
        "Fig. 5b: mean normalised gain vs speed, 1 s",
        ("speed (m/s)", "speed_mps"),
        gain,
        &to_series(&by_speed),
    )?);
    line_chart(
        &figs.join("fig7_bpd_cdf"),
        &Chart {
            title: &format!(
                "Beam-power difference CDF (best over used beam), 1 s, {} m/s",
                cfg.focus_speed_mps
            ),
            x_label: "beam-power difference (dB)",
            y_label: "CDF",
            y_range: (0.4, 1.01),
            series: &cdfs,
        },
    )?;
    write_series_csv(&figs.join("fig7_bpd_cdf.csv"), "bpd_db", &cdfs)?;
    figures.push("fig7_bpd_cdf");
    let s6a: Vec<Series> = long_per_instant
        .iter()
        .map(|(k, v)| Series {
            label: k.clone(),
            points: v
                .iter()
                .enumerate()
                .map(|(i, g)| (i as f64 * 0.1, *g))
                .collect(),
        })
        .collect();
    figures.push(figure(
        &figs,
        "fig6a_gain_vs_time",
        &format!(
            "Fig. 6a: normalised gain per period, 4 s, {} m/s",
            cfg.focus_speed_mps
        ),
        ("time (s)", "time_s"),
        gain,
        &s6a,
    )?);
    figures.push(figure(
        &figs,
        "fig6b_gain_vs_speed",
        "Fig. 6b: mean normalised gain vs speed, 4 s with mode switching",
        ("speed (m/s)", "speed_mps"),
        gain,
        &to_series(&long_by_speed),
    )?);
    // Gain against overhead: one point per speed, a series per rule (realisable rows).
    let frontier: Vec<Series> = long_by_speed
        .iter()
        .filter(|(name, _)| !run.results.iter().any(|r| &r.method == *name && r.genie))
        .filter_map(|(name, gains)| {
            let ov = overhead.get(name)?;
            let mut points: Vec<(f64, f64)> =
                ov.iter().zip(gains).map(|(o, g)| (o.1, g.1)).collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Some(Series {
                label: name.clone(),
                points,
            })
        })
        .collect();
    line_chart(
        &figs.join("fig6c_gain_vs_overhead"),
        &Chart {
            title: "Fig. 6c: mean normalised gain vs training overhead, 4 s (a point per speed)",
            x_label: "training overhead",
            y_label: gain,
            y_range: (0.0, 1.02),
            series: &frontier,
        },
    )?;
    // Long format: each series has its own x values.
    let rows: Vec<Vec<String>> = long_by_speed
        .iter()
        .flat_map(|(name, gains)| {
            let ov = overhead.get(name).cloned().unwrap_or_default();
            gains
                .iter()
                .zip(ov)
                .map(|(g, o)| {
                    vec![
                        format!("\"{name}\""),
                        format!("{}", g.0),
                        format!("{:.6}", o.1),
                        format!("{:.6}", g.1),
                    ]
                })
                .collect::<Vec<_>>()
        })
        .collect();
    write_csv(
        &figs.join("fig6c_gain_vs_overhead.csv"),
        &["method", "speed_mps", "overhead", "gain"],
        &rows,
    )?;
    figures.push("fig6c_gain_vs_overhead");
    let sov = to_series(&overhead);
    write_series_csv(&out.join("table2_overhead.csv"), "speed_mps", &sov)?;

    write_atomic(
        &out.join("results.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "config": cfg,
            "setting": setting.description,
            "models": models.describe(),
            "results": run.results,
        }))?
        .as_bytes(),
    )?;
    let report = out.join("report.md");
    write_atomic(
        &report,
        report_md(cfg, setting, models, &figures, &sov, &run.results).as_bytes(),
    )?;
    let _ = run.out;
    Ok(ReproduceOutput {
        results: run.results,
        report,
    })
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

/// Mean normalised gain of each period (averaged over its instants and the trajectories).
fn per_period_gain(m: &Method, set: &Dataset, seed: u64) -> Result<Vec<f64>> {
    use aoba_protocol::{BeamAligner, Genie, SampleEnvironment, SampleGenie};
    let p = set.spec.periods;
    let mut sums = vec![0.0; p];
    let mut count = vec![0usize; p];
    let genie_needed = m.uses_genie();
    for s in &set.samples {
        let mut pred = (m.factory)();
        let mut env = SampleEnvironment::new(s, seed);
        let genie = SampleGenie(s);
        let g: Option<&dyn Genie> = if genie_needed { Some(&genie) } else { None };
        let r = BeamAligner::new(m.aligner.clone(), pred.as_mut()).run(&mut env, g)?;
        for (n, per) in r.periods.iter().enumerate() {
            for (k, &b) in per.beams.iter().enumerate() {
                sums[n] += genie.normalized_gain(n, k, b);
                count[n] += 1;
            }
        }
    }
    Ok(sums
        .iter()
        .zip(&count)
        .map(|(s, &c)| s / c.max(1) as f64)
        .collect())
}

/// Draw one figure (PNG + SVG) and write the numbers behind it (CSV);
/// returns its name for the report.
fn figure(
    dir: &Path,
    name: &'static str,
    title: &str,
    (x_label, x_column): (&str, &str),
    y_label: &str,
    series: &[Series],
) -> Result<&'static str> {
    line_chart(
        &dir.join(name),
        &Chart {
            title,
            x_label,
            y_label,
            y_range: (0.0, 1.02),
            series,
        },
    )?;
    write_series_csv(&dir.join(format!("{name}.csv")), x_column, series)?;
    Ok(name)
}

fn write_series_csv(path: &Path, x: &str, series: &[Series]) -> Result<()> {
    let mut header = vec![x.to_string()];
    header.extend(series.iter().map(|s| format!("\"{}\"", s.label)));
    let n = series.iter().map(|s| s.points.len()).max().unwrap_or(0);
    let rows: Vec<Vec<String>> = (0..n)
        .map(|i| {
            let mut r = vec![series
                .iter()
                .find_map(|s| s.points.get(i))
                .map(|p| format!("{}", p.0))
                .unwrap_or_default()];
            r.extend(series.iter().map(|s| {
                s.points
                    .get(i)
                    .map(|p| format!("{:.6}", p.1))
                    .unwrap_or_default()
            }));
            r
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(path, &h, &rows)
}

fn report_md(
    cfg: &ReproduceConfig,
    setting: &Setting,
    models: &dyn LearnedModels,
    figures: &[&str],
    overhead: &[Series],
    results: &[ResultRow],
) -> String {
    let mut s = String::new();
    s += "# aoba reproduce report\n\n";
    if cfg.scale == "quick" {
        s += &format!(
            "**Quick run** (reduced sizes: {} test trajectories of 1 s and {} of 4 s per speed; learned models trained on reduced sets). \
             Numbers are indicative; `aoba reproduce --full` runs the paper's scale.\n\n",
            cfg.test_trajectories, cfg.long_trajectories
        );
    }
    s += &format!("Channels: {}.\n\n", setting.description);
    s += "Everything below uses only what a real system observes (measured pilots, received power), except rows marked *genie*: \
          the oracle and the authors' ablation that switches on the true gain.\n\n";
    s += "## Models\n\n";
    for d in models.describe() {
        s += &format!("- {d}\n");
    }
    s += "\n## Figures\n\n";
    for f in figures {
        s += &format!("![{f}](figures/{f}.png)\n\n");
    }
    s += "## Table II: training overhead (beams probed / (Q x periods)), 4 s\n\n| method |";
    let speeds: Vec<f64> = overhead
        .first()
        .map(|x| x.points.iter().map(|p| p.0).collect())
        .unwrap_or_default();
    for v in &speeds {
        s += &format!(" {v} m/s |");
    }
    s += "\n|---|";
    for _ in &speeds {
        s += "---|";
    }
    s += "\n";
    for o in overhead {
        s += &format!("| {} |", o.label);
        for p in &o.points {
            s += &format!(" {:.1}% |", 100.0 * p.1);
        }
        s += "\n";
    }
    s += "\n## KPIs as the industry scores beam prediction, 1 s\n\n";
    s += &legend();
    s += "\n\n| method | speed (m/s) | gain | Top-1 | Top-3 | Top-5 | ≤1 dB | ΔP mean (dB) | ΔP p90 | ΔP p95 | DBA | RS reduction |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in results.iter().filter(|r| r.experiment == "1s") {
        let k = &r.kpis;
        s += &format!(
            "| {}{} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} | {:.3} | {:.1}% |\n",
            r.method,
            if r.genie { " *genie*" } else { "" },
            r.speed_mps,
            r.mean_gain,
            k.top_k_accuracy[0],
            k.top_k_accuracy[2],
            k.top_k_accuracy[4],
            k.top1_within_1db,
            k.bpd_mean_db,
            k.bpd_p90_db,
            k.bpd_p95_db,
            k.dba,
            100.0 * k.overhead_reduction
        );
    }
    s += "\n## All results\n\n| experiment | method | speed (m/s) | gain | accuracy | overhead | SE (bit/s/Hz) |\n|---|---|---|---|---|---|---|\n";
    for r in results {
        s += &format!(
            "| {} | {}{} | {} | {:.3} | {:.3} | {:.3} | {:.2} |\n",
            r.experiment,
            r.method,
            if r.genie { " *genie*" } else { "" },
            r.speed_mps,
            r.mean_gain,
            r.accuracy,
            r.overhead,
            r.spectral_efficiency
        );
    }
    s += &format!(
        "\n## Settings\n\n```json\n{}\n```\n",
        serde_json::to_string_pretty(cfg).unwrap_or_default()
    );
    s
}

//! The files of `aoba evaluate`: one method on one data set, its industry
//! KPIs as `kpis.json` ([`KpiFile`]) and `kpis_per_tau.csv`, and the
//! beam-power-difference CDF as `bpd_cdf.csv` and a figure.

use crate::evaluate::{evaluate_in_order, merge_all, RunOrder};
use crate::kpis::{bpd_cdf, per_instant_rows, KpiSummary, PER_INSTANT_HEADER};
use crate::methods::Method;
use crate::output::write_csv;
use crate::plot::{line_chart, Chart, Series};
use anyhow::{Context, Result};
use aoba_channel::outdir::{write_atomic, OutputFolder};
use aoba_dataset::Dataset;
use aoba_protocol::{AlignerConfig, Environment, Metrics, SampleEnvironment};
use serde::Serialize;
use std::path::Path;

/// The contents of `kpis.json`.
#[derive(Debug, Clone, Serialize)]
pub struct KpiFile {
    /// Method name.
    pub method: String,
    /// The data set, as the user named it.
    pub dataset: String,
    /// Trajectories evaluated.
    pub trajectories: usize,
    /// The protocol the method ran under.
    pub protocol: AlignerConfig,
    /// Reads ground truth (oracle or genie ablation).
    pub genie: bool,
    /// Mean normalised gain.
    pub normalized_gain: f64,
    /// Top-1 accuracy.
    pub top1_accuracy: f64,
    /// Training overhead (1 = full scan every T).
    pub overhead: f64,
    /// Mean spectral efficiency (bit/s/Hz); `null` for a noiseless set, whose
    /// SNR is infinite so that `log2(1 + SNR)` has no value (then
    /// `spectral_efficiency_note` says so).
    pub spectral_efficiency: Option<f64>,
    /// Why `spectral_efficiency` is `null`; absent when it has a value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectral_efficiency_note: Option<String>,
    /// The industry KPIs.
    #[serde(flatten)]
    pub kpis: KpiSummary,
}

/// A method's evaluation on a set: the contents of `kpis.json` and the
/// metrics behind the other files.
pub struct Evaluation {
    /// The contents of `kpis.json`.
    pub file: KpiFile,
    /// The accumulated metrics.
    pub metrics: Metrics,
}

/// Evaluate `method` on `set` (named `dataset`); `seed` drives the
/// power-measurement noise.
pub fn evaluate_method(
    method: &Method,
    set: &Dataset,
    dataset: &Path,
    seed: u64,
) -> Result<Evaluation> {
    evaluate_method_in_order(method, set, dataset, seed, RunOrder::Lockstep)
}

/// [`evaluate_method`] with the trajectories run in `order`: one by one for a
/// predictor whose instances share one state (a predictor written in Python,
/// one object for every trajectory), which lockstep batches would interleave.
pub fn evaluate_method_in_order(
    method: &Method,
    set: &Dataset,
    dataset: &Path,
    seed: u64,
    order: RunOrder,
) -> Result<Evaluation> {
    let metrics = evaluate_in_order(method, set, seed, order)
        .map(|parts| merge_all(&parts))
        .with_context(|| format!("evaluating {} on {}", method.name, dataset.display()))?;
    let file = KpiFile {
        method: method.name.clone(),
        dataset: dataset.display().to_string(),
        trajectories: set.samples.len(),
        protocol: method.aligner.clone(),
        genie: method.uses_genie(),
        normalized_gain: metrics.mean_gain(),
        top1_accuracy: metrics.accuracy(),
        overhead: metrics.overhead(),
        spectral_efficiency: metrics.defined_spectral_efficiency(),
        spectral_efficiency_note: metrics.defined_spectral_efficiency().is_none().then(|| {
            format!(
                "no value: {} of {} instants have noiseless pilots (an infinite SNR); \
                 evaluate a set with noise (a link budget or --snr) for it",
                metrics.se_noiseless, metrics.total
            )
        }),
        kpis: KpiSummary::of(&metrics),
    };
    Ok(Evaluation { file, metrics })
}

/// Write `kpis.json`, `kpis_per_tau.csv` (the query instants of the first
/// trajectory of `set`), `bpd_cdf.csv` and `bpd_cdf.png`/`.svg` into `out` as a
/// whole ([`OutputFolder`]): staged, then moved in with the manifest
/// [`MANIFEST_FILE`](aoba_channel::outdir::MANIFEST_FILE) written last, so a
/// run stopped before that leaves an older run's files as they were (and one
/// stopped while moving them in leaves `out` without a manifest, marked
/// incomplete), and files of an older run that this one does not write go.
pub fn write_kpi_files(out: &Path, e: &Evaluation, set: &Dataset) -> Result<()> {
    let folder = OutputFolder::stage(out)?;
    stage_kpi_files(folder.staging(), e, set)?;
    folder.commit()?;
    Ok(())
}

/// Write the files of [`write_kpi_files`] straight into the folder `out` (the
/// staging folder of an [`OutputFolder`]).
fn stage_kpi_files(out: &Path, e: &Evaluation, set: &Dataset) -> Result<()> {
    write_atomic(
        &out.join("kpis.json"),
        serde_json::to_string_pretty(&e.file)?.as_bytes(),
    )?;
    write_csv(
        &out.join("kpis_per_tau.csv"),
        &PER_INSTANT_HEADER,
        &per_instant_rows(
            &e.metrics,
            &SampleEnvironment::new(&set.samples[0], 0).query_taus(0),
        ),
    )?;
    let cdf = bpd_cdf(&e.metrics, 0.1, 40.0);
    let rows: Vec<Vec<String>> = cdf
        .iter()
        .map(|(x, y)| vec![format!("{x:.1}"), format!("{y:.6}")])
        .collect();
    write_csv(&out.join("bpd_cdf.csv"), &["bpd_db", "cdf"], &rows)?;
    let shown: Vec<(f64, f64)> = cdf.into_iter().filter(|p| p.0 <= 20.0).collect();
    line_chart(
        &out.join("bpd_cdf"),
        &Chart {
            title: &format!("Beam-power difference CDF: {}", e.file.method),
            x_label: "beam-power difference, best over used beam (dB)",
            y_label: "CDF",
            y_range: (0.0, 1.02),
            series: &[Series {
                label: e.file.method.clone(),
                points: shown,
            }],
        },
    )?;
    Ok(())
}

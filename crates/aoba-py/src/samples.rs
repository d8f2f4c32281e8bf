//! `aoba.samples`: the training samples the Rust trainer builds from a data set
//! (`aoba_predict::bridge::WindowSamples`, the one function behind the trainer's
//! batches), as numpy arrays; and the hidden `_trainer_samples`, the batches
//! themselves as `aoba train`'s recipe makes them, which the tests compare it with.

use crate::dataset::DatasetArg;
use crate::errors::{value_error, OrPy};
use aoba_dataset::Dataset;
use aoba_experiments::{ProtocolOptions, SwitchingChoice};
use aoba_predict::bridge::{
    protocol_samples, ModelKind, ModelRecipe, PilotView, Preset, Refinements, WindowSamples,
    TRAINING_SCAN_EVERY, WINDOW,
};
use aoba_predict::{BatchSource, SeedRng};
use aoba_protocol::{AlignerConfig, SwitchingRule, KEEP_PATHS_MAX_DB};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

/// The keywords of `samples` that shape the protocol and the view.
struct Keywords<'a> {
    kind: &'a str,
    strategy: Option<&'a str>,
    tracking_beams: Option<usize>,
    centre: Option<&'a str>,
    keep_paths_db: Option<f64>,
    every: usize,
    encoding: &'a str,
}

/// The recipe `aoba train --model KIND` trains (its defaults where a keyword is
/// not given) on the codebook of `set`.
fn recipe(set: &Dataset, path: &Path, kind: &str) -> PyResult<ModelRecipe> {
    let kind = match kind {
        "track" => ModelKind::Track,
        "scan" => ModelKind::Scan,
        other => {
            return Err(value_error(format!(
                "samples(): kind `{other}`: expected track (the S candidate beams) or scan \
                 (all beams of a scan every period)"
            )))
        }
    };
    if set.samples.is_empty() {
        return Err(value_error(format!(
            "{}: the data set has no trajectories",
            path.display()
        )));
    }
    Ok(ModelRecipe {
        codebook_beams: set.spec.beams,
        ..ModelRecipe::new(kind, Preset::Paper)
    })
}

/// The view and protocol of `k` on `set` (the data set at `path`, named in errors).
fn setup(set: &Dataset, path: &Path, k: &Keywords<'_>) -> PyResult<(PilotView, AlignerConfig)> {
    let mut r = recipe(set, path, k.kind)?;
    let q = set.spec.beams;
    r.refinements = Refinements {
        encoding: k
            .encoding
            .parse()
            .map_err(|e| value_error(format!("samples(): {e}")))?,
        ..r.refinements
    };
    if let Some(s) = k.strategy {
        r.strategy = s
            .parse()
            .map_err(|e| value_error(format!("samples(): strategy: {e}")))?;
    }
    if let Some(s) = k.tracking_beams {
        if s == 0 || s > q {
            return Err(value_error(format!(
                "samples(): tracking_beams {s}: must be in 1..={q} (the codebook of {})",
                path.display()
            )));
        }
        r.tracking_beams = s;
    }
    if k.every == 0 {
        return Err(value_error(
            "samples(): every 0: a periodic rule scans every N >= 1 periods",
        ));
    }
    if let Some(db) = k.keep_paths_db {
        if !(db.is_finite() && (0.0..=KEEP_PATHS_MAX_DB).contains(&db)) {
            return Err(value_error(format!(
                "samples(): keep_paths_db {db}: must be in 0..={KEEP_PATHS_MAX_DB} dB (0: the \
                 paper's window)"
            )));
        }
    }
    let (view, mut aligner) = (r.view(), r.aligner());
    let options = ProtocolOptions {
        centre: k
            .centre
            .map(str::parse)
            .transpose()
            .map_err(|e| value_error(format!("samples(): centre: {e}")))?,
        keep_paths_db: k.keep_paths_db,
        every: r.kind.tracks().then_some(k.every),
        switching: r.kind.tracks().then_some(SwitchingChoice::Periodic),
        ..ProtocolOptions::default()
    };
    options
        .apply(set, path, &mut aligner)
        .map_err(|e| value_error(format!("samples(): {e:#}")))?;
    Ok((view, aligner))
}

/// A switching rule as the `switching` keyword of `evaluate` and `run` names it.
fn switching_name(rule: &SwitchingRule) -> &'static str {
    match rule {
        SwitchingRule::None => "track-only",
        SwitchingRule::AlwaysScan => "scan-every-t",
        SwitchingRule::Periodic { .. } => "periodic",
        SwitchingRule::Adaptive { .. } => "adaptive",
        SwitchingRule::Triggered { .. } => "triggered",
    }
}

fn i64s(v: &[usize]) -> Vec<i64> {
    v.iter().map(|&x| x as i64).collect()
}

/// The training samples of `dataset` as the Rust trainer builds them, as a dict
/// of numpy arrays (wrapped by `aoba.samples` in `aoba.Samples`).
#[pyfunction]
#[pyo3(signature = (dataset, *, kind="track", strategy=None, tracking_beams=None, centre=None, keep_paths_db=None, every=TRAINING_SCAN_EVERY, seed=1, encoding="re-im"))]
#[allow(clippy::too_many_arguments)]
pub fn samples<'py>(
    py: Python<'py>,
    dataset: DatasetArg,
    kind: &str,
    strategy: Option<&str>,
    tracking_beams: Option<usize>,
    centre: Option<&str>,
    keep_paths_db: Option<f64>,
    every: usize,
    seed: u64,
    encoding: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (set, path) = dataset.resolve(py)?;
    let k = Keywords {
        kind,
        strategy,
        tracking_beams,
        centre,
        keep_paths_db,
        every,
        encoding,
    };
    let (view, aligner) = setup(&set, &path, &k)?;
    let w = py
        .detach(|| WindowSamples::of(&set, view, &aligner, seed))
        .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
    let [n, c, p, s] = w.shape;
    let kq = w.queries;
    let label_beams: Vec<i64> = w
        .labels
        .iter()
        .enumerate()
        .map(|(i, &l)| w.window_beams[(i / kq) * s + l as usize] as i64)
        .collect();
    let out = PyDict::new(py);
    out.set_item(
        "pilots",
        PyArray1::from_vec(py, w.pilots).reshape([n, c, p, s])?,
    )?;
    out.set_item(
        "window_beams",
        PyArray1::from_vec(py, i64s(&w.window_beams)).reshape([n, p, s])?,
    )?;
    out.set_item("taus", PyArray1::from_vec(py, w.taus).reshape([n, p, kq])?)?;
    out.set_item(
        "labels",
        PyArray1::from_vec(py, w.labels).reshape([n, p, kq])?,
    )?;
    out.set_item(
        "label_beams",
        PyArray1::from_vec(py, label_beams).reshape([n, p, kq])?,
    )?;
    out.set_item(
        "best_beams",
        PyArray1::from_vec(py, i64s(&w.best_beams)).reshape([n, p, kq])?,
    )?;
    out.set_item(
        "gains",
        PyArray1::from_vec(py, w.gains).reshape([n, p, kq, s])?,
    )?;
    out.set_item(
        "trajectories",
        PyArray1::from_vec(py, i64s(&w.trajectories)),
    )?;
    let names: Vec<&str> = w.switching.iter().map(switching_name).collect();
    out.set_item("switching", names)?;
    out.set_item("every", every)?;
    out.set_item("kind", kind)?;
    out.set_item("seed", seed)?;
    out.set_item("window", WINDOW)?;
    Ok(out)
}

/// The batches `aoba train --model KIND` trains on for `dataset` with protocol
/// seed `seed`, in set order (no shuffle): `pilots`, `taus` and `labels` as numpy
/// arrays. For the tests: the route of the trainer, against `samples`.
#[pyfunction]
#[pyo3(signature = (dataset, *, kind="track", seed=1, batch_size=3))]
pub fn _trainer_samples<'py>(
    py: Python<'py>,
    dataset: DatasetArg,
    kind: &str,
    seed: u64,
    batch_size: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let (set, path) = dataset.resolve(py)?;
    let r = recipe(&set, &path, kind)?;
    let (pilots, shape, taus, labels, k) = py
        .detach(|| -> anyhow::Result<_> {
            let mut src = protocol_samples(&set, r.view(), &r.aligner(), batch_size, seed)?
                .with_shuffle(false);
            src.start_epoch(0, &mut SeedRng::new(seed));
            let (mut pilots, mut taus, mut labels) = (Vec::new(), Vec::new(), Vec::new());
            let (mut shape, mut k) = ([0usize; 4], 0);
            while let Some(b) = src.next_batch().map_err(|e| anyhow::anyhow!("{e}"))? {
                shape = [
                    shape[0] + b.pilots_shape[0],
                    b.pilots_shape[1],
                    b.pilots_shape[2],
                    b.pilots_shape[3],
                ];
                k = b.queries;
                pilots.extend(b.pilots);
                taus.extend(b.offsets);
                labels.extend(b.labels);
            }
            Ok((pilots, shape, taus, labels, k))
        })
        .or_py()?;
    let [n, _, p, _] = shape;
    let out = PyDict::new(py);
    out.set_item("pilots", PyArray1::from_vec(py, pilots).reshape(shape)?)?;
    out.set_item("taus", PyArray1::from_vec(py, taus).reshape([n, p, k])?)?;
    out.set_item("labels", PyArray1::from_vec(py, labels).reshape([n, p, k])?)?;
    Ok(out)
}

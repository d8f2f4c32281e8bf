//! A model folder written by `aoba train`, loaded for a data set: its beams
//! checked against the set's codebook, and run as a [`Method`] under the
//! protocol it was trained for.

use crate::methods::Method;
use anyhow::{bail, Context, Result};
use aoba_dataset::Dataset;
use aoba_predict::bridge::{protocol_predictor, ModelDir, PilotView, ProtocolFile};
use aoba_predict::NativeModel;
use std::path::Path;
use std::sync::Arc;

/// Loads the model folder `dir` and checks that its beams fit the codebook of
/// `Q = q` beams of the data set at `dataset` (shared by `predict` and `evaluate`).
pub fn load_fitting_model(dir: &Path, dataset: &Path, q: usize) -> Result<ModelDir> {
    let loaded =
        ModelDir::load(dir).with_context(|| format!("loading the model in {}", dir.display()))?;
    check_fit(&loaded.protocol.view, dir, dataset, q)?;
    Ok(loaded)
}

/// Checks that a model seeing `view` (from the folder `dir`) fits the codebook
/// of `Q = q` beams of the data set at `dataset`.
pub fn check_fit(view: &PilotView, dir: &Path, dataset: &Path, q: usize) -> Result<()> {
    let beams = view.beams();
    if matches!(view, PilotView::Scanning { .. }) && beams != q {
        bail!(
            "{}: the model takes {beams} beams per pilot but the data set {} has a codebook of Q = {q} beams",
            dir.display(),
            dataset.display()
        );
    }
    if beams > q {
        bail!(
            "{}: the model takes {beams} beams per pilot, more than the codebook of {} (Q = {q})",
            dir.display(),
            dataset.display()
        );
    }
    Ok(())
}

/// The model folder `dir` as a method (native engine) on `set` (the data set
/// at `path`), under the protocol it was trained for.
pub fn model_method(dir: &Path, set: &Dataset, path: &Path) -> Result<Method> {
    let loaded = load_fitting_model(dir, path, set.spec.beams)?;
    let kind = loaded.model.kind();
    Ok(native_method(
        loaded.model.native()?,
        &loaded.protocol,
        kind,
        dir,
    ))
}

/// A model already loaded, as its native engine `native` (a `kind` model from the
/// folder `dir`, with its `protocol.json`), as a method under that protocol.
/// Check it against the data set with [`check_fit`] first.
pub fn native_method(
    native: NativeModel,
    protocol: &ProtocolFile,
    kind: &str,
    dir: &Path,
) -> Method {
    let (view, aligner) = (protocol.view, protocol.aligner.clone());
    let name = format!("{kind} ({})", dir.display());
    let folder = dir.to_path_buf();
    Method::new(
        name.clone(),
        Arc::new(move || {
            Box::new(
                protocol_predictor(native.clone(), view, name.clone())
                    .from_folder(&folder)
                    .batched(),
            )
        }),
        aligner,
    )
}

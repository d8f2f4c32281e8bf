//! `aoba.load_model(dir)`: a model folder written by `aoba train` or
//! `aoba reproduce`, as its native engine. The `Model` is a callable (one
//! user's window of pilots and the query offsets in, the beam probabilities
//! out) and a predictor that `aoba.evaluate` runs under the protocol it was
//! trained for.

use crate::errors::{value_error, OrPy};
use crate::numpy_in::{checked_values, f32_array};
use aoba_predict::bridge::{ModelDir, ProtocolFile};
use aoba_predict::NativeModel;
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A trained model (native engine) and the protocol it was trained for.
#[pyclass(frozen, module = "aoba")]
pub struct Model {
    pub(crate) dir: PathBuf,
    pub(crate) native: NativeModel,
    pub(crate) protocol: ProtocolFile,
    pub(crate) kind: &'static str,
}

/// Load the model folder `dir` (`config.json`, `weights.bpk`, `protocol.json`).
#[pyfunction]
pub fn load_model(py: Python<'_>, dir: PathBuf) -> PyResult<Model> {
    if !dir.is_dir() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
            "{}: no such model folder (`aoba train --out DIR` writes one)",
            dir.display()
        )));
    }
    py.detach(|| -> anyhow::Result<Model> {
        let loaded = ModelDir::load(&dir)
            .map_err(anyhow::Error::from)
            .map_err(|e| e.context(format!("loading the model in {}", dir.display())))?;
        let kind = loaded.model.kind();
        let native = loaded.model.native()?;
        Ok(Model {
            dir,
            native,
            protocol: loaded.protocol,
            kind,
        })
    })
    .or_py()
}

#[pymethods]
impl Model {
    /// Beam probabilities `[K, beams]` at the `K` query offsets `taus`
    /// (fractions of the period after the last pilot, increasing) from one
    /// user's window `pilots` (`[channels, P, beams]`, as a `View` holds it).
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        pilots: &Bound<'py, PyAny>,
        taus: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (c, b) = (self.native.in_channels(), self.native.num_beams());
        let a = f32_array(pilots, "pilots")?;
        let p = a.shape().get(1).copied().unwrap_or(0);
        let values = checked_values(&a, "pilots", &[Some(c), None, Some(b)])?;
        let offsets = checked_values(&f32_array(taus, "taus")?, "taus", &[None])?;
        let native = self.native.clone();
        let prediction = py.detach(|| native.predict(&values, p, &offsets)).or_py()?;
        let flat: Vec<f32> = prediction.probabilities.concat();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([offsets.len(), b])?
            .into_any())
    }

    /// `ode_lstm` or `lstm_baseline`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// Beams per pilot the model takes (S when tracking, Q when scanning).
    #[getter]
    fn beams(&self) -> usize {
        self.native.num_beams()
    }

    /// Input channels per beam (2: real and imaginary part).
    #[getter]
    fn channels(&self) -> usize {
        self.native.in_channels()
    }

    /// The folder it was loaded from.
    #[getter]
    fn dir(&self) -> PathBuf {
        self.dir.clone()
    }

    /// Its `protocol.json` (the view, the aligner, the switching rule, ...) as a dict.
    #[getter]
    fn protocol<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.protocol).map_err(|e| value_error(e.to_string()))?;
        py.import("json")?.call_method1("loads", (json,))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({}, {} beams, from {})",
            self.kind,
            self.native.num_beams(),
            self.dir.display()
        )
    }
}

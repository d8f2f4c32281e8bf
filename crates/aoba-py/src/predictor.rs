//! A predictor written in Python, inside the protocol: any object with
//! `predict(view)`, called once per period with the same window of pilots,
//! view beams and query offsets that the trained models get (a [`View`]). It
//! answers with a beam per query instant or with scores over the view's beams.
//!
//! It runs as a [`UserPredictor`] engine inside the models' own
//! `ProtocolPredictor`, so the window, the mapping back to the codebook and
//! the rankings are the models', not a copy. An exception raised by
//! `predict` stops the run and is raised again, unchanged, by `evaluate`.

use aoba_predict::{PredictError, Prediction, UserPredictor};
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// What a Python predictor is given each period.
#[pyclass(frozen, module = "aoba")]
pub struct View {
    /// The window of the last stages, `[channels, P, beams]` float32: each
    /// stage's pilots on the view's beams over their largest magnitude, real
    /// then imaginary part; the last row along `P` is the current period's.
    #[pyo3(get)]
    pilots: Py<PyAny>,
    /// The global codebook beam of each of the `beams` columns of the last stage (int64).
    #[pyo3(get)]
    beams: Py<PyAny>,
    /// The same for every stage of the window, `[P, beams]` (int64; the window
    /// moves with the candidate set, so a column is not the same beam in every stage).
    #[pyo3(get)]
    window_beams: Py<PyAny>,
    /// The query instants of the current period, fractions of T after its pilot (float64).
    #[pyo3(get)]
    taus: Py<PyAny>,
}

#[pymethods]
impl View {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let shape = |a: &Py<PyAny>| -> PyResult<Vec<usize>> {
            Ok(a.bind(py).cast::<numpy::PyUntypedArray>()?.shape().to_vec())
        };
        Ok(format!(
            "View(pilots {:?}, beams {:?}, taus {:?})",
            shape(&self.pilots)?,
            shape(&self.beams)?,
            shape(&self.taus)?
        ))
    }
}

/// The first exception a Python predictor raised in a run, kept to be raised again.
pub type Raised = Arc<Mutex<Option<PyErr>>>;

/// A Python object with `predict(view)` as an engine of the protocol's model wrapper.
pub struct PythonEngine {
    object: Arc<Py<PyAny>>,
    beams: usize,
    channels: usize,
    raised: Raised,
}

impl PythonEngine {
    /// `object` taking `beams` beams of `channels` channels per stage.
    pub fn new(object: Arc<Py<PyAny>>, beams: usize, channels: usize, raised: Raised) -> Self {
        Self {
            object,
            beams,
            channels,
            raised,
        }
    }

    fn keep(&self, py: Python<'_>, e: PyErr) -> PredictError {
        let message = format!("the Python predictor raised {}", e.value(py));
        let mut slot = self.raised.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
        PredictError::Engine(message)
    }

    fn call(
        &self,
        py: Python<'_>,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
        view_beams: &[usize],
    ) -> Result<Prediction, PredictError> {
        let k = offsets.len();
        let window_beams: Vec<i64> = view_beams.iter().map(|&b| b as i64).collect();
        let view_beams = &view_beams[view_beams.len().saturating_sub(self.beams)..];
        let view = View {
            pilots: PyArray1::from_vec(py, pilots.to_vec())
                .reshape([self.channels, num_pilots, self.beams])
                .map_err(|e| self.keep(py, e))?
                .into_any()
                .unbind(),
            beams: PyArray1::from_vec(py, view_beams.iter().map(|&b| b as i64).collect())
                .into_any()
                .unbind(),
            window_beams: PyArray1::from_vec(py, window_beams)
                .reshape([num_pilots, self.beams])
                .map_err(|e| self.keep(py, e))?
                .into_any()
                .unbind(),
            taus: PyArray1::from_vec(py, offsets.iter().map(|&t| f64::from(t)).collect())
                .into_any()
                .unbind(),
        };
        let answer = self
            .object
            .bind(py)
            .call_method1("predict", (view,))
            .map_err(|e| self.keep(py, e))?;
        let np = py.import("numpy").map_err(|e| self.keep(py, e))?;
        let a = np
            .call_method1("asarray", (answer,))
            .map_err(|e| self.keep(py, e))?;
        let a = a
            .cast_into::<numpy::PyUntypedArray>()
            .map_err(|e| self.keep(py, e.into()))?;
        let shape = a.shape().to_vec();
        let bad = |why: String| {
            PredictError::Engine(format!(
                "predict(view) returned an array of shape {shape:?}: {why}; expected {k} beams \
                 (one per tau) or [{k}, {}] scores over view.beams",
                self.beams
            ))
        };
        match shape.as_slice() {
            [n] if *n == k => {
                // Beams are whole numbers: a float is taken only when it is one
                // (4.0, not 4.7 or NaN); bools, strings and objects are refused.
                let kind = a.dtype().kind();
                let beams: Vec<i64> =
                    match kind {
                        b'i' | b'u' => np
                            .call_method1("asarray", (a, "int64"))
                            .and_then(|b| b.extract::<Vec<i64>>())
                            .map_err(|e| self.keep(py, e))?,
                        b'f' => {
                            let values: Vec<f64> = np
                                .call_method1("asarray", (a, "float64"))
                                .and_then(|b| b.extract::<Vec<f64>>())
                                .map_err(|e| self.keep(py, e))?;
                            if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| {
                                !(v.is_finite() && v.fract() == 0.0 && v.abs() < 1e15)
                            }) {
                                return Err(bad(format!(
                                    "beam {v} at tau index {i} is not a whole number (a beam is \
                                 one of view.beams; return scores of shape [{k}, {}] to rank \
                                 beams instead)",
                                    self.beams
                                )));
                            }
                            values.into_iter().map(|v| v as i64).collect()
                        }
                        _ => {
                            return Err(bad(format!(
                                "its dtype {} is not a number type (beams are integers)",
                                a.dtype()
                            )))
                        }
                    };
                let mut idx = Vec::with_capacity(k);
                for (i, &b) in beams.iter().enumerate() {
                    let at = view_beams
                        .iter()
                        .position(|&v| v as i64 == b)
                        .ok_or_else(|| {
                            bad(format!(
                                "beam {b} at tau index {i} is not among view.beams {view_beams:?}"
                            ))
                        })?;
                    idx.push(at);
                }
                // No scores: the protocol ranks the other beams by their distance
                // to the chosen one, as for any predictor that names one beam.
                Ok(Prediction {
                    offsets: offsets.to_vec(),
                    beams: idx,
                    probabilities: vec![Vec::new(); k],
                })
            }
            [n, s] if *n == k && *s == self.beams => {
                let scores = np
                    .call_method1("asarray", (a, "float64"))
                    .map_err(|e| self.keep(py, e))?
                    .cast_into::<PyArrayDyn<f64>>()
                    .map_err(|e| self.keep(py, e.into()))?;
                let values: Vec<f64> = scores
                    .readonly()
                    .as_slice()
                    .map_err(|e| self.keep(py, e.into()))?
                    .to_vec();
                if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                    return Err(bad(format!(
                        "score [{}, {}] is {} (not finite)",
                        i / s,
                        i % s,
                        values[i]
                    )));
                }
                Ok(Prediction::from_probabilities(
                    offsets,
                    softmax_rows(&values, *s),
                    *s,
                ))
            }
            _ => Err(bad("wrong shape".into())),
        }
    }
}

/// Each row of `scores` (`width` wide) as probabilities: the order of a row
/// is kept, so the arg-max and the ranking are the scores', and every value
/// lies in [0, 1] like a model's.
fn softmax_rows(scores: &[f64], width: usize) -> Vec<f32> {
    scores
        .chunks(width)
        .flat_map(|row| {
            let top = row.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let e: Vec<f64> = row.iter().map(|v| (v - top).exp()).collect();
            let sum: f64 = e.iter().sum();
            e.into_iter().map(move |v| (v / sum) as f32)
        })
        .collect()
}

impl UserPredictor for PythonEngine {
    fn num_beams(&self) -> usize {
        self.beams
    }

    /// Calls `reset()` on the object, if it has one (a new trajectory starts);
    /// an exception is kept and raised again when the run ends.
    fn reset(&mut self) {
        Python::attach(|py| {
            let o = self.object.bind(py);
            if o.hasattr("reset").unwrap_or(false) {
                if let Err(e) = o.call_method0("reset") {
                    self.keep(py, e);
                }
            }
        })
    }

    fn predict(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
    ) -> Result<Prediction, PredictError> {
        self.predict_in_view(pilots, num_pilots, offsets, &[])
    }

    fn predict_in_view(
        &self,
        pilots: &[f32],
        num_pilots: usize,
        offsets: &[f32],
        view_beams: &[usize],
    ) -> Result<Prediction, PredictError> {
        Python::attach(|py| self.call(py, pilots, num_pilots, offsets, view_beams))
    }
}

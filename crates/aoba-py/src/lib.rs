//! # aoba-py
//!
//! The Python package `aoba` (module `aoba._aoba`, wrapped by the pure-Python
//! files under `python/aoba`): the ray tracer's scenes, the data sets, the
//! native engine of a trained model, the baselines, and the alignment
//! protocol run over any of them or over a predictor written in Python.
//!
//! Nothing here decides anything the Rust crates decide: each function turns
//! numpy arrays and keyword arguments into the crates' types, calls them with
//! the GIL released, and turns the answer back into arrays and dicts. Errors
//! arrive as `ValueError` or `OSError` with the command line's messages
//! (the `errors` module).

mod baselines;
mod dataset;
mod errors;
mod evaluate;
mod interrupt;
mod model;
mod numpy_in;
mod predictor;
mod samples;
mod scene;
mod train;

use pyo3::prelude::*;

/// The extension module `aoba._aoba`.
#[pymodule]
fn _aoba(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scene::Scene>()?;
    m.add_class::<dataset::Dataset>()?;
    m.add_class::<model::Model>()?;
    m.add_class::<baselines::Baseline>()?;
    m.add_class::<predictor::View>()?;
    m.add_function(wrap_pyfunction!(dataset::dataset, m)?)?;
    m.add_function(wrap_pyfunction!(model::load_model, m)?)?;
    m.add_function(wrap_pyfunction!(baselines::baseline, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::run, m)?)?;
    m.add_function(wrap_pyfunction!(samples::samples, m)?)?;
    m.add_function(wrap_pyfunction!(samples::_trainer_samples, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

//! The classical baselines by name (`aoba.baselines.ekf()`, `hold()`,
//! `arima()`, `drift()`, `oracle()`, `window_oracle()`), as predictors that
//! `aoba.evaluate` runs: the same methods as `aoba evaluate --baseline`.

use crate::errors::{value_error, OrPy};
use aoba_dataset::DatasetSpec;
use aoba_experiments::Method;
use pyo3::prelude::*;

/// A classical baseline.
#[pyclass(frozen, module = "aoba")]
pub struct Baseline {
    pub(crate) name: String,
    kind: Kind,
}

#[derive(Clone, Copy)]
enum Kind {
    Named(aoba_experiments::Baseline),
    Oracle,
}

/// The baseline called `name`: `hold`, `ekf`, `arima`, `drift`, `oracle`
/// (genie: the truly best beam, scanning every period) or `window_oracle`
/// (genie: the truly best probed beam, windows centred on it).
#[pyfunction]
pub fn baseline(name: &str) -> PyResult<Baseline> {
    use aoba_experiments::Baseline as B;
    let kind = match name {
        "oracle" => Kind::Oracle,
        "window-oracle" => {
            return Err(value_error(
                "baseline `window-oracle`: in Python it is spelled window_oracle",
            ))
        }
        named => Kind::Named(named.parse::<B>().map_err(|_| {
            value_error(format!(
                "baseline `{named}`: expected hold, ekf, arima, drift, oracle or window_oracle"
            ))
        })?),
    };
    Ok(Baseline {
        name: name.to_string(),
        kind,
    })
}

impl Baseline {
    /// The method on the array, codebook and period of `spec`, under its
    /// default protocol.
    pub(crate) fn method(&self, spec: &DatasetSpec) -> PyResult<Method> {
        match self.kind {
            Kind::Named(b) => b.method(spec, b.default_aligner()).or_py(),
            Kind::Oracle => Ok(aoba_experiments::oracle()),
        }
    }
}

#[pymethods]
impl Baseline {
    /// The name it was made with.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    fn __repr__(&self) -> String {
        format!("aoba.baselines.{}()", self.name)
    }
}

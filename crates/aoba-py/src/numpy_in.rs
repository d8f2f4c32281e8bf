//! numpy arrays in and out: any array-like converted to a C-contiguous array
//! of the wanted dtype (so lists and integer arrays work), checked for shape
//! and finiteness with the argument named; and arrays handed back read-only
//! where they are views of something the bindings keep.

use crate::errors::value_error;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `obj` as a C-contiguous float64 array (numpy's `ascontiguousarray`).
pub fn f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    contiguous(obj, name, "float64")
}

/// `obj` as a C-contiguous float32 array.
pub fn f32_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    contiguous(obj, name, "float32")
}

fn contiguous<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dtype: &str,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let py = obj.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", dtype)?;
    let a = py
        .import("numpy")?
        .call_method("ascontiguousarray", (obj,), Some(&kwargs))
        .map_err(|e| value_error(format!("{name}: not convertible to a {dtype} array: {e}")))?;
    Ok(a.cast_into::<PyArrayDyn<T>>()?)
}

/// The values of `a` (row-major) after checking its shape against `want`
/// (`None`: any length on that axis) and that every value is finite.
pub fn checked_values<T: numpy::Element + Copy + Into<f64>>(
    a: &Bound<'_, PyArrayDyn<T>>,
    name: &str,
    want: &[Option<usize>],
) -> PyResult<Vec<T>> {
    let shape = a.shape().to_vec();
    let fits = shape.len() == want.len()
        && shape
            .iter()
            .zip(want)
            .all(|(&s, w)| w.is_none_or(|w| w == s));
    if !fits {
        let want: Vec<String> = want
            .iter()
            .map(|w| w.map_or("n".to_string(), |w| w.to_string()))
            .collect();
        return Err(value_error(format!(
            "{name}: shape {shape:?}, expected [{}]",
            want.join(", ")
        )));
    }
    let values: Vec<T> = a.readonly().as_slice()?.to_vec();
    if let Some(i) = values.iter().position(|&v| !v.into().is_finite()) {
        let index = unravel(i, &shape);
        return Err(value_error(format!(
            "{name}{index:?} = {} is not finite",
            values[i].into()
        )));
    }
    Ok(values)
}

fn unravel(mut i: usize, shape: &[usize]) -> Vec<usize> {
    let mut out = vec![0; shape.len()];
    for (axis, &n) in shape.iter().enumerate().rev() {
        out[axis] = i % n.max(1);
        i /= n.max(1);
    }
    out
}

/// Mark `a` read-only (it shows data the bindings keep).
pub fn read_only<'py, T>(a: Bound<'py, T>) -> PyResult<Bound<'py, T>> {
    let kwargs = PyDict::new(a.py());
    kwargs.set_item("write", false)?;
    a.as_any().call_method("setflags", (), Some(&kwargs))?;
    Ok(a)
}

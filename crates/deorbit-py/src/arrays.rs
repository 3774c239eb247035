//! Array conversions shared by the bindings.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

/// Rows of fixed width as an (n, N) float array.
pub fn rows<'py, const N: usize>(
    py: Python<'py>,
    v: &[[f64; N]],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|r| r.iter().copied()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), N])
}

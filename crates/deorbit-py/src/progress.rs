//! Long core calls with the GIL released: progress callbacks and Ctrl-C reach Python through one
//! helper, so every long call is cancellable the same way.

use crate::errors::to_py;
use deorbit_core::Result as CoreResult;
use pyo3::prelude::*;

/// Runs `f` without the GIL. `f` gets a callback `progress(fraction) -> continue?` which checks
/// for Ctrl-C and calls the Python `progress` (if any); a pending signal or an exception in the
/// callback stops the core call and is re-raised here.
pub fn run_with_progress<T: Send>(
    py: Python<'_>,
    progress: Option<PyObject>,
    f: impl FnOnce(&mut dyn FnMut(f64) -> bool) -> CoreResult<T> + Send,
) -> PyResult<T> {
    let mut py_err: Option<PyErr> = None;
    let res = py.allow_threads(|| {
        let mut cb = |fraction: f64| -> bool {
            Python::with_gil(|py| {
                if let Err(e) = py.check_signals() {
                    py_err = Some(e);
                    return false;
                }
                if let Some(p) = &progress {
                    if let Err(e) = p.call1(py, (fraction,)) {
                        py_err = Some(e);
                        return false;
                    }
                }
                true
            })
        };
        f(&mut cb)
    });
    if let Some(e) = py_err {
        return Err(e);
    }
    res.map_err(to_py)
}

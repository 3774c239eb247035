//! Sun position and Earth's shadow, over arrays of samples.

use crate::arrays::rows;
use crate::errors::to_py;
use deorbit_core::environment::sun::{
    illuminated_fraction_conical, in_cylindrical_shadow, sun_position_gcrf_m as core_sun_gcrf_m,
};
use deorbit_core::error::invalid;
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// Geocentric Sun position (GCRF, m) at `epoch` + each of `t_s`: an (N, 3) array.
#[pyfunction]
fn sun_position_gcrf_m<'py>(
    py: Python<'py>,
    epoch: &str,
    t_s: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let e0 = Epoch::from_iso(epoch).map_err(to_py)?;
    let t = t_s.as_array();
    if t.iter().any(|x| !x.is_finite()) {
        return Err(to_py(invalid("t_s", "must be finite")));
    }
    let out: Vec<[f64; 3]> = t
        .iter()
        .map(|&dt| {
            let s = core_sun_gcrf_m(&e0.plus_seconds(dt));
            [s.x, s.y, s.z]
        })
        .collect();
    rows(py, &out)
}

/// Fraction of the solar disc seen at each sample: "cylindrical" (0 or 1) or "conical" (umbra,
/// penumbra, full sun). `r_gcrf_m` and `sun_gcrf_m` are (N, 3) arrays of geocentric positions.
#[pyfunction]
#[pyo3(signature = (r_gcrf_m, sun_gcrf_m, model="conical"))]
fn illuminated_fraction<'py>(
    py: Python<'py>,
    r_gcrf_m: PyReadonlyArray2<'py, f64>,
    sun_gcrf_m: PyReadonlyArray2<'py, f64>,
    model: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (r, s) = (r_gcrf_m.as_array(), sun_gcrf_m.as_array());
    if r.ncols() != 3 || s.ncols() != 3 || r.nrows() != s.nrows() {
        return Err(to_py(invalid(
            "r_gcrf_m",
            "r_gcrf_m and sun_gcrf_m must be (N, 3) arrays of the same length",
        )));
    }
    let conical = match model {
        "conical" => true,
        "cylindrical" => false,
        other => {
            return Err(to_py(invalid(
                "model",
                format!("unknown shadow model {other:?}; allowed: cylindrical, conical"),
            )))
        }
    };
    let mut out = Vec::with_capacity(r.nrows());
    for k in 0..r.nrows() {
        let rk = Vector3::new(r[(k, 0)], r[(k, 1)], r[(k, 2)]);
        let sk = Vector3::new(s[(k, 0)], s[(k, 1)], s[(k, 2)]);
        out.push(if conical {
            illuminated_fraction_conical(&rk, &sk).map_err(to_py)?
        } else if in_cylindrical_shadow(&rk, &sk) {
            0.0
        } else {
            1.0
        });
    }
    Ok(PyArray1::from_vec(py, out))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sun_position_gcrf_m, m)?)?;
    m.add_function(wrap_pyfunction!(illuminated_fraction, m)?)?;
    Ok(())
}

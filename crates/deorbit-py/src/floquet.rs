//! Floquet stability of P1's reduced closed loop (P1 eqs 10–21; docs/models.md#p1-floquet-analysis).

use crate::errors::to_py;
use crate::progress::run_with_progress;
use deorbit_core::analysis::floquet::{floquet_sweep_with, AcVariant, FloquetConfig};
use deorbit_core::analysis::floquet_orbit::{
    circular_period_s, field_magnitude_along_frozen_orbit,
};
use deorbit_core::analysis::floquet_signal::PeriodicSignal;
use deorbit_core::environment::magnetic::FieldModel;
use deorbit_core::error::invalid;
use deorbit_core::sim::environment::build_magnetic_field;
use deorbit_core::time::Epoch;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Floquet sweep over ωx. Returns arrays wx_rad_s, max_real_exponent_per_s, multiplier moduli and
/// the b_x(t) samples used.
#[pyfunction]
#[pyo3(signature = (*, j_xx_kg_m2, j_yy_kg_m2, j_zz_kg_m2, k1, k2, variant, a_m, inc_rad, raan_rad, epoch,
                    field, wx_grid_rad_s, n_samples=512, rtol=1e-10, progress=None))]
#[allow(clippy::too_many_arguments)]
fn floquet_analysis<'py>(
    py: Python<'py>,
    j_xx_kg_m2: f64,
    j_yy_kg_m2: f64,
    j_zz_kg_m2: f64,
    k1: f64,
    k2: f64,
    variant: &str,
    a_m: f64,
    inc_rad: f64,
    raan_rad: f64,
    epoch: &str,
    field: &str,
    wx_grid_rad_s: Vec<f64>,
    n_samples: usize,
    rtol: f64,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let e = Epoch::from_iso(epoch).map_err(to_py)?;
    let variant = match variant {
        "as_printed" => AcVariant::AsPrinted,
        "first_principles" => AcVariant::FirstPrinciples,
        o => {
            return Err(to_py(invalid(
                "variant",
                format!("unknown '{o}'; allowed: as_printed, first_principles"),
            )))
        }
    };
    if wx_grid_rad_s.is_empty() || wx_grid_rad_s.iter().any(|w| !w.is_finite()) {
        return Err(to_py(invalid(
            "wx grid",
            "needs at least one finite spin rate",
        )));
    }
    let most = deorbit_core::limits::limit("count.floquet_points").hi;
    if wx_grid_rad_s.len() as f64 > most {
        return Err(to_py(invalid(
            "wx grid",
            format!("at most {most} spin rates, got {}", wx_grid_rad_s.len()),
        )));
    }
    let model =
        build_magnetic_field(FieldModel::from_tag(field).map_err(to_py)?, &e).map_err(to_py)?;
    let period = circular_period_s(a_m).map_err(to_py)?;
    let mut cfg = FloquetConfig::p1(period);
    cfg.j_xx_kg_m2 = j_xx_kg_m2;
    cfg.j_yy_kg_m2 = j_yy_kg_m2;
    cfg.j_zz_kg_m2 = j_zz_kg_m2;
    cfg.k1 = k1;
    cfg.k2 = k2;
    cfg.variant = variant;
    cfg.rtol = rtol;
    cfg.validate().map_err(to_py)?;
    let samples =
        field_magnitude_along_frozen_orbit(model.as_ref(), &e, a_m, inc_rad, raan_rad, n_samples)
            .map_err(to_py)?;
    let signal = PeriodicSignal::from_samples(period, &samples).map_err(to_py)?;
    // Ctrl-C is checked between grid points; `progress(fraction)` is called as they finish
    let res = run_with_progress(py, progress, |cb| {
        floquet_sweep_with(&cfg, &signal, &wx_grid_rad_s, cb)
    })?;
    let d = PyDict::new(py);
    d.set_item("period_s", period)?;
    d.set_item(
        "wx_rad_s",
        PyArray1::from_vec(py, res.iter().map(|r| r.wx_rad_s).collect()),
    )?;
    d.set_item(
        "max_real_exponent_per_s",
        PyArray1::from_vec(py, res.iter().map(|r| r.max_real_exponent_per_s).collect()),
    )?;
    d.set_item(
        "sum_real_exponents_per_s",
        PyArray1::from_vec(py, res.iter().map(|r| r.sum_real_exponents_per_s).collect()),
    )?;
    let moduli: Vec<Vec<f64>> = res
        .iter()
        .map(|r| r.multipliers.iter().map(|m| m.norm()).collect())
        .collect();
    d.set_item("multiplier_moduli", moduli)?;
    let exps: Vec<Vec<(f64, f64)>> = res
        .iter()
        .map(|r| r.exponents_per_s.iter().map(|x| (x.re, x.im)).collect())
        .collect();
    d.set_item("exponents_per_s", exps)?;
    d.set_item("stable", res.iter().all(|r| r.stable))?;
    d.set_item(
        "multipliers_resolved",
        res.iter().all(|r| r.multipliers_resolved),
    )?;
    d.set_item("bx_samples_T", PyArray1::from_vec(py, samples))?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(floquet_analysis, m)?)?;
    Ok(())
}

//! D3 boom deployer binding: one `Deployer` stepped from Python (the flight-software fault
//! campaign drives it step by step). Configuration, commands and faults are the core's serde
//! types given as plain dicts and strings; checks are the core's.

use crate::errors::{config_error, to_py};
use deorbit_core::spacecraft::deployer::{
    Deployer as CoreDeployer, DeployerConfig, DeployerFault, DeployerTelemetry, MotorCommand,
};
use pyo3::prelude::*;

/// What one step reports (measured current, counts and direction; the truth beside them).
#[pyclass(
    name = "DeployerTelemetry",
    module = "deorbit._native",
    frozen,
    get_all
)]
pub struct PyTelemetry {
    time_s: f64,
    current_A: f64,
    counts: i64,
    direction: i8,
    length_m: f64,
    motor_speed_rad_s: f64,
    power_W: f64,
    stalled: bool,
}

impl From<DeployerTelemetry> for PyTelemetry {
    fn from(t: DeployerTelemetry) -> Self {
        PyTelemetry {
            time_s: t.time_s,
            current_A: t.current_A,
            counts: t.counts,
            direction: t.direction,
            length_m: t.length_m,
            motor_speed_rad_s: t.motor_speed_rad_s,
            power_W: t.power_W,
            stalled: t.stalled,
        }
    }
}

/// One D3 boom deployer (DC motor, 262:1 gearbox, spool, encoder wheel), stepped in time.
#[pyclass(name = "Deployer", module = "deorbit._native")]
pub struct PyDeployer {
    inner: CoreDeployer,
}

#[pymethods]
impl PyDeployer {
    #[new]
    #[pyo3(signature = (config=None, seed=0))]
    fn new(config: Option<&Bound<'_, PyAny>>, seed: u64) -> PyResult<Self> {
        let cfg: DeployerConfig = match config {
            Some(d) => pythonize::depythonize(d).map_err(|e| config_error("deployer config", e))?,
            None => DeployerConfig::default(),
        };
        let inner = CoreDeployer::new(cfg, seed).map_err(to_py)?;
        Ok(PyDeployer { inner })
    }

    /// Injects a fault (`{"kind": "jam" | "encoder_contact_lost" | "encoder_dead" |
    /// "encoder_channel", "reported": "deploy" | "retract"}`) acting from `onset_s` on.
    fn inject_fault(&mut self, fault: &Bound<'_, PyAny>, onset_s: f64) -> PyResult<()> {
        let f: DeployerFault =
            pythonize::depythonize(fault).map_err(|e| config_error("deployer fault", e))?;
        self.inner.inject_fault(f, onset_s).map_err(to_py)
    }

    /// Advances by `dt_s` with `command` ("off", "deploy", "retract") held.
    fn step(&mut self, dt_s: f64, command: &Bound<'_, PyAny>) -> PyResult<PyTelemetry> {
        let cmd: MotorCommand =
            pythonize::depythonize(command).map_err(|e| config_error("deployer command", e))?;
        Ok(self.inner.step(dt_s, cmd).map_err(to_py)?.into())
    }

    /// The configuration in use (SI), as a dict.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, self.inner.config())
            .map_err(|e| config_error("deployer config", e))
    }

    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.time_s()
    }

    #[getter]
    fn length_m(&self) -> f64 {
        self.inner.length_m()
    }

    #[getter]
    fn rolling_radius_m(&self) -> f64 {
        self.inner.rolling_radius_m()
    }
}

/// The D3 deployer's default configuration (derived from the paper's power figures), as a dict.
#[pyfunction]
fn deployer_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    pythonize::pythonize(py, &DeployerConfig::default())
        .map_err(|e| config_error("deployer defaults", e))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDeployer>()?;
    m.add_class::<PyTelemetry>()?;
    m.add_function(wrap_pyfunction!(deployer_defaults, m)?)?;
    Ok(())
}

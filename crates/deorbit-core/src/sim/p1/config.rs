//! Validated, nested configuration of a P1 run (docs/models.md#p1; defaults are the paper's
//! values and our documented choices for what it leaves unstated). Plain data (SI units), read
//! by the bindings through serde; [`P1Config::validate`] checks every value against
//! [`crate::limits`] and builds nothing.

use crate::environment::magnetic::FieldModel;
use crate::error::{invalid, Result};
use crate::limits::{check, check_at, check_each};
use crate::sim::config::{check_sample_count, InitialState};
use crate::sim::environment::EnvironmentConfig;
use crate::spacecraft::{DragArea, Geometry, MassProperties, ThrustModel, Thruster};
use crate::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

crate::tagged_enum! {
    /// Attitude propagation mode.
    pub enum AttitudeMode: "attitude_mode" {
        /// Full quaternion + Euler dynamics with the field-tracker control (the default).
        #[default]
        Full = "full",
        /// "Ideal tracking" fast mode: body +x ≡ b̂ exactly (docs/models.md#ideal-tracking); no
        /// attitude state.
        IdealTracking = "ideal_tracking",
    }
}

crate::tagged_enum! {
    /// Which law commands the magnetorquers.
    pub enum ControlLaw: "control_law" {
        /// P1 eq 7: rate-gyro damping.
        #[default]
        Gyro = "gyro",
        /// P1 eq 6: finite-difference field-direction rate.
        Magnetometer = "magnetometer",
        /// B-dot detumbling only (m = −k ḃ), no tracking.
        BDot = "bdot" | "b-dot" | "b_dot",
    }
}

/// The spacecraft: mass properties, drag geometry and which torques act.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P1Spacecraft {
    pub mass_kg: f64,
    /// Inertia about the centre of mass, body axes.
    pub inertia_kg_m2: [[f64; 3]; 3],
    pub cd: f64,
    pub drag_area: DragArea,
    /// Box edges along body x, y, z (`drag_area = box`).
    pub dims_m: [f64; 3],
    /// Reference area (`drag_area = constant`).
    pub constant_area_m2: f64,
    /// Centre of mass minus geometric centre (the aerodynamic torque's arm).
    pub com_offset_body_m: [f64; 3],
    pub aero_torque: bool,
    pub gravity_gradient_torque: bool,
}

impl Default for P1Spacecraft {
    /// The 3U of P1: 3.5 kg, J = diag(0.01, 0.0506, 0.0506) kg m², 0.3 × 0.1 × 0.1 m, C_d 2.2.
    fn default() -> Self {
        P1Spacecraft {
            mass_kg: 3.5,
            inertia_kg_m2: [[0.01, 0.0, 0.0], [0.0, 0.0506, 0.0], [0.0, 0.0, 0.0506]],
            cd: 2.2,
            drag_area: DragArea::Box,
            dims_m: [0.3, 0.1, 0.1],
            constant_area_m2: 0.02,
            com_offset_body_m: [0.0; 3],
            aero_torque: false,
            gravity_gradient_torque: true,
        }
    }
}

impl P1Spacecraft {
    pub fn mass_properties(&self) -> Result<MassProperties> {
        check("spacecraft.mass_kg", self.mass_kg)?;
        let j = self.inertia_kg_m2;
        check_each("spacecraft.inertia_kg_m2", &j.concat())?;
        MassProperties::new(self.mass_kg, Matrix3::from_fn(|i, k| j[i][k]))
    }

    pub fn geometry(&self) -> Result<Geometry> {
        let g = match self.drag_area {
            DragArea::Box => {
                check_each("spacecraft.dims_m", &self.dims_m)?;
                let [x, y, z] = self.dims_m;
                Geometry::box_m(x, y, z)?
            }
            DragArea::Constant => Geometry::constant_area(check(
                "spacecraft.constant_area_m2",
                self.constant_area_m2,
            )?)?,
        };
        check_each("spacecraft.com_offset_body_m", &self.com_offset_body_m)?;
        g.with_com_offset(Vector3::from(self.com_offset_body_m))
    }
}

/// Initial attitude and rates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P1Attitude {
    pub mode: AttitudeMode,
    /// Body +x at this angle from the local field direction at the start (used unless a
    /// quaternion is given).
    pub initial_error_rad: f64,
    /// Explicit quaternion [q1 q2 q3 q4] (scalar last), ECI → body; normalised on use.
    pub quaternion: Option<[f64; 4]>,
    pub rate_rad_s: [f64; 3],
}

impl Default for P1Attitude {
    fn default() -> Self {
        P1Attitude {
            mode: AttitudeMode::Full,
            initial_error_rad: 100f64.to_radians(),
            quaternion: None,
            rate_rad_s: [0.0; 3],
        }
    }
}

/// The field tracker, the B-dot detumbler and the magnetorquer duty cycle.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P1Control {
    pub law: ControlLaw,
    pub k1: f64,
    pub k2: f64,
    /// B-dot gain k (A·m² per T/s); 1e5 saturates 0.2 A·m² at ḃ ≈ 2 µT/s (≈ 4°/s in 30 µT).
    pub bdot_gain: f64,
    /// If set, B-dot runs first until the measured rate falls below this, then the tracker.
    pub detumble_until_rad_s: Option<f64>,
    pub torquer_on_s: f64,
    pub measure_s: f64,
    pub dipole_max_A_m2: f64,
}

impl Default for P1Control {
    fn default() -> Self {
        P1Control {
            law: ControlLaw::Gyro,
            k1: 0.5,
            k2: 25.0,
            bdot_gain: 1.0e5,
            detumble_until_rad_s: None,
            torquer_on_s: 4.0,
            measure_s: 1.0,
            dipole_max_A_m2: 0.2,
        }
    }
}

impl P1Control {
    /// Period of the duty cycle.
    pub fn cycle_s(&self) -> f64 {
        self.torquer_on_s + self.measure_s
    }
}

/// The thruster: a catalogue engine (with optional overrides) or a custom one.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P1Thruster {
    /// A catalogue tag (`electrospray`, `uppt`, `hall`, `cat`, `ucat`) or `custom`.
    pub engine: String,
    /// Thrust (required for `custom`, an override otherwise).
    pub thrust_N: Option<f64>,
    pub isp_s: Option<f64>,
    pub thrust_model: ThrustModel,
    /// Mass decreases with the propellant flow ṁ = T / (Isp g0).
    pub propellant_depletion: bool,
    /// Stop firing after this much on-time (enforced only when given).
    pub lifetime_s: Option<f64>,
}

impl Default for P1Thruster {
    fn default() -> Self {
        P1Thruster {
            engine: "electrospray".into(),
            thrust_N: None,
            isp_s: None,
            thrust_model: ThrustModel::Physical,
            propellant_depletion: true,
            lifetime_s: None,
        }
    }
}

impl P1Thruster {
    /// The engine with its overrides.
    pub fn thruster(&self) -> Result<Thruster> {
        if let Some(t) = self.thrust_N {
            check("thruster.thrust_N", t)?;
        }
        if let Some(i) = self.isp_s {
            check("thruster.isp_s", i)?;
        }
        let mut t = if self.engine == "custom" {
            match (self.thrust_N, self.isp_s) {
                (Some(thrust), Some(isp)) => Thruster::new("custom", thrust, isp, 0.0, 0.0, None)?,
                _ => {
                    return Err(invalid(
                        "thruster.engine",
                        "a custom engine needs thrust_N and isp_s",
                    ))
                }
            }
        } else {
            let mut t = Thruster::from_tag(&self.engine)
                .map_err(|_| invalid("thruster.engine", engine_error(&self.engine)))?;
            if let Some(v) = self.thrust_N {
                t.thrust_N = v;
            }
            if let Some(v) = self.isp_s {
                t.isp_s = v;
            }
            t
        };
        if let Some(l) = self.lifetime_s {
            t.lifetime_s = Some(check("thruster.lifetime_s", l)?);
        }
        t.validate()?;
        Ok(t)
    }

    /// The rated lifetime is enforced only when the configuration gives one.
    pub fn enforce_lifetime(&self) -> bool {
        self.lifetime_s.is_some()
    }
}

fn engine_error(engine: &str) -> String {
    format!(
        "unknown '{engine}'; allowed: {}, custom",
        crate::spacecraft::THRUSTER_TAGS.join(", ")
    )
}

/// Sensor noise (1σ, white) and constant biases.
#[allow(non_snake_case)]
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P1Sensors {
    pub magnetometer_noise_T: f64,
    pub magnetometer_bias_T: [f64; 3],
    pub gyro_noise_rad_s: f64,
    pub gyro_bias_rad_s: [f64; 3],
    pub gps_position_noise_m: f64,
    pub gps_velocity_noise_m_s: f64,
}

/// Run length, stop condition, integration steps, output sampling and the random seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P1Simulation {
    pub duration_s: f64,
    pub stop_altitude_m: f64,
    /// RK4 steps per torquer-on phase and per measurement window.
    pub substeps_torquer: usize,
    pub substeps_measure: usize,
    pub sample_interval_s: f64,
    pub seed: u64,
}

impl Default for P1Simulation {
    fn default() -> Self {
        P1Simulation {
            duration_s: 20.0 * crate::constants::DAY_S,
            stop_altitude_m: 100_000.0,
            substeps_torquer: 1,
            substeps_measure: 1,
            sample_interval_s: 60.0,
            seed: 0,
        }
    }
}

/// Environment defaults of P1: J2, US76, IGRF-12 (the paper's generation), constant indices.
pub fn p1_environment_default() -> EnvironmentConfig {
    EnvironmentConfig {
        gravity: crate::environment::gravity::GravityModel::J2,
        atmosphere: crate::environment::atmosphere::AtmosphereModel::Us76,
        magnetic_field: Some(FieldModel::Igrf12),
        ..Default::default()
    }
}

/// A P1 run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct P1Config {
    pub orbit: InitialState,
    #[serde(default)]
    pub spacecraft: P1Spacecraft,
    #[serde(default)]
    pub attitude: P1Attitude,
    #[serde(default)]
    pub control: P1Control,
    #[serde(default)]
    pub thruster: P1Thruster,
    #[serde(default)]
    pub sensors: P1Sensors,
    #[serde(default = "p1_environment_default")]
    pub environment: EnvironmentConfig,
    #[serde(default)]
    pub simulation: P1Simulation,
}

impl P1Config {
    /// The defaults for a given initial state (electrospray, physical thrust, IGRF-12, US76).
    pub fn new(orbit: InitialState) -> P1Config {
        P1Config {
            orbit,
            spacecraft: P1Spacecraft::default(),
            attitude: P1Attitude::default(),
            control: P1Control::default(),
            thruster: P1Thruster::default(),
            sensors: P1Sensors::default(),
            environment: p1_environment_default(),
            simulation: P1Simulation::default(),
        }
    }

    /// Checks every value (naming the field); the derived objects are built by the run.
    pub fn validate(&self) -> Result<()> {
        self.orbit.validate()?;
        let sc = &self.spacecraft;
        sc.mass_properties()?;
        check("spacecraft.cd", sc.cd)?;
        sc.geometry()?;
        let att = &self.attitude;
        check_each("attitude.rate_rad_s", &att.rate_rad_s)?;
        match att.quaternion {
            Some(q) => {
                let n = Vector3::new(q[0], q[1], q[2]).norm_squared() + q[3] * q[3];
                if !(n.is_finite() && n > 1e-12) {
                    return Err(invalid(
                        "attitude.quaternion",
                        "must be a non-zero finite 4-vector",
                    ));
                }
            }
            None => {
                check("attitude.initial_error_rad", att.initial_error_rad)?;
            }
        }
        let c = &self.control;
        check("control.k1", c.k1)?;
        check("control.k2", c.k2)?;
        check("control.bdot_gain", c.bdot_gain)?;
        if let Some(w) = c.detumble_until_rad_s {
            check("control.detumble_until_rad_s", w)?;
        }
        check("control.torquer_on_s", c.torquer_on_s)?;
        check("control.measure_s", c.measure_s)?;
        check("control.dipole_max_A_m2", c.dipole_max_A_m2)?;
        self.thruster.thruster()?;
        let s = &self.sensors;
        check("sensors.magnetometer_noise_T", s.magnetometer_noise_T)?;
        check_each("sensors.magnetometer_bias_T", &s.magnetometer_bias_T)?;
        check("sensors.gyro_noise_rad_s", s.gyro_noise_rad_s)?;
        check_each("sensors.gyro_bias_rad_s", &s.gyro_bias_rad_s)?;
        check("sensors.gps_position_noise_m", s.gps_position_noise_m)?;
        check("sensors.gps_velocity_noise_m_s", s.gps_velocity_noise_m_s)?;
        self.environment.space_weather.validate()?;
        if self.environment.magnetic_field.is_none() {
            return Err(invalid(
                "environment.magnetic_field",
                "P1 needs a geomagnetic field model",
            ));
        }
        let sim = &self.simulation;
        check("simulation.duration_s", sim.duration_s)?;
        check("simulation.stop_altitude_m", sim.stop_altitude_m)?;
        let substeps = "simulation.substeps";
        check_at(
            "simulation.substeps_torquer",
            substeps,
            sim.substeps_torquer as f64,
        )?;
        check_at(
            "simulation.substeps_measure",
            substeps,
            sim.substeps_measure as f64,
        )?;
        check("simulation.sample_interval_s", sim.sample_interval_s)?;
        check_sample_count(
            "simulation.sample_interval_s",
            sim.duration_s,
            sim.sample_interval_s,
        )?;
        Ok(())
    }
}

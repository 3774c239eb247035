//! Validated configuration of a P1 run (SPEC part A; defaults = SPEC C.1 proposals).

use crate::environment::gravity::GravityModel;
use crate::error::{check_positive, check_range, invalid, Result};
use crate::sim::models::SpaceWeatherSpec;
use crate::spacecraft::{Geometry, MassProperties, ThrustModel, Thruster};
use crate::time::Epoch;
use crate::{Matrix3, Vector3};
use nalgebra::Vector4;

/// Attitude propagation mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AttitudeMode {
    /// Full quaternion + Euler dynamics with the field-tracker control (the default).
    Full,
    /// "Ideal tracking" fast mode: body +x ≡ b̂ exactly (SPEC A.6); no attitude state.
    IdealTracking,
}

/// Which tracker law the controller uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlLaw {
    /// Eq. 7: rate-gyro damping.
    Gyro,
    /// Eq. 6: finite-difference field-direction rate.
    Magnetometer,
    /// B-dot detumbling only (m = −k ḃ), no tracking.
    BDot,
}

/// How the initial attitude is given.
#[derive(Clone, Debug, PartialEq)]
pub enum InitialAttitude {
    /// Body +x at this angle (rad) from the local field direction (SPEC U5).
    ErrorAngle(f64),
    /// Explicit quaternion [q1 q2 q3 q4] (scalar last), ECI → body; normalised on use.
    Quaternion(Vector4<f64>),
}

#[derive(Clone, Debug)]
pub struct P1Config {
    pub epoch: Epoch,
    pub r0_gcrf_m: Vector3,
    pub v0_gcrf_m_s: Vector3,
    pub mass: MassProperties,
    pub geometry: Geometry,
    pub cd: f64,
    pub aero_torque: bool,
    pub attitude_mode: AttitudeMode,
    pub initial_attitude: InitialAttitude,
    pub omega0_body_rad_s: Vector3,
    pub k1: f64,
    pub k2: f64,
    pub law: ControlLaw,
    /// B-dot gain k (A·m² per T/s) for `ControlLaw::BDot` and the detumble phase [U: 1e5, which
    /// saturates 0.2 A·m² at ḃ ≈ 2 µT/s, i.e. ≈ 4°/s in a 30 µT field].
    pub bdot_gain: f64,
    /// If set, B-dot detumbling runs first until the measured rate falls below this (rad/s), then
    /// the tracker law takes over.
    pub detumble_until_rad_s: Option<f64>,
    pub torquer_on_s: f64,
    pub measure_s: f64,
    pub dipole_max_a_m2: f64,
    pub thruster: Thruster,
    pub thrust_model: ThrustModel,
    pub propellant_depletion: bool,
    pub enforce_lifetime: bool,
    pub magnetometer_sigma_t: f64,
    pub magnetometer_bias_t: Vector3,
    pub gyro_sigma_rad_s: f64,
    pub gyro_bias_rad_s: Vector3,
    pub gps_sigma_m: f64,
    pub gps_sigma_m_s: f64,
    pub gravity: GravityModel,
    pub atmosphere: String,
    /// Indices for NRLMSISE-00 (constant, or the shipped/a user CSSI table).
    pub space_weather: SpaceWeatherSpec,
    pub magnetic_field: String,
    pub onboard_field: String,
    pub gravity_gradient: bool,
    pub use_eop: bool,
    pub duration_s: f64,
    pub stop_altitude_m: f64,
    pub substeps_torquer: usize,
    pub substeps_measure: usize,
    pub sample_interval_s: f64,
    pub seed: u64,
}

impl P1Config {
    /// The SPEC defaults for a given initial state (electrospray, physical thrust, IGRF-12, US76).
    pub fn new(epoch: Epoch, r0_gcrf_m: Vector3, v0_gcrf_m_s: Vector3) -> P1Config {
        P1Config {
            epoch,
            r0_gcrf_m,
            v0_gcrf_m_s,
            mass: MassProperties::from_principal(3.5, 0.01, 0.0506, 0.0506).expect("valid default"),
            geometry: Geometry::p1_3u(),
            cd: 2.2,
            aero_torque: false,
            attitude_mode: AttitudeMode::Full,
            initial_attitude: InitialAttitude::ErrorAngle(100f64.to_radians()),
            omega0_body_rad_s: Vector3::zeros(),
            k1: 0.5,
            k2: 25.0,
            law: ControlLaw::Gyro,
            bdot_gain: 1.0e5,
            detumble_until_rad_s: None,
            torquer_on_s: 4.0,
            measure_s: 1.0,
            dipole_max_a_m2: 0.2,
            thruster: Thruster::from_tag("electrospray").expect("catalogue"),
            thrust_model: ThrustModel::Physical,
            propellant_depletion: true,
            enforce_lifetime: false,
            magnetometer_sigma_t: 0.0,
            magnetometer_bias_t: Vector3::zeros(),
            gyro_sigma_rad_s: 0.0,
            gyro_bias_rad_s: Vector3::zeros(),
            gps_sigma_m: 0.0,
            gps_sigma_m_s: 0.0,
            gravity: GravityModel::J2,
            atmosphere: "us76".into(),
            space_weather: SpaceWeatherSpec::Constant {
                f107: 150.0,
                f107a: 150.0,
                ap: 4.0,
            },
            magnetic_field: "igrf12".into(),
            onboard_field: "igrf12".into(),
            gravity_gradient: true,
            use_eop: true,
            duration_s: 20.0 * 86_400.0,
            stop_altitude_m: 100_000.0,
            substeps_torquer: 1,
            substeps_measure: 1,
            sample_interval_s: 60.0,
            seed: 0,
        }
    }

    /// Period of the duty cycle.
    pub fn cycle_s(&self) -> f64 {
        self.torquer_on_s + self.measure_s
    }

    pub fn validate(&self) -> Result<()> {
        if !self.r0_gcrf_m.iter().all(|x| x.is_finite()) || self.r0_gcrf_m.norm() < 6.4e6 {
            return Err(invalid(
                "orbit",
                "initial position must be finite and above the Earth's surface",
            ));
        }
        if !self.v0_gcrf_m_s.iter().all(|x| x.is_finite()) {
            return Err(invalid("orbit", "initial velocity must be finite"));
        }
        check_range("spacecraft.cd", self.cd, 0.0, 10.0)?;
        check_range("control.k1", self.k1, 0.0, 1e6)?;
        check_range("control.k2", self.k2, 0.0, 1e8)?;
        check_range("control.bdot_gain", self.bdot_gain, 0.0, 1e12)?;
        if let Some(w) = self.detumble_until_rad_s {
            check_range("control.detumble_until_rate_rad_s", w, 0.0, 10.0)?;
        }
        check_positive("control.torquer_on_s", self.torquer_on_s)?;
        check_positive("control.measure_s", self.measure_s)?;
        check_positive("control.dipole_max_A_m2", self.dipole_max_a_m2)?;
        check_range(
            "sensors.magnetometer_noise_nT",
            self.magnetometer_sigma_t * 1e9,
            0.0,
            1e5,
        )?;
        check_range("sensors.gyro_noise_rad_s", self.gyro_sigma_rad_s, 0.0, 1.0)?;
        check_range("sensors.gps_position_noise_m", self.gps_sigma_m, 0.0, 1e5)?;
        check_range(
            "sensors.gps_velocity_noise_m_s",
            self.gps_sigma_m_s,
            0.0,
            1e3,
        )?;
        for (name, w) in [("attitude.rate_rad_s", self.omega0_body_rad_s)] {
            if !w.iter().all(|x| x.is_finite() && x.abs() <= 10.0) {
                return Err(invalid(
                    name,
                    "each component must be finite and within ±10 rad/s",
                ));
            }
        }
        if let InitialAttitude::Quaternion(q) = &self.initial_attitude {
            let n = q.norm();
            if !(n.is_finite() && n > 1e-6) {
                return Err(invalid(
                    "attitude.quaternion",
                    "must be a non-zero finite 4-vector",
                ));
            }
        }
        if let InitialAttitude::ErrorAngle(a) = self.initial_attitude {
            check_range("attitude.initial_error_deg", a.to_degrees(), 0.0, 180.0)?;
        }
        check_positive("simulation.duration_days", self.duration_s)?;
        check_range(
            "simulation.stop_altitude_km",
            self.stop_altitude_m / 1000.0,
            0.0,
            2000.0,
        )?;
        if self.substeps_torquer == 0 || self.substeps_measure == 0 {
            return Err(invalid(
                "simulation.substeps_torquer",
                "substeps must be >= 1",
            ));
        }
        check_positive("output.sample_interval_s", self.sample_interval_s)?;
        if let SpaceWeatherSpec::Constant { f107, f107a, ap } = self.space_weather {
            check_range("environment.f107", f107, 0.0, 1000.0)?;
            check_range("environment.f107a", f107a, 0.0, 1000.0)?;
            check_range("environment.ap", ap, 0.0, 400.0)?;
        }
        self.thruster.validate()?;
        Ok(())
    }
}

/// Inertia matrix from its six components (symmetric), validated by `MassProperties`.
pub fn inertia_from_components(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> Matrix3 {
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

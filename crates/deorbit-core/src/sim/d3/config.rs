//! Configuration of the D3 dart attitude simulation (SI; docs/models.md#d3-dart-attitude).

use crate::environment::magnetic::FieldModel;
use crate::error::{invalid, Result};
use crate::limits::check_at;
use crate::sim::config::{check_sample_count, InitialState};
use crate::sim::environment::{EnvironmentConfig, SpaceWeatherConfig};
use crate::spacecraft::dart::{Dart, DartConfig, N_BOOMS};
use crate::spacecraft::drag_device::D3_BOOM_LENGTH_M;
use serde::{Deserialize, Serialize};

/// One revolution per minute (rad/s).
pub const RPM_RAD_S: f64 = std::f64::consts::TAU / 60.0;

/// Per-axis dipole limit of the D3 torquers (A·m²). The paper gives their mass (101 g) and their
/// power (≤ 1 W during detumble), not the dipole: 0.2 A·m² per axis is our assumption (a common
/// CubeSat torque rod, the same as the P1 default).
pub const D3_TORQUER_MAX_DIPOLE_A_M2: f64 = 0.2;

/// Electrical power of one torquer at its full dipole (W): the paper's ≤ 1 W during detumble
/// shared by the three axes (our reading of its component budget).
pub const D3_TORQUER_FULL_POWER_W: f64 = 1.0 / 3.0;

/// The initial attitude and body rates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct D3Attitude {
    /// [q1 q2 q3 q4] (scalar last, GCRF → body); None: from `velocity_offset_rad`.
    pub quaternion: Option<[f64; 4]>,
    /// Without a quaternion: +z on the velocity, +y toward the zenith, then turned by this angle
    /// about body x (rad).
    pub velocity_offset_rad: f64,
    /// Body rates with respect to GCRF (rad/s, body axes).
    pub rate_rad_s: [f64; 3],
}

impl Default for D3Attitude {
    fn default() -> Self {
        D3Attitude {
            quaternion: None,
            velocity_offset_rad: 0.0,
            rate_rad_s: [0.0; 3],
        }
    }
}

/// A boom command of the plan: from `t_s` on, drive the booms toward `lengths_m`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoomCommand {
    pub t_s: f64,
    pub lengths_m: [f64; N_BOOMS],
}

/// The boom lengths over the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoomPlan {
    /// Lengths at t = 0 (m): booms +x, +y, −x, −y.
    pub initial_lengths_m: [f64; N_BOOMS],
    /// Deployment/retraction speed of every boom (m/s).
    pub speed_m_s: f64,
    /// Timed commands (in increasing time).
    pub schedule: Vec<BoomCommand>,
    /// The concept of operations: deploy to `deploy_lengths_m` once the rate is below the detumble
    /// threshold.
    pub deploy_after_detumble: bool,
    pub deploy_lengths_m: [f64; N_BOOMS],
}

impl Default for BoomPlan {
    fn default() -> Self {
        BoomPlan {
            initial_lengths_m: [0.0; N_BOOMS],
            speed_m_s: 0.01,
            schedule: Vec::new(),
            deploy_after_detumble: false,
            deploy_lengths_m: [D3_BOOM_LENGTH_M; N_BOOMS],
        }
    }
}

/// The B-dot detumble controller on the D3 torquers.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct D3Control {
    /// B-dot on at the start.
    pub bdot: bool,
    /// Gain k of m = −k ḃ (A·m² per T/s).
    pub bdot_gain: f64,
    /// Per-axis dipole limit (A·m²).
    pub max_dipole_A_m2: f64,
    /// Sample (and hold) period of the magnetometer and the dipole (s).
    pub period_s: f64,
    /// Torquers off from this time on (s); None: never.
    pub torquers_off_after_s: Option<f64>,
    /// The rate below which the dart counts as detumbled (rad/s): 1 RPM.
    pub detumble_rate_rad_s: f64,
    /// Power of one torquer at full dipole (W); the power goes as the square of the dipole.
    pub full_dipole_power_W: f64,
}

impl Default for D3Control {
    fn default() -> Self {
        D3Control {
            bdot: true,
            bdot_gain: 2.0e4,
            max_dipole_A_m2: D3_TORQUER_MAX_DIPOLE_A_M2,
            period_s: 1.0,
            torquers_off_after_s: None,
            detumble_rate_rad_s: RPM_RAD_S,
            full_dipole_power_W: D3_TORQUER_FULL_POWER_W,
        }
    }
}

/// Run length, step, output and which torques act.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct D3Simulation {
    pub duration_s: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
    pub sample_interval_s: f64,
    pub aero_torque: bool,
    pub gravity_gradient: bool,
}

impl Default for D3Simulation {
    fn default() -> Self {
        D3Simulation {
            duration_s: 10_800.0,
            substeps: 2,
            sample_interval_s: 10.0,
            aero_torque: true,
            gravity_gradient: true,
        }
    }
}

/// The whole configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct D3AttitudeConfig {
    pub orbit: InitialState,
    #[serde(default = "default_environment")]
    pub environment: EnvironmentConfig,
    #[serde(default)]
    pub dart: DartConfig,
    #[serde(default)]
    pub attitude: D3Attitude,
    #[serde(default)]
    pub booms: BoomPlan,
    #[serde(default)]
    pub control: D3Control,
    #[serde(default)]
    pub simulation: D3Simulation,
}

/// The defaults of every section of [`D3AttitudeConfig`] but the orbit (which has none): what
/// the bindings export for the scenario models.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct D3AttitudeDefaults {
    pub environment: EnvironmentConfig,
    pub dart: DartConfig,
    pub attitude: D3Attitude,
    pub booms: BoomPlan,
    pub control: D3Control,
    pub simulation: D3Simulation,
}

impl Default for D3AttitudeDefaults {
    fn default() -> Self {
        D3AttitudeDefaults {
            environment: default_environment(),
            dart: DartConfig::default(),
            attitude: D3Attitude::default(),
            booms: BoomPlan::default(),
            control: D3Control::default(),
            simulation: D3Simulation::default(),
        }
    }
}

/// NRLMSISE-00 with constant moderate indices (F10.7 = 150) and IGRF-14.
pub fn default_environment() -> EnvironmentConfig {
    EnvironmentConfig {
        space_weather: SpaceWeatherConfig::default(),
        magnetic_field: Some(FieldModel::Igrf14),
        ..Default::default()
    }
}

impl D3AttitudeConfig {
    pub fn new(orbit: InitialState) -> Self {
        let d = D3AttitudeDefaults::default();
        D3AttitudeConfig {
            orbit,
            environment: d.environment,
            dart: d.dart,
            attitude: d.attitude,
            booms: d.booms,
            control: d.control,
            simulation: d.simulation,
        }
    }

    /// Checks every section (errors name the field).
    pub fn validate(&self) -> Result<()> {
        self.orbit.validate()?;
        self.environment.space_weather.validate()?;
        if self.environment.magnetic_field.is_none() {
            return Err(invalid(
                "environment.magnetic_field",
                "the torquers need a geomagnetic field model",
            ));
        }
        let dart = Dart::new(self.dart.clone())?;
        let a = &self.attitude;
        if let Some(q) = a.quaternion {
            let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            check_at("attitude.quaternion", "d3.attitude.quaternion_norm", n)?;
        }
        check_at(
            "attitude.velocity_offset_rad",
            "d3.attitude.velocity_offset_rad",
            a.velocity_offset_rad,
        )?;
        for (i, w) in a.rate_rad_s.iter().enumerate() {
            check_at(
                &format!("attitude.rate_rad_s[{i}]"),
                "d3.attitude.rate_rad_s",
                *w,
            )?;
        }
        let b = &self.booms;
        let lengths = |field: &str, l: &[f64; N_BOOMS]| {
            dart.check_lengths(l).map_err(|e| match e {
                crate::DeorbitError::InvalidInput {
                    field: f,
                    message,
                    bound,
                } => crate::DeorbitError::InvalidInput {
                    field: f.replace("dart.boom_lengths_m", field),
                    message,
                    bound,
                },
                other => other,
            })
        };
        lengths("booms.initial_lengths_m", &b.initial_lengths_m)?;
        lengths("booms.deploy_lengths_m", &b.deploy_lengths_m)?;
        check_at("booms.speed_m_s", "d3.booms.speed_m_s", b.speed_m_s)?;
        let mut t_prev = f64::NEG_INFINITY;
        for (i, c) in b.schedule.iter().enumerate() {
            check_at(&format!("booms.schedule[{i}].t_s"), "d3.time_s", c.t_s)?;
            if c.t_s < t_prev {
                return Err(invalid(
                    format!("booms.schedule[{i}].t_s"),
                    format!(
                        "must not be before the previous command ({t_prev} s), got {}",
                        c.t_s
                    ),
                ));
            }
            t_prev = c.t_s;
            lengths(&format!("booms.schedule[{i}].lengths_m"), &c.lengths_m)?;
        }
        let c = &self.control;
        check_at("control.bdot_gain", "d3.control.bdot_gain", c.bdot_gain)?;
        for (field, v) in [
            ("control.max_dipole_A_m2", c.max_dipole_A_m2),
            ("control.period_s", c.period_s),
            ("control.detumble_rate_rad_s", c.detumble_rate_rad_s),
            ("control.full_dipole_power_W", c.full_dipole_power_W),
        ] {
            check_at(field, &format!("d3.{field}"), v)?;
        }
        if let Some(t) = c.torquers_off_after_s {
            check_at("control.torquers_off_after_s", "d3.time_s", t)?;
        }
        let s = &self.simulation;
        check_at(
            "simulation.duration_s",
            "d3.simulation.duration_s",
            s.duration_s,
        )?;
        check_at(
            "simulation.substeps",
            "d3.simulation.substeps",
            s.substeps as f64,
        )?;
        check_at(
            "simulation.sample_interval_s",
            "simulation.sample_interval_s",
            s.sample_interval_s,
        )?;
        check_sample_count(
            "simulation.sample_interval_s",
            s.duration_s,
            s.sample_interval_s,
        )?;
        Ok(())
    }
}

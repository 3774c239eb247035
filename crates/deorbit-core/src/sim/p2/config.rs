//! Validated, nested configuration of a P2 run (docs/models.md#p2-closed-loop): the orbit, the
//! target, the D3 device, the guidance and what it knows, the truth, tracking, navigation and the
//! simulation. Plain data (SI units), read by the bindings through serde.

use crate::constants::{DAY_S, HOUR_S};
use crate::error::{invalid, out_of_bound, quantity_of, Bound, Result};
use crate::gnc::ekf::{DensityErrorSettings, EkfSettings};
use crate::gnc::tracking::TrackingSettings;
use crate::limits::{check, check_at, limit};
use crate::sim::environment::{EnvironmentConfig, SpaceWeatherConfig};
use crate::sim::p2::guidance::{GuidanceSettings, Target};
use crate::spacecraft::drag_device::DragDeviceConfig;
use crate::time::Epoch;
use serde::{Deserialize, Serialize};

crate::tagged_enum! {
    /// What the onboard guidance knows of the space weather.
    pub enum Knowledge: "knowledge" {
        /// The same indices as the truth (the paper's case: the density error is the
        /// sinusoidal model error alone).
        #[default]
        Same = "same",
        /// The indices frozen at their last observed values when the guidance is generated or
        /// refreshed (a persistence forecast, what an operator could uplink).
        FrozenIndices = "frozen_indices",
    }
}

crate::tagged_enum! {
    /// The truth density's error against the model.
    pub enum DensityErrorKind: "density_error" {
        /// ρ_true = ρ_model.
        None = "none",
        /// ρ_true = ρ_model [1 + Σ A_k sin(2π t / P_k + φ_k)] (P2 Fig 9's periods).
        #[default]
        Sinusoids = "sinusoids",
    }
}

/// The initial orbit: circular, at a given altitude or at the altitude that gives a lifetime.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P2Orbit {
    #[serde(with = "crate::sim::config::epoch_iso")]
    pub epoch: Epoch,
    pub inclination_rad: f64,
    pub raan_rad: f64,
    pub arg_latitude_rad: f64,
    /// Start altitude above the equatorial radius; None: the altitude whose lifetime at the
    /// middle of the C_b range is `lifetime_s` under the guidance's model.
    pub altitude_m: Option<f64>,
    pub lifetime_s: f64,
}

impl Default for P2Orbit {
    fn default() -> Self {
        P2Orbit {
            epoch: Epoch::from_iso("2018-01-01T00:00:00Z").expect("valid"),
            inclination_rad: 51.6f64.to_radians(),
            raan_rad: 0.0,
            arg_latitude_rad: 0.0,
            altitude_m: None,
            lifetime_s: 16.0 * DAY_S,
        }
    }
}

/// The density error model of the truth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DensityError {
    pub kind: DensityErrorKind,
    pub amplitudes: Vec<f64>,
    pub periods_s: Vec<f64>,
    /// Phases (rad); None: drawn uniformly in [0, 2π) from the run's seed.
    pub phases_rad: Option<Vec<f64>>,
}

impl Default for DensityError {
    /// A = (0.15, 0.10, 0.05) at 26 d, 1 d and 5400 s.
    fn default() -> Self {
        DensityError {
            kind: DensityErrorKind::Sinusoids,
            amplitudes: vec![0.15, 0.10, 0.05],
            periods_s: vec![26.0 * DAY_S, DAY_S, 5400.0],
            phases_rad: None,
        }
    }
}

/// The truth: its environment and density error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P2Truth {
    pub environment: EnvironmentConfig,
    pub density_error: DensityError,
}

impl Default for P2Truth {
    fn default() -> Self {
        P2Truth {
            environment: p2_environment_default(),
            density_error: DensityError::default(),
        }
    }
}

/// J2 + NRLMSISE-00 on the shipped index table, splined in time (continuous density).
pub fn p2_environment_default() -> EnvironmentConfig {
    EnvironmentConfig {
        space_weather: SpaceWeatherConfig::Table {
            text: None,
            interpolation: crate::environment::space_weather::Interpolation::Cubic,
            ap_history: false,
        },
        ..Default::default()
    }
}

/// Absolute position tolerance per unit of relative tolerance (m): 1000 km, the scale of an
/// orbit's radius, so that the absolute test never binds harder than the relative one on the
/// position. The P2 defaults (rtol 1e-10, atol 1e-4 m) follow it; so do the looser
/// tolerances derived from them.
pub const ATOL_M_PER_RTOL: f64 = 1.0e6;

/// The absolute position tolerance that goes with `rtol` ([`ATOL_M_PER_RTOL`]).
pub fn position_atol_m(rtol: f64) -> f64 {
    rtol * ATOL_M_PER_RTOL
}

/// The guidance: its algorithm, what it knows and its integrator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P2Guidance {
    #[serde(flatten)]
    pub settings: GuidanceSettings,
    pub knowledge: Knowledge,
    pub rtol: f64,
    pub atol_m: f64,
}

impl Default for P2Guidance {
    fn default() -> Self {
        P2Guidance {
            settings: GuidanceSettings::default(),
            knowledge: Knowledge::Same,
            rtol: 1e-10,
            atol_m: position_atol_m(1e-10),
        }
    }
}

/// LQR tracking (eq 15).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P2Tracking {
    pub q_diag: [f64; 4],
    pub r: f64,
    pub recompute_interval_s: f64,
}

impl Default for P2Tracking {
    fn default() -> Self {
        let t = TrackingSettings::default();
        P2Tracking {
            q_diag: t.q_diag,
            r: t.r,
            recompute_interval_s: t.recompute_interval_s,
        }
    }
}

/// GPS and the navigation filter (eqs 16–19).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P2Navigation {
    /// GPS noise per axis (ECI), white.
    pub gps_sigma_pos_m: f64,
    pub gps_sigma_vel_m_s: f64,
    /// σ_a of the filter as a fraction of ρv²C_b.
    pub accel_noise_fraction: f64,
    pub lambda: f64,
    /// Estimate the fractional density error as a fifth state.
    pub density_state: bool,
    pub density_sigma0: f64,
    pub density_random_walk_per_sqrt_s: f64,
}

impl Default for P2Navigation {
    fn default() -> Self {
        P2Navigation {
            gps_sigma_pos_m: 10.0,
            gps_sigma_vel_m_s: 0.1,
            accel_noise_fraction: 1.0,
            lambda: 1.01,
            density_state: true,
            density_sigma0: 0.3,
            density_random_walk_per_sqrt_s: 2.0e-4,
        }
    }
}

impl P2Navigation {
    pub fn ekf_settings(&self) -> EkfSettings {
        EkfSettings {
            sigma_pos_m: self.gps_sigma_pos_m,
            sigma_vel_m_s: self.gps_sigma_vel_m_s,
            accel_noise_fraction: self.accel_noise_fraction,
            lambda: self.lambda,
            density_error: self.density_state.then_some(DensityErrorSettings {
                sigma0: self.density_sigma0,
                random_walk_per_sqrt_s: self.density_random_walk_per_sqrt_s,
            }),
        }
    }
}

/// Guidance refresh: once the tracker has been saturated for `saturation_s` (it cannot hold the
/// guidance), the navigation state is flown open loop on the rest of the profile; if that misses
/// the guidance's de-orbit point by more than the threshold, a new guidance is generated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P2Refresh {
    pub enabled: bool,
    pub threshold_m: f64,
    /// Least time between two checks.
    pub check_interval_s: f64,
    /// Continuous saturation of the command that prompts a check.
    pub saturation_s: f64,
    /// No refresh when less lifetime than this remains.
    pub min_lifetime_s: f64,
}

impl Default for P2Refresh {
    fn default() -> Self {
        P2Refresh {
            enabled: true,
            threshold_m: 100.0e3,
            check_interval_s: 6.0 * HOUR_S,
            saturation_s: 6.0 * HOUR_S,
            min_lifetime_s: 2.0 * DAY_S,
        }
    }
}

/// Loop timing and the end of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct P2Simulation {
    /// Control, GPS and filter period.
    pub control_step_s: f64,
    /// The run ends at this geodetic altitude (the tracking metrics are also taken at the
    /// guidance's de-orbit altitude on the way).
    pub final_altitude_m: f64,
    pub rtol: f64,
    pub atol_m: f64,
    pub seed: u64,
    /// Run the closed loop (false: guidance only).
    pub closed_loop: bool,
}

impl Default for P2Simulation {
    fn default() -> Self {
        P2Simulation {
            control_step_s: 60.0,
            final_altitude_m: 90.0e3,
            rtol: 1e-10,
            atol_m: position_atol_m(1e-10),
            seed: 1,
            closed_loop: true,
        }
    }
}

/// A whole P2 run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct P2Config {
    pub orbit: P2Orbit,
    pub target: Target,
    pub device: DragDeviceConfig,
    pub guidance: P2Guidance,
    pub truth: P2Truth,
    pub tracking: P2Tracking,
    pub navigation: P2Navigation,
    pub refresh: P2Refresh,
    pub simulation: P2Simulation,
}

impl Default for Target {
    fn default() -> Self {
        Target {
            lat_rad: 30f64.to_radians(),
            lon_rad: 45f64.to_radians(),
        }
    }
}

/// Where the EKF's settings come from in the P2 configuration (for its errors).
const EKF_FIELDS: [(&str, &str); 6] = [
    ("ekf.sigma_pos_m", "navigation.gps_sigma_pos_m"),
    ("ekf.sigma_vel_m_s", "navigation.gps_sigma_vel_m_s"),
    (
        "ekf.accel_noise_fraction",
        "navigation.accel_noise_fraction",
    ),
    ("ekf.lambda", "navigation.lambda"),
    ("ekf.density_error.sigma0", "navigation.density_sigma0"),
    (
        "ekf.density_error.random_walk_per_sqrt_s",
        "navigation.density_random_walk_per_sqrt_s",
    ),
];

impl P2Config {
    /// Checks every value (the error names the field); builds nothing.
    pub fn validate(&self) -> Result<()> {
        let o = &self.orbit;
        check_at(
            "orbit.inclination_rad",
            "p2.orbit.inclination_rad",
            o.inclination_rad,
        )?;
        for (k, v) in [
            ("orbit.raan_rad", o.raan_rad),
            ("orbit.arg_latitude_rad", o.arg_latitude_rad),
        ] {
            if !v.is_finite() {
                return Err(invalid(k, "must be finite"));
            }
        }
        if let Some(h) = o.altitude_m {
            check_at("orbit.altitude_m", "p2.orbit.altitude_m", h)?;
        }
        check_at("orbit.lifetime_s", "p2.orbit.lifetime_s", o.lifetime_s)?;
        let t = &self.target;
        let reach = o
            .inclination_rad
            .min(std::f64::consts::PI - o.inclination_rad);
        if !(t.lat_rad.is_finite() && t.lat_rad.abs() < reach) {
            let bound = Bound {
                value: t.lat_rad,
                lo: -reach,
                hi: reach,
                lo_open: true,
                hi_open: true,
                unit: "rad",
                quantity: quantity_of("rad"),
                limit: "",
            };
            return Err(out_of_bound(
                "target.lat_rad",
                format!(
                    "must be finite and below the inclination's reach ({reach:.3} rad); got {}",
                    t.lat_rad
                ),
                bound,
            ));
        }
        if !t.lon_rad.is_finite() {
            return Err(invalid("target.lon_rad", "must be finite"));
        }
        self.device
            .validate()
            .map_err(|e| e.renamed("drag_device.", "device."))?;
        self.guidance.settings.validate()?;
        check_at("guidance.rtol", "propagation.rtol", self.guidance.rtol)?;
        check_at(
            "guidance.atol_m",
            "propagation.atol_m",
            self.guidance.atol_m,
        )?;
        self.truth.environment.space_weather.validate()?;
        let d = &self.truth.density_error;
        if d.kind == DensityErrorKind::Sinusoids {
            if d.amplitudes.len() != d.periods_s.len() {
                return Err(invalid(
                    "truth.density_error",
                    "needs as many amplitudes as periods",
                ));
            }
            for a in &d.amplitudes {
                check("truth.density_error.amplitudes", *a)?;
            }
            if d.amplitudes.iter().sum::<f64>() >= 1.0 {
                return Err(invalid(
                    "truth.density_error.amplitudes",
                    "must sum to less than 1 (the density must stay positive)",
                ));
            }
            for p in &d.periods_s {
                check("truth.density_error.periods_s", *p)?;
            }
            if let Some(ph) = &d.phases_rad {
                if ph.len() != d.periods_s.len() || ph.iter().any(|x| !x.is_finite()) {
                    return Err(invalid(
                        "truth.density_error.phases_rad",
                        "needs one finite phase per period",
                    ));
                }
            }
        }
        self.tracking_settings().validate()?;
        self.navigation
            .ekf_settings()
            .validate()
            .map_err(|e| EKF_FIELDS.iter().fold(e, |e, (a, b)| e.renamed(a, b)))?;
        let s = &self.simulation;
        let final_key = "p2.simulation.final_altitude_m";
        check_at(
            "simulation.control_step_s",
            "p2.simulation.control_step_s",
            s.control_step_s,
        )?;
        check_at("simulation.final_altitude_m", final_key, s.final_altitude_m)?;
        let deorbit_m = self.guidance.settings.deorbit_altitude_m;
        if s.final_altitude_m > deorbit_m {
            let bound = Bound {
                value: s.final_altitude_m,
                lo: limit(final_key).lo,
                hi: deorbit_m,
                lo_open: false,
                hi_open: false,
                unit: "m",
                quantity: quantity_of("m"),
                limit: "",
            };
            return Err(out_of_bound(
                "simulation.final_altitude_m",
                format!(
                    "must not be above guidance.deorbit_altitude_m ({deorbit_m} m); got {} m",
                    s.final_altitude_m
                ),
                bound,
            ));
        }
        check_at("simulation.rtol", "propagation.rtol", s.rtol)?;
        check_at("simulation.atol_m", "propagation.atol_m", s.atol_m)?;
        let r = &self.refresh;
        check_at(
            "refresh.threshold_m",
            "p2.refresh.threshold_m",
            r.threshold_m,
        )?;
        let interval = "p2.refresh.check_interval_s";
        check_at("refresh.check_interval_s", interval, r.check_interval_s)?;
        check_at("refresh.saturation_s", interval, r.saturation_s)?;
        check_at(
            "refresh.min_lifetime_s",
            "guidance.min_lifetime_s",
            r.min_lifetime_s,
        )?;
        Ok(())
    }

    pub fn tracking_settings(&self) -> TrackingSettings {
        TrackingSettings {
            q_diag: self.tracking.q_diag,
            r: self.tracking.r,
            cb_min_m2_kg: self.device.cb_min(),
            cb_max_m2_kg: self.device.cb_max(),
            recompute_interval_s: self.tracking.recompute_interval_s,
        }
    }
}

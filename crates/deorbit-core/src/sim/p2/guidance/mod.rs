//! Onboard guidance generation of the drag re-entry targeting (Omar & Bevilacqua 2019, §3.1,
//! Fig 6): the shrinking-horizon loop around the analytic pieces of [`crate::gnc::guidance`],
//! propagating candidate C_b profiles with the guidance's own model (docs/models.md#guidance-generation).
//!
//! A profile is (C_b1 until the swap energy, C_b2 until the terminal energy, C_bterm until the
//! de-orbit altitude). Switches happen at energy levels, expressed as levels of the cumulative
//! drag work W_d (the total energy with the conservative gravity field is E0 + W_d), so a
//! profile's remainder is the same trajectory whichever epoch it is propagated from. Angles are
//! measured in one quasi-inertial frame for the whole guidance: the ITRF axes frozen at the
//! guidance epoch, in which the Earth turns by ω_E·t.

//! Split by responsibility: this file holds the settings, results and the generator's state;
//! [`propagation`] runs and replays profiles with the guidance's own model and measures their
//! miss, [`solve`] turns a miss into a new profile (and enforces the drag work), [`generate`] is
//! the shrinking-horizon loop and the profile's schedule.

mod generate;
mod propagation;
mod solve;

pub use generate::profile_schedule;

use crate::constants::{MU_EARTH_M3_S2, OMEGA_EARTH_RAD_S, R_EARTH_EQ_M};
use crate::dynamics::ballistic::BallisticSchedule;
use crate::dynamics::forces::pole_gcrf;
use crate::environment::gravity::Gravity;
use crate::error::{invalid, DeorbitError, Result};
use crate::frames::TerrestrialFrame;
use crate::gnc::guidance::phase::{closed_form_controls, predict, Amounts, OldTrajectory};
use crate::gnc::guidance::phase::{Controls, TrackSample};
use crate::gnc::guidance::targeting::{
    choose_candidate, geocentric_latitude, geodetic_ground_point, great_circle_distance_m,
    ground_point, joint_candidates, joint_solve, phase_candidates, relative_change,
    time_candidates, wrap_pi, CbBounds, Choice, GroundPoint, LongitudeRate, OldArrival,
};
use crate::limits::check;
use crate::sim::propagate::{PropagationRequest, Propagator, StopReason};
use crate::time::Epoch;
use crate::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

crate::tagged_enum! {
    /// How a solve turns the old trajectory's miss into a new profile.
    pub enum GuidanceMethod: "guidance.method" {
        /// The joint linear solve for the final argument of latitude and longitude, with the
        /// old longitude measured at the target argument of latitude (the default).
        #[default]
        Joint = "joint",
        /// The paper as printed: eq 9 for Δu_t, eq 10 for Δt_t, then eqs 6–8.
        Paper = "paper",
    }
}

/// The guidance's parameters (SI). Defaults: docs/models.md#guidance-generation.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceSettings {
    pub method: GuidanceMethod,
    pub longitude_rate: LongitudeRate,
    /// Re-solves at the same epoch before a step is committed (0 = the paper).
    pub inner_iterations: u32,
    /// Shrinking-horizon step t_g.
    pub step_s: f64,
    /// Stop when the propagated de-orbit point is this close to the target (ε).
    pub stop_error_m: f64,
    /// Stop when less lifetime than this remains (L_min).
    pub min_lifetime_s: f64,
    /// Terminal energy: that of a circular orbit of radius R_E + this (a_term).
    pub terminal_altitude_m: f64,
    /// C_b below the terminal energy; None = the middle of the device's range.
    pub terminal_cb_m2_kg: Option<f64>,
    /// The de-orbit event (geodetic altitude).
    pub deorbit_altitude_m: f64,
    /// Fraction of the C_b range kept free at each end for tracking.
    pub tracking_margin: f64,
    /// Relative density error δ the tracker must be able to absorb at either end of the range:
    /// planned C_b in [C_b,min (1 + δ), C_b,max (1 − δ)] as well (0 = none). Default 0.3, the
    /// largest error of the sinusoidal truth model (amplitudes 0.15 + 0.10 + 0.05).
    pub tracking_density_margin: f64,
    /// Largest change of the predicted lifetime one solve may make; None = no cap.
    pub max_lifetime_change_s: Option<f64>,
    /// Scale each committed step's C_b so that its drag work meets the phase-scaling target.
    pub drag_work_enforcement: bool,
    pub drag_work_rtol: f64,
    /// Upper bound on solves (safety; the horizon shrinks long before).
    pub max_solves: u32,
    /// Sampling of the recorded trajectories.
    pub record_step_s: f64,
    /// A profile that has not re-entered after this long is an error.
    pub max_horizon_s: f64,
    /// A band of the old trajectory shorter than this is merged (no swap right at the epoch).
    pub min_band_s: f64,
    /// Whole revolutions searched on either side of the nearest one: for the joint solve around
    /// each arrival's natural count (the arrivals span the lifetime cap, or `spread` Earth turns
    /// without one); for the paper's method, the whole Earth turns of eq 10 instead (with the
    /// revolution nearest the old one only).
    pub spread: u32,
}

impl Default for GuidanceSettings {
    fn default() -> Self {
        GuidanceSettings {
            method: GuidanceMethod::Joint,
            longitude_rate: LongitudeRate::EarthMinusNodal,
            inner_iterations: 3,
            step_s: crate::constants::DAY_S,
            stop_error_m: 25.0e3,
            min_lifetime_s: 2.0 * crate::constants::DAY_S,
            terminal_altitude_m: 150.0e3,
            terminal_cb_m2_kg: None,
            deorbit_altitude_m: 120.0e3,
            tracking_margin: 0.075,
            tracking_density_margin: 0.3,
            max_lifetime_change_s: Some(3.0 * crate::constants::DAY_S),
            drag_work_enforcement: false,
            drag_work_rtol: 1.0e-7,
            max_solves: 60,
            record_step_s: 30.0,
            max_horizon_s: 60.0 * crate::constants::DAY_S,
            min_band_s: 6.0 * crate::constants::HOUR_S,
            spread: 4,
        }
    }
}

impl GuidanceSettings {
    /// The paper's literal guidance: eqs 6–10, ω_E in eq 10, no inner re-solves, no cap, no
    /// density margin.
    pub fn paper() -> GuidanceSettings {
        GuidanceSettings {
            method: GuidanceMethod::Paper,
            longitude_rate: LongitudeRate::Earth,
            inner_iterations: 0,
            max_lifetime_change_s: None,
            tracking_density_margin: 0.0,
            ..Default::default()
        }
    }

    pub fn validate(&self) -> Result<()> {
        check("guidance.step_s", self.step_s)?;
        check("guidance.stop_error_m", self.stop_error_m)?;
        check("guidance.min_lifetime_s", self.min_lifetime_s)?;
        check("guidance.terminal_altitude_m", self.terminal_altitude_m)?;
        if let Some(c) = self.terminal_cb_m2_kg {
            check("guidance.terminal_cb_m2_kg", c)?;
        }
        check("guidance.deorbit_altitude_m", self.deorbit_altitude_m)?;
        if self.deorbit_altitude_m >= self.terminal_altitude_m {
            return Err(invalid(
                "guidance.deorbit_altitude_m",
                format!(
                    "must be below guidance.terminal_altitude_m ({} m); got {} m",
                    self.terminal_altitude_m, self.deorbit_altitude_m
                ),
            ));
        }
        check("guidance.tracking_margin", self.tracking_margin)?;
        check(
            "guidance.tracking_density_margin",
            self.tracking_density_margin,
        )?;
        if let Some(c) = self.max_lifetime_change_s {
            check("guidance.max_lifetime_change_s", c)?;
        }
        check("guidance.drag_work_rtol", self.drag_work_rtol)?;
        check("guidance.inner_iterations", self.inner_iterations as f64)?;
        check("guidance.max_solves", self.max_solves as f64)?;
        check("guidance.record_step_s", self.record_step_s)?;
        check("guidance.max_horizon_s", self.max_horizon_s)?;
        check("guidance.min_band_s", self.min_band_s)?;
        check("guidance.spread", self.spread as f64)?;
        Ok(())
    }
}

/// A target on the ground (geodetic latitude, longitude).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub lat_rad: f64,
    pub lon_rad: f64,
}

/// One piece of the piecewise-constant C_b profile (seconds from the guidance epoch).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CbSegment {
    pub start_s: f64,
    pub end_s: f64,
    pub cb_m2_kg: f64,
}

/// What happened at one step of the generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IterationLog {
    pub iteration: usize,
    /// The solve's epoch (s from the guidance epoch).
    pub epoch_offset_s: f64,
    /// "initial", "inner" (re-solve at the same epoch), "step" (after a committed t_g),
    /// "reshape" (a short band merged), "final" (the accepted trajectory).
    pub kind: String,
    /// Distance of this trajectory's de-orbit point from the target.
    pub error_m: f64,
    /// Where this trajectory was good enough to stop: the distance of the de-orbit point of the
    /// whole profile so far replayed as a time schedule (what is handed over), which decides.
    #[serde(default)]
    pub schedule_error_m: Option<f64>,
    pub cb1_m2_kg: f64,
    pub cb2_m2_kg: f64,
    /// De-orbit time of this trajectory (s from the guidance epoch).
    pub deorbit_s: f64,
    /// The phase-scaling prediction's error for the profile propagated here (None at the start).
    pub predicted_error_m: Option<f64>,
    /// The drag-work scale of the committed step (enforcement on).
    pub kappa: Option<f64>,
    /// (W_d − W_target)/(W_target − W_d,start) at the committed step's end (enforcement on).
    pub work_residual: Option<f64>,
}

/// The generated guidance.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GuidanceResult {
    pub profile: Vec<CbSegment>,
    /// De-orbit (the de-orbit altitude) of the profile replayed as a time schedule from the
    /// guidance epoch: what a spacecraft flying `profile` reaches in the guidance's model.
    pub reentry_s: f64,
    pub reentry_lat_rad: f64,
    pub reentry_lon_rad: f64,
    /// Distance of that de-orbit point from the target.
    pub error_m: f64,
    /// The same for the generator's own last trajectory (its swaps at energy levels, restarted
    /// at every committed step): it differs from the replay by integration noise.
    #[serde(default)]
    pub own_error_m: f64,
    /// The replay's error is below the stop error.
    pub converged: bool,
    pub iterations: Vec<IterationLog>,
    pub propagations: usize,
    pub terminal_cb_m2_kg: f64,
    /// The terminal energy as a drag-work level (J/kg, from the guidance epoch's state).
    pub terminal_drag_work_J_kg: f64,
}

/// A state on the guidance's timeline (s from the guidance epoch).
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
struct At {
    t_s: f64,
    r: Vector3,
    v: Vector3,
    w_J_kg: f64,
}

/// What one solve produced: the new profile, its controls, the predicted miss, how many
/// candidates the solve had and whether one of them was feasible.
struct Solved {
    profile: Profile,
    controls: Controls,
    predicted_error_m: f64,
    candidates: usize,
    feasible: bool,
}

/// A profile replayed as a time schedule: its de-orbit time, point and miss.
struct Replayed {
    reentry_s: f64,
    ground: GroundPoint,
    error_m: f64,
}

/// A profile with its switches as drag-work levels.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Profile {
    cb1: f64,
    cb2: f64,
    w_swap: f64,
}

/// One propagated profile from a state to the de-orbit altitude (or to a time limit).
#[derive(Clone, Debug, Default)]
struct Run {
    t: Vec<f64>,
    r: Vec<Vector3>,
    v: Vec<Vector3>,
    w: Vec<f64>,
    u: Vec<f64>,
    raan: Vec<f64>,
    incl: Vec<f64>,
    /// Profile pieces actually flown.
    segments: Vec<CbSegment>,
    t_swap: Option<f64>,
    t_term: Option<f64>,
    t_deorbit: Option<f64>,
    ground: Option<GroundPoint>,
}

impl Run {
    fn end(&self) -> At {
        let k = self.t.len() - 1;
        At {
            t_s: self.t[k],
            r: self.r[k],
            v: self.v[k],
            w_J_kg: self.w[k],
        }
    }

    /// Index of the first sample at or after t.
    fn index_at(&self, t: f64) -> usize {
        self.t
            .partition_point(|x| *x < t - 1e-9)
            .min(self.t.len() - 1)
    }

    /// Time at which the drag work falls to `w` (linear in the samples).
    fn time_at_work(&self, w: f64) -> f64 {
        let k = self
            .w
            .partition_point(|x| *x > w)
            .clamp(1, self.w.len() - 1);
        let (w0, w1) = (self.w[k - 1], self.w[k]);
        let f = if w1 != w0 { (w - w0) / (w1 - w0) } else { 0.0 };
        self.t[k - 1] + f.clamp(0.0, 1.0) * (self.t[k] - self.t[k - 1])
    }
}

/// Orbit angles (u, Ω, i) of a state whose components are in the frozen frame.
fn angles(r: &Vector3, v: &Vector3) -> (f64, f64, f64) {
    let h = r.cross(v);
    let raan = h.x.atan2(-h.y);
    let incl = h.x.hypot(h.y).atan2(h.z);
    let hn = h / h.norm();
    let node = Vector3::new(raan.cos(), raan.sin(), 0.0);
    let u = r.dot(&hn.cross(&node)).atan2(r.dot(&node));
    (u, raan, incl)
}

fn unwrap_near(x: f64, prev: f64) -> f64 {
    prev + wrap_pi(x - prev)
}

/// The generator: one propagator (the guidance's model) called many times.
pub struct GuidanceGenerator<'a> {
    prop: &'a mut Propagator,
    settings: GuidanceSettings,
    epoch: Epoch,
    target: Target,
    /// Target in the formula's terms: geocentric latitude at the de-orbit altitude.
    target_lat_gc: f64,
    bounds: CbBounds,
    cb_term: f64,
    cb_mid: f64,
    w_term: f64,
    frozen: Matrix3,
    frame: TerrestrialFrame,
    propagations: usize,
    lock_deorbit_s: Option<f64>,
    cancel: &'a mut dyn FnMut(f64) -> bool,
}

impl<'a> GuidanceGenerator<'a> {
    /// `cb_range` is the device's [C_b_min, C_b_max]; `progress(fraction)` returning false
    /// cancels.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        prop: &'a mut Propagator,
        settings: &GuidanceSettings,
        epoch: Epoch,
        r0: &Vector3,
        v0: &Vector3,
        target: Target,
        cb_range: (f64, f64),
        progress: &'a mut dyn FnMut(f64) -> bool,
    ) -> Result<GuidanceGenerator<'a>> {
        settings.validate()?;
        let bounds = CbBounds::new(cb_range.0, cb_range.1, settings.tracking_margin)?
            .with_density_margin(settings.tracking_density_margin)?;
        if !(target.lat_rad.is_finite() && target.lat_rad.abs() <= std::f64::consts::FRAC_PI_2) {
            return Err(invalid(
                "target.lat_rad",
                format!("must be in [-pi/2, pi/2]; got {}", target.lat_rad),
            ));
        }
        if !target.lon_rad.is_finite() {
            return Err(invalid("target.lon_rad", "must be finite"));
        }
        let cb_mid = 0.5 * (cb_range.0 + cb_range.1);
        let cb_term = settings.terminal_cb_m2_kg.unwrap_or(cb_mid);
        if !(cb_range.0..=cb_range.1).contains(&cb_term) {
            return Err(invalid(
                "guidance.terminal_cb_m2_kg",
                format!(
                    "must lie in the device's range [{}, {}] m2/kg; got {cb_term}",
                    cb_range.0, cb_range.1
                ),
            ));
        }
        let mut frame = prop.environment().frame();
        let frozen = frame.dcm_itrf_gcrf(&epoch);
        let gravity = Gravity::new(prop.settings().environment.gravity);
        let e0 = 0.5 * v0.norm_squared() + gravity.potential(r0, &pole_gcrf(&frozen));
        let a_term = R_EARTH_EQ_M + settings.terminal_altitude_m;
        let w_term = -MU_EARTH_M3_S2 / (2.0 * a_term) - e0;
        if w_term >= 0.0 {
            return Err(invalid(
                "guidance.terminal_altitude_m",
                "the start is already below the terminal energy",
            ));
        }
        let target_lat_gc = geocentric_latitude(target.lat_rad, settings.deorbit_altitude_m)?;
        Ok(GuidanceGenerator {
            prop,
            settings: settings.clone(),
            epoch,
            target,
            target_lat_gc,
            bounds,
            cb_term,
            cb_mid,
            w_term,
            frozen,
            frame,
            propagations: 0,
            lock_deorbit_s: None,
            cancel: progress,
        })
    }

    fn target_geodetic(&self) -> GroundPoint {
        GroundPoint {
            lat_rad: self.target.lat_rad,
            lon_rad: self.target.lon_rad,
        }
    }
}

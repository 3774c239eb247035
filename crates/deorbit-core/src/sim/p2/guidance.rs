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

    /// Propagates `profile` from `start` to the de-orbit altitude, or until `until_s`.
    fn run_profile(
        &mut self,
        start: At,
        profile: &Profile,
        kappa: f64,
        until_s: f64,
    ) -> Result<Run> {
        self.propagations += 1;
        let phases = [
            (profile.cb1 * kappa, Some(profile.w_swap)),
            (profile.cb2 * kappa, Some(self.w_term)),
            (self.cb_term * kappa, None),
        ];
        let mut run = Run::default();
        let mut at = start;
        let limit_s = (start.t_s + self.settings.max_horizon_s).min(until_s);
        let (mut prev_u, mut prev_raan) = (f64::NAN, f64::NAN);
        for (p, (cb, level)) in phases.iter().enumerate() {
            if let Some(lv) = level {
                if at.w_J_kg <= *lv {
                    continue;
                }
            }
            if at.t_s >= limit_s - 1e-9 {
                break;
            }
            let req = PropagationRequest {
                epoch: self.epoch.plus_seconds(at.t_s),
                r0_gcrf_m: at.r,
                v0_gcrf_m_s: at.v,
                drag_work0_J_kg: at.w_J_kg,
                duration_s: limit_s - at.t_s,
                ballistic: BallisticSchedule::Constant(*cb),
                stop_altitude_m: Some(self.settings.deorbit_altitude_m),
                stop_drag_work_J_kg: *level,
                // Sampled here from every step's interpolant (the step ends exactly, inside a
                // step every record_step_s), so the integrator needs no 7th-order dense output.
                output_step_s: None,
            };
            let every = self.settings.record_step_s;
            let mut samples: Vec<(f64, [f64; 7])> = vec![(
                0.0,
                [at.r.x, at.r.y, at.r.z, at.v.x, at.v.y, at.v.z, at.w_J_kg],
            )];
            let res = self.prop.run_with(&req, &mut |seg| {
                let mut t = (seg.t0 / every).floor() * every + every;
                while t < seg.t1 - 1e-6 {
                    let y = seg.eval(t);
                    samples.push((t, [y[0], y[1], y[2], y[3], y[4], y[5], y[6]]));
                    t += every;
                }
                let y = seg.eval(seg.t1);
                samples.push((seg.t1, [y[0], y[1], y[2], y[3], y[4], y[5], y[6]]));
                true
            })?;
            // The end exactly as the propagator reports it.
            let f = res.final_state;
            match samples.last_mut() {
                Some(last) if (last.0 - res.final_t_s).abs() < 1e-9 => *last = (res.final_t_s, f),
                _ => samples.push((res.final_t_s, f)),
            }
            let skip = usize::from(!run.t.is_empty());
            for (t_rel, y) in samples.iter().skip(skip) {
                let r = Vector3::new(y[0], y[1], y[2]);
                let v = Vector3::new(y[3], y[4], y[5]);
                let (u, raan, incl) = angles(&(self.frozen * r), &(self.frozen * v));
                let (u, raan) = if prev_u.is_nan() {
                    (u, raan)
                } else {
                    (unwrap_near(u, prev_u), unwrap_near(raan, prev_raan))
                };
                prev_u = u;
                prev_raan = raan;
                run.t.push(at.t_s + t_rel);
                run.r.push(r);
                run.v.push(v);
                run.w.push(y[6]);
                run.u.push(u);
                run.raan.push(raan);
                run.incl.push(incl);
            }
            let f = res.final_state;
            let t_end = at.t_s + res.final_t_s;
            run.segments.push(CbSegment {
                start_s: at.t_s,
                end_s: t_end,
                cb_m2_kg: *cb,
            });
            at = At {
                t_s: t_end,
                r: Vector3::new(f[0], f[1], f[2]),
                v: Vector3::new(f[3], f[4], f[5]),
                w_J_kg: f[6],
            };
            match res.stop {
                StopReason::DragWork if p == 0 => run.t_swap = Some(t_end),
                StopReason::DragWork => run.t_term = Some(t_end),
                StopReason::Altitude => {
                    run.t_deorbit = Some(t_end);
                    break;
                }
                StopReason::Callback => {
                    return Err(DeorbitError::Integration("cancelled".into()));
                }
                StopReason::Duration => break,
            }
        }
        if run.t.is_empty() {
            return Err(invalid("guidance", "nothing to propagate"));
        }
        if let Some(td) = run.t_deorbit {
            let e = self.epoch.plus_seconds(td);
            run.ground = Some(geodetic_ground_point(&mut self.frame, &e, &run.end().r));
        } else if until_s >= start.t_s + self.settings.max_horizon_s {
            return Err(invalid(
                "guidance",
                format!(
                    "the profile does not re-enter within guidance.max_horizon_s = {} days",
                    self.settings.max_horizon_s / crate::constants::DAY_S
                ),
            ));
        }
        Ok(run)
    }

    /// Flies `profile` as a time schedule from the guidance epoch's state to the de-orbit
    /// altitude (one propagation: what the spacecraft is given, in the guidance's model).
    fn replay_schedule(&mut self, start: &At, profile: Vec<CbSegment>) -> Result<Replayed> {
        self.propagations += 1;
        let res = self.prop.run(&PropagationRequest {
            epoch: self.epoch.plus_seconds(start.t_s),
            r0_gcrf_m: start.r,
            v0_gcrf_m_s: start.v,
            drag_work0_J_kg: start.w_J_kg,
            duration_s: self.settings.max_horizon_s,
            ballistic: profile_schedule(&profile)?,
            stop_altitude_m: Some(self.settings.deorbit_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })?;
        let Some(t_de) = res.reentry_time_s else {
            return Err(invalid(
                "guidance",
                format!(
                    "the profile replayed as a time schedule does not re-enter within \
                     guidance.max_horizon_s = {} days",
                    self.settings.max_horizon_s / crate::constants::DAY_S
                ),
            ));
        };
        let f = res.final_state;
        let e = self.epoch.plus_seconds(start.t_s + t_de);
        let ground = geodetic_ground_point(&mut self.frame, &e, &Vector3::new(f[0], f[1], f[2]));
        Ok(Replayed {
            reentry_s: start.t_s + t_de,
            error_m: great_circle_distance_m(&ground, &self.target_geodetic()),
            ground,
        })
    }

    fn error_of(&self, run: &Run) -> f64 {
        run.ground
            .map(|g| great_circle_distance_m(&g, &self.target_geodetic()))
            .unwrap_or(f64::INFINITY)
    }

    /// The old trajectory of the phase scaling from a run that starts at the solve's epoch.
    /// A swap already passed (or a constant profile) becomes a pseudo-swap at the middle of the
    /// remaining energy band; a swap leaving a band shorter than min_band_s gives None (the
    /// caller re-shapes the profile: a swap right at the epoch makes the solve singular).
    fn old_of(&self, run: &Run, profile: &Profile) -> Result<Option<OldTrajectory>> {
        self.old_of_at(run, profile, 0.5)
    }

    /// As [`Self::old_of`], a pseudo-swap put at `fraction` of the remaining energy band.
    fn old_of_at(
        &self,
        run: &Run,
        profile: &Profile,
        fraction: f64,
    ) -> Result<Option<OldTrajectory>> {
        let (Some(t_term), Some(t_de)) = (run.t_term, run.t_deorbit) else {
            return Err(invalid(
                "guidance",
                "the trajectory re-enters before the terminal energy (the C_b range is too high for the start)",
            ));
        };
        let t0 = run.t[0];
        let single = run.t_swap.is_none() || profile.cb1 == profile.cb2;
        let (swap, cb1, cb2) = if single {
            let cb = if run.t_swap.is_none() {
                profile.cb2
            } else {
                profile.cb1
            };
            let w = run.w[0] + fraction * (self.w_term - run.w[0]);
            (run.time_at_work(w), cb, cb)
        } else {
            let ts = run.t_swap.expect("a swap ahead");
            if ts - t0 < self.settings.min_band_s || t_term - ts < self.settings.min_band_s {
                return Ok(None);
            }
            (ts, profile.cb1, profile.cb2)
        };
        let k_term = run.index_at(t_term);
        let mut track: Vec<TrackSample> = (0..=k_term)
            .map(|k| TrackSample {
                t_s: run.t[k] - t0,
                u_rad: run.u[k],
                raan_rad: run.raan[k],
                energy_J_kg: run.w[k],
            })
            .collect();
        track.dedup_by(|cur, prev| cur.t_s <= prev.t_s);
        let kd = run.t.len() - 1;
        let phase4 = Amounts {
            dt_s: t_de - run.t[k_term],
            du_rad: run.u[kd] - run.u[k_term],
            draan_rad: run.raan[kd] - run.raan[k_term],
        };
        Ok(Some(OldTrajectory::new(
            cb1,
            cb2,
            swap - t0,
            track,
            phase4,
        )?))
    }

    /// Ground point (geocentric latitude) of a predicted final (Δt, Δu, ΔΩ) from the solve at
    /// run.t[0], with the formula's bias on the old trajectory added.
    fn predicted_point(&self, run: &Run, bias: (f64, f64), total: &Amounts) -> GroundPoint {
        let kd = run.t.len() - 1;
        let g = ground_point(
            run.u[0] + total.du_rad,
            run.raan[0] + total.draan_rad,
            run.incl[kd],
            OMEGA_EARTH_RAD_S * (run.t[0] + total.dt_s),
        );
        GroundPoint {
            lat_rad: g.lat_rad + bias.0,
            lon_rad: wrap_pi(g.lon_rad + bias.1),
        }
    }

    /// The target with a geocentric latitude (at the de-orbit altitude).
    fn target_gc(&self) -> GroundPoint {
        GroundPoint {
            lat_rad: self.target_lat_gc,
            lon_rad: self.target.lon_rad,
        }
    }

    /// The actual de-orbit point (geocentric latitude) minus the formula's, on the old
    /// trajectory: what the spherical, frozen-frame formula misses (a few metres to kilometres).
    fn formula_bias(&self, run: &Run) -> Result<(f64, f64)> {
        let kd = run.t.len() - 1;
        let f = ground_point(
            run.u[kd],
            run.raan[kd],
            run.incl[kd],
            OMEGA_EARTH_RAD_S * run.t[kd],
        );
        let a = run.ground.expect("de-orbited");
        let lat_gc = geocentric_latitude(a.lat_rad, self.settings.deorbit_altitude_m)?;
        Ok((lat_gc - f.lat_rad, wrap_pi(a.lon_rad - f.lon_rad)))
    }

    /// One solve: the new profile from the old trajectory (run from the solve's epoch), the
    /// new swap at the old swap's energy, or (joint solve, `split_s`) at the old trajectory's
    /// energy at that old time. Returns the profile, its controls, the predicted error, the
    /// number of candidates and whether one of them was feasible.
    fn solve(&mut self, run: &Run, old: &OldTrajectory, split_s: Option<f64>) -> Result<Solved> {
        let bands = match (split_s, self.settings.method) {
            (Some(t), GuidanceMethod::Joint) => old.two_bands_split_at(t),
            _ => old.two_bands(),
        };
        let phase4 = old.phase4();
        let kd = run.t.len() - 1;
        let i_f = run.incl[kd];
        let t0 = run.t[0];
        let bias = self.formula_bias(run)?;
        let old_total = old.total();
        // The target in the formula's terms: the bias it has on this trajectory removed.
        let lat_f = self.target_lat_gc - bias.0;
        let lon_f = self.target.lon_rad - bias.1;
        let spread = self.settings.spread;
        let mut candidates: Vec<Controls> = Vec::new();
        match self.settings.method {
            GuidanceMethod::Joint => {
                let arrival = OldArrival {
                    u0_rad: run.u[0],
                    raan0_rad: run.raan[0],
                    theta0_rad: OMEGA_EARTH_RAD_S * t0,
                    omega_earth_rad_s: OMEGA_EARTH_RAD_S,
                    inclination_rad: i_f,
                    total: old_total,
                };
                // Arrivals as far as the lifetime cap lets a solve move (without a cap, as far
                // as `spread` Earth turns), and one more turn for the shape's own reach.
                let window = self
                    .settings
                    .max_lifetime_change_s
                    .unwrap_or(spread as f64 * crate::constants::DAY_S)
                    + crate::constants::DAY_S;
                for jt in joint_candidates(&arrival, lat_f, lon_f, window, spread)? {
                    if let Ok(sol) = joint_solve(&bands, &phase4, &jt) {
                        candidates.push(sol.controls);
                    }
                }
            }
            GuidanceMethod::Paper => {
                let pcs = phase_candidates(lat_f, i_f, run.u[0], old_total.du_rad, 0)?;
                let g_old = run.ground.expect("de-orbited");
                let rate = self
                    .settings
                    .longitude_rate
                    .rate_rad_s(OMEGA_EARTH_RAD_S, old_total.draan_rad / old_total.dt_s);
                for pc in pcs {
                    let tcs = time_candidates(
                        old_total.dt_s,
                        g_old.lon_rad,
                        self.target.lon_rad,
                        rate,
                        spread,
                    );
                    for (_, dt_t) in tcs {
                        if let Ok(c) = closed_form_controls(
                            &bands,
                            dt_t - phase4.dt_s,
                            pc.du_total_rad - phase4.du_rad,
                        ) {
                            candidates.push(c);
                        }
                    }
                }
            }
        }
        // Filter: lifetime cap and (after the first choice) the locked de-orbit epoch.
        let mut preds = Vec::with_capacity(candidates.len());
        for c in &candidates {
            preds.push(predict(old, c).ok());
        }
        let cap = self.settings.max_lifetime_change_s;
        let within_cap = |k: usize| -> bool {
            match (&preds[k], cap) {
                (Some(p), Some(cap)) => (p.total.dt_s - old_total.dt_s).abs() <= cap,
                (Some(_), None) => true,
                (None, _) => false,
            }
        };
        let (cb10, cb20) = (old.cb1_m2_kg(), old.cb2_m2_kg());
        let feasible: Vec<usize> = (0..candidates.len())
            .filter(|&k| within_cap(k) && self.bounds.feasible(&candidates[k]))
            .collect();
        let pick: Option<usize> = match (self.settings.method, self.lock_deorbit_s) {
            (GuidanceMethod::Joint, Some(lock)) => feasible.iter().copied().min_by(|&a, &b| {
                let da = (t0 + preds[a].as_ref().unwrap().total.dt_s - lock).abs();
                let db = (t0 + preds[b].as_ref().unwrap().total.dt_s - lock).abs();
                da.total_cmp(&db)
            }),
            (GuidanceMethod::Joint, None) => feasible.iter().copied().min_by(|&a, &b| {
                relative_change(&candidates[a], cb10, cb20).total_cmp(&relative_change(
                    &candidates[b],
                    cb10,
                    cb20,
                ))
            }),
            // The paper: the first feasible in the order of smallest Δu, then smallest |k|.
            (GuidanceMethod::Paper, _) => feasible.first().copied(),
        };
        let damped = if pick.is_none() && self.settings.method == GuidanceMethod::Joint {
            self.damped_step(&candidates, &within_cap, cb10, cb20)
        } else {
            None
        };
        let controls = match (pick, damped) {
            (Some(k), _) => candidates[k],
            (None, Some(c)) => c,
            (None, None) => {
                let capped: Vec<Controls> = (0..candidates.len())
                    .filter(|&k| within_cap(k) || cap.is_none())
                    .map(|k| candidates[k])
                    .collect();
                let pool = if capped.is_empty() {
                    &candidates
                } else {
                    &capped
                };
                let target = self.target_gc();
                let choice = choose_candidate(pool, cb10, cb20, &self.bounds, |c| {
                    let p = predict(old, c)?;
                    let g = self.predicted_point(run, bias, &p.total);
                    Ok(great_circle_distance_m(&g, &target))
                });
                match choice {
                    Ok(Choice::Clipped { controls, .. }) => controls,
                    Ok(Choice::Feasible { index, .. }) => pool[index],
                    // Nothing usable at all: stay with the old profile, clipped.
                    Err(_) => self.bounds.clip(&Controls {
                        cb1_m2_kg: cb10,
                        cb2_m2_kg: cb20,
                        swap_s: old.swap_s(),
                    }),
                }
            }
        };
        let p = predict(old, &controls)?;
        if self.lock_deorbit_s.is_none() && pick.is_some() {
            self.lock_deorbit_s = Some(t0 + p.total.dt_s);
        }
        let g = self.predicted_point(run, bias, &p.total);
        let predicted_error = great_circle_distance_m(&g, &self.target_gc());
        Ok(Solved {
            profile: Profile {
                cb1: controls.cb1_m2_kg,
                cb2: controls.cb2_m2_kg,
                w_swap: p.swap_energy_J_kg,
            },
            controls,
            predicted_error_m: predicted_error,
            candidates: candidates.len(),
            feasible: pick.is_some(),
        })
    }

    /// No candidate is feasible (joint solve): a damped step instead of a clipped one. Take the
    /// candidate with the smallest relative change and go along its direction in ln C_b as far as
    /// the planning bounds allow (clipping each C_b separately turns the step and, after an
    /// overshoot, can repeat the same clipped profile forever). The swap keeps its energy.
    fn damped_step(
        &self,
        candidates: &[Controls],
        within_cap: &dyn Fn(usize) -> bool,
        cb10: f64,
        cb20: f64,
    ) -> Option<Controls> {
        let (lo, hi) = self.bounds.planning();
        let usable = |c: &Controls| {
            c.cb1_m2_kg.is_finite()
                && c.cb2_m2_kg.is_finite()
                && c.cb1_m2_kg > 0.0
                && c.cb2_m2_kg > 0.0
        };
        let k = (0..candidates.len())
            .filter(|&k| usable(&candidates[k]) && within_cap(k))
            .min_by(|&a, &b| {
                relative_change(&candidates[a], cb10, cb20).total_cmp(&relative_change(
                    &candidates[b],
                    cb10,
                    cb20,
                ))
            })?;
        let c = candidates[k];
        // Largest α in (0, 1] keeping exp(ln c0 + α (ln c − ln c0)) inside [lo, hi] for both.
        let (c10, c20) = (cb10.clamp(lo, hi), cb20.clamp(lo, hi));
        let mut alpha: f64 = 1.0;
        for (from, to) in [(c10, c.cb1_m2_kg), (c20, c.cb2_m2_kg)] {
            let d = (to / from).ln();
            if to > hi {
                alpha = alpha.min((hi / from).ln() / d);
            } else if to < lo {
                alpha = alpha.min((lo / from).ln() / d);
            }
        }
        let alpha = alpha.clamp(0.0, 1.0);
        let cb1 = (c10.ln() + alpha * (c.cb1_m2_kg / c10).ln())
            .exp()
            .clamp(lo, hi);
        let cb2 = (c20.ln() + alpha * (c.cb2_m2_kg / c20).ln())
            .exp()
            .clamp(lo, hi);
        Some(Controls {
            cb1_m2_kg: cb1,
            cb2_m2_kg: cb2,
            swap_s: c.swap_s * c.cb1_m2_kg / cb1,
        })
    }

    /// Drag-work enforcement over [t0, t_end] (eqs 11–12): the scale κ on the profile's C_b
    /// such that the drag work at t_end meets the phase-scaling target W_old(t_eq), t_eq being
    /// the old time with the same energy (mapped band by band); secant iterations on κ. A step
    /// that reaches the terminal energy is not enforced (κ = 1).
    fn enforce(
        &mut self,
        start: At,
        profile: &Profile,
        controls: &Controls,
        old: &OldTrajectory,
        t_end: f64,
    ) -> Result<(Run, f64, f64)> {
        let tau = t_end - start.t_s;
        let p = predict(old, controls)?;
        let (mut new_acc, mut old_acc) = (0.0, 0.0);
        let mut t_eq = None;
        for b in &p.bands {
            if new_acc + b.new.dt_s >= tau {
                t_eq = Some(old_acc + (tau - new_acc) * b.cb_new_m2_kg / b.cb_old_m2_kg);
                break;
            }
            new_acc += b.new.dt_s;
            old_acc += b.old.dt_s;
        }
        let Some(t_eq) = t_eq else {
            return Ok((self.run_profile(start, profile, 1.0, t_end)?, 1.0, 0.0));
        };
        let w_target = old.at(t_eq).energy_J_kg;
        let scale = (w_target - start.w_J_kg).abs();
        let tol = self.settings.drag_work_rtol * scale;
        let mut k0 = 1.0;
        let mut r0 = self.run_profile(start, profile, k0, t_end)?;
        let mut f0 = r0.end().w_J_kg - w_target;
        if f0.abs() <= tol {
            return Ok((r0, k0, f0 / scale));
        }
        // W_d over the step is proportional to κ to first order.
        let dw = r0.end().w_J_kg - start.w_J_kg;
        let mut k1 = k0 * (1.0 - f0 / dw);
        for _ in 0..8 {
            if !(k1.is_finite() && k1 > 0.0) {
                break;
            }
            let r1 = self.run_profile(start, profile, k1, t_end)?;
            let f1 = r1.end().w_J_kg - w_target;
            if f1.abs() <= tol || r1.t_deorbit.is_some() {
                return Ok((r1, k1, f1 / scale));
            }
            let k2 = k1 - f1 * (k1 - k0) / (f1 - f0);
            (k0, f0, r0) = (k1, f1, r1);
            k1 = k2;
        }
        if f0.abs() > tol {
            return Err(DeorbitError::Integration(format!(
                "drag-work enforcement did not converge (residual {:.3e} of the step's work)",
                f0 / dw
            )));
        }
        Ok((r0, k0, f0 / scale))
    }

    /// Runs the generation from (epoch, r0, v0).
    pub fn generate(&mut self, r0: &Vector3, v0: &Vector3) -> Result<GuidanceResult> {
        let s = self.settings.clone();
        let start = At {
            t_s: 0.0,
            r: *r0,
            v: *v0,
            w_J_kg: 0.0,
        };
        // Initial guess: mid-range C_b, a pseudo-swap at the middle of the energy band.
        let mut profile = Profile {
            cb1: self.cb_mid,
            cb2: self.cb_mid,
            w_swap: 0.5 * self.w_term,
        };
        let mut run = self.run_profile(start, &profile, 1.0, f64::INFINITY)?;
        let mut committed: Vec<CbSegment> = Vec::new();
        let mut logs: Vec<IterationLog> = Vec::new();
        let mut kind = "initial";
        let mut predicted: Option<f64> = None;
        let mut kappa: Option<f64> = None;
        let mut residual: Option<f64> = None;
        let mut inner = 0u32;
        let mut converged = false;
        let mut replayed: Option<Replayed> = None;
        for solve_no in 0..=s.max_solves {
            let error = self.error_of(&run);
            let t0 = run.t[0];
            let t_de = run.t_deorbit.expect("a full run re-enters");
            logs.push(IterationLog {
                iteration: logs.len(),
                epoch_offset_s: t0,
                kind: kind.to_string(),
                error_m: error,
                schedule_error_m: None,
                cb1_m2_kg: profile.cb1,
                cb2_m2_kg: profile.cb2,
                deorbit_s: t_de,
                predicted_error_m: predicted,
                kappa,
                work_residual: residual,
            });
            if !(self.cancel)((t0 / t_de).clamp(0.0, 1.0)) {
                return Err(DeorbitError::Integration("cancelled".into()));
            }
            // Good enough on its own trajectory: judge the profile as it will be handed over
            // (the committed steps and this trajectory as one time schedule). Near the stop
            // error the two can fall on either side of it; if the replay misses, solve again.
            replayed = None;
            if error < s.stop_error_m {
                let mut flown = committed.clone();
                flown.extend(run.segments.iter().copied());
                let rp = self.replay_schedule(&start, merge_segments(flown))?;
                if let Some(last) = logs.last_mut() {
                    last.schedule_error_m = Some(rp.error_m);
                }
                replayed = Some(rp);
            }
            converged = replayed
                .as_ref()
                .is_some_and(|rp| rp.error_m < s.stop_error_m);
            if converged || t_de - t0 < s.min_lifetime_s || solve_no == s.max_solves {
                break;
            }
            let old = match self.old_of(&run, &profile)? {
                Some(o) => o,
                None => {
                    // A band too short to solve on: fly the current band's C_b to the terminal
                    // energy and solve again from there.
                    let here = run.t_swap.map_or(profile.cb2, |ts| {
                        if ts - t0 < s.min_band_s {
                            profile.cb2
                        } else {
                            profile.cb1
                        }
                    });
                    profile = Profile {
                        cb1: here,
                        cb2: here,
                        w_swap: 0.5 * (run.w[0] + self.w_term),
                    };
                    let at = At {
                        t_s: t0,
                        r: run.r[0],
                        v: run.v[0],
                        w_J_kg: run.w[0],
                    };
                    run = self.run_profile(at, &profile, 1.0, f64::INFINITY)?;
                    kind = "reshape";
                    predicted = None;
                    kappa = None;
                    residual = None;
                    continue;
                }
            };
            let mut old = old;
            let mut solved = self.solve(&run, &old, None)?;
            let (found, feasible) = (solved.candidates, solved.feasible);
            // With the swap pinned at the old swap's energy the reachable longitudes for a given
            // revolution count form a thin wedge (the two bands' Δλ/Δu ratios differ by a few per
            // cent); a pseudo-swap can sit anywhere, so try other places before giving up.
            // (With candidates that are all infeasible, only a feasible alternative is taken.)
            let single = old.cb1_m2_kg() == old.cb2_m2_kg();
            if single && (found == 0 || (!feasible && s.method == GuidanceMethod::Joint)) {
                for fraction in [0.8, 0.2, 0.95, 0.05] {
                    let Some(alt) = self.old_of_at(&run, &profile, fraction)? else {
                        continue;
                    };
                    let sol = self.solve(&run, &alt, None)?;
                    if (found == 0 && sol.candidates > 0) || sol.feasible {
                        solved = sol;
                        old = alt;
                        break;
                    }
                }
            } else if !feasible && !single && s.method == GuidanceMethod::Joint {
                // The same wedge with a real swap: nothing feasible with the swap at its energy.
                // Let the swap move (the paper's profile has three parameters): split the old
                // trajectory at other energies of the band and solve there.
                // (An old trajectory always reaches the terminal energy: `old_of` checked it.)
                let t_term = run.t_term.unwrap_or(f64::NEG_INFINITY);
                for fraction in [0.8, 0.2, 0.95, 0.05, 0.65, 0.35] {
                    let w = run.w[0] + fraction * (self.w_term - run.w[0]);
                    let t_split = run.time_at_work(w);
                    if t_split - t0 < s.min_band_s || t_term - t_split < s.min_band_s {
                        continue;
                    }
                    let sol = self.solve(&run, &old, Some(t_split - t0))?;
                    if sol.feasible {
                        solved = sol;
                        break;
                    }
                }
            }
            predicted = Some(solved.predicted_error_m);
            let at = At {
                t_s: t0,
                r: run.r[0],
                v: run.v[0],
                w_J_kg: run.w[0],
            };
            profile = solved.profile;
            if inner < s.inner_iterations {
                inner += 1;
                run = self.run_profile(at, &profile, 1.0, f64::INFINITY)?;
                kind = "inner";
                kappa = None;
                residual = None;
                continue;
            }
            inner = 0;
            // Commit t_g of the new profile, then propagate the rest: the new old trajectory.
            let t_g = (t0 + s.step_s).min(t_de);
            let (seg, k) = if s.drag_work_enforcement {
                let (r, k, res) = self.enforce(at, &profile, &solved.controls, &old, t_g)?;
                residual = Some(res);
                (r, Some(k))
            } else {
                (self.run_profile(at, &profile, 1.0, t_g)?, None)
            };
            kappa = k;
            if seg.t_deorbit.is_some() {
                run = seg;
                replayed = None;
                break;
            }
            committed.extend(seg.segments.iter().copied());
            let rest = self.run_profile(seg.end(), &profile, 1.0, f64::INFINITY)?;
            run = rest;
            kind = "step";
        }
        committed.extend(run.segments.iter().copied());
        let mut profile_out = merge_segments(committed);
        let own_error = self.error_of(&run);
        let rp = match replayed {
            Some(rp) => rp,
            None => {
                let rp = self.replay_schedule(&start, profile_out.clone())?;
                if let Some(last) = logs.last_mut() {
                    last.schedule_error_m = Some(rp.error_m);
                }
                converged = rp.error_m < s.stop_error_m;
                rp
            }
        };
        if let Some(last) = logs.last_mut() {
            last.kind = "final".into();
        }
        // The terminal C_b is held to the replay's de-orbit.
        if let Some(last) = profile_out.last_mut() {
            last.end_s = rp.reentry_s;
        }
        Ok(GuidanceResult {
            profile: profile_out,
            reentry_s: rp.reentry_s,
            reentry_lat_rad: rp.ground.lat_rad,
            reentry_lon_rad: rp.ground.lon_rad,
            error_m: rp.error_m,
            own_error_m: own_error,
            converged,
            iterations: logs,
            propagations: self.propagations,
            terminal_cb_m2_kg: self.cb_term,
            terminal_drag_work_J_kg: self.w_term,
        })
    }
}

/// Adjacent segments with the same C_b merged; zero-length ones dropped.
fn merge_segments(segs: Vec<CbSegment>) -> Vec<CbSegment> {
    let mut out: Vec<CbSegment> = Vec::new();
    for s in segs {
        if s.end_s <= s.start_s {
            continue;
        }
        match out.last_mut() {
            Some(last) if last.cb_m2_kg == s.cb_m2_kg && (last.end_s - s.start_s).abs() < 1e-6 => {
                last.end_s = s.end_s;
            }
            _ => out.push(s),
        }
    }
    out
}

/// The profile as a time schedule (switch times and values) from the guidance epoch.
pub fn profile_schedule(profile: &[CbSegment]) -> Result<BallisticSchedule> {
    if profile.is_empty() {
        return Err(invalid("guidance.profile", "is empty"));
    }
    let times: Vec<f64> = profile.iter().skip(1).map(|s| s.start_s).collect();
    let values: Vec<f64> = profile.iter().map(|s| s.cb_m2_kg).collect();
    BallisticSchedule::piecewise(times, values)
}

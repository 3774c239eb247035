//! The P2 closed loop (docs/models.md#p2-closed-loop): guidance generation, then the truth
//! spacecraft flown on the sampled-data loop with GPS → EKF → LQR → D3 deployer, guidance
//! refresh, down to the final altitude.

use crate::constants::{DAY_S, MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::dynamics::ballistic::BallisticSchedule;
use crate::dynamics::forces::{
    geodetic_altitude_at_m, BallisticSource, DragForce, ForceInput, ForceModel, GravityForce,
    Wrench,
};
use crate::dynamics::orbit::{OrbitDynamics, OrbitState, ORBIT_STATE_DIM};
use crate::environment::space_weather::Interpolation;
use crate::error::{invalid, DeorbitError, Result};
use crate::frames::geodetic::geodetic_from_itrf;
use crate::frames::{KeplerElements, TerrestrialFrame};
use crate::gnc::guidance::targeting::{
    geodetic_ground_point, great_circle_distance_m, GroundPoint,
};
use crate::gnc::relative::GuidanceFrame;
use crate::integrate::{integrate, AdaptiveOptions, Direction, Event};
use crate::sim::environment::{EnvironmentConfig, SpaceWeatherConfig};
use crate::sim::p2::config::{position_atol_m, DensityErrorKind, Knowledge, P2Config};
use crate::sim::p2::guidance::{
    profile_schedule, CbSegment, GuidanceGenerator, GuidanceResult, GuidanceSettings,
};
use crate::sim::p2::track::{replay, GuidanceTrack};
use crate::sim::p2::tracker::Tracker;
use crate::sim::propagate::{PropagationRequest, Propagator, PropagatorSettings};
use crate::sim::sampled::{
    run_sampled_loop, Controller, Phase, Plant, Recorder, StepEnd, Timeline,
};
use crate::spacecraft::drag_device::DragDevice;
use crate::spacecraft::Rng;
use crate::time::Epoch;
use crate::Vector3;
use nalgebra::Vector4;
use serde::Serialize;
use std::f64::consts::TAU;
use std::sync::Arc;
use std::time::Instant;

/// ρ_true/ρ_model − 1 = Σ A_k sin(2π t/P_k + φ_k) (t from the run's start).
#[derive(Clone, Debug, PartialEq)]
pub struct SinusoidalDensityError {
    pub amplitudes: Vec<f64>,
    pub periods_s: Vec<f64>,
    pub phases_rad: Vec<f64>,
}

impl SinusoidalDensityError {
    pub fn none() -> Self {
        SinusoidalDensityError {
            amplitudes: vec![],
            periods_s: vec![],
            phases_rad: vec![],
        }
    }

    pub fn error(&self, t_s: f64) -> f64 {
        self.amplitudes
            .iter()
            .zip(&self.periods_s)
            .zip(&self.phases_rad)
            .map(|((a, p), ph)| a * (TAU * t_s / p + ph).sin())
            .sum()
    }
}

/// Drag with the truth's density error: drag is linear in ρ, so the wrench scales.
#[derive(Clone, Debug)]
pub struct PerturbedDrag {
    pub drag: DragForce,
    pub error: SinusoidalDensityError,
}

impl ForceModel for PerturbedDrag {
    fn name(&self) -> &'static str {
        "drag"
    }

    fn evaluate(&self, x: &ForceInput) -> Wrench {
        let mut w = self.drag.evaluate(x);
        let f = 1.0 + self.error.error(x.t_s);
        w.accel_gcrf_m_s2 *= f;
        w.drag_power_W_kg *= f;
        w.density_kg_m3 *= f;
        w
    }
}

/// The space weather an operator could uplink at `epoch`: the previous day's F10.7, the mean of
/// the 81 previous days' values (a trailing mean: the centred one needs the future) and the last
/// complete day's Ap, held constant (continuous time).
pub fn frozen_indices(truth: &SpaceWeatherConfig, epoch: &Epoch) -> Result<SpaceWeatherConfig> {
    let table = match truth {
        SpaceWeatherConfig::Table { text, .. } => SpaceWeatherConfig::Table {
            text: text.clone(),
            interpolation: Interpolation::Step,
            ap_history: false,
        },
        SpaceWeatherConfig::Constant {
            f107, f107a, ap, ..
        } => {
            return Ok(SpaceWeatherConfig::Constant {
                f107: *f107,
                f107a: *f107a,
                ap: *ap,
                continuous_time: true,
            })
        }
    };
    let sw = table.build()?;
    let now = sw.at(epoch);
    let mean81 = (0..81)
        .map(|k| sw.at(&epoch.plus_seconds(-(k as f64) * DAY_S)).f107)
        .sum::<f64>()
        / 81.0;
    let ap = sw.at(&epoch.plus_seconds(-DAY_S)).ap_daily;
    Ok(SpaceWeatherConfig::Constant {
        f107: now.f107,
        f107a: mean81,
        ap,
        continuous_time: true,
    })
}

/// The environment of the guidance at `epoch` (what it knows then).
pub fn guidance_environment(cfg: &P2Config, epoch: &Epoch) -> Result<EnvironmentConfig> {
    let mut env = cfg.truth.environment.clone();
    env.magnetic_field = None;
    env.onboard_field = None;
    env.space_weather = match cfg.guidance.knowledge {
        Knowledge::Same => match &env.space_weather {
            SpaceWeatherConfig::Constant {
                f107, f107a, ap, ..
            } => SpaceWeatherConfig::Constant {
                f107: *f107,
                f107a: *f107a,
                ap: *ap,
                continuous_time: true,
            },
            other => other.clone(),
        },
        Knowledge::FrozenIndices => frozen_indices(&env.space_weather, epoch)?,
    };
    Ok(env)
}

pub(crate) fn guidance_propagator(cfg: &P2Config, epoch: &Epoch) -> Result<Propagator> {
    let settings = PropagatorSettings {
        environment: guidance_environment(cfg, epoch)?,
        method: Default::default(),
        rtol: cfg.guidance.rtol,
        atol_m: cfg.guidance.atol_m,
    };
    let end = epoch.plus_seconds(cfg.guidance.settings.max_horizon_s + DAY_S);
    Propagator::new(&settings, epoch, &end)
}

/// Circular orbit state (GCRF elements) at an altitude above the equatorial radius.
pub fn circular_state(cfg: &P2Config, altitude_m: f64) -> Result<(Vector3, Vector3)> {
    KeplerElements {
        a_m: R_EARTH_EQ_M + altitude_m,
        e: 0.0,
        i_rad: cfg.orbit.inclination_rad,
        raan_rad: cfg.orbit.raan_rad,
        argp_rad: 0.0,
        ta_rad: cfg.orbit.arg_latitude_rad,
    }
    .to_state(MU_EARTH_M3_S2)
}

/// Relative tolerance of the lifetime propagations that choose the start altitude. The
/// altitude is wanted to 0.1 % of lifetime (≈ 20 min of a 16-day life); the integration error
/// of a lifetime at this tolerance is some seconds (a test compares it with the guidance's
/// 1e-10), and the propagations take about half as many steps.
pub const START_ALTITUDE_RTOL: f64 = 1e-8;

/// Trial propagations of the start-altitude search at most: the two first guesses and 20 secant steps.
const START_ALTITUDE_MAX_TRIALS: u32 = 22;

/// The start altitude whose lifetime to the de-orbit altitude at the middle of the C_b range
/// is `cfg.orbit.lifetime_s` under the guidance's model (secant on ln lifetime, to 0.1 %).
pub fn start_altitude_m(cfg: &P2Config) -> Result<f64> {
    start_altitude_m_with(cfg, &mut |_| true)
}

/// [`start_altitude_m`], asking `progress(fraction)` before each trial propagation whether to go on: a
/// `false` ends the search with an error (the bindings' Ctrl-C, so that a mission's start can be interrupted).
pub fn start_altitude_m_with(cfg: &P2Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<f64> {
    if let Some(h) = cfg.orbit.altitude_m {
        return Ok(h);
    }
    let epoch = cfg.orbit.epoch;
    let mut loose = cfg.clone();
    loose.guidance.rtol = cfg.guidance.rtol.max(START_ALTITUDE_RTOL);
    loose.guidance.atol_m = cfg
        .guidance
        .atol_m
        .max(position_atol_m(START_ALTITUDE_RTOL));
    let mut prop = guidance_propagator(&loose, &epoch)?;
    let prop = &mut prop;
    let cb = 0.5 * (cfg.device.cb_min() + cfg.device.cb_max());
    let target = cfg.orbit.lifetime_s;
    let horizon = (4.0 * target).min(cfg.guidance.settings.max_horizon_s);
    let mut trials = 0_u32;
    let mut life = |h: f64| -> Result<f64> {
        if !progress(f64::from(trials) / f64::from(START_ALTITUDE_MAX_TRIALS)) {
            return Err(DeorbitError::Integration("cancelled".into()));
        }
        trials += 1;
        let (r, v) = circular_state(cfg, h)?;
        let res = prop.run(&PropagationRequest {
            epoch: cfg.orbit.epoch,
            r0_gcrf_m: r,
            v0_gcrf_m_s: v,
            drag_work0_J_kg: 0.0,
            duration_s: horizon,
            ballistic: BallisticSchedule::Constant(cb),
            stop_altitude_m: Some(cfg.guidance.settings.deorbit_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })?;
        Ok(res.reentry_time_s.unwrap_or(horizon * 1.5))
    };
    // Short lifetimes first (cheap propagations); the secant walks up.
    let (mut h0, mut h1) = (300.0e3, 330.0e3);
    let (mut l0, mut l1) = (life(h0)?.ln(), life(h1)?.ln());
    let goal = target.ln();
    for _ in 0..START_ALTITUDE_MAX_TRIALS - 2 {
        if (l1 - goal).abs() < 1e-3 {
            return Ok(h1);
        }
        let slope = (l1 - l0) / (h1 - h0);
        let h2 = if slope.is_finite() && slope > 0.0 {
            (h1 + (goal - l1) / slope).clamp(150.0e3, 1000.0e3)
        } else {
            // Both lifetimes past the horizon (a lifetime of a day or less: both start points
            // are too high) or both too short: walk towards the goal instead.
            let walk = if l1 > goal { -30.0e3 } else { 30.0e3 };
            (h1 + walk).clamp(150.0e3, 1000.0e3)
        };
        if h2 == h1 {
            break;
        }
        (h0, l0) = (h1, l1);
        h1 = h2;
        l1 = life(h1)?.ln();
    }
    if (l1 - goal).abs() < 1e-2 {
        return Ok(h1);
    }
    Err(invalid(
        "p2.orbit.lifetime_s",
        format!(
            "no start altitude gives a lifetime of {:.2} days at mid C_b",
            target / DAY_S
        ),
    ))
}

/// Falling crossing of a geodetic altitude.
struct AltitudeCrossing<'a> {
    alt_m: f64,
    epoch0: Epoch,
    frame: &'a mut TerrestrialFrame,
    terminal: bool,
}

impl Event<ORBIT_STATE_DIM> for AltitudeCrossing<'_> {
    fn value(&mut self, t: f64, y: &OrbitState) -> f64 {
        let e = self.epoch0.plus_seconds(t);
        geodetic_altitude_at_m(self.frame, &e, &Vector3::new(y[0], y[1], y[2])) - self.alt_m
    }
    fn direction(&self) -> Direction {
        Direction::Falling
    }
    fn terminal(&self) -> bool {
        self.terminal
    }
}

/// The truth spacecraft: orbit dynamics with the commanded C_b and the density error.
pub(crate) struct TruthPlant {
    pub(crate) dynamics: OrbitDynamics<(GravityForce, PerturbedDrag)>,
    pub(crate) frame: TerrestrialFrame,
    pub(crate) rtol: f64,
    pub(crate) atol: f64,
    pub(crate) eval_alt_m: f64,
    pub(crate) final_alt_m: f64,
    /// (t, state) where the de-orbit altitude was crossed.
    pub(crate) crossing: Option<(f64, OrbitState)>,
    /// The integrator's step proposal at the end of the previous control interval: each
    /// interval restarts the integration (the commanded C_b may change there) but not from the
    /// starting-step heuristic, which would cost several short steps every interval.
    pub(crate) h_next: Option<f64>,
}

impl TruthPlant {
    /// The truth plant of a configuration from `epoch0` in `env`, with the density error `error`
    /// on the drag the boom commands.
    pub(crate) fn new(
        cfg: &P2Config,
        env: &Arc<crate::sim::environment::Environment>,
        epoch0: Epoch,
        error: SinusoidalDensityError,
    ) -> TruthPlant {
        let forces = (
            GravityForce::default(),
            PerturbedDrag {
                drag: DragForce::new(BallisticSource::Commanded),
                error,
            },
        );
        TruthPlant {
            dynamics: OrbitDynamics::new(epoch0, env.clone(), forces),
            frame: env.frame(),
            rtol: cfg.simulation.rtol,
            atol: cfg.simulation.atol_m,
            eval_alt_m: cfg.guidance.settings.deorbit_altitude_m,
            final_alt_m: cfg.simulation.final_altitude_m,
            crossing: None,
            h_next: None,
        }
    }
}

impl Plant for TruthPlant {
    type State = OrbitState;
    type Input = f64;

    fn step(&mut self, t: f64, y: &OrbitState, h: f64, cb: &f64) -> Result<StepEnd<OrbitState>> {
        self.dynamics.actuation.cb_m2_kg = *cb;
        let epoch0 = self.dynamics.epoch0;
        let low = Vector3::new(y[0], y[1], y[2]).norm() < R_EARTH_EQ_M + self.eval_alt_m + 60.0e3;
        let opts = AdaptiveOptions {
            rtol: self.rtol,
            atol: self.atol,
            dense_output: false,
            h_init: self.h_next,
            ..Default::default()
        };
        let mut ev_eval = AltitudeCrossing {
            alt_m: self.eval_alt_m,
            epoch0,
            frame: &mut self.frame.clone(),
            terminal: false,
        };
        let mut frame2 = self.frame.clone();
        let mut ev_final = AltitudeCrossing {
            alt_m: self.final_alt_m,
            epoch0,
            frame: &mut frame2,
            terminal: true,
        };
        let mut events: Vec<&mut dyn Event<ORBIT_STATE_DIM>> = if low {
            vec![&mut ev_eval, &mut ev_final]
        } else {
            vec![]
        };
        let out = integrate(
            &mut self.dynamics,
            t,
            *y,
            t + h,
            &opts,
            &mut events,
            &mut |_| true,
        )?;
        self.h_next = (out.h_next > 0.0).then_some(out.h_next);
        for hit in &out.events {
            if hit.index == 0 && self.crossing.is_none() {
                self.crossing = Some((hit.t, hit.y));
            }
        }
        Ok(match out.terminated_by {
            Some(_) => StepEnd::Stop {
                t_s: out.t,
                y: out.y,
            },
            None => StepEnd::Continue(out.y),
        })
    }
}

/// One control decision.
#[derive(Clone, Debug, Default)]
struct Command {
    cb_guid: f64,
    cb_cmd: f64,
    /// Time mean of the actual C_b over the coming step (the plant's input).
    cb_mean: f64,
    boom_length_m: f64,
    motor_on: bool,
    est: Vector4<f64>,
    density_est: f64,
    saturated: bool,
}

/// How long the closed loop goes on past the re-entry of the guidance in force (a spacecraft
/// that is late still reaches its final altitude; one that never comes down ends here).
const AFTER_REENTRY_S: f64 = 10.0 * DAY_S;

/// The flight software: GPS, EKF, LQR, the deployer, and the guidance refresh.
struct FlightSoftware<'a> {
    cfg: &'a P2Config,
    track: GuidanceTrack,
    tracks_done: Vec<GuidanceTrack>,
    /// The EKF + LQR along the current track.
    tracker: Tracker,
    device: DragDevice,
    rng: Rng,
    /// The mean C_b the device gave over the last control step (the EKF's known input).
    applied_cb: f64,
    next_check_s: f64,
    saturated_since: Option<f64>,
    refreshes: usize,
    checks: usize,
    guidance_compute_s: f64,
    motor_on_s: f64,
    /// The run went past the guidance's end (the terminal C_b was held).
    past_guidance: bool,
    progress_scale: f64,
}

impl FlightSoftware<'_> {
    fn measurement(&mut self, y: &OrbitState) -> (Vector3, Vector3) {
        let c = &self.cfg.navigation;
        let r = Vector3::new(y[0], y[1], y[2])
            + Vector3::from_fn(|_, _| self.rng.normal(0.0, c.gps_sigma_pos_m));
        let v = Vector3::new(y[3], y[4], y[5])
            + Vector3::from_fn(|_, _| self.rng.normal(0.0, c.gps_sigma_vel_m_s));
        (r, v)
    }

    /// Whether the navigation state, flown open loop on the rest of the profile, misses the
    /// guidance's de-orbit point by more than the threshold; if so a new guidance replaces it.
    fn maybe_refresh(&mut self, t: f64, r_nav: &Vector3, v_nav: &Vector3) -> Result<()> {
        let cfg = self.cfg;
        let g = &self.track.result;
        let remaining = self.track.reentry().0 - t;
        if remaining < cfg.refresh.min_lifetime_s {
            self.next_check_s = f64::INFINITY;
            return Ok(());
        }
        self.checks += 1;
        let epoch = cfg.orbit.epoch.plus_seconds(t);
        let started = Instant::now();
        let mut prop = guidance_propagator(cfg, &epoch)?;
        let shifted: Vec<CbSegment> = g
            .profile
            .iter()
            .filter(|s| s.end_s > t - self.track.t0_s)
            .map(|s| CbSegment {
                start_s: (s.start_s - (t - self.track.t0_s)).max(0.0),
                end_s: s.end_s - (t - self.track.t0_s),
                cb_m2_kg: s.cb_m2_kg,
            })
            .collect();
        let res = prop.run(&PropagationRequest {
            epoch,
            r0_gcrf_m: *r_nav,
            v0_gcrf_m_s: *v_nav,
            drag_work0_J_kg: 0.0,
            duration_s: remaining + 10.0 * DAY_S,
            ballistic: profile_schedule(&shifted)?,
            stop_altitude_m: Some(cfg.guidance.settings.deorbit_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })?;
        let miss = match res.reentry_time_s {
            Some(td) => {
                let f = res.final_state;
                let mut frame = prop.environment().frame();
                let r = Vector3::new(f[0], f[1], f[2]);
                great_circle_distance_m(
                    &geodetic_ground_point(&mut frame, &epoch.plus_seconds(td), &r),
                    &GroundPoint {
                        lat_rad: g.reentry_lat_rad,
                        lon_rad: g.reentry_lon_rad,
                    },
                )
            }
            None => f64::INFINITY,
        };
        self.next_check_s = t + cfg.refresh.check_interval_s;
        if miss <= cfg.refresh.threshold_m {
            self.guidance_compute_s += started.elapsed().as_secs_f64();
            return Ok(());
        }
        let result = generate(cfg, &mut prop, &epoch, r_nav, v_nav, &mut |_| true)?;
        let track = replay(
            &mut prop,
            &cfg.orbit.epoch,
            t,
            r_nav,
            v_nav,
            result,
            cfg.simulation.control_step_s,
            cfg.simulation.final_altitude_m,
        )?;
        self.guidance_compute_s += started.elapsed().as_secs_f64();
        let old = std::mem::replace(&mut self.track, track);
        self.tracks_done.push(old);
        self.refreshes += 1;
        self.saturated_since = None;
        // The estimate is now relative to the new guidance, which starts at the navigation state;
        // the covariance and the density-error estimate carry over.
        self.tracker = Tracker::new(cfg, Some(&self.tracker))?;
        Ok(())
    }
}

impl Controller<TruthPlant> for FlightSoftware<'_> {
    type Command = Command;

    fn sample(&mut self, t: f64, y: &OrbitState, _plant: &TruthPlant) -> Result<Command> {
        let h = self.cfg.simulation.control_step_s;
        let (r_m, v_m) = self.measurement(y);
        let Some(k) = self.track.index(t) else {
            // Past the guidance's end: hold the terminal C_b.
            self.past_guidance = true;
            let cb = self.track.result.terminal_cb_m2_kg;
            self.device.command_cb(cb);
            let st = self.device.step(h);
            self.motor_on_s += st.motor_on_s;
            return Ok(Command {
                cb_guid: cb,
                cb_cmd: cb,
                cb_mean: st.mean_cb_m2_kg,
                boom_length_m: self.device.length_m(),
                motor_on: st.motor_on_s > 0.0,
                ..Default::default()
            });
        };
        let tc = self
            .tracker
            .command_on(&self.track, t, &r_m, &v_m, self.applied_cb)?;
        let (cb_guid, cb_cmd, saturated) =
            (tc.cb_guidance_m2_kg, tc.cb_command_m2_kg, tc.saturated);
        let x = Vector4::from(tc.estimate);
        let eps = tc.density_error_est;
        self.device.command_cb(cb_cmd);
        let st = self.device.step(h);
        self.motor_on_s += st.motor_on_s;
        self.applied_cb = st.mean_cb_m2_kg;
        self.saturated_since = if saturated {
            self.saturated_since.or(Some(t))
        } else {
            None
        };
        let lost = self
            .saturated_since
            .is_some_and(|s0| t - s0 >= self.cfg.refresh.saturation_s);
        if self.cfg.refresh.enabled && lost && t >= self.next_check_s {
            let frame = GuidanceFrame::new(&self.track.r[k], &self.track.v[k])?;
            let rel = frame.relative(&r_m, &v_m);
            let (r_nav, v_nav) = frame.absolute(
                &crate::gnc::relative::RelativeState::from_in_plane(&x, rel.dr_m.z, rel.dv_m_s.z),
            );
            self.maybe_refresh(t, &r_nav, &v_nav)?;
        }
        Ok(Command {
            cb_guid,
            cb_cmd,
            cb_mean: st.mean_cb_m2_kg,
            boom_length_m: self.device.length_m(),
            motor_on: st.motor_on_s > 0.0,
            est: x,
            density_est: eps,
            saturated,
        })
    }

    fn input(&self, command: &Command, _phase: usize) -> f64 {
        command.cb_mean
    }

    /// `AFTER_REENTRY_S` after the re-entry of the guidance tracked now: a refresh that moves
    /// the re-entry later moves the end with it.
    fn end_s(&self) -> Option<f64> {
        Some(self.track.reentry().0 + AFTER_REENTRY_S)
    }
}

/// The recorded closed-loop series (one row per control step).
#[allow(non_snake_case)]
#[derive(Clone, Debug, Default, Serialize)]
pub struct P2Series {
    pub t_s: Vec<f64>,
    pub r_gcrf_m: Vec<[f64; 3]>,
    pub v_gcrf_m_s: Vec<[f64; 3]>,
    pub altitude_m: Vec<f64>,
    pub lat_deg: Vec<f64>,
    pub lon_deg: Vec<f64>,
    pub guidance_lat_deg: Vec<f64>,
    pub guidance_lon_deg: Vec<f64>,
    pub guidance_altitude_m: Vec<f64>,
    /// True position and velocity relative to the guidance (LVLH_P2).
    pub dr_m: Vec<[f64; 3]>,
    pub dv_m_s: Vec<[f64; 3]>,
    pub est: Vec<[f64; 4]>,
    pub density_error: Vec<f64>,
    pub density_error_est: Vec<f64>,
    pub cb_guidance_m2_kg: Vec<f64>,
    pub cb_command_m2_kg: Vec<f64>,
    pub cb_actual_m2_kg: Vec<f64>,
    pub boom_length_m: Vec<f64>,
    pub motor_on: Vec<bool>,
    pub saturated: Vec<bool>,
}

struct P2Recorder {
    series: P2Series,
    frame: TerrestrialFrame,
    epoch: Epoch,
    error: SinusoidalDensityError,
}

impl P2Recorder {
    fn geodetic(&mut self, t: f64, r: &Vector3) -> (f64, f64, f64) {
        let g = geodetic_from_itrf(&(self.frame.dcm_itrf_gcrf(&self.epoch.plus_seconds(t)) * r));
        (g.lat_rad.to_degrees(), g.lon_rad.to_degrees(), g.alt_m)
    }
}

impl P2Recorder {
    fn record(&mut self, t: f64, y: &OrbitState, c: &Command, fsw: &FlightSoftware) {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let (lat, lon, alt) = self.geodetic(t, &r);
        let s = &mut self.series;
        s.t_s.push(t);
        s.r_gcrf_m.push(r.into());
        s.v_gcrf_m_s.push(v.into());
        s.altitude_m.push(alt);
        s.lat_deg.push(lat);
        s.lon_deg.push(lon);
        let guid = fsw.track.state_at(t);
        let (glat, glon, galt, dr, dv) = match guid {
            Some((rg, vg)) => {
                let rel = GuidanceFrame::new(&rg, &vg)
                    .map(|f| f.relative(&r, &v))
                    .ok();
                let (a, b, c) = self.geodetic(t, &rg);
                match rel {
                    Some(rel) => (a, b, c, rel.dr_m.into(), rel.dv_m_s.into()),
                    None => (a, b, c, [f64::NAN; 3], [f64::NAN; 3]),
                }
            }
            None => (f64::NAN, f64::NAN, f64::NAN, [f64::NAN; 3], [f64::NAN; 3]),
        };
        let s = &mut self.series;
        s.guidance_lat_deg.push(glat);
        s.guidance_lon_deg.push(glon);
        s.guidance_altitude_m.push(galt);
        s.dr_m.push(dr);
        s.dv_m_s.push(dv);
        s.est.push([c.est[0], c.est[1], c.est[2], c.est[3]]);
        s.density_error.push(self.error.error(t));
        s.density_error_est.push(c.density_est);
        s.cb_guidance_m2_kg.push(c.cb_guid);
        s.cb_command_m2_kg.push(c.cb_cmd);
        s.cb_actual_m2_kg.push(c.cb_mean);
        s.boom_length_m.push(c.boom_length_m);
        s.motor_on.push(c.motor_on);
        s.saturated.push(c.saturated);
    }
}

/// Wraps the flight software so the recorder sees each sample's own command.
struct Recording<'a, 'b> {
    fsw: FlightSoftware<'a>,
    rec: &'b mut P2Recorder,
}

impl Controller<TruthPlant> for Recording<'_, '_> {
    type Command = Command;
    fn sample(&mut self, t: f64, y: &OrbitState, plant: &TruthPlant) -> Result<Command> {
        let c = self.fsw.sample(t, y, plant)?;
        self.rec.record(t, y, &c, &self.fsw);
        Ok(c)
    }
    fn input(&self, command: &Command, phase: usize) -> f64 {
        self.fsw.input(command, phase)
    }
    fn end_s(&self) -> Option<f64> {
        self.fsw.end_s()
    }
}

struct NoRecorder;
impl<'a, 'b> Recorder<TruthPlant, Recording<'a, 'b>> for NoRecorder {
    fn at_sample(&mut self, _t: f64, _y: &OrbitState, _c: &Command, _plant: &TruthPlant) {}
}

/// Summary of a P2 run (SI; None where it did not happen).
#[derive(Clone, Debug, Default, Serialize)]
pub struct P2Summary {
    pub start_altitude_m: f64,
    pub deorbited: bool,
    pub target_lat_rad: f64,
    pub target_lon_rad: f64,
    /// The first guidance's de-orbit point (of its replay, the tracked reference; the
    /// generator's own prediction without closed loop) and its distance from the target.
    pub guidance_error_m: f64,
    /// The generator's own prediction's distance from the target.
    pub guidance_internal_error_m: f64,
    pub guidance_converged: bool,
    pub guidance_reentry_s: f64,
    pub guidance_reentry_lat_rad: f64,
    pub guidance_reentry_lon_rad: f64,
    /// The guidance in force at the end (after refreshes).
    pub final_guidance_error_m: f64,
    pub final_guidance_reentry_s: f64,
    pub final_guidance_reentry_lat_rad: f64,
    pub final_guidance_reentry_lon_rad: f64,
    pub guidance_propagations: usize,
    pub guidance_compute_s: f64,
    pub refresh_compute_s: f64,
    pub refreshes: usize,
    pub refresh_checks: usize,
    /// The spacecraft at the de-orbit altitude.
    pub reentry_s: Option<f64>,
    pub reentry_lat_rad: Option<f64>,
    pub reentry_lon_rad: Option<f64>,
    pub reentry_miss_target_m: Option<f64>,
    pub reentry_miss_guidance_m: Option<f64>,
    pub tracking_error_m_at_deorbit_altitude: Option<f64>,
    /// Distance between the points where the spacecraft and the tracked guidance cross the
    /// final altitude (each at its own crossing time).
    pub tracking_error_m_at_final_altitude: Option<f64>,
    /// Distance to the guidance at the instant the spacecraft crosses the final altitude.
    pub position_error_m_at_final_altitude_same_time: Option<f64>,
    /// Ground distance from the spacecraft's crossing of the final altitude to the target (the
    /// mission's success criterion is scored there).
    pub final_altitude_miss_target_m: Option<f64>,
    /// The largest distance from the guidance over the whole run, the uncontrolled fall below
    /// the de-orbit altitude included.
    pub max_position_error_m: f64,
    /// The largest distance from the guidance while the loop tracks it: samples up to the
    /// spacecraft's de-orbit-altitude crossing (the whole run when it has none).
    pub max_position_error_m_tracked: f64,
    /// The deployer's on-time over the flight time (`motor_on` in the series marks the samples
    /// whose following step had any boom motion, a different count).
    pub motor_on_fraction: f64,
    pub motor_on_s: f64,
    pub end_s: f64,
    pub cycles: u64,
    /// The spacecraft outlived the guidance trajectory (then held the terminal C_b).
    pub past_guidance: bool,
}

/// Everything a P2 run produces.
#[derive(Clone, Debug, Serialize)]
pub struct P2Output {
    pub guidance: GuidanceResult,
    /// Every guidance flown: (start offset s, result).
    pub guidances: Vec<(f64, GuidanceResult)>,
    /// The C_b profile actually planned over the run (refreshes spliced in), from the run start.
    pub cb_profile: Vec<CbSegment>,
    pub series: Option<P2Series>,
    pub summary: P2Summary,
}

pub(crate) fn generate(
    cfg: &P2Config,
    prop: &mut Propagator,
    epoch: &Epoch,
    r: &Vector3,
    v: &Vector3,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<GuidanceResult> {
    let settings: &GuidanceSettings = &cfg.guidance.settings;
    let mut g = GuidanceGenerator::new(
        prop,
        settings,
        *epoch,
        r,
        v,
        cfg.target,
        (cfg.device.cb_min(), cfg.device.cb_max()),
        progress,
    )?;
    g.generate(r, v)
}

/// The initial truth density error of a run.
pub(crate) fn density_error(cfg: &P2Config) -> SinusoidalDensityError {
    let d = &cfg.truth.density_error;
    if d.kind == DensityErrorKind::None {
        return SinusoidalDensityError::none();
    }
    let phases = d.phases_rad.clone().unwrap_or_else(|| {
        let mut rng = Rng::derive(cfg.simulation.seed, 0xD3);
        d.periods_s
            .iter()
            .map(|_| rng.uniform_range(0.0, TAU))
            .collect()
    });
    SinusoidalDensityError {
        amplitudes: d.amplitudes.clone(),
        periods_s: d.periods_s.clone(),
        phases_rad: phases,
    }
}

/// Runs a P2 scenario: guidance, then (if configured) the closed loop. `progress(fraction)`
/// returning false cancels.
pub fn run_p2(cfg: &P2Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<P2Output> {
    cfg.validate()?;
    let epoch = cfg.orbit.epoch;
    let mut prop = guidance_propagator(cfg, &epoch)?;
    let h0 = start_altitude_m(cfg)?;
    let (r0, v0) = circular_state(cfg, h0)?;
    let started = Instant::now();
    let closed = cfg.simulation.closed_loop;
    let g_share = if closed { 0.25 } else { 1.0 };
    let guidance = generate(cfg, &mut prop, &epoch, &r0, &v0, &mut |f| {
        progress(f * g_share)
    })?;
    let guidance_compute_s = started.elapsed().as_secs_f64();
    let target = GroundPoint {
        lat_rad: cfg.target.lat_rad,
        lon_rad: cfg.target.lon_rad,
    };
    let mut summary = P2Summary {
        start_altitude_m: h0,
        target_lat_rad: cfg.target.lat_rad,
        target_lon_rad: cfg.target.lon_rad,
        guidance_error_m: guidance.error_m,
        guidance_internal_error_m: guidance.own_error_m,
        guidance_converged: guidance.converged,
        guidance_reentry_s: guidance.reentry_s,
        guidance_reentry_lat_rad: guidance.reentry_lat_rad,
        guidance_reentry_lon_rad: guidance.reentry_lon_rad,
        final_guidance_error_m: guidance.error_m,
        final_guidance_reentry_s: guidance.reentry_s,
        final_guidance_reentry_lat_rad: guidance.reentry_lat_rad,
        final_guidance_reentry_lon_rad: guidance.reentry_lon_rad,
        guidance_propagations: guidance.propagations,
        guidance_compute_s,
        max_position_error_m: f64::NAN,
        max_position_error_m_tracked: f64::NAN,
        ..Default::default()
    };
    if !closed {
        return Ok(P2Output {
            cb_profile: guidance.profile.clone(),
            guidances: vec![(0.0, guidance.clone())],
            guidance,
            series: None,
            summary,
        });
    }
    let h = cfg.simulation.control_step_s;
    let track = replay(
        &mut prop,
        &epoch,
        0.0,
        &r0,
        &v0,
        guidance.clone(),
        h,
        cfg.simulation.final_altitude_m,
    )?;
    if let Some((t, lat, lon)) = track.reentry {
        summary.guidance_reentry_s = t;
        summary.guidance_reentry_lat_rad = lat;
        summary.guidance_reentry_lon_rad = lon;
        summary.guidance_error_m = great_circle_distance_m(
            &GroundPoint {
                lat_rad: lat,
                lon_rad: lon,
            },
            &target,
        );
    }
    // The truth.
    let truth_env = Arc::new(crate::sim::environment::Environment::build(
        &cfg.truth.environment,
        &epoch,
        &epoch.plus_seconds(cfg.guidance.settings.max_horizon_s + DAY_S),
    )?);
    let err = density_error(cfg);
    let mut plant = TruthPlant::new(cfg, &truth_env, epoch, err.clone());
    let cb0 = track.cb[0];
    let device = DragDevice::new(
        cfg.device.clone(),
        cfg.device
            .length_from_cb(cb0.clamp(cfg.device.cb_min(), cfg.device.cb_max()))?,
    )?;
    let fsw = FlightSoftware {
        cfg,
        track,
        tracks_done: Vec::new(),
        tracker: Tracker::new(cfg, None)?,
        device,
        rng: Rng::derive(cfg.simulation.seed, 0x6B5),
        applied_cb: cb0,
        next_check_s: 0.0,
        saturated_since: None,
        refreshes: 0,
        checks: 0,
        guidance_compute_s: 0.0,
        motor_on_s: 0.0,
        past_guidance: false,
        progress_scale: 1.0 - g_share,
    };
    let mut rec = P2Recorder {
        series: P2Series::default(),
        frame: truth_env.frame(),
        epoch,
        error: err,
    };
    // The loop ends AFTER_REENTRY_S after the re-entry of the guidance in force (the flight
    // software's `end_s`). This bounds the work whatever the refreshes do: a refresh made before
    // the first guidance's re-entry re-enters within the guidance horizon of that.
    let duration = guidance.reentry_s + cfg.guidance.settings.max_horizon_s + AFTER_REENTRY_S;
    let timeline = Timeline {
        phases: vec![Phase {
            duration_s: h,
            steps: 1,
        }],
        duration_s: duration,
        progress_every_cycles: 60,
    };
    let y0 = OrbitState::from_column_slice(&[r0.x, r0.y, r0.z, v0.x, v0.y, v0.z, 0.0]);
    let mut ctl = Recording { fsw, rec: &mut rec };
    let scale = ctl.fsw.progress_scale;
    let expected = guidance.reentry_s;
    let outcome = run_sampled_loop(
        &mut plant,
        &mut ctl,
        &mut NoRecorder,
        &timeline,
        y0,
        &mut |f| progress(g_share + scale * (f * duration / expected).min(1.0)),
    )?;
    let fsw = ctl.fsw;
    if outcome.stopped_at_s.is_some() {
        // The last row of the series: the spacecraft at its final-altitude crossing (the loop's
        // end time is the crossing's, inside the last control step) beside the guidance then.
        rec.record(outcome.t_s, &outcome.y, &outcome.command, &fsw);
    }
    summary.past_guidance = fsw.past_guidance;
    // Metrics.
    let mut frame = truth_env.frame();
    let final_track = &fsw.track;
    let gpos = |t: f64| final_track.state_at(t);
    summary.end_s = outcome.t_s;
    summary.cycles = outcome.cycles;
    summary.deorbited = outcome.stopped_at_s.is_some();
    summary.motor_on_s = fsw.motor_on_s;
    summary.motor_on_fraction = fsw.motor_on_s / outcome.t_s.max(1.0);
    summary.refreshes = fsw.refreshes;
    summary.refresh_checks = fsw.checks;
    summary.refresh_compute_s = fsw.guidance_compute_s;
    let (fg_t, fg_lat, fg_lon) = final_track.reentry();
    summary.final_guidance_reentry_s = fg_t;
    summary.final_guidance_reentry_lat_rad = fg_lat;
    summary.final_guidance_reentry_lon_rad = fg_lon;
    summary.final_guidance_error_m = great_circle_distance_m(
        &GroundPoint {
            lat_rad: fg_lat,
            lon_rad: fg_lon,
        },
        &target,
    );
    if let Some((tc, yc)) = plant.crossing {
        let r = Vector3::new(yc[0], yc[1], yc[2]);
        let p = geodetic_ground_point(&mut frame, &epoch.plus_seconds(tc), &r);
        summary.reentry_s = Some(tc);
        summary.reentry_lat_rad = Some(p.lat_rad);
        summary.reentry_lon_rad = Some(p.lon_rad);
        summary.reentry_miss_target_m = Some(great_circle_distance_m(&p, &target));
        summary.reentry_miss_guidance_m = Some(great_circle_distance_m(
            &p,
            &GroundPoint {
                lat_rad: fg_lat,
                lon_rad: fg_lon,
            },
        ));
        summary.tracking_error_m_at_deorbit_altitude = gpos(tc).map(|(rg, _)| (r - rg).norm());
    }
    if summary.deorbited {
        // Both at the spacecraft's crossing time (`outcome.t_s` is the crossing, inside the last
        // control step), and where each crosses the final altitude (each at its own time).
        let y = outcome.y;
        let r = Vector3::new(y[0], y[1], y[2]);
        summary.position_error_m_at_final_altitude_same_time =
            gpos(outcome.t_s).map(|(rg, _)| (r - rg).norm());
        summary.tracking_error_m_at_final_altitude = final_track
            .crossing(&mut prop, &epoch, cfg.simulation.final_altitude_m)
            .map(|(_, rg)| (r - rg).norm());
        let p = geodetic_ground_point(&mut frame, &epoch.plus_seconds(outcome.t_s), &r);
        summary.final_altitude_miss_target_m = Some(great_circle_distance_m(&p, &target));
    }
    let s = &rec.series;
    let tracked_until_s = summary.reentry_s.unwrap_or(f64::INFINITY);
    let max_norm = |until_s: f64| {
        s.t_s
            .iter()
            .zip(&s.dr_m)
            .filter(|(t, _)| **t <= until_s)
            .map(|(_, d)| Vector3::from(*d).norm())
            .filter(|x| x.is_finite())
            .fold(0.0, f64::max)
    };
    summary.max_position_error_m = max_norm(f64::INFINITY);
    summary.max_position_error_m_tracked = max_norm(tracked_until_s);
    // The planned profile with the refreshes spliced in.
    let mut cb_profile: Vec<CbSegment> = Vec::new();
    let all: Vec<&GuidanceTrack> = fsw.tracks_done.iter().chain([&fsw.track]).collect();
    for (j, tr) in all.iter().enumerate() {
        let until = all.get(j + 1).map(|n| n.t0_s).unwrap_or(f64::INFINITY);
        for seg in &tr.result.profile {
            let (a, b) = (tr.t0_s + seg.start_s, (tr.t0_s + seg.end_s).min(until));
            if b > a {
                cb_profile.push(CbSegment {
                    start_s: a,
                    end_s: b,
                    cb_m2_kg: seg.cb_m2_kg,
                });
            }
        }
    }
    let guidances = all.iter().map(|t| (t.t0_s, t.result.clone())).collect();
    Ok(P2Output {
        guidance,
        guidances,
        cb_profile,
        series: Some(rec.series),
        summary,
    })
}

/// The guidance alone (`deorbit guidance`).
pub fn run_guidance(cfg: &P2Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<P2Output> {
    let mut c = cfg.clone();
    c.simulation.closed_loop = false;
    run_p2(&c, progress)
}

//! Orbit propagation to a duration or a re-entry altitude: a reusable [`Propagator`] that builds
//! its environment once and is called many times (the drag guidance calls it dozens of times per
//! solve), and the one-shot [`propagate`] of `deorbit propagate` and the orbit scenarios.

use crate::constants::R_EARTH_EQ_M;
use crate::dynamics::ballistic::BallisticSchedule;
use crate::dynamics::forces::geodetic_altitude_at_m;
use crate::dynamics::forces::{BallisticSource, DragForce, GravityForce, ThirdBodyForce};
use crate::dynamics::orbit::{OrbitDynamics, OrbitState, ORBIT_STATE_DIM};
use crate::environment::atmosphere::AtmosphereModel;
use crate::environment::gravity::GravityModel;
use crate::error::{invalid, DeorbitError, Result};
use crate::frames::TerrestrialFrame;
use crate::integrate::{integrate, AdaptiveOptions, DenseSegment, Direction, Event, Method};
use crate::limits::check;
use crate::sim::config::{check_sample_count, check_start_altitude};
use crate::sim::environment::{Environment, EnvironmentConfig, SpaceWeatherConfig};
use crate::time::Epoch;
use crate::Vector3;
use std::sync::Arc;

/// The surface (geodetic altitude, m): every propagation stops there at the latest.
pub const SURFACE_ALTITUDE_M: f64 = 0.0;

/// How a propagator integrates: the environment and the integrator settings.
#[derive(Clone, Debug, PartialEq)]
pub struct PropagatorSettings {
    pub environment: EnvironmentConfig,
    pub method: Method,
    pub rtol: f64,
    pub atol_m: f64,
}

impl Default for PropagatorSettings {
    /// J2, NRLMSISE-00 with constant indices, DOP853 at rtol 1e-10.
    fn default() -> Self {
        PropagatorSettings {
            environment: EnvironmentConfig::default(),
            method: Method::DormandPrince853,
            rtol: 1e-10,
            atol_m: 1e-4,
        }
    }
}

/// One propagation: initial state, span, ballistic coefficient and what to record.
#[derive(Clone, Debug, PartialEq)]
pub struct PropagationRequest {
    pub epoch: Epoch,
    pub r0_gcrf_m: Vector3,
    pub v0_gcrf_m_s: Vector3,
    /// Drag work accumulated before the start (J/kg; 0 for a fresh start).
    pub drag_work0_J_kg: f64,
    pub duration_s: f64,
    pub ballistic: BallisticSchedule,
    /// Stop at this geodetic altitude (falling crossing), if given.
    pub stop_altitude_m: Option<f64>,
    /// Stop when the cumulative drag work falls to this level (J/kg, ≤ the start's), if given:
    /// with a conservative gravity field the total energy is E0 + W_d, so this is a stop at an
    /// energy level (the drag guidance switches C_b there).
    pub stop_drag_work_J_kg: Option<f64>,
    /// Sampling interval of the recorded trajectory; None records only the start and the end.
    pub output_step_s: Option<f64>,
}

/// Sampled trajectory (GCRF).
#[allow(non_snake_case)]
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    pub t_s: Vec<f64>,
    pub r_gcrf_m: Vec<[f64; 3]>,
    pub v_gcrf_m_s: Vec<[f64; 3]>,
    pub drag_work_J_kg: Vec<f64>,
    pub altitude_m: Vec<f64>,
}

impl Trajectory {
    fn push(&mut self, t: f64, y: &OrbitState, alt: f64) {
        self.t_s.push(t);
        self.r_gcrf_m.push([y[0], y[1], y[2]]);
        self.v_gcrf_m_s.push([y[3], y[4], y[5]]);
        self.drag_work_J_kg.push(y[6]);
        self.altitude_m.push(alt);
    }
}

/// What ended a propagation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The requested duration ran out.
    Duration,
    /// The stop altitude (or, without one, the surface) was reached.
    Altitude,
    /// The drag work fell to its stop level.
    DragWork,
    /// The step callback asked to stop.
    Callback,
}

#[derive(Clone, Debug)]
pub struct PropagationResult {
    pub trajectory: Trajectory,
    /// Seconds from the epoch to the stop-altitude crossing, if it happened.
    pub reentry_time_s: Option<f64>,
    pub stop: StopReason,
    pub final_t_s: f64,
    /// r (3), v (3), drag work (1) at the end.
    pub final_state: [f64; 7],
    pub n_steps: usize,
    pub n_evals: usize,
}

/// Falling crossing of the geodetic altitude `alt_m` (t from `epoch0`), ending the integration
/// if `terminal`: the propagator's stop altitude and the P2 truth's de-orbit and final altitudes.
pub(crate) struct AltitudeCrossing<'a> {
    pub(crate) alt_m: f64,
    pub(crate) epoch0: Epoch,
    pub(crate) frame: &'a mut TerrestrialFrame,
    pub(crate) terminal: bool,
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

/// The drag work (7th state) falling to a level.
struct DragWorkEvent {
    level_J_kg: f64,
}

impl Event<ORBIT_STATE_DIM> for DragWorkEvent {
    fn value(&mut self, _t: f64, y: &OrbitState) -> f64 {
        y[6] - self.level_J_kg
    }
    fn direction(&self) -> Direction {
        Direction::Falling
    }
    fn terminal(&self) -> bool {
        true
    }
}

/// Times (s from epoch) of UTC day starts in (0, duration), or of 3-hour boundaries, where daily
/// (3-hourly) indices and the integer day of year of NRLMSISE-00 jump.
pub fn index_breakpoints(epoch: &Epoch, duration_s: f64, every_s: f64) -> Vec<f64> {
    let (_, sec) = epoch.utc_mjd_and_seconds();
    let mut t = every_s - sec.rem_euclid(every_s);
    let mut out = Vec::new();
    while t < duration_s {
        if t > 1e-6 {
            out.push(t);
        }
        t += every_s;
    }
    out
}

/// A propagator built once (environment, space-weather table, Earth-orientation caches) and run
/// many times with different initial states, spans and ballistic schedules.
pub struct Propagator {
    env: Arc<Environment>,
    settings: PropagatorSettings,
    dynamics_frame: Option<TerrestrialFrame>,
    event_frame: TerrestrialFrame,
    sample_frame: TerrestrialFrame,
    /// The Moon's and the Sun's pull ([`ThirdBodyForce`]); off unless set.
    third_bodies: bool,
}

impl Propagator {
    /// Builds the environment for runs inside [span_start, span_end] (the space-weather table
    /// must cover it; each run is checked again for its own span).
    pub fn new(
        settings: &PropagatorSettings,
        span_start: &Epoch,
        span_end: &Epoch,
    ) -> Result<Propagator> {
        check("propagation.rtol", settings.rtol)?;
        check("propagation.atol_m", settings.atol_m)?;
        let env = Arc::new(Environment::build(
            &settings.environment,
            span_start,
            span_end,
        )?);
        Ok(Propagator {
            dynamics_frame: Some(env.frame()),
            event_frame: env.frame(),
            sample_frame: env.frame(),
            env,
            settings: settings.clone(),
            third_bodies: false,
        })
    }

    /// A propagator over an environment built by the caller (for instance one whose
    /// space-weather source or density scale the caller set); `settings` gives the integrator
    /// and the index-jump interval (its environment part is not rebuilt).
    pub fn with_environment(
        settings: &PropagatorSettings,
        env: Arc<Environment>,
    ) -> Result<Propagator> {
        check("propagation.rtol", settings.rtol)?;
        check("propagation.atol_m", settings.atol_m)?;
        Ok(Propagator {
            dynamics_frame: Some(env.frame()),
            event_frame: env.frame(),
            sample_frame: env.frame(),
            env,
            settings: settings.clone(),
            third_bodies: false,
        })
    }

    /// The same propagator with the Moon's and the Sun's pull on or off.
    pub fn with_third_bodies(mut self, on: bool) -> Propagator {
        self.third_bodies = on;
        self
    }

    pub fn environment(&self) -> &Arc<Environment> {
        &self.env
    }

    pub fn settings(&self) -> &PropagatorSettings {
        &self.settings
    }

    /// Geodetic altitude (m) of a GCRF position at an epoch.
    pub fn altitude_m(&mut self, epoch: &Epoch, r_gcrf_m: &Vector3) -> f64 {
        geodetic_altitude_at_m(&mut self.sample_frame, epoch, r_gcrf_m)
    }

    fn validate(&self, req: &PropagationRequest) -> Result<()> {
        check("propagation.duration_s", req.duration_s)?;
        if let Some(step) = req.output_step_s {
            check("propagation.output_step_s", step)?;
            check_sample_count("propagation.output_step_s", req.duration_s, step)?;
        }
        let r = req.r0_gcrf_m.norm();
        if !req.r0_gcrf_m.iter().all(|x| x.is_finite()) || r < 6.0e6 {
            return Err(invalid(
                "r_gcrf_m",
                format!("position must be finite and outside the Earth (|r| = {r:.0} m)"),
            ));
        }
        if !req.v0_gcrf_m_s.iter().all(|x| x.is_finite()) {
            return Err(invalid("v_gcrf_m_s", "velocity must be finite"));
        }
        if !req.drag_work0_J_kg.is_finite() {
            return Err(invalid("drag_work0_J_kg", "must be finite"));
        }
        if let Some(h) = req.stop_altitude_m {
            check("simulation.stop_altitude_m", h)?;
        }
        if let Some(w) = req.stop_drag_work_J_kg {
            if !(w.is_finite() && w < req.drag_work0_J_kg) {
                return Err(invalid(
                    "stop_drag_work_J_kg",
                    format!(
                        "must be finite and below the start's drag work {} J/kg; got {w}",
                        req.drag_work0_J_kg
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Runs one propagation.
    pub fn run(&mut self, req: &PropagationRequest) -> Result<PropagationResult> {
        self.run_with(req, &mut |_| true)
    }

    /// Runs one propagation; `on_step` sees every accepted step's dense segment and may return
    /// `false` to stop early (cancellation).
    pub fn run_with(
        &mut self,
        req: &PropagationRequest,
        on_step: &mut dyn FnMut(&DenseSegment<ORBIT_STATE_DIM>) -> bool,
    ) -> Result<PropagationResult> {
        self.validate(req)?;
        let alt0 = self.altitude_m(&req.epoch, &req.r0_gcrf_m);
        check_start_altitude(alt0, req.stop_altitude_m.unwrap_or(SURFACE_ALTITUDE_M))?;
        let end = req.epoch.plus_seconds(req.duration_s);
        self.env.check_coverage(&req.epoch, &end)?;
        let mut breakpoints = req.ballistic.discontinuities();
        if self.env.uses_space_weather() {
            if let Some(every) = self.settings.environment.space_weather.jump_interval_s() {
                breakpoints.extend(index_breakpoints(&req.epoch, req.duration_s, every));
            }
        }
        breakpoints.retain(|t| *t > 0.0 && *t < req.duration_s);
        breakpoints.sort_by(|a, b| a.total_cmp(b));
        breakpoints.dedup();

        let forces = (
            GravityForce::default(),
            DragForce::new(BallisticSource::Schedule(req.ballistic.clone())),
            if self.third_bodies {
                ThirdBodyForce::lunisolar(&req.epoch)
            } else {
                ThirdBodyForce::off()
            },
        );
        let mut dyn_ = OrbitDynamics {
            epoch0: req.epoch,
            env: self.env.clone(),
            forces,
            frame: self
                .dynamics_frame
                .take()
                .unwrap_or_else(|| self.env.frame()),
            actuation: Default::default(),
        };
        let (r0, v0) = (req.r0_gcrf_m, req.v0_gcrf_m_s);
        let y0 = OrbitState::from_column_slice(&[
            r0.x,
            r0.y,
            r0.z,
            v0.x,
            v0.y,
            v0.z,
            req.drag_work0_J_kg,
        ]);

        // The 7th-order interpolant of DOP853 costs 3 extra evaluations per step; it is only
        // needed to sample inside steps.
        let step = req.output_step_s.unwrap_or(f64::INFINITY);
        // (Events are located on it too, but the integrator builds it only for the step in which
        // one changes sign.)
        let needs_dense = step < req.duration_s;
        let opts = AdaptiveOptions {
            method: self.settings.method,
            rtol: self.settings.rtol,
            atol: self.settings.atol_m,
            breakpoints,
            dense_output: needs_dense,
            ..Default::default()
        };
        let epoch0 = req.epoch;
        let sample_frame = &mut self.sample_frame;
        let mut alt_of = |t: f64, y: &OrbitState| {
            let r = Vector3::new(y[0], y[1], y[2]);
            geodetic_altitude_at_m(sample_frame, &epoch0.plus_seconds(t), &r)
        };
        let mut traj = Trajectory::default();
        traj.push(0.0, &y0, alt_of(0.0, &y0));
        let mut next_out = step;
        // Without a stop altitude the run still ends at the surface: checked at every step end
        // and located on the step's interpolant (no event, so no dense output is forced).
        let watch_surface = req.stop_altitude_m.is_none();
        let mut surface_hit: Option<(f64, OrbitState)> = None;
        let mut sampler = |seg: &DenseSegment<ORBIT_STATE_DIM>| {
            let mut t_end = seg.t1;
            // The geodetic altitude is at least |r| − R_eq (no surface point is farther from the
            // centre than the equator), so the exact check only runs within 1 km of that.
            let y1 = seg.eval(seg.t1);
            let near_ground = Vector3::new(y1[0], y1[1], y1[2]).norm() < R_EARTH_EQ_M + 1.0e3;
            if watch_surface && near_ground && alt_of(seg.t1, &y1) <= SURFACE_ALTITUDE_M {
                let (mut lo, mut hi) = (seg.t0, seg.t1);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if alt_of(mid, &seg.eval(mid)) > SURFACE_ALTITUDE_M {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                t_end = hi;
                surface_hit = Some((hi, seg.eval(hi)));
            }
            while next_out <= t_end + 1e-9 {
                let y = seg.eval(next_out.min(t_end));
                traj.push(next_out, &y, alt_of(next_out, &y));
                next_out += step;
            }
            surface_hit.is_none() && on_step(seg)
        };
        let mut stop_event = req.stop_altitude_m.map(|h| AltitudeCrossing {
            alt_m: h,
            epoch0,
            frame: &mut self.event_frame,
            terminal: true,
        });
        let mut work_event = req
            .stop_drag_work_J_kg
            .map(|w| DragWorkEvent { level_J_kg: w });
        let n_alt_events = usize::from(stop_event.is_some());
        let mut events: Vec<&mut dyn Event<ORBIT_STATE_DIM>> = stop_event
            .iter_mut()
            .map(|ev| ev as &mut dyn Event<ORBIT_STATE_DIM>)
            .collect();
        if let Some(ev) = work_event.as_mut() {
            events.push(ev as &mut dyn Event<ORBIT_STATE_DIM>);
        }
        let outcome = integrate(
            &mut dyn_,
            0.0,
            y0,
            req.duration_s,
            &opts,
            &mut events,
            &mut sampler,
        );
        self.dynamics_frame = Some(dyn_.frame);
        let outcome = outcome?;
        let (t_final, y, reentry_time_s, stop) = match surface_hit {
            Some((t, y)) => (t, y, Some(t), StopReason::Altitude),
            None => match outcome.terminated_by {
                Some(i) if i < n_alt_events => {
                    (outcome.t, outcome.y, Some(outcome.t), StopReason::Altitude)
                }
                Some(_) => (outcome.t, outcome.y, None, StopReason::DragWork),
                None if outcome.t < req.duration_s - 1e-9 => {
                    (outcome.t, outcome.y, None, StopReason::Callback)
                }
                None => (outcome.t, outcome.y, None, StopReason::Duration),
            },
        };
        if traj
            .t_s
            .last()
            .map(|t| (t_final - t).abs() > 1e-9)
            .unwrap_or(true)
        {
            traj.push(t_final, &y, alt_of(t_final, &y));
        }
        if !y.iter().all(|x| x.is_finite()) {
            return Err(DeorbitError::Integration("non-finite final state".into()));
        }
        Ok(PropagationResult {
            trajectory: traj,
            reentry_time_s,
            stop,
            final_t_s: t_final,
            final_state: [y[0], y[1], y[2], y[3], y[4], y[5], y[6]],
            n_steps: outcome.n_steps,
            n_evals: outcome.n_evals,
        })
    }
}

/// A one-shot propagation request with its models (the `deorbit propagate` form).
#[derive(Clone, Debug)]
pub struct PropagationConfig {
    pub epoch: Epoch,
    pub r0_gcrf_m: Vector3,
    pub v0_gcrf_m_s: Vector3,
    pub duration_s: f64,
    pub gravity: GravityModel,
    pub atmosphere: AtmosphereModel,
    pub space_weather: SpaceWeatherConfig,
    pub ballistic: BallisticSchedule,
    pub stop_altitude_m: Option<f64>,
    /// Output sampling interval; the final (or re-entry) state is always included.
    pub output_step_s: f64,
    pub method: Method,
    pub rtol: f64,
    pub atol_m: f64,
    pub use_eop: bool,
    /// The Moon's and the Sun's gravity ([`ThirdBodyForce`]).
    pub third_bodies: bool,
}

impl PropagationConfig {
    /// Defaults: J2, no atmosphere, no drag, 60 s output, DOP853 at rtol 1e-10.
    pub fn new(
        epoch: Epoch,
        r0_gcrf_m: Vector3,
        v0_gcrf_m_s: Vector3,
        duration_s: f64,
    ) -> PropagationConfig {
        PropagationConfig {
            epoch,
            r0_gcrf_m,
            v0_gcrf_m_s,
            duration_s,
            gravity: GravityModel::J2,
            atmosphere: AtmosphereModel::None,
            space_weather: SpaceWeatherConfig::default(),
            ballistic: BallisticSchedule::None,
            stop_altitude_m: None,
            output_step_s: 60.0,
            method: Method::DormandPrince853,
            rtol: 1e-10,
            atol_m: 1e-4,
            use_eop: true,
            third_bodies: false,
        }
    }

    pub fn settings(&self) -> PropagatorSettings {
        PropagatorSettings {
            environment: EnvironmentConfig {
                gravity: self.gravity,
                atmosphere: self.atmosphere,
                space_weather: self.space_weather.clone(),
                magnetic_field: None,
                onboard_field: None,
                use_eop: self.use_eop,
            },
            method: self.method,
            rtol: self.rtol,
            atol_m: self.atol_m,
        }
    }

    pub fn request(&self) -> PropagationRequest {
        PropagationRequest {
            epoch: self.epoch,
            r0_gcrf_m: self.r0_gcrf_m,
            v0_gcrf_m_s: self.v0_gcrf_m_s,
            drag_work0_J_kg: 0.0,
            duration_s: self.duration_s,
            ballistic: self.ballistic.clone(),
            stop_altitude_m: self.stop_altitude_m,
            stop_drag_work_J_kg: None,
            output_step_s: Some(self.output_step_s),
        }
    }
}

/// Runs a one-shot propagation.
pub fn propagate(cfg: &PropagationConfig) -> Result<PropagationResult> {
    propagate_with(cfg, &mut |_| true)
}

/// As [`propagate`]; `on_step` may return `false` to cancel.
pub fn propagate_with(
    cfg: &PropagationConfig,
    on_step: &mut dyn FnMut(&DenseSegment<ORBIT_STATE_DIM>) -> bool,
) -> Result<PropagationResult> {
    let req = cfg.request();
    // the span must be valid before the environment is built for it
    check("propagation.duration_s", req.duration_s)?;
    let end = cfg.epoch.plus_seconds(cfg.duration_s);
    let mut p =
        Propagator::new(&cfg.settings(), &cfg.epoch, &end)?.with_third_bodies(cfg.third_bodies);
    p.run_with(&req, on_step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::{DAY_S, HOUR_S};

    #[test]
    fn breakpoints_land_on_utc_midnights() {
        let e = Epoch::from_iso("2018-01-01T18:00:00Z").unwrap();
        let b = index_breakpoints(&e, 3.0 * DAY_S, DAY_S);
        assert_eq!(b.len(), 3);
        assert!((b[0] - 21_600.0).abs() < 1e-6);
        assert!((b[1] - b[0] - DAY_S).abs() < 1e-6);
    }

    #[test]
    fn without_a_stop_altitude_the_run_ends_at_the_surface_and_bad_starts_are_refused() {
        let e = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
        // a sub-orbital lob from 200 km: falls back within minutes
        let r = Vector3::new(6_578_137.0, 0.0, 0.0);
        let v = Vector3::new(0.0, 5000.0, 0.0);
        let cfg = PropagationConfig::new(e, r, v, DAY_S);
        let res = propagate(&cfg).unwrap();
        let t = res.reentry_time_s.expect("hits the ground");
        assert!(t < HOUR_S && (res.final_t_s - t).abs() < 1e-9);
        let alt = *res.trajectory.altitude_m.last().unwrap();
        assert!(alt.abs() < 1e-3, "final altitude {alt} m");
        assert!(res.trajectory.altitude_m.iter().all(|a| *a > -1e-3));
        // under the ground, or stop altitude above the start
        let mut under = cfg.clone();
        under.r0_gcrf_m = Vector3::new(6_370_000.0, 0.0, 0.0);
        let err = propagate(&under).unwrap_err().to_string();
        assert!(err.contains("below the Earth's surface"), "{err}");
        let mut stop = cfg.clone();
        stop.stop_altitude_m = Some(300e3);
        let err = propagate(&stop).unwrap_err().to_string();
        assert!(
            err.contains("stop_altitude") && err.contains("below the initial"),
            "{err}"
        );
        let mut many = cfg;
        many.output_step_s = 1e-6;
        let err = propagate(&many).unwrap_err().to_string();
        assert!(
            err.contains("output_step_s") && err.contains("rows"),
            "{err}"
        );
    }

    #[test]
    fn a_propagator_reused_gives_the_same_result_as_a_fresh_one() {
        let e = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
        let (r, v) = crate::frames::KeplerElements {
            a_m: 6_778_137.0,
            e: 0.001,
            i_rad: 0.9,
            raan_rad: 0.1,
            argp_rad: 0.2,
            ta_rad: 0.3,
        }
        .to_state(crate::constants::MU_EARTH_M3_S2)
        .unwrap();
        let mut cfg = PropagationConfig::new(e, r, v, 6.0 * HOUR_S);
        cfg.atmosphere = AtmosphereModel::Nrlmsise00;
        cfg.ballistic = BallisticSchedule::Constant(0.02);
        let fresh = propagate(&cfg).unwrap();
        let mut p = Propagator::new(&cfg.settings(), &e, &e.plus_seconds(DAY_S)).unwrap();
        let mut req = cfg.request();
        // a different run first, then the same request twice
        req.ballistic = BallisticSchedule::Constant(0.001);
        p.run(&req).unwrap();
        req.ballistic = BallisticSchedule::Constant(0.02);
        let a = p.run(&req).unwrap();
        let b = p.run(&req).unwrap();
        assert_eq!(a.final_state, fresh.final_state);
        assert_eq!(b.final_state, fresh.final_state);
        // more drag -> more (negative) drag work
        assert!(a.final_state[6] < 0.0);
    }
}

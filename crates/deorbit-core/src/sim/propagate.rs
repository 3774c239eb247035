//! Orbit-only propagation to a duration or a re-entry altitude (the `deorbit propagate` /
//! orbit-scenario engine).

use crate::dynamics::ballistic::BallisticSchedule;
use crate::dynamics::orbit::{geodetic_altitude_m, OrbitDynamics, OrbitForces, ORBIT_STATE_DIM};
use crate::environment::gravity::{Gravity, GravityModel};
use crate::environment::space_weather::Interpolation;
use crate::error::{check_positive, check_range, invalid, Result};
use crate::frames::TerrestrialFrame;
use crate::integrate::{integrate, AdaptiveOptions, DenseSegment, Direction, Event, Method};
use crate::sim::models::{
    build_atmosphere_with, build_space_weather, check_space_weather_coverage, SpaceWeatherSpec,
};
use crate::time::Epoch;
use crate::Vector3;
use nalgebra::SVector;

type State = SVector<f64, ORBIT_STATE_DIM>;

/// A validated propagation request.
#[derive(Clone, Debug)]
pub struct PropagationConfig {
    pub epoch: Epoch,
    pub r0_gcrf_m: Vector3,
    pub v0_gcrf_m_s: Vector3,
    pub duration_s: f64,
    pub gravity: GravityModel,
    /// `none`, `us76`, `nrlmsise00`, `exponential`.
    pub atmosphere: String,
    pub space_weather: SpaceWeatherSpec,
    pub ballistic: BallisticSchedule,
    pub stop_altitude_m: Option<f64>,
    /// Output sampling interval; the final (or re-entry) state is always included.
    pub output_step_s: f64,
    pub method: Method,
    pub rtol: f64,
    pub atol_m: f64,
    pub use_eop: bool,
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
            atmosphere: "none".into(),
            space_weather: SpaceWeatherSpec::Constant {
                f107: 150.0,
                f107a: 150.0,
                ap: 4.0,
            },
            ballistic: BallisticSchedule::None,
            stop_altitude_m: None,
            output_step_s: 60.0,
            method: Method::DormandPrince853,
            rtol: 1e-10,
            atol_m: 1e-4,
            use_eop: true,
        }
    }

    fn validate(&self) -> Result<()> {
        check_positive("duration_s", self.duration_s)?;
        check_range(
            "duration_s",
            self.duration_s,
            0.0,
            100.0 * 365.25 * 86_400.0,
        )?;
        check_positive("output_step_s", self.output_step_s)?;
        check_range("rtol", self.rtol, 1e-14, 1e-2)?;
        check_positive("atol_m", self.atol_m)?;
        let r = self.r0_gcrf_m.norm();
        if !self.r0_gcrf_m.iter().all(|x| x.is_finite()) || r < 6.0e6 {
            return Err(invalid(
                "r_gcrf_m",
                format!("position must be finite and outside the Earth (|r| = {r:.0} m)"),
            ));
        }
        if !self.v0_gcrf_m_s.iter().all(|x| x.is_finite()) {
            return Err(invalid("v_gcrf_m_s", "velocity must be finite"));
        }
        if let Some(h) = self.stop_altitude_m {
            check_range("stop_altitude_km", h / 1000.0, 0.0, 2000.0)?;
        }
        Ok(())
    }
}

/// Sampled trajectory (GCRF).
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    pub t_s: Vec<f64>,
    pub r_gcrf_m: Vec<[f64; 3]>,
    pub v_gcrf_m_s: Vec<[f64; 3]>,
    pub drag_work_j_kg: Vec<f64>,
    pub altitude_m: Vec<f64>,
}

impl Trajectory {
    fn push(&mut self, t: f64, y: &State, alt: f64) {
        self.t_s.push(t);
        self.r_gcrf_m.push([y[0], y[1], y[2]]);
        self.v_gcrf_m_s.push([y[3], y[4], y[5]]);
        self.drag_work_j_kg.push(y[6]);
        self.altitude_m.push(alt);
    }
}

#[derive(Clone, Debug)]
pub struct PropagationResult {
    pub trajectory: Trajectory,
    /// Seconds from the epoch to the stop-altitude crossing, if it happened.
    pub reentry_time_s: Option<f64>,
    pub final_t_s: f64,
    pub final_state: [f64; 7],
    pub n_steps: usize,
    pub n_evals: usize,
}

/// Geodetic altitude crossing (falling) of `stop_alt_m`.
struct AltitudeEvent {
    stop_alt_m: f64,
    epoch0: Epoch,
    frame: TerrestrialFrame,
}

impl Event<ORBIT_STATE_DIM> for AltitudeEvent {
    fn value(&mut self, t: f64, y: &State) -> f64 {
        let e = self.epoch0.plus_seconds(t);
        let dcm = self.frame.dcm_itrf_gcrf(&e);
        let pole = Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)]);
        geodetic_altitude_m(&Vector3::new(y[0], y[1], y[2]), &pole) - self.stop_alt_m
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

/// Runs a propagation.
pub fn propagate(cfg: &PropagationConfig) -> Result<PropagationResult> {
    cfg.validate()?;
    let continuous = matches!(
        cfg.space_weather,
        SpaceWeatherSpec::Table {
            interpolation: Interpolation::Cubic,
            ..
        }
    );
    let atmosphere = build_atmosphere_with(&cfg.atmosphere, continuous)?;
    let end = cfg.epoch.plus_seconds(cfg.duration_s);
    let uses_sw = atmosphere
        .as_ref()
        .map(|a| a.uses_space_weather())
        .unwrap_or(false);
    let space_weather = build_space_weather(&cfg.space_weather)?;
    if uses_sw {
        check_space_weather_coverage(space_weather.as_ref(), &cfg.epoch, &end)?;
    }
    let mut breakpoints = cfg.ballistic.discontinuities();
    if uses_sw && !continuous {
        // daily indices and the integer day of year jump at UTC midnight; 3-hourly Ap every 3 h
        let every = match &cfg.space_weather {
            SpaceWeatherSpec::Table {
                ap_history: true, ..
            } => 10_800.0,
            _ => 86_400.0,
        };
        breakpoints.extend(index_breakpoints(&cfg.epoch, cfg.duration_s, every));
    }
    breakpoints.retain(|t| *t > 0.0 && *t < cfg.duration_s);
    breakpoints.sort_by(|a, b| a.partial_cmp(b).unwrap());
    breakpoints.dedup();

    let forces = OrbitForces {
        gravity: Gravity::new(cfg.gravity),
        atmosphere,
        space_weather,
        ballistic: cfg.ballistic.clone(),
        density_scale: 1.0,
    };
    let mut dyn_ = OrbitDynamics::new(cfg.epoch, forces, cfg.use_eop);
    let r0 = cfg.r0_gcrf_m;
    let v0 = cfg.v0_gcrf_m_s;
    let y0 = State::from_column_slice(&[r0.x, r0.y, r0.z, v0.x, v0.y, v0.z, 0.0]);

    // The 7th-order interpolant of DOP853 costs 3 extra evaluations per step; it is only needed to
    // sample inside steps (output grid finer than the run) or to locate the stop-altitude event.
    let needs_dense = cfg.stop_altitude_m.is_some() || cfg.output_step_s < cfg.duration_s;
    let opts = AdaptiveOptions {
        method: cfg.method,
        rtol: cfg.rtol,
        atol: cfg.atol_m,
        breakpoints,
        dense_output: needs_dense,
        ..Default::default()
    };
    let mut traj = Trajectory::default();
    let mut alt_frame = TerrestrialFrame::new(cfg.use_eop);
    let epoch0 = cfg.epoch;
    let mut alt_of = |t: f64, y: &State| {
        let e = epoch0.plus_seconds(t);
        let dcm = alt_frame.dcm_itrf_gcrf(&e);
        let pole = Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)]);
        geodetic_altitude_m(&Vector3::new(y[0], y[1], y[2]), &pole)
    };
    traj.push(0.0, &y0, alt_of(0.0, &y0));
    let step = cfg.output_step_s;
    let mut next_out = step;
    let mut on_step = |seg: &DenseSegment<ORBIT_STATE_DIM>| {
        while next_out <= seg.t1 + 1e-9 {
            let y = seg.eval(next_out.min(seg.t1));
            traj.push(next_out, &y, alt_of(next_out, &y));
            next_out += step;
        }
        true
    };
    let mut stop_event = cfg.stop_altitude_m.map(|h| AltitudeEvent {
        stop_alt_m: h,
        epoch0,
        frame: TerrestrialFrame::new(cfg.use_eop),
    });
    let mut events: Vec<&mut dyn Event<ORBIT_STATE_DIM>> = stop_event
        .iter_mut()
        .map(|ev| ev as &mut dyn Event<ORBIT_STATE_DIM>)
        .collect();
    let outcome = integrate(
        &mut dyn_,
        0.0,
        y0,
        cfg.duration_s,
        &opts,
        &mut events,
        &mut on_step,
    )?;
    let y = outcome.y;
    if traj
        .t_s
        .last()
        .map(|t| (outcome.t - t).abs() > 1e-9)
        .unwrap_or(true)
    {
        let alt = alt_of(outcome.t, &y);
        traj.push(outcome.t, &y, alt);
    }
    if !y.iter().all(|x| x.is_finite()) {
        return Err(crate::error::DeorbitError::Integration(
            "non-finite final state".into(),
        ));
    }
    Ok(PropagationResult {
        trajectory: traj,
        reentry_time_s: outcome.terminated_by.map(|_| outcome.t),
        final_t_s: outcome.t,
        final_state: [y[0], y[1], y[2], y[3], y[4], y[5], y[6]],
        n_steps: outcome.n_steps,
        n_evals: outcome.n_evals,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn breakpoints_land_on_utc_midnights() {
        let e = Epoch::from_iso("2018-01-01T18:00:00Z").unwrap();
        let b = index_breakpoints(&e, 3.0 * 86_400.0, 86_400.0);
        assert_eq!(b.len(), 3);
        assert!((b[0] - 21_600.0).abs() < 1e-6);
        assert!((b[1] - b[0] - 86_400.0).abs() < 1e-6);
    }
}

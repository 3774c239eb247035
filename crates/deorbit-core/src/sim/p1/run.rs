//! The P1 run loop: the 5 s duty cycle (torquers on, then the magnetometer window), sensors, the
//! field-tracker control law, the thrust on/off rule and the coupled RK4 integration, wired on the
//! sampled-data loop (`sim::sampled`): the plant integrates the coupled dynamics, the controller is
//! the flight software (sensors, tracker or B-dot, thrust rule, engine bookkeeping), the recorder
//! the output.
//!
//! Timeline of one cycle k, t_k = k·(torquer_on_s + measure_s):
//! * [t_k, t_k + torquer_on_s): the dipole commanded at the end of the previous window is applied
//!   (per-axis saturated); the thruster state chosen at that same instant is held;
//! * [t_k + torquer_on_s, t_{k+1}): torquers off (dipole 0) while the magnetometer measures;
//! * at t_{k+1}: the magnetometer, gyro and GPS are sampled; the tracker computes the next dipole
//!   and the thrust rule (onboard field model at the GPS position, LVLH_P1 x-component > 0) the next
//!   thruster state. An initial measurement at t = 0 sets the first cycle's commands.

use crate::constants::{DAY_S, R_EARTH_EQ_M};
use crate::dynamics::forces::{
    geodetic_altitude_m, pole_gcrf, Actuation, BallisticSource, DragForce, GravityForce,
    MagneticTorque, ThrustForce,
};
use crate::environment::magnetic::MagneticField;
use crate::error::{DeorbitError, Result};
use crate::frames::{KeplerElements, TerrestrialFrame};
use crate::gnc::attitude::{
    quat_from_dcm, quat_identity, quat_normalize, quat_x_axis_at_angle, Quat,
};
use crate::gnc::bdot::BDot;
use crate::gnc::duty_cycle::{DutyCycle, DutyPhase};
use crate::gnc::field_tracker::{tracking_error_deg, FieldTracker, TrackerMode};
use crate::gnc::thrust_logic::{b_lvlh_p1, thrust_on_from_lvlh};
use crate::integrate::rk4_step;
use crate::sim::config::check_start_altitude;
use crate::sim::environment::Environment;
use crate::sim::p1::config::{AttitudeMode, ControlLaw, P1Config};
use crate::sim::p1::dynamics::{P1Dynamics, P1State, StepInputs};
use crate::sim::sampled::{
    run_sampled_loop, Controller, Phase, Plant, Recorder, StepEnd, Timeline,
};
use crate::spacecraft::{Gps, Magnetometer, Magnetorquers, RateGyro, Rng, Thruster, ThrusterState};
use crate::time::Epoch;
use crate::{Matrix3, Vector3};
use std::sync::Arc;

/// Sampled time series (one row per output sample).
#[allow(non_snake_case)]
#[derive(Clone, Debug, Default)]
pub struct P1Series {
    pub t_s: Vec<f64>,
    pub r_gcrf_m: Vec<[f64; 3]>,
    pub v_gcrf_m_s: Vec<[f64; 3]>,
    pub quaternion: Vec<[f64; 4]>,
    pub omega_body_rad_s: Vec<[f64; 3]>,
    pub dipole_A_m2: Vec<[f64; 3]>,
    pub b_body_T: Vec<[f64; 3]>,
    pub thruster_on: Vec<bool>,
    pub tracking_error_deg: Vec<f64>,
    pub b_lvlh_x_T: Vec<f64>,
    pub altitude_m: Vec<f64>,
    pub mass_kg: Vec<f64>,
}

/// Scalar results of a run.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct P1Summary {
    pub deorbited: bool,
    pub deorbit_time_s: Option<f64>,
    pub end_time_s: f64,
    pub initial_perigee_altitude_m: f64,
    pub final_perigee_altitude_m: f64,
    pub final_apogee_altitude_m: f64,
    pub final_altitude_m: f64,
    pub tracking_error_deg_median_after_1d: Option<f64>,
    pub tracking_error_deg_max_after_1d: Option<f64>,
    pub thruster_on_time_s: f64,
    pub thruster_duty_fraction: f64,
    pub thruster_exhausted: bool,
    pub propellant_used_kg: f64,
    pub cycles: u64,
    pub steps: u64,
}

/// What the run loop knows at a cycle boundary, for one output row.
#[allow(non_snake_case)]
struct Sample<'a> {
    t: f64,
    y: &'a P1State,
    a_bg: Matrix3,
    b_gcrf_T: Vector3,
    dipole: Vector3,
    thrust_on: bool,
    b_lvlh_x: f64,
    alt_m: f64,
    full_attitude: bool,
}

impl P1Series {
    /// Appends one row; returns the tracking error (deg).
    fn push(&mut self, s: Sample) -> f64 {
        let y = s.y;
        let b_body = s.a_bg * s.b_gcrf_T;
        let err = tracking_error_deg(&b_body);
        let q = if s.full_attitude {
            [y[6], y[7], y[8], y[9]]
        } else {
            let q = quat_of(&s.a_bg);
            [q[0], q[1], q[2], q[3]]
        };
        self.t_s.push(s.t);
        self.r_gcrf_m.push([y[0], y[1], y[2]]);
        self.v_gcrf_m_s.push([y[3], y[4], y[5]]);
        self.quaternion.push(q);
        self.omega_body_rad_s.push([y[10], y[11], y[12]]);
        self.dipole_A_m2.push([s.dipole.x, s.dipole.y, s.dipole.z]);
        self.b_body_T.push([b_body.x, b_body.y, b_body.z]);
        self.thruster_on.push(s.thrust_on);
        self.tracking_error_deg.push(err);
        self.b_lvlh_x_T.push(s.b_lvlh_x);
        self.altitude_m.push(s.alt_m);
        self.mass_kg.push(y[13]);
        err
    }
}

#[derive(Clone, Debug, Default)]
pub struct P1Result {
    pub series: P1Series,
    pub summary: P1Summary,
}

/// The field model evaluated along the orbit with its own Earth-orientation cache.
struct FieldEval {
    epoch0: Epoch,
    frame: TerrestrialFrame,
    field: Arc<dyn MagneticField>,
}

impl FieldEval {
    /// (b_gcrf_T, dcm_itrf_gcrf) at t for a GCRF position.
    fn at(&mut self, t: f64, r_gcrf: &Vector3) -> (Vector3, Matrix3) {
        let e = self.epoch0.plus_seconds(t);
        let dcm = self.frame.dcm_itrf_gcrf(&e);
        let b_itrf = self.field.field_itrf_T(&e, &(dcm * r_gcrf));
        (dcm.transpose() * b_itrf, dcm)
    }
}

fn vec3(y: &P1State, k: usize) -> Vector3 {
    Vector3::new(y[k], y[k + 1], y[k + 2])
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

fn perigee_apogee_alt(r: &Vector3, v: &Vector3, mu: f64) -> (f64, f64) {
    match KeplerElements::from_state(r, v, mu) {
        Ok(el) => (
            el.perigee_radius_m() - R_EARTH_EQ_M,
            el.apogee_radius_m() - R_EARTH_EQ_M,
        ),
        Err(_) => (f64::NAN, f64::NAN),
    }
}

/// Initial quaternion: explicit, or body +x at the given angle from the field direction.
fn initial_quaternion(cfg: &P1Config, b_gcrf: &Vector3) -> Result<Quat> {
    match cfg.attitude.quaternion {
        Some(q) => quat_normalize(&nalgebra::Vector4::from(q)),
        None => quat_x_axis_at_angle(b_gcrf, cfg.attitude.initial_error_rad),
    }
}

/// Quaternion of an attitude matrix for output (identity if the matrix is degenerate).
fn quat_of(a: &Matrix3) -> Quat {
    quat_from_dcm(a).unwrap_or_else(|_| quat_identity())
}

/// The plant: the coupled dynamics integrated with RK4, with the truth field evaluated once per
/// step (at the step end, at a predicted position) and the stop altitude checked after each step.
struct P1Plant {
    dynamics: P1Dynamics<P1Forces>,
    truth: FieldEval,
    epoch0: Epoch,
    stop_altitude_m: f64,
    /// Field, Earth orientation and altitude at the current time.
    b_now: Vector3,
    dcm_now: Matrix3,
    alt_now: f64,
}

/// Largest body rotation (rad) one RK4 step may take: a step of length h is split into
/// ⌈|ω| h / MAX_ROTATION_PER_STEP_RAD⌉ equal steps when the body spins fast. RK4 on the attitude
/// kinematics (eigenvalues ±i|ω|/2) is stable up to |ω| h ≈ 5.7 but loses accuracy long before;
/// at 0.5 rad its local error is ≈ (|ω|h/2)^5/120 ≈ 8e-6 rad per step. The nominal tracking runs
/// (|ω| ≲ 0.02 rad/s, h ≤ 4 s) never split.
pub const MAX_ROTATION_PER_STEP_RAD: f64 = 0.5;

/// Most sub-steps one step may be split into (a rate of 10 rad/s with 4 s steps needs 80).
pub const MAX_SPLIT: usize = 1000;

impl P1Plant {
    /// One RK4 step of length h (no splitting).
    fn rk4_step(&mut self, t: f64, y: &P1State, h: f64, u: &Actuation) -> Result<StepEnd<P1State>> {
        let r = vec3(y, 0);
        let v = vec3(y, 3);
        let sys = &mut self.dynamics;
        // predicted end position (the field there is interpolated over the step)
        let a_grav = sys.env.gravity.acceleration(&r, &sys.step.pole_gcrf);
        let r_pred = r + v * h + a_grav * (0.5 * h * h);
        // the rotation vector at the step start first: the frame's interpolation interval then
        // moves forward only (no recomputation when a step crosses a node)
        let epoch_start = self.epoch0.plus_seconds(t);
        let omega_earth_gcrf = self.truth.frame.omega_earth_gcrf(&epoch_start);
        let (b_end, dcm_end) = self.truth.at(t + h, &r_pred);
        sys.step = StepInputs {
            t_start: t,
            t_end: t + h,
            b_start_gcrf_T: self.b_now,
            b_end_gcrf_T: b_end,
            dcm_itrf_gcrf: self.dcm_now,
            pole_gcrf: pole_gcrf(&self.dcm_now),
            omega_earth_gcrf,
            epoch_start,
        };
        sys.actuation = *u;
        let mut y_new = rk4_step(sys, t, y, h);
        if !y_new.iter().all(|x| x.is_finite()) {
            return Err(DeorbitError::Integration(format!(
                "non-finite state at t = {:.1} s",
                t + h
            )));
        }
        let alt_new = geodetic_altitude_m(&vec3(&y_new, 0), &pole_gcrf(&dcm_end));
        if alt_new <= self.stop_altitude_m {
            let w =
                ((self.alt_now - self.stop_altitude_m) / (self.alt_now - alt_new)).clamp(0.0, 1.0);
            // the state at the crossing (t + w h), linear within the step, as the loop expects
            let mut y_stop = y + (y_new - y) * w;
            if sys.mode == AttitudeMode::Full {
                let qn = y_stop.fixed_rows::<4>(6).normalize();
                y_stop.fixed_rows_mut::<4>(6).copy_from(&qn);
            }
            self.alt_now = geodetic_altitude_m(&vec3(&y_stop, 0), &pole_gcrf(&dcm_end));
            self.b_now = b_end;
            return Ok(StepEnd::Stop {
                t_s: t + w * h,
                y: y_stop,
            });
        }
        if sys.mode == AttitudeMode::Full {
            let qn = y_new.fixed_rows::<4>(6).normalize();
            y_new.fixed_rows_mut::<4>(6).copy_from(&qn);
        }
        self.alt_now = alt_new;
        self.b_now = b_end;
        self.dcm_now = dcm_end;
        Ok(StepEnd::Continue(y_new))
    }
}

impl Plant for P1Plant {
    type State = P1State;
    type Input = Actuation;

    fn step(&mut self, t: f64, y: &P1State, h: f64, u: &Actuation) -> Result<StepEnd<P1State>> {
        let spin = if self.dynamics.mode == AttitudeMode::Full {
            vec3(y, 10).norm() * h
        } else {
            0.0
        };
        if spin <= MAX_ROTATION_PER_STEP_RAD {
            return self.rk4_step(t, y, h, u);
        }
        let n = ((spin / MAX_ROTATION_PER_STEP_RAD).ceil() as usize).min(MAX_SPLIT);
        let dh = h / n as f64;
        let mut y_k = *y;
        for k in 0..n {
            match self.rk4_step(t + k as f64 * dh, &y_k, dh, u)? {
                StepEnd::Continue(y_next) => y_k = y_next,
                stop @ StepEnd::Stop { .. } => return Ok(stop),
            }
        }
        Ok(StepEnd::Continue(y_k))
    }
}

/// What the flight software decides at a sample.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug)]
struct P1Command {
    dipole_A_m2: Vector3,
    thrust_on: bool,
    b_lvlh_x_T: f64,
}

/// The flight software: sensors, the tracker (or B-dot), the thrust rule and the engine's
/// on-time bookkeeping.
struct P1Controller {
    magnetometer: Magnetometer,
    gyro: RateGyro,
    gps: Gps,
    tracker: FieldTracker,
    bdot: BDot,
    torquers: Magnetorquers,
    law: ControlLaw,
    detumble_until_rad_s: Option<f64>,
    detumbling: bool,
    mode: AttitudeMode,
    onboard: FieldEval,
    /// The onboard model is the truth model and GPS is exact: reuse the truth field.
    onboard_is_exact: bool,
    thruster: Thruster,
    thruster_state: ThrusterState,
    enforce_lifetime: bool,
    propellant_depletion: bool,
}

impl Controller<P1Plant> for P1Controller {
    type Command = P1Command;

    fn sample(&mut self, t: f64, y: &P1State, plant: &P1Plant) -> Result<P1Command> {
        let r = vec3(y, 0);
        let v = vec3(y, 3);
        let a_bg = plant.dynamics.attitude(t, y);
        let b_meas = self.magnetometer.sample(&a_bg, &plant.b_now);
        let w_meas = self.gyro.sample(&vec3(y, 10));
        if self.detumbling && self.law != ControlLaw::BDot {
            if let Some(limit) = self.detumble_until_rad_s {
                self.detumbling = w_meas.norm() >= limit;
            }
        }
        let dipole = match self.mode {
            AttitudeMode::IdealTracking => Vector3::zeros(),
            AttitudeMode::Full if self.detumbling => self.bdot.command(&b_meas),
            AttitudeMode::Full => self.torquers.clip(&self.tracker.command(&b_meas, &w_meas)),
        };
        let (r_gps, v_gps) = self.gps.sample(&r, &v);
        let b_onboard = if self.onboard_is_exact {
            plant.b_now
        } else {
            self.onboard.at(t, &r_gps).0
        };
        let b_lvlh = b_lvlh_p1(&b_onboard, &r_gps, &v_gps).unwrap_or_else(|_| Vector3::zeros());
        Ok(P1Command {
            dipole_A_m2: dipole,
            thrust_on: thrust_on_from_lvlh(&b_lvlh) && self.thruster_state.available(),
            b_lvlh_x_T: b_lvlh.x,
        })
    }

    /// The phases of the duty cycle: torquers on, then the magnetometer window (torquers off). The
    /// thruster state chosen at the sample holds over the whole cycle.
    fn input(&self, c: &P1Command, phase: usize) -> Actuation {
        Actuation {
            dipole_body_A_m2: match DutyCycle::PHASES[phase] {
                DutyPhase::Actuating => c.dipole_A_m2,
                DutyPhase::Measuring => Vector3::zeros(),
            },
            thrust_N: if c.thrust_on {
                self.thruster.thrust_N
            } else {
                0.0
            },
            mass_flow_kg_s: if c.thrust_on && self.propellant_depletion {
                self.thruster.mass_flow_kg_s()
            } else {
                0.0
            },
            cb_m2_kg: 0.0,
        }
    }

    fn after_step(&mut self, c: &P1Command, _phase: usize, dt_s: f64) {
        if c.thrust_on {
            self.thruster_state
                .record_firing(&self.thruster, dt_s, self.enforce_lifetime);
        }
    }
}

/// The output: a row every sample interval (at cycle boundaries) and the tracking statistics
/// after the first day.
struct P1Recorder {
    series: P1Series,
    next_sample_s: f64,
    interval_s: f64,
    full_attitude: bool,
    after_1d: Vec<f64>,
    max_after_1d: Option<f64>,
}

impl P1Recorder {
    fn push(&mut self, t: f64, y: &P1State, c: &P1Command, plant: &P1Plant) -> f64 {
        self.series.push(Sample {
            t,
            y,
            a_bg: plant.dynamics.attitude(t, y),
            b_gcrf_T: plant.b_now,
            dipole: c.dipole_A_m2,
            thrust_on: c.thrust_on,
            b_lvlh_x: c.b_lvlh_x_T,
            alt_m: plant.alt_now,
            full_attitude: self.full_attitude,
        })
    }
}

impl Recorder<P1Plant, P1Controller> for P1Recorder {
    fn at_sample(&mut self, t: f64, y: &P1State, c: &P1Command, plant: &P1Plant) {
        if t + 1e-9 >= self.next_sample_s {
            let err = self.push(t, y, c, plant);
            if t >= DAY_S {
                self.after_1d.push(err);
                self.max_after_1d = Some(self.max_after_1d.map_or(err, |m| m.max(err)));
            }
            self.next_sample_s += self.interval_s;
        }
    }
}

/// The force models of P1, in the order they are summed: magnetic torque (zero without a full
/// attitude), gravity with the gradient torque, drag on the attitude-dependent geometry, thrust.
type P1Forces = (MagneticTorque, GravityForce, DragForce, ThrustForce);

fn p1_forces(cfg: &P1Config) -> Result<P1Forces> {
    let full = cfg.attitude.mode == AttitudeMode::Full;
    Ok((
        MagneticTorque,
        GravityForce {
            gradient_torque: full && cfg.spacecraft.gravity_gradient_torque,
        },
        DragForce::new(BallisticSource::Geometry {
            geometry: cfg.spacecraft.geometry()?,
            cd: cfg.spacecraft.cd,
            torque: full && cfg.spacecraft.aero_torque,
        }),
        ThrustForce {
            model: cfg.thruster.thrust_model,
        },
    ))
}

/// Runs one P1 simulation. `progress(fraction)` is called every few thousand cycles; returning
/// `false` cancels the run with an error.
pub fn simulate_p1(cfg: &P1Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<P1Result> {
    cfg.validate()?;
    let epoch0 = cfg.orbit.epoch;
    let sim = &cfg.simulation;
    let end_epoch = epoch0.plus_seconds(sim.duration_s);
    let env = Arc::new(Environment::build(&cfg.environment, &epoch0, &end_epoch)?);
    let truth_field = env
        .magnetic_field
        .clone()
        .expect("validated: P1 has a field");
    let onboard_field = env.onboard_field.clone().expect("built with the truth");
    let mu = env.gravity.mu_m3_s2;
    let (r0, v0) = (cfg.orbit.r(), cfg.orbit.v());

    let mut truth = FieldEval {
        epoch0,
        frame: env.frame(),
        field: truth_field,
    };
    let (b0, dcm0) = truth.at(0.0, &r0);
    let q0 = initial_quaternion(cfg, &b0)?;
    let mass = cfg.spacecraft.mass_properties()?;
    let mut y = P1State::zeros();
    y.fixed_rows_mut::<3>(0).copy_from(&r0);
    y.fixed_rows_mut::<3>(3).copy_from(&v0);
    y.fixed_rows_mut::<4>(6).copy_from(&q0);
    y.fixed_rows_mut::<3>(10)
        .copy_from(&Vector3::from(cfg.attitude.rate_rad_s));
    y[13] = mass.mass_kg();

    let ctl = &cfg.control;
    let sen = &cfg.sensors;
    let seed = sim.seed;
    let torquers = Magnetorquers::new(ctl.dipole_max_A_m2)?;
    let duty = DutyCycle::new(ctl.torquer_on_s, ctl.measure_s)?;
    let tracker_mode = match ctl.law {
        ControlLaw::Magnetometer => TrackerMode::MagnetometerOnly,
        ControlLaw::Gyro | ControlLaw::BDot => TrackerMode::Gyro,
    };
    let mut controller = P1Controller {
        magnetometer: Magnetometer::isotropic(
            Vector3::from(sen.magnetometer_bias_T),
            sen.magnetometer_noise_T,
            Rng::derive(seed, 1),
        )?,
        gyro: RateGyro::isotropic(
            Vector3::from(sen.gyro_bias_rad_s),
            sen.gyro_noise_rad_s,
            Rng::derive(seed, 2),
        )?,
        gps: Gps::new(
            Vector3::repeat(sen.gps_position_noise_m),
            Vector3::repeat(sen.gps_velocity_noise_m_s),
            Rng::derive(seed, 3),
        )?,
        tracker: FieldTracker::new(ctl.k1, ctl.k2, tracker_mode, duty.period_s())?,
        bdot: BDot::new(ctl.bdot_gain, duty.period_s(), torquers.clone())?,
        torquers,
        law: ctl.law,
        detumble_until_rad_s: ctl.detumble_until_rad_s,
        detumbling: ctl.law == ControlLaw::BDot || ctl.detumble_until_rad_s.is_some(),
        mode: cfg.attitude.mode,
        onboard: FieldEval {
            epoch0,
            frame: env.frame(),
            field: onboard_field,
        },
        onboard_is_exact: env.onboard_is_truth
            && sen.gps_position_noise_m == 0.0
            && sen.gps_velocity_noise_m_s == 0.0,
        thruster: cfg.thruster.thruster()?,
        thruster_state: ThrusterState::new(),
        enforce_lifetime: cfg.thruster.enforce_lifetime(),
        propellant_depletion: cfg.thruster.propellant_depletion,
    };

    let mut plant = P1Plant {
        dynamics: P1Dynamics {
            env: env.clone(),
            forces: p1_forces(cfg)?,
            mass: mass.clone(),
            mode: cfg.attitude.mode,
            step: StepInputs {
                t_start: 0.0,
                t_end: 0.0,
                b_start_gcrf_T: b0,
                b_end_gcrf_T: b0,
                dcm_itrf_gcrf: dcm0,
                pole_gcrf: pole_gcrf(&dcm0),
                omega_earth_gcrf: truth.frame.omega_earth_gcrf(&epoch0),
                epoch_start: epoch0,
            },
            actuation: Actuation::default(),
        },
        epoch0,
        stop_altitude_m: sim.stop_altitude_m,
        b_now: b0,
        dcm_now: dcm0,
        alt_now: geodetic_altitude_m(&r0, &pole_gcrf(&dcm0)),
        truth,
    };
    check_start_altitude(plant.alt_now, sim.stop_altitude_m)?;
    let full_attitude = cfg.attitude.mode == AttitudeMode::Full;
    let mut recorder = P1Recorder {
        series: P1Series::default(),
        next_sample_s: 0.0,
        interval_s: sim.sample_interval_s,
        full_attitude,
        after_1d: Vec::new(),
        max_after_1d: None,
    };
    let timeline = Timeline {
        phases: vec![
            Phase {
                duration_s: duty.torquer_on_s(),
                steps: sim.substeps_torquer,
            },
            Phase {
                duration_s: duty.measure_s(),
                steps: sim.substeps_measure,
            },
        ],
        duration_s: sim.duration_s,
        progress_every_cycles: 2000,
    };
    let outcome = run_sampled_loop(
        &mut plant,
        &mut controller,
        &mut recorder,
        &timeline,
        y,
        progress,
    )?;
    if outcome.stopped_at_s.is_some() {
        progress(1.0);
    }

    let (peri0, _) = perigee_apogee_alt(&r0, &v0, mu);
    let t = outcome.t_s;
    let y = outcome.y;
    let (peri, apo) = perigee_apogee_alt(&vec3(&y, 0), &vec3(&y, 3), mu);
    let ts = &controller.thruster_state;
    let end_time_s = outcome.stopped_at_s.unwrap_or(t);
    let summary = P1Summary {
        deorbited: outcome.stopped_at_s.is_some(),
        deorbit_time_s: outcome.stopped_at_s,
        end_time_s,
        initial_perigee_altitude_m: peri0,
        final_perigee_altitude_m: peri,
        final_apogee_altitude_m: apo,
        final_altitude_m: plant.alt_now,
        tracking_error_deg_median_after_1d: median(&mut recorder.after_1d),
        tracking_error_deg_max_after_1d: recorder.max_after_1d,
        thruster_on_time_s: ts.on_time_s,
        thruster_duty_fraction: if end_time_s > 0.0 {
            ts.on_time_s / end_time_s
        } else {
            0.0
        },
        thruster_exhausted: ts.exhausted,
        propellant_used_kg: if cfg.thruster.propellant_depletion {
            mass.mass_kg() - y[13]
        } else {
            ts.propellant_used_kg(&controller.thruster)
        },
        cycles: outcome.cycles,
        steps: outcome.steps,
    };
    // final row
    if recorder
        .series
        .t_s
        .last()
        .map(|s| t - s > 1e-9)
        .unwrap_or(true)
    {
        recorder.push(t, &y, &outcome.command, &plant);
    }
    Ok(P1Result {
        series: recorder.series,
        summary,
    })
}

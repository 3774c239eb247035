//! The P1 run loop: the 5 s duty cycle (torquers on, then the magnetometer window), sensors, the
//! field-tracker control law, the thrust on/off rule and the coupled RK4 integration.
//!
//! Timeline of one cycle k, t_k = k·(torquer_on_s + measure_s):
//! * [t_k, t_k + torquer_on_s): the dipole commanded at the end of the previous window is applied
//!   (per-axis saturated); the thruster state chosen at that same instant is held;
//! * [t_k + torquer_on_s, t_{k+1}): torquers off (dipole 0) while the magnetometer measures;
//! * at t_{k+1}: the magnetometer, gyro and GPS are sampled; the tracker computes the next dipole
//!   and the thrust rule (onboard field model at the GPS position, LVLH_P1 x-component > 0) the next
//!   thruster state. An initial measurement at t = 0 sets the first cycle's commands.

use crate::constants::R_EARTH_EQ_M;
use crate::dynamics::orbit::geodetic_altitude_m;
use crate::environment::gravity::Gravity;
use crate::environment::magnetic::MagneticField;
use crate::error::{DeorbitError, Result};
use crate::frames::{KeplerElements, TerrestrialFrame};
use crate::gnc::attitude::{
    quat_from_dcm, quat_identity, quat_normalize, quat_x_axis_at_angle, Quat,
};
use crate::gnc::bdot::BDot;
use crate::gnc::field_tracker::{tracking_error_deg, FieldTracker, TrackerMode};
use crate::gnc::thrust_logic::b_lvlh_p1;
use crate::integrate::rk4_step;
use crate::sim::models::{
    build_atmosphere, build_magnetic_field, build_space_weather, check_space_weather_coverage,
};
use crate::sim::p1::config::{AttitudeMode, ControlLaw, InitialAttitude, P1Config};
use crate::sim::p1::dynamics::{P1Dynamics, P1State, StepInputs};
use crate::spacecraft::{Gps, Magnetometer, Magnetorquers, RateGyro, Rng, ThrusterState};
use crate::time::Epoch;
use crate::{Matrix3, Vector3};
use std::sync::Arc;

/// Sampled time series (one row per output sample).
#[derive(Clone, Debug, Default)]
pub struct P1Series {
    pub t_s: Vec<f64>,
    pub r_gcrf_m: Vec<[f64; 3]>,
    pub v_gcrf_m_s: Vec<[f64; 3]>,
    pub quaternion: Vec<[f64; 4]>,
    pub omega_body_rad_s: Vec<[f64; 3]>,
    pub dipole_a_m2: Vec<[f64; 3]>,
    pub b_body_t: Vec<[f64; 3]>,
    pub thruster_on: Vec<bool>,
    pub tracking_error_deg: Vec<f64>,
    pub b_lvlh_x_t: Vec<f64>,
    pub altitude_m: Vec<f64>,
    pub mass_kg: Vec<f64>,
}

/// Scalar results of a run.
#[derive(Clone, Debug, Default)]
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
struct Sample<'a> {
    t: f64,
    y: &'a P1State,
    a_bg: Matrix3,
    b_gcrf_t: Vector3,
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
        let b_body = s.a_bg * s.b_gcrf_t;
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
        self.dipole_a_m2.push([s.dipole.x, s.dipole.y, s.dipole.z]);
        self.b_body_t.push([b_body.x, b_body.y, b_body.z]);
        self.thruster_on.push(s.thrust_on);
        self.tracking_error_deg.push(err);
        self.b_lvlh_x_t.push(s.b_lvlh_x);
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

struct FieldEval {
    epoch0: Epoch,
    frame: TerrestrialFrame,
    field: Arc<dyn MagneticField>,
}

impl FieldEval {
    /// (b_gcrf_t, dcm_itrf_gcrf) at t for a GCRF position.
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
fn initial_quaternion(init: &InitialAttitude, b_gcrf: &Vector3) -> Result<Quat> {
    match init {
        InitialAttitude::Quaternion(q) => quat_normalize(q),
        InitialAttitude::ErrorAngle(angle) => quat_x_axis_at_angle(b_gcrf, *angle),
    }
}

/// Quaternion of an attitude matrix for output (identity if the matrix is degenerate).
fn quat_of(a: &Matrix3) -> Quat {
    quat_from_dcm(a).unwrap_or_else(|_| quat_identity())
}

/// Runs one P1 simulation. `progress(fraction)` is called every few thousand cycles; returning
/// `false` cancels the run with an error.
pub fn simulate_p1(cfg: &P1Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<P1Result> {
    cfg.validate()?;
    let truth_field = build_magnetic_field(&cfg.magnetic_field, &cfg.epoch)?;
    let end_epoch = cfg.epoch.plus_seconds(cfg.duration_s);
    build_magnetic_field(&cfg.magnetic_field, &end_epoch)?;
    let same_onboard = cfg.onboard_field == cfg.magnetic_field;
    let onboard_field = if same_onboard {
        truth_field.clone()
    } else {
        build_magnetic_field(&cfg.onboard_field, &cfg.epoch)?
    };
    let atmosphere = build_atmosphere(&cfg.atmosphere)?;
    let space_weather = build_space_weather(&cfg.space_weather)?;
    if atmosphere.as_ref().is_some_and(|a| a.uses_space_weather()) {
        check_space_weather_coverage(space_weather.as_ref(), &cfg.epoch, &end_epoch)?;
    }
    let gravity = Gravity::new(cfg.gravity);
    let mu = gravity.mu_m3_s2;

    let mut truth = FieldEval {
        epoch0: cfg.epoch,
        frame: TerrestrialFrame::new(cfg.use_eop),
        field: truth_field,
    };
    let mut onboard = FieldEval {
        epoch0: cfg.epoch,
        frame: TerrestrialFrame::new(cfg.use_eop),
        field: onboard_field,
    };

    let torquers = Magnetorquers::new(cfg.dipole_max_a_m2)?;
    let mut magnetometer = Magnetometer::isotropic(
        cfg.magnetometer_bias_t,
        cfg.magnetometer_sigma_t,
        Rng::derive(cfg.seed, 1),
    )?;
    let mut gyro = RateGyro::isotropic(
        cfg.gyro_bias_rad_s,
        cfg.gyro_sigma_rad_s,
        Rng::derive(cfg.seed, 2),
    )?;
    let mut gps = Gps::new(
        Vector3::repeat(cfg.gps_sigma_m),
        Vector3::repeat(cfg.gps_sigma_m_s),
        Rng::derive(cfg.seed, 3),
    )?;
    let noiseless_gps = cfg.gps_sigma_m == 0.0 && cfg.gps_sigma_m_s == 0.0;
    let mode = match cfg.law {
        ControlLaw::Magnetometer => TrackerMode::MagnetometerOnly,
        ControlLaw::Gyro | ControlLaw::BDot => TrackerMode::Gyro,
    };
    let mut tracker = FieldTracker::new(cfg.k1, cfg.k2, mode, cfg.cycle_s())?;
    let mut bdot = BDot::new(cfg.bdot_gain, cfg.cycle_s(), torquers.clone())?;
    let mut detumbling = cfg.law == ControlLaw::BDot || cfg.detumble_until_rad_s.is_some();
    let mut thruster_state = ThrusterState::new();

    // initial state
    let (b0, dcm0) = truth.at(0.0, &cfg.r0_gcrf_m);
    let q0 = initial_quaternion(&cfg.initial_attitude, &b0)?;
    let mut y = P1State::zeros();
    y.fixed_rows_mut::<3>(0).copy_from(&cfg.r0_gcrf_m);
    y.fixed_rows_mut::<3>(3).copy_from(&cfg.v0_gcrf_m_s);
    y.fixed_rows_mut::<4>(6).copy_from(&q0);
    y.fixed_rows_mut::<3>(10).copy_from(&cfg.omega0_body_rad_s);
    y[13] = cfg.mass.mass_kg();

    let pole_of = |dcm: &Matrix3| Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)]);
    let mut sys = P1Dynamics {
        mass: cfg.mass.clone(),
        geometry: cfg.geometry.clone(),
        cd: cfg.cd,
        aero_torque: cfg.aero_torque,
        gravity,
        gravity_gradient: cfg.gravity_gradient,
        atmosphere,
        space_weather,
        thrust_model: cfg.thrust_model,
        mode: cfg.attitude_mode,
        step: StepInputs {
            t_start: 0.0,
            t_end: 0.0,
            b_start_gcrf_t: b0,
            b_end_gcrf_t: b0,
            dipole_body_a_m2: Vector3::zeros(),
            thrust_n: 0.0,
            mass_flow_kg_s: 0.0,
            dcm_itrf_gcrf: dcm0,
            pole_gcrf: pole_of(&dcm0),
            epoch_start: cfg.epoch,
        },
    };

    let (peri0, _) = perigee_apogee_alt(&cfg.r0_gcrf_m, &cfg.v0_gcrf_m_s, mu);
    let mut series = P1Series::default();
    let mut summary = P1Summary {
        initial_perigee_altitude_m: peri0,
        ..Default::default()
    };

    // measurement + decisions at time t with the current truth field b_now
    let mut b_now = b0;
    let mut dcm_now = dcm0;
    let mut measure = |t: f64,
                       y: &P1State,
                       b_now: &Vector3,
                       sys: &P1Dynamics,
                       tracker: &mut FieldTracker,
                       thruster_state: &ThrusterState|
     -> (Vector3, bool, f64) {
        let r = vec3(y, 0);
        let v = vec3(y, 3);
        let a_bg = sys.attitude(t, y);
        let b_meas = magnetometer.sample(&a_bg, b_now);
        let w_meas = gyro.sample(&vec3(y, 10));
        if detumbling && cfg.law != ControlLaw::BDot {
            if let Some(limit) = cfg.detumble_until_rad_s {
                detumbling = w_meas.norm() >= limit;
            }
        }
        let m_cmd = match cfg.attitude_mode {
            AttitudeMode::IdealTracking => Vector3::zeros(),
            AttitudeMode::Full if detumbling => bdot.command(&b_meas),
            AttitudeMode::Full => torquers.clip(&tracker.command(&b_meas, &w_meas)),
        };
        let (r_gps, v_gps) = gps.sample(&r, &v);
        let b_onboard = if same_onboard && noiseless_gps {
            *b_now
        } else {
            onboard.at(t, &r_gps).0
        };
        let bx = b_lvlh_p1(&b_onboard, &r_gps, &v_gps)
            .map(|b| b.x)
            .unwrap_or(0.0);
        (m_cmd, bx > 0.0 && thruster_state.available(), bx)
    };

    let cycle = cfg.cycle_s();
    let full_attitude = cfg.attitude_mode == AttitudeMode::Full;
    let n_cycles = (cfg.duration_s / cycle).ceil() as u64;
    let phases = [
        (cfg.torquer_on_s, cfg.substeps_torquer, true),
        (cfg.measure_s, cfg.substeps_measure, false),
    ];
    let mut next_sample = 0.0;
    let mut t = 0.0;
    let stop_alt = cfg.stop_altitude_m;
    let mut alt_now = geodetic_altitude_m(&cfg.r0_gcrf_m, &pole_of(&dcm0));
    let progress_every = 2000u64;
    let mut after_1d: Vec<f64> = Vec::new();
    let mut max_after_1d: f64 = f64::NAN;

    let (mut dipole, mut thrust_on, mut b_lvlh_x) =
        measure(0.0, &y, &b_now, &sys, &mut tracker, &thruster_state);

    'cycles: for k in 0..n_cycles {
        if k % progress_every == 0 && !progress(t / cfg.duration_s) {
            return Err(DeorbitError::Integration("cancelled".into()));
        }
        // sample output at cycle boundaries
        if t + 1e-9 >= next_sample {
            let err = series.push(Sample {
                t,
                y: &y,
                a_bg: sys.attitude(t, &y),
                b_gcrf_t: b_now,
                dipole,
                thrust_on,
                b_lvlh_x,
                alt_m: alt_now,
                full_attitude,
            });
            if t >= 86_400.0 {
                after_1d.push(err);
                max_after_1d = if max_after_1d.is_nan() {
                    err
                } else {
                    max_after_1d.max(err)
                };
            }
            next_sample += cfg.sample_interval_s;
        }
        let firing = thrust_on;
        let thrust_n = if firing { cfg.thruster.thrust_n } else { 0.0 };
        let flow = if firing && cfg.propellant_depletion {
            cfg.thruster.mass_flow_kg_s()
        } else {
            0.0
        };
        for (span, n_sub, torquers_on) in phases {
            let h = span / n_sub as f64;
            for _ in 0..n_sub {
                let r = vec3(&y, 0);
                let v = vec3(&y, 3);
                let a_grav = sys.gravity.acceleration(&r, &sys.step.pole_gcrf);
                let r_pred = r + v * h + a_grav * (0.5 * h * h);
                let (b_end, dcm_end) = truth.at(t + h, &r_pred);
                sys.step = StepInputs {
                    t_start: t,
                    t_end: t + h,
                    b_start_gcrf_t: b_now,
                    b_end_gcrf_t: b_end,
                    dipole_body_a_m2: if torquers_on {
                        dipole
                    } else {
                        Vector3::zeros()
                    },
                    thrust_n,
                    mass_flow_kg_s: flow,
                    dcm_itrf_gcrf: dcm_now,
                    pole_gcrf: pole_of(&dcm_now),
                    epoch_start: cfg.epoch.plus_seconds(t),
                };
                let y_new = rk4_step(&mut sys, t, &y, h);
                summary.steps += 1;
                if !y_new.iter().all(|x| x.is_finite()) {
                    return Err(DeorbitError::Integration(format!(
                        "non-finite state at t = {:.1} s",
                        t + h
                    )));
                }
                let alt_new = geodetic_altitude_m(&vec3(&y_new, 0), &pole_of(&dcm_end));
                if alt_new <= stop_alt {
                    let w = ((alt_now - stop_alt) / (alt_now - alt_new)).clamp(0.0, 1.0);
                    let t_cross = t + w * h;
                    summary.deorbited = true;
                    summary.deorbit_time_s = Some(t_cross);
                    if firing {
                        thruster_state.record_firing(
                            &cfg.thruster,
                            t_cross - t,
                            cfg.enforce_lifetime,
                        );
                    }
                    y = y_new;
                    t += h;
                    alt_now = alt_new;
                    b_now = b_end;
                    break 'cycles;
                }
                if firing {
                    thruster_state.record_firing(&cfg.thruster, h, cfg.enforce_lifetime);
                }
                y = y_new;
                if cfg.attitude_mode == AttitudeMode::Full {
                    let qn = y.fixed_rows::<4>(6).normalize();
                    y.fixed_rows_mut::<4>(6).copy_from(&qn);
                }
                t += h;
                alt_now = alt_new;
                b_now = b_end;
                dcm_now = dcm_end;
            }
        }
        summary.cycles += 1;
        let (m, on, bx) = measure(t, &y, &b_now, &sys, &mut tracker, &thruster_state);
        dipole = m;
        thrust_on = on;
        b_lvlh_x = bx;
        if t >= cfg.duration_s - 1e-9 {
            break;
        }
    }
    progress(1.0);
    let r = vec3(&y, 0);
    let v = vec3(&y, 3);
    let (peri, apo) = perigee_apogee_alt(&r, &v, mu);
    summary.end_time_s = summary.deorbit_time_s.unwrap_or(t);
    summary.final_perigee_altitude_m = peri;
    summary.final_apogee_altitude_m = apo;
    summary.final_altitude_m = alt_now;
    summary.tracking_error_deg_median_after_1d = median(&mut after_1d);
    summary.tracking_error_deg_max_after_1d = if max_after_1d.is_nan() {
        None
    } else {
        Some(max_after_1d)
    };
    summary.thruster_on_time_s = thruster_state.on_time_s;
    summary.thruster_duty_fraction = if summary.end_time_s > 0.0 {
        thruster_state.on_time_s / summary.end_time_s
    } else {
        0.0
    };
    summary.thruster_exhausted = thruster_state.exhausted;
    summary.propellant_used_kg = if cfg.propellant_depletion {
        cfg.mass.mass_kg() - y[13]
    } else {
        thruster_state.propellant_used_kg(&cfg.thruster)
    };
    // final row
    if series.t_s.last().map(|s| t - s > 1e-9).unwrap_or(true) {
        series.push(Sample {
            t,
            y: &y,
            a_bg: sys.attitude(t, &y),
            b_gcrf_t: b_now,
            dipole,
            thrust_on,
            b_lvlh_x,
            alt_m: alt_now,
            full_attitude,
        });
    }
    Ok(P1Result { series, summary })
}

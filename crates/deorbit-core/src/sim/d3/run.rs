//! The D3 dart attitude run (docs/models.md#d3-dart-attitude) on the sampled-data loop
//! (`sim::sampled`): the plant integrates orbit and attitude with RK4 under the held dipole and
//! boom targets; the flight software samples an ideal magnetometer and gyro every control period,
//! runs B-dot on the D3 torquers and commands the booms (timed plan, or deployment once the rate is
//! below the detumble threshold, the concept of operations).
//!
//! State (13): r_gcrf_m, v_gcrf_m_s, q (scalar last, GCRF → body), H_body (angular momentum about
//! the centre of mass in body axes). With the angular momentum as the state, a change of inertia
//! (a boom moving) conserves H and changes ω = J⁻¹H, as it should; the momentum of the strip's own
//! motion relative to the bus (1 cm/s) is neglected. Ḣ = τ − ω × H with τ = aerodynamic (facet
//! model) + gravity gradient + m × b. The translational acceleration is the environment's gravity
//! plus the facet model's drag force over the mass.
//!
//! Held over one step: the boom lengths (mass properties and facets; the booms move between
//! steps), the density (at the step start) and the dipole; the field is interpolated linearly
//! between the step's start and end.

use crate::dynamics::forces::{
    geodetic_altitude_m, pole_gcrf, Actuation, DragForce, ForceInput, ForceModel, GravityForce,
    MagneticTorque,
};
use crate::environment::magnetic::MagneticField;
use crate::error::{invalid, DeorbitError, Result};
use crate::frames::TerrestrialFrame;
use crate::gnc::attitude::{
    angle_between_rad, dcm_body_gcrf, quat_compose, quat_derivative, quat_from_axis_angle,
    quat_from_dcm, quat_normalize, Quat,
};
use crate::gnc::bdot::BDot;
use crate::integrate::{rk4_step, OdeSystem};
use crate::sim::d3::config::D3AttitudeConfig;
use crate::sim::d3::forces::DartDrag;
use crate::sim::environment::Environment;
use crate::sim::sampled::{
    run_sampled_loop, Controller, Phase, Plant, Recorder, StepEnd, Timeline,
};
use crate::spacecraft::dart::{Dart, DartState, N_BOOMS};
use crate::spacecraft::Magnetorquers;
use crate::time::Epoch;
use crate::{Matrix3, Vector3};
use nalgebra::{SVector, Vector4};
use std::sync::Arc;

pub const D3_STATE_DIM: usize = 13;
pub type D3State = SVector<f64, D3_STATE_DIM>;

/// Largest body rotation one RK4 step may take (rad), checked on the initial rate.
pub const MAX_ROTATION_PER_STEP_RAD: f64 = 0.5;

/// Sampled time series (one row per output sample).
#[allow(non_snake_case)]
#[derive(Clone, Debug, Default)]
pub struct D3Series {
    pub t_s: Vec<f64>,
    pub r_gcrf_m: Vec<[f64; 3]>,
    pub v_gcrf_m_s: Vec<[f64; 3]>,
    pub quaternion: Vec<[f64; 4]>,
    pub omega_body_rad_s: Vec<[f64; 3]>,
    pub boom_lengths_m: Vec<[f64; N_BOOMS]>,
    pub dipole_A_m2: Vec<[f64; 3]>,
    /// Angle between body +z and the velocity relative to the atmosphere (deg).
    pub velocity_error_deg: Vec<f64>,
    /// Angle between the line of the minimum principal axis of inertia and the local vertical
    /// (deg, 0–90).
    pub nadir_error_deg: Vec<f64>,
    pub altitude_m: Vec<f64>,
    pub density_kg_m3: Vec<f64>,
    pub aero_torque_N_m: Vec<f64>,
    pub gravity_gradient_torque_N_m: Vec<f64>,
    pub magnetic_torque_N_m: Vec<f64>,
    pub torquer_power_W: Vec<f64>,
}

/// Scalar results of a run.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct D3Summary {
    /// The rate is below the threshold at the end, and has been since `detumble_time_s`.
    pub detumbled: bool,
    /// First control sample with |ω| below the threshold (s).
    pub detumble_time_s: Option<f64>,
    pub initial_rate_rad_s: f64,
    pub final_rate_rad_s: f64,
    pub torquer_energy_J: f64,
    pub torquer_on_time_s: f64,
    /// When the deployment after detumble was commanded (s).
    pub deploy_command_s: Option<f64>,
    pub final_lengths_m: [f64; N_BOOMS],
    pub end_time_s: f64,
    pub cycles: u64,
    pub steps: u64,
}

#[derive(Clone, Debug, Default)]
pub struct D3Result {
    pub series: D3Series,
    pub summary: D3Summary,
}

pub(crate) fn vec3(y: &D3State, k: usize) -> Vector3 {
    Vector3::new(y[k], y[k + 1], y[k + 2])
}

fn quat(y: &D3State) -> Quat {
    Vector4::new(y[6], y[7], y[8], y[9])
}

/// Body rate ω = J⁻¹ H.
pub fn body_rate(dart: &DartState, y: &D3State) -> Vector3 {
    dart.mass.inertia_inv() * vec3(y, 10)
}

/// Attitude with +z along `v`, +y toward the zenith (orthogonalised), turned by `offset_rad` about
/// body x.
pub fn velocity_aligned_quat(r: &Vector3, v: &Vector3, offset_rad: f64) -> Result<Quat> {
    let z = v.normalize();
    let y = (r - z * z.dot(r)).normalize();
    let x = y.cross(&z);
    let a = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
    let q0 = quat_from_dcm(&a)?;
    Ok(quat_compose(
        &quat_from_axis_angle(&Vector3::x(), offset_rad)?,
        &q0,
    ))
}

/// The equations of motion with everything held over one step.
#[allow(non_snake_case)]
struct D3Dynamics<'a> {
    env: &'a Environment,
    dart: &'a DartState,
    rho_kg_m3: f64,
    t_start: f64,
    epoch_start: Epoch,
    h: f64,
    b_start_gcrf_T: Vector3,
    b_end_gcrf_T: Vector3,
    pole_gcrf: Vector3,
    omega_earth_gcrf: Vector3,
    dipole_A_m2: Vector3,
    aero: bool,
    gg: bool,
}

impl OdeSystem<D3_STATE_DIM> for D3Dynamics<'_> {
    fn derivative(&mut self, t: f64, y: &D3State) -> D3State {
        let r = vec3(y, 0);
        let v = vec3(y, 3);
        let q = quat(y);
        let h_b = vec3(y, 10);
        let a_bg = dcm_body_gcrf(&q);
        let w = self.dart.mass.inertia_inv() * h_b;
        let frac = ((t - self.t_start) / self.h).clamp(0.0, 1.0);
        let b = self.b_start_gcrf_T * (1.0 - frac) + self.b_end_gcrf_T * frac;
        // On the force/torque seam, summed in this order (m × b, facet drag, gravity and its
        // gradient torque): the order of the sums the inline code had, so the run is unchanged.
        let actuation = Actuation {
            dipole_body_A_m2: self.dipole_A_m2,
            ..Default::default()
        };
        let input = ForceInput {
            t_s: t,
            epoch: self.epoch_start.plus_seconds(t - self.t_start),
            r_gcrf_m: r,
            v_gcrf_m_s: v,
            r_itrf_m: Vector3::zeros(), // no force of this set reads it (the density is held)
            pole_gcrf: self.pole_gcrf,
            omega_earth_gcrf: self.omega_earth_gcrf,
            mass_kg: self.dart.mass.mass_kg(),
            dcm_body_gcrf: Some(&a_bg),
            inertia_kg_m2: Some(self.dart.mass.inertia_kg_m2()),
            b_gcrf_T: Some(b),
            actuation: &actuation,
            env: self.env,
        };
        let forces = (
            MagneticTorque,
            DartDrag {
                dart: self.dart,
                rho_kg_m3: self.rho_kg_m3,
                torque: self.aero,
            },
            GravityForce {
                gradient_torque: self.gg,
            },
        );
        let wrench = forces.evaluate(&input);
        let (acc, tau) = (wrench.accel_gcrf_m_s2, wrench.torque_body_N_m);
        let qd = quat_derivative(&q, &w);
        let hd = tau - w.cross(&h_b);
        let mut out = D3State::zeros();
        out.fixed_rows_mut::<3>(0).copy_from(&v);
        out.fixed_rows_mut::<3>(3).copy_from(&acc);
        out.fixed_rows_mut::<4>(6).copy_from(&qd);
        out.fixed_rows_mut::<3>(10).copy_from(&hd);
        out
    }
}

/// What the plant holds over a step.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug)]
pub(crate) struct D3Input {
    pub(crate) dipole_A_m2: Vector3,
    pub(crate) targets_m: [f64; N_BOOMS],
}

pub(crate) struct D3Plant {
    pub(crate) env: Arc<Environment>,
    pub(crate) field: Arc<dyn MagneticField>,
    pub(crate) frame: TerrestrialFrame,
    pub(crate) epoch0: Epoch,
    pub(crate) model: Dart,
    pub(crate) dart: DartState,
    pub(crate) speed_m_s: f64,
    pub(crate) aero: bool,
    pub(crate) gg: bool,
    pub(crate) b_now: Vector3,
    pub(crate) dcm_now: Matrix3,
    pub(crate) rho_now: f64,
}

impl D3Plant {
    /// Field (GCRF) and ITRF rotation at t for a GCRF position.
    #[allow(non_snake_case)]
    fn field_at(&mut self, t: f64, r: &Vector3) -> (Vector3, Matrix3) {
        let e = self.epoch0.plus_seconds(t);
        let dcm = self.frame.dcm_itrf_gcrf(&e);
        let b_itrf = self.field.field_itrf_T(&e, &(dcm * r));
        (dcm.transpose() * b_itrf, dcm)
    }

    /// The force seam's input at time `t` for state `y`: the Earth orientation the plant holds
    /// (`dcm_now`, the frame's at `t`), the frame's rotation vector `omega_earth_gcrf` at `t`, the
    /// one environment, the field held by the plant. The held density of a step is
    /// [`DragForce::density_at`] of this input at the step's start.
    pub(crate) fn force_input<'a>(
        &'a self,
        t: f64,
        y: &D3State,
        omega_earth_gcrf: Vector3,
        dcm_body_gcrf: Option<&'a Matrix3>,
        actuation: &'a Actuation,
    ) -> ForceInput<'a> {
        let r = vec3(y, 0);
        ForceInput {
            t_s: t,
            epoch: self.epoch0.plus_seconds(t),
            r_gcrf_m: r,
            v_gcrf_m_s: vec3(y, 3),
            r_itrf_m: self.dcm_now * r,
            pole_gcrf: pole_gcrf(&self.dcm_now),
            omega_earth_gcrf,
            mass_kg: self.dart.mass.mass_kg(),
            dcm_body_gcrf,
            inertia_kg_m2: Some(self.dart.mass.inertia_kg_m2()),
            b_gcrf_T: Some(self.b_now),
            actuation,
            env: &self.env,
        }
    }

    fn altitude_m(&self, r: &Vector3) -> f64 {
        geodetic_altitude_m(r, &pole_gcrf(&self.dcm_now))
    }
}

impl Plant for D3Plant {
    type State = D3State;
    type Input = D3Input;

    fn step(&mut self, t: f64, y: &D3State, h: f64, u: &D3Input) -> Result<StepEnd<D3State>> {
        let epoch_start = self.epoch0.plus_seconds(t);
        let omega_earth_gcrf = self.frame.omega_earth_gcrf(&epoch_start);
        let pole = pole_gcrf(&self.dcm_now);
        // on the seam at the step's start: the held density (the drag force's) and the gravity
        // of the predicted end position where the field is evaluated
        let (rho, r_pred) = {
            let still = Actuation::default();
            let x0 = self.force_input(t, y, omega_earth_gcrf, None, &still);
            let g = GravityForce::default().evaluate(&x0).accel_gcrf_m_s2;
            (
                DragForce::density_at(&x0),
                x0.r_gcrf_m + x0.v_gcrf_m_s * h + g * (0.5 * h * h),
            )
        };
        self.rho_now = rho;
        let (b_end, dcm_end) = self.field_at(t + h, &r_pred);
        let mut sys = D3Dynamics {
            env: &self.env,
            dart: &self.dart,
            rho_kg_m3: self.rho_now,
            t_start: t,
            epoch_start,
            h,
            b_start_gcrf_T: self.b_now,
            b_end_gcrf_T: b_end,
            pole_gcrf: pole,
            omega_earth_gcrf,
            dipole_A_m2: u.dipole_A_m2,
            aero: self.aero,
            gg: self.gg,
        };
        let mut y_new = rk4_step(&mut sys, t, y, h);
        if !y_new.iter().all(|x| x.is_finite()) {
            return Err(DeorbitError::Integration(format!(
                "non-finite state at t = {:.1} s",
                t + h
            )));
        }
        let qn = y_new.fixed_rows::<4>(6).normalize();
        y_new.fixed_rows_mut::<4>(6).copy_from(&qn);
        self.b_now = b_end;
        self.dcm_now = dcm_end;
        // the booms move toward their targets between steps (H is conserved across the change)
        let mut lengths = self.dart.lengths_m;
        let dl = self.speed_m_s * h;
        for (l, target) in lengths.iter_mut().zip(u.targets_m) {
            *l = if (target - *l).abs() <= dl {
                target
            } else {
                *l + dl * (target - *l).signum()
            };
        }
        if lengths != self.dart.lengths_m {
            self.dart = self.model.state(&lengths)?;
        }
        Ok(StepEnd::Continue(y_new))
    }
}

#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug)]
struct D3Command {
    dipole_A_m2: Vector3,
    targets_m: [f64; N_BOOMS],
    power_W: f64,
}

/// The flight software: ideal magnetometer and gyro, B-dot, the boom plan.
struct D3Fsw {
    bdot: BDot,
    bdot_on: bool,
    torquers_off_after_s: Option<f64>,
    threshold_rad_s: f64,
    full_power_W: f64,
    max_dipole: f64,
    schedule: Vec<(f64, [f64; N_BOOMS])>,
    next_command: usize,
    deploy_after_detumble: bool,
    deploy_lengths_m: [f64; N_BOOMS],
    targets_m: [f64; N_BOOMS],
    detumble_time_s: Option<f64>,
    last_above_s: Option<f64>,
    deploy_command_s: Option<f64>,
    energy_J: f64,
    on_time_s: f64,
}

impl Controller<D3Plant> for D3Fsw {
    type Command = D3Command;

    fn sample(&mut self, t: f64, y: &D3State, plant: &D3Plant) -> Result<D3Command> {
        let rate = body_rate(&plant.dart, y).norm();
        if rate < self.threshold_rad_s {
            if self.detumble_time_s.is_none() {
                self.detumble_time_s = Some(t);
                if self.deploy_after_detumble {
                    self.targets_m = self.deploy_lengths_m;
                    self.deploy_command_s = Some(t);
                }
            }
        } else {
            self.last_above_s = Some(t);
        }
        while self.next_command < self.schedule.len() && self.schedule[self.next_command].0 <= t {
            self.targets_m = self.schedule[self.next_command].1;
            self.next_command += 1;
        }
        let active = self.bdot_on && self.torquers_off_after_s.is_none_or(|off| t < off);
        let dipole = if active {
            let b_body = dcm_body_gcrf(&quat(y)) * plant.b_now;
            self.bdot.command(&b_body)
        } else {
            self.bdot.reset();
            Vector3::zeros()
        };
        let power_W = self.full_power_W * (dipole / self.max_dipole).norm_squared();
        Ok(D3Command {
            dipole_A_m2: dipole,
            targets_m: self.targets_m,
            power_W,
        })
    }

    fn input(&self, c: &D3Command, _phase: usize) -> D3Input {
        D3Input {
            dipole_A_m2: c.dipole_A_m2,
            targets_m: c.targets_m,
        }
    }

    fn after_step(&mut self, c: &D3Command, _phase: usize, dt_s: f64) {
        if c.power_W > 0.0 {
            self.energy_J += c.power_W * dt_s;
            self.on_time_s += dt_s;
        }
    }
}

struct D3Recorder {
    series: D3Series,
    interval_s: f64,
    next_s: f64,
    /// The truth's frame: its Earth rotation vector gives the air-relative velocity.
    frame: TerrestrialFrame,
}

impl D3Recorder {
    fn push(&mut self, t: f64, y: &D3State, c: &D3Command, p: &D3Plant) {
        let s = &mut self.series;
        let r = vec3(y, 0);
        let v = vec3(y, 3);
        let q = quat(y);
        let a_bg = dcm_body_gcrf(&q);
        let w = body_rate(&p.dart, y);
        // each torque on the seam, as the dynamics sums them, whether or not the run applies it
        let omega_earth_gcrf = self.frame.omega_earth_gcrf(&p.epoch0.plus_seconds(t));
        let actuation = Actuation {
            dipole_body_A_m2: c.dipole_A_m2,
            ..Default::default()
        };
        let x = p.force_input(t, y, omega_earth_gcrf, Some(&a_bg), &actuation);
        let v_body = a_bg * x.v_air_gcrf_m_s();
        let nadir_body = a_bg * (-r.normalize());
        let axis = p.dart.min_inertia_axis();
        let nadir_err = axis.dot(&nadir_body).abs().clamp(0.0, 1.0).acos();
        let rho = DragForce::density_at(&x);
        let t_aero = DartDrag {
            dart: &p.dart,
            rho_kg_m3: rho,
            torque: true,
        }
        .evaluate(&x)
        .torque_body_N_m;
        let t_gg = GravityForce {
            gradient_torque: true,
        }
        .evaluate(&x)
        .torque_body_N_m;
        let t_mag = MagneticTorque.evaluate(&x).torque_body_N_m;
        s.t_s.push(t);
        s.r_gcrf_m.push(r.into());
        s.v_gcrf_m_s.push(v.into());
        s.quaternion.push(q.into());
        s.omega_body_rad_s.push(w.into());
        s.boom_lengths_m.push(p.dart.lengths_m);
        s.dipole_A_m2.push(c.dipole_A_m2.into());
        s.velocity_error_deg
            .push(angle_between_rad(&Vector3::z(), &v_body).to_degrees());
        s.nadir_error_deg.push(nadir_err.to_degrees());
        s.altitude_m.push(p.altitude_m(&r));
        s.density_kg_m3.push(rho);
        s.aero_torque_N_m.push(t_aero.norm());
        s.gravity_gradient_torque_N_m.push(t_gg.norm());
        s.magnetic_torque_N_m.push(t_mag.norm());
        s.torquer_power_W.push(c.power_W);
    }
}

impl Recorder<D3Plant, D3Fsw> for D3Recorder {
    fn at_sample(&mut self, t: f64, y: &D3State, c: &D3Command, p: &D3Plant) {
        if t + 1e-9 >= self.next_s {
            self.push(t, y, c, p);
            self.next_s += self.interval_s;
        }
    }
}

/// The plant and its initial state for a configuration: orbit, initial attitude (given, or aligned
/// with the air-relative velocity) and rate, the dart at its initial boom lengths, the environment
/// over `span_s`. Errors when the initial rate turns the body too far in one integration step.
pub(crate) fn initial_plant(cfg: &D3AttitudeConfig, span_s: f64) -> Result<(D3Plant, D3State)> {
    let sim = &cfg.simulation;
    let h = cfg.control.period_s / sim.substeps as f64;
    let w0 = Vector3::from(cfg.attitude.rate_rad_s);
    if w0.norm() * h > MAX_ROTATION_PER_STEP_RAD {
        return Err(invalid(
            "simulation.substeps",
            format!(
                "the initial rate {:.3} rad/s turns the body {:.2} rad per step (at most {MAX_ROTATION_PER_STEP_RAD}); raise the substeps or shorten control.period_s",
                w0.norm(),
                w0.norm() * h
            ),
        ));
    }
    let epoch0 = cfg.orbit.epoch;
    let end = epoch0.plus_seconds(span_s.max(h));
    let env = Arc::new(Environment::build(&cfg.environment, &epoch0, &end)?);
    let field = env
        .magnetic_field
        .clone()
        .ok_or_else(|| invalid("environment.magnetic_field", "is required"))?;
    let model = Dart::new(cfg.dart.clone())?;
    let dart = model.state(&cfg.booms.initial_lengths_m)?;
    let r0 = cfg.orbit.r();
    let v0 = cfg.orbit.v();
    let mut frame = env.frame();
    let dcm0 = frame.dcm_itrf_gcrf(&epoch0);
    let b0 = dcm0.transpose() * field.field_itrf_T(&epoch0, &(dcm0 * r0));
    let q0 = match cfg.attitude.quaternion {
        Some(q) => quat_normalize(&Vector4::from(q))?,
        None => velocity_aligned_quat(
            &r0,
            &(v0 - frame.omega_earth_gcrf(&epoch0).cross(&r0)),
            cfg.attitude.velocity_offset_rad,
        )?,
    };
    let h0 = dart.mass.inertia_kg_m2() * w0;
    let mut y0 = D3State::zeros();
    y0.fixed_rows_mut::<3>(0).copy_from(&r0);
    y0.fixed_rows_mut::<3>(3).copy_from(&v0);
    y0.fixed_rows_mut::<4>(6).copy_from(&q0);
    y0.fixed_rows_mut::<3>(10).copy_from(&h0);
    let plant = D3Plant {
        env,
        field,
        frame,
        epoch0,
        model,
        dart,
        speed_m_s: cfg.booms.speed_m_s,
        aero: sim.aero_torque,
        gg: sim.gravity_gradient,
        b_now: b0,
        dcm_now: dcm0,
        rho_now: 0.0,
    };
    Ok((plant, y0))
}

/// Runs the D3 attitude simulation. `progress(fraction)` returning false cancels.
pub fn simulate_d3_attitude(
    cfg: &D3AttitudeConfig,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<D3Result> {
    cfg.validate()?;
    let sim = &cfg.simulation;
    let ctl = &cfg.control;
    let (mut plant, y0) = initial_plant(cfg, sim.duration_s)?;
    let torquers = Magnetorquers::new(ctl.max_dipole_A_m2)?;
    let mut fsw = D3Fsw {
        bdot: BDot::new(ctl.bdot_gain, ctl.period_s, torquers)?,
        bdot_on: ctl.bdot,
        torquers_off_after_s: ctl.torquers_off_after_s,
        threshold_rad_s: ctl.detumble_rate_rad_s,
        full_power_W: ctl.full_dipole_power_W,
        max_dipole: ctl.max_dipole_A_m2,
        schedule: cfg
            .booms
            .schedule
            .iter()
            .map(|c| (c.t_s, c.lengths_m))
            .collect(),
        next_command: 0,
        deploy_after_detumble: cfg.booms.deploy_after_detumble,
        deploy_lengths_m: cfg.booms.deploy_lengths_m,
        targets_m: cfg.booms.initial_lengths_m,
        detumble_time_s: None,
        last_above_s: None,
        deploy_command_s: None,
        energy_J: 0.0,
        on_time_s: 0.0,
    };
    let mut rec = D3Recorder {
        series: D3Series::default(),
        interval_s: sim.sample_interval_s,
        next_s: 0.0,
        frame: plant.env.frame(),
    };
    let timeline = Timeline {
        phases: vec![Phase {
            duration_s: ctl.period_s,
            steps: sim.substeps,
        }],
        duration_s: sim.duration_s,
        progress_every_cycles: ((sim.duration_s / ctl.period_s) as u64 / 200).max(1),
    };
    let initial_rate = Vector3::from(cfg.attitude.rate_rad_s).norm();
    let out = run_sampled_loop(&mut plant, &mut fsw, &mut rec, &timeline, y0, progress)?;
    rec.push(out.t_s, &out.y, &out.command, &plant);
    let final_rate = body_rate(&plant.dart, &out.y).norm();
    // detumbled: below the threshold at the end and at every control sample since the first
    // crossing
    let stayed = match (fsw.detumble_time_s, fsw.last_above_s) {
        (Some(t_d), Some(t_up)) => t_up < t_d,
        (Some(_), None) => true,
        _ => false,
    };
    Ok(D3Result {
        summary: D3Summary {
            detumbled: stayed && final_rate < ctl.detumble_rate_rad_s,
            detumble_time_s: fsw.detumble_time_s,
            initial_rate_rad_s: initial_rate,
            final_rate_rad_s: final_rate,
            torquer_energy_J: fsw.energy_J,
            torquer_on_time_s: fsw.on_time_s,
            deploy_command_s: fsw.deploy_command_s,
            final_lengths_m: plant.dart.lengths_m,
            end_time_s: out.t_s,
            cycles: out.cycles,
            steps: out.steps,
        },
        series: rec.series,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::atmosphere::AtmosphereModel;
    use crate::environment::gravity::GravityModel;
    use crate::sim::config::InitialState;
    use crate::sim::d3::config::{BoomCommand, RPM_RAD_S};

    /// A circular 400 km orbit at 51.6°.
    fn iss_orbit() -> InitialState {
        let r = crate::constants::R_EARTH_EQ_M + 400e3;
        let v = (crate::constants::MU_EARTH_M3_S2 / r).sqrt();
        let i = f64::to_radians(51.6);
        InitialState::new(
            Epoch::from_iso("2018-06-01T00:00:00Z").unwrap(),
            Vector3::new(r, 0.0, 0.0),
            Vector3::new(0.0, v * i.cos(), v * i.sin()),
        )
    }

    #[test]
    fn bdot_detumbles_the_stowed_dart_below_one_rpm_and_then_deploys() {
        let mut cfg = D3AttitudeConfig::new(iss_orbit());
        cfg.environment.gravity = GravityModel::PointMass;
        cfg.environment.atmosphere = AtmosphereModel::Exponential;
        cfg.attitude.rate_rad_s = [
            f64::to_radians(10.0),
            f64::to_radians(-10.0),
            f64::to_radians(10.0),
        ];
        cfg.booms.deploy_after_detumble = true;
        cfg.simulation.duration_s = 6000.0;
        cfg.simulation.sample_interval_s = 60.0;
        let res = simulate_d3_attitude(&cfg, &mut |_| true).unwrap();
        let s = &res.summary;
        assert!(s.detumbled, "{s:?}");
        let t_d = s.detumble_time_s.unwrap();
        assert!(t_d > 60.0 && t_d < 5000.0, "{t_d}");
        assert!(s.final_rate_rad_s < RPM_RAD_S);
        assert!(s.initial_rate_rad_s > 2.5 * RPM_RAD_S);
        assert!(s.torquer_energy_J > 0.0 && s.torquer_energy_J <= s.torquer_on_time_s * 1.0 + 1e-9);
        // the booms were commanded out once detumbled and move at 1 cm/s
        assert_eq!(s.deploy_command_s, Some(t_d));
        let l = s.final_lengths_m[0];
        let expected = ((6000.0 - t_d) * 0.01).min(3.7);
        assert!((l - expected).abs() < 0.02, "{l} vs {expected}");
        // without torquers the rate stays
        cfg.control.bdot = false;
        cfg.simulation.duration_s = 600.0;
        let free = simulate_d3_attitude(&cfg, &mut |_| true).unwrap();
        assert!(!free.summary.detumbled);
        assert_eq!(free.summary.torquer_energy_J, 0.0);
        assert!(free.summary.final_rate_rad_s > 2.0 * RPM_RAD_S);
    }

    #[test]
    fn torque_free_motion_conserves_angular_momentum_across_a_boom_deployment() {
        let mut cfg = D3AttitudeConfig::new(iss_orbit());
        cfg.environment.atmosphere = AtmosphereModel::None;
        cfg.environment.gravity = GravityModel::PointMass;
        cfg.control.bdot = false;
        cfg.simulation.gravity_gradient = false;
        cfg.attitude.rate_rad_s = [0.02, -0.01, 0.05];
        cfg.booms.schedule = vec![BoomCommand {
            t_s: 10.0,
            lengths_m: [1.0, 0.5, 1.0, 0.5],
        }];
        cfg.simulation.duration_s = 200.0;
        cfg.simulation.substeps = 10;
        let res = simulate_d3_attitude(&cfg, &mut |_| true).unwrap();
        let s = &res.series;
        let dart = Dart::new(Default::default()).unwrap();
        let h_gcrf = |k: usize| {
            let st = dart.state(&s.boom_lengths_m[k]).unwrap();
            let a = dcm_body_gcrf(&Vector4::from(s.quaternion[k]));
            a.transpose() * (st.mass.inertia_kg_m2() * Vector3::from(s.omega_body_rad_s[k]))
        };
        let h0 = h_gcrf(0);
        let n = s.t_s.len() - 1;
        assert!(
            (h_gcrf(n) - h0).norm() < 1e-6 * h0.norm(),
            "{} {}",
            h0,
            h_gcrf(n)
        );
        // the booms grew and the spin slowed
        assert_eq!(res.summary.final_lengths_m, [1.0, 0.5, 1.0, 0.5]);
        assert!(res.summary.final_rate_rad_s < 0.5 * res.summary.initial_rate_rad_s);
    }

    #[test]
    fn the_recorded_density_is_the_drag_force_s_of_the_one_environment() {
        // the plant holds the density of the force seam (DragForce on the one environment, with
        // the frame's Earth orientation)
        let mut cfg = D3AttitudeConfig::new(iss_orbit());
        cfg.environment.atmosphere = AtmosphereModel::Us76;
        cfg.simulation.duration_s = 120.0;
        let res = simulate_d3_attitude(&cfg, &mut |_| true).unwrap();
        let s = &res.series;
        let epoch0 = cfg.orbit.epoch;
        let env =
            Environment::build(&cfg.environment, &epoch0, &epoch0.plus_seconds(120.0)).unwrap();
        let mut frame = env.frame();
        let act = crate::dynamics::forces::Actuation {
            cb_m2_kg: 1.0,
            ..Default::default()
        };
        for k in [0, s.t_s.len() / 2, s.t_s.len() - 1] {
            let e = epoch0.plus_seconds(s.t_s[k]);
            let dcm = frame.dcm_itrf_gcrf(&e);
            let r = Vector3::from(s.r_gcrf_m[k]);
            let x = ForceInput {
                t_s: s.t_s[k],
                epoch: e,
                r_gcrf_m: r,
                v_gcrf_m_s: Vector3::from(s.v_gcrf_m_s[k]),
                r_itrf_m: dcm * r,
                pole_gcrf: pole_gcrf(&dcm),
                omega_earth_gcrf: frame.omega_earth_gcrf(&e),
                mass_kg: 1.0,
                dcm_body_gcrf: None,
                inertia_kg_m2: None,
                b_gcrf_T: None,
                actuation: &act,
                env: &env,
            };
            let rho = crate::dynamics::forces::DragForce::new(
                crate::dynamics::forces::BallisticSource::Commanded,
            )
            .evaluate(&x)
            .density_kg_m3;
            assert!(rho > 0.0);
            assert_eq!(s.density_kg_m3[k], rho, "sample {k}");
        }
    }

    #[test]
    fn bad_input_is_refused_by_name() {
        let mut cfg = D3AttitudeConfig::new(iss_orbit());
        cfg.booms.initial_lengths_m = [0.0, 4.0, 0.0, 0.0];
        let e = simulate_d3_attitude(&cfg, &mut |_| true).unwrap_err();
        assert!(e.to_string().contains("booms.initial_lengths_m[1]"), "{e}");
        let mut cfg = D3AttitudeConfig::new(iss_orbit());
        cfg.attitude.rate_rad_s = [3.0, 0.0, 0.0];
        let e = simulate_d3_attitude(&cfg, &mut |_| true).unwrap_err();
        assert!(e.to_string().contains("simulation.substeps"), "{e}");
        let mut cfg = D3AttitudeConfig::new(iss_orbit());
        cfg.control.max_dipole_A_m2 = -0.1;
        assert!(simulate_d3_attitude(&cfg, &mut |_| true)
            .unwrap_err()
            .to_string()
            .contains("control.max_dipole_A_m2"));
    }
}

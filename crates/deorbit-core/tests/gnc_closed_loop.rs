//! Closed-loop checks of the field tracker and B-dot on a rigid body in a constant inertial field,
//! with the P1 duty cycle, per-axis saturation and ideal sensors (no orbit).
#![allow(non_snake_case)] // unit suffixes: _T, _N_m, _A_m2

use deorbit_core::gnc::attitude::*;
use deorbit_core::gnc::field_tracker::tracking_error_deg;
use deorbit_core::gnc::{BDot, DutyCycle, FieldTracker, TrackerMode};
use deorbit_core::integrate::{rk4_step, OdeSystem};
use deorbit_core::spacecraft::{Magnetometer, Magnetorquers, MassProperties, RateGyro, Rng};
use deorbit_core::Vector3;
use nalgebra::SVector;

type State = SVector<f64, 7>;

fn pack(q: &Quat, w: &Vector3) -> State {
    State::from_column_slice(&[q[0], q[1], q[2], q[3], w.x, w.y, w.z])
}

fn unpack(y: &State) -> (Quat, Vector3) {
    (
        Quat::new(y[0], y[1], y[2], y[3]),
        Vector3::new(y[4], y[5], y[6]),
    )
}

/// Rigid body, dipole held constant, inertially fixed field.
struct Plant {
    mp: MassProperties,
    b_gcrf_T: Vector3,
    m_body_A_m2: Vector3,
}

impl OdeSystem<7> for Plant {
    fn derivative(&mut self, _t: f64, y: &State) -> State {
        let (q, w) = unpack(y);
        let b_body = dcm_body_gcrf(&q) * self.b_gcrf_T;
        let tau = self.m_body_A_m2.cross(&b_body);
        pack(
            &quat_derivative(&q, &w),
            &euler_omega_dot(&self.mp, &w, &tau),
        )
    }
}

fn advance(plant: &mut Plant, y: State, t0: f64, t1: f64, h_max: f64) -> State {
    let n = ((t1 - t0) / h_max).ceil().max(1.0) as usize;
    let h = (t1 - t0) / n as f64;
    let mut y = y;
    for k in 0..n {
        y = rk4_step(plant, t0 + k as f64 * h, &y, h);
    }
    let (q, w) = unpack(&y);
    pack(&quat_normalize(&q).unwrap(), &w)
}

fn error_deg(y: &State, b_gcrf: &Vector3) -> f64 {
    let (q, _) = unpack(y);
    tracking_error_deg(&(dcm_body_gcrf(&q) * b_gcrf))
}

/// Runs the duty-cycled tracker; returns (error history per cycle in degrees, final state,
/// whether any command saturated).
fn run_tracker(
    mut tracker: FieldTracker,
    y0: State,
    b_gcrf: Vector3,
    t_end: f64,
) -> (Vec<f64>, State, bool) {
    let duty = DutyCycle::default();
    let torquers = Magnetorquers::default();
    let mut mag = Magnetometer::default();
    let mut gyro = RateGyro::default();
    let mut plant = Plant {
        mp: MassProperties::p1_3u(),
        b_gcrf_T: b_gcrf,
        m_body_A_m2: Vector3::zeros(),
    };
    let mut y = y0;
    let mut hist = vec![];
    let mut saturated = false;
    let n_cycles = (t_end / duty.period_s()) as i64;
    for k in 0..n_cycles {
        let (t0, t_meas, t1) = duty.cycle_bounds_s(k);
        let (q, w) = unpack(&y);
        let b_meas = mag.sample(&dcm_body_gcrf(&q), &b_gcrf);
        let m_cmd = tracker.command(&b_meas, &gyro.sample(&w));
        saturated |= torquers.saturated_axes(&m_cmd).iter().any(|&s| s);
        plant.m_body_A_m2 = torquers.clip(&m_cmd);
        y = advance(&mut plant, y, t0, t_meas, 0.25);
        plant.m_body_A_m2 = Vector3::zeros();
        y = advance(&mut plant, y, t_meas, t1, 0.25);
        hist.push(error_deg(&y, &b_gcrf));
    }
    (hist, y, saturated)
}

#[test]
fn k1_term_turns_x_toward_the_field_single_axis() {
    // Field in the body x-y plane at 30° from +x, body at rest, no damping, continuous control:
    // the torque is along +z and the error decreases; motion stays about z only.
    let b_gcrf = Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0) * 3e-5;
    let mut tracker = FieldTracker::new(0.5, 0.0, TrackerMode::Gyro, 5.0).unwrap();
    let mut plant = Plant {
        mp: MassProperties::p1_3u(),
        b_gcrf_T: b_gcrf,
        m_body_A_m2: Vector3::zeros(),
    };
    let mut y = pack(&quat_identity(), &Vector3::zeros());
    let mut prev = error_deg(&y, &b_gcrf);
    assert!((prev - 30.0).abs() < 1e-12);
    for step in 0..40 {
        let (q, w) = unpack(&y);
        let b_body = dcm_body_gcrf(&q) * b_gcrf;
        plant.m_body_A_m2 = tracker.command(&b_body, &w);
        if step == 0 {
            assert!(plant.m_body_A_m2.cross(&b_body).z > 0.0);
        }
        y = advance(&mut plant, y, step as f64, step as f64 + 1.0, 0.1);
        let e = error_deg(&y, &b_gcrf);
        assert!(e < prev, "error rose at step {step}: {prev} -> {e}");
        prev = e;
        let (_, w) = unpack(&y);
        assert!(w.x.abs() < 1e-15 && w.y.abs() < 1e-15);
    }
    assert!(prev < 29.0);
}

#[test]
fn p1_tracker_converges_from_100_degrees_with_duty_cycle() {
    let b_gcrf = Vector3::new(0.3, -0.5, 0.8).normalize() * 3e-5;
    let q0 = quat_x_axis_at_angle(&b_gcrf, 100f64.to_radians()).unwrap();
    let y0 = pack(&q0, &Vector3::zeros());
    assert!((error_deg(&y0, &b_gcrf) - 100.0).abs() < 1e-9);
    let (hist, y, saturated) = run_tracker(FieldTracker::default(), y0, b_gcrf, 4000.0);
    assert!(saturated, "P1 reports initial saturation at a 100° error");
    let final_err = *hist.last().unwrap();
    let (_, w) = unpack(&y);
    eprintln!(
        "gyro mode: error after 1000 s {:.2}°, after 4000 s {final_err:.4}°, |ω| {:.2e}",
        hist[199],
        w.norm()
    );
    assert!(
        hist[199] < 2.0 && final_err < 0.01,
        "error {} at 1000 s, {final_err} at the end",
        hist[199]
    );
    // the rate across the field is damped (the roll about b is unobservable to the law)
    let (q, _) = unpack(&y);
    let b_hat = (dcm_body_gcrf(&q) * b_gcrf).normalize();
    assert!((w - b_hat * w.dot(&b_hat)).norm() < 1e-4);
}

#[test]
fn magnetometer_only_mode_also_converges() {
    let b_gcrf = Vector3::new(-0.2, 0.9, 0.4).normalize() * 2.5e-5;
    let q0 = quat_x_axis_at_angle(&b_gcrf, 100f64.to_radians()).unwrap();
    let tracker = FieldTracker::new(0.5, 25.0, TrackerMode::MagnetometerOnly, 5.0).unwrap();
    let (hist, _, _) = run_tracker(tracker, pack(&q0, &Vector3::zeros()), b_gcrf, 6000.0);
    let final_err = *hist.last().unwrap();
    eprintln!("magnetometer-only mode: error after 6000 s {final_err:.3}°");
    assert!(final_err < 0.1, "final error {final_err}");
}

#[test]
fn bdot_detumbles_with_duty_cycle() {
    let b_gcrf = Vector3::new(3e-5, 0.0, 0.0);
    let mp = MassProperties::p1_3u();
    // H ⊥ b so all of the rotational energy is removable (torques are ⊥ b).
    let w0 = Vector3::new(0.0, 0.1, 0.05);
    let e0 = kinetic_energy_J(mp.inertia_kg_m2(), &w0);
    let duty = DutyCycle::new(0.8, 0.2).unwrap();
    let mut bdot = BDot::new(1e5, duty.period_s(), Magnetorquers::default()).unwrap();
    let mut mag = Magnetometer::isotropic(Vector3::zeros(), 1e-8, Rng::derive(4, 1)).unwrap();
    let mut plant = Plant {
        mp: mp.clone(),
        b_gcrf_T: b_gcrf,
        m_body_A_m2: Vector3::zeros(),
    };
    let mut y = pack(&quat_identity(), &w0);
    let mut energies = vec![e0];
    for k in 0..3000 {
        let (t0, t_meas, t1) = duty.cycle_bounds_s(k);
        let (q, _) = unpack(&y);
        plant.m_body_A_m2 = bdot.command(&mag.sample(&dcm_body_gcrf(&q), &b_gcrf));
        y = advance(&mut plant, y, t0, t_meas, 0.1);
        plant.m_body_A_m2 = Vector3::zeros();
        y = advance(&mut plant, y, t_meas, t1, 0.1);
        let (_, w) = unpack(&y);
        energies.push(kinetic_energy_J(mp.inertia_kg_m2(), &w));
    }
    let e_end = *energies.last().unwrap();
    eprintln!("B-dot: energy {e0:.3e} J -> {e_end:.3e} J after 3000 s");
    assert!(e_end < 0.02 * e0);
    // mostly monotone: the 500-cycle averages decrease
    let chunks: Vec<f64> = energies
        .chunks(500)
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    assert!(chunks.windows(2).all(|p| p[1] < p[0]), "{chunks:?}");
}

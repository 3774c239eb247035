//! Attitude kinematics / dynamics validation: closed-form rotations, conservation laws, the
//! axisymmetric torque-free solution, and scipy reference values
//! (tests/validation/gnc_attitude_reference.json, see PROVENANCE_gnc.md).
#![allow(non_snake_case)] // unit suffixes: _T, _N_m, _A_m2

use deorbit_core::gnc::attitude::*;
use deorbit_core::integrate::{rk4_step, OdeSystem};
use deorbit_core::spacecraft::MassProperties;
use deorbit_core::{Matrix3, Vector3};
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

/// Rigid body with an optional constant body torque.
struct RigidBody {
    mp: MassProperties,
    torque: Vector3,
}

impl OdeSystem<7> for RigidBody {
    fn derivative(&mut self, _t: f64, y: &State) -> State {
        let (q, w) = unpack(y);
        let qd = quat_derivative(&q, &w);
        let wd = euler_omega_dot(&self.mp, &w, &self.torque);
        pack(&qd, &wd)
    }
}

/// Kinematics only, constant body rate.
struct ConstantRate(Vector3);

impl OdeSystem<4> for ConstantRate {
    fn derivative(&mut self, _t: f64, q: &Quat) -> Quat {
        quat_derivative(q, &self.0)
    }
}

fn propagate(sys: &mut RigidBody, y0: State, t_end: f64, h: f64) -> State {
    let n = (t_end / h).round() as usize;
    let mut y = y0;
    for k in 0..n {
        y = rk4_step(sys, k as f64 * h, &y, h);
    }
    y
}

#[test]
fn kinematics_match_closed_form_rotation() {
    let w = Vector3::new(0.03, -0.07, 0.05);
    let q0 = quat_x_axis_at_angle(&Vector3::new(0.2, 0.5, -0.8), 1.2).unwrap();
    let a0 = dcm_body_gcrf(&q0);
    // RK4 truncation error ~ (|ω| h)^5 per step: h = 0.1 s keeps it ~1e-10 over 1000 s.
    let h = 0.1;
    let mut q = q0;
    for k in 1..=10_000 {
        q = rk4_step(&mut ConstantRate(w), (k - 1) as f64 * h, &q, h);
        if k % 2500 == 0 {
            let t = k as f64 * h;
            // constant body rate: A(t) = R(ω̂, |ω| t) A(0) with R the frame rotation
            let r = dcm_body_gcrf(&quat_from_axis_angle(&w, w.norm() * t).unwrap());
            let err = (dcm_body_gcrf(&q) - r * a0).abs().max();
            assert!(err < 1e-9, "t = {t}: {err:e}");
            assert!((q.norm() - 1.0).abs() < 1e-10);
        }
    }
    // the body axis along ω is fixed in inertial space
    let axis_gcrf_0 = a0.transpose() * w.normalize();
    let axis_gcrf_T = dcm_body_gcrf(&q).transpose() * w.normalize();
    assert!((axis_gcrf_0 - axis_gcrf_T).norm() < 1e-9);
}

#[test]
fn torque_free_conserves_energy_and_inertial_momentum() {
    let mut j = Matrix3::from_diagonal(&Vector3::new(0.012, 0.0506, 0.0455));
    j[(0, 1)] = -0.0006;
    j[(1, 0)] = -0.0006;
    let mp = MassProperties::new(3.5, j).unwrap();
    let q0 = quat_normalize(&Quat::new(0.1, 0.7, -0.2, 0.5)).unwrap();
    let w0 = Vector3::new(0.1, -0.2, 0.15);
    let (e0, h0) = (
        kinetic_energy_J(&j, &w0),
        angular_momentum_gcrf(&q0, &j, &w0),
    );
    let mut sys = RigidBody {
        mp,
        torque: Vector3::zeros(),
    };
    let y = propagate(&mut sys, pack(&q0, &w0), 2000.0, 0.05);
    let (q, w) = unpack(&y);
    let q = quat_normalize(&q).unwrap();
    let (e1, h1) = (kinetic_energy_J(&j, &w), angular_momentum_gcrf(&q, &j, &w));
    assert!(
        ((e1 - e0) / e0).abs() < 1e-9,
        "energy drift {:e}",
        (e1 - e0) / e0
    );
    assert!(
        (h1 - h0).norm() / h0.norm() < 1e-8,
        "H drift {:e}",
        (h1 - h0).norm() / h0.norm()
    );
    // it did move (so the conservation check is not trivial)
    assert!((w - w0).norm() > 0.05);
}

#[test]
fn axisymmetric_body_matches_analytic_solution() {
    // J = diag(Jx, Jt, Jt): ω_x constant, (ω_y, ω_z) rotates at λ = (Jt − Jx) ω_x / Jt.
    let mp = MassProperties::p1_3u();
    let (jx, jt) = (0.01, 0.0506);
    let w0 = Vector3::new(0.2, 0.03, -0.01);
    let mut sys = RigidBody {
        mp,
        torque: Vector3::zeros(),
    };
    let t = 300.0;
    let (_, w) = unpack(&propagate(&mut sys, pack(&quat_identity(), &w0), t, 0.05));
    let lam = (jt - jx) * w0.x / jt;
    let (s, c) = (lam * t).sin_cos();
    let expected = Vector3::new(w0.x, w0.y * c + w0.z * s, -w0.y * s + w0.z * c);
    assert!((w - expected).norm() < 1e-10, "{w} vs {expected}");
}

#[test]
fn constant_torque_spins_up_as_expected() {
    // about a principal axis, from rest: ω = τ/J t, angle = ½ τ/J t²
    let mp = MassProperties::p1_3u();
    let tau = Vector3::new(0.0, 0.0, 1e-5);
    let mut sys = RigidBody { mp, torque: tau };
    let t = 100.0;
    let (q, w) = unpack(&propagate(
        &mut sys,
        pack(&quat_identity(), &Vector3::zeros()),
        t,
        0.1,
    ));
    assert!((w.z - 1e-5 / 0.0506 * t).abs() < 1e-12);
    let angle = 0.5 * 1e-5 / 0.0506 * t * t;
    let expected = quat_from_axis_angle(&Vector3::z(), angle).unwrap();
    assert!((quat_canonical(&q) - expected).norm() < 1e-10);
}

// ---- scipy reference -------------------------------------------------------------------------

fn reference() -> serde_json::Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/validation/gnc_attitude_reference.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference file")).unwrap()
}

fn vec_of(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn mat_of(v: &serde_json::Value) -> Matrix3 {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(vec_of).collect();
    Matrix3::from_fn(|i, j| rows[i][j])
}

#[test]
fn dcm_and_shepperd_match_scipy() {
    let r = reference();
    let cases = r["dcm_cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    let mut worst = (0.0f64, 0.0f64);
    for c in cases {
        let q = vec_of(&c["q"]);
        let q = Quat::new(q[0], q[1], q[2], q[3]);
        let a_ref = mat_of(&c["dcm_body_gcrf"]);
        let err_a = (dcm_body_gcrf(&q) - a_ref).abs().max();
        let qb = vec_of(&c["q_from_dcm"]);
        let qb = Quat::new(qb[0], qb[1], qb[2], qb[3]);
        let err_q = (quat_from_dcm(&a_ref).unwrap() - qb).norm();
        worst = (worst.0.max(err_a), worst.1.max(err_q));
    }
    assert!(worst.0 < 1e-14 && worst.1 < 1e-14, "worst {worst:?}");
}

#[test]
fn torque_free_trajectory_matches_scipy_dcm_integration() {
    let r = reference();
    let tf = &r["torque_free"];
    let j = mat_of(&tf["inertia_kg_m2"]);
    let q0 = vec_of(&tf["q0"]);
    let q0 = Quat::new(q0[0], q0[1], q0[2], q0[3]);
    let w0 = vec_of(&tf["omega0_body_rad_s"]);
    let w0 = Vector3::new(w0[0], w0[1], w0[2]);
    let mut sys = RigidBody {
        mp: MassProperties::new(3.5, j).unwrap(),
        torque: Vector3::zeros(),
    };
    let h = 0.02;
    let mut y = pack(&q0, &w0);
    let mut t = 0.0;
    for p in tf["trajectory"].as_array().unwrap() {
        let t_ref = p["t_s"].as_f64().unwrap();
        while t < t_ref - 1e-9 {
            y = rk4_step(&mut sys, t, &y, h);
            t += h;
        }
        let (q, w) = unpack(&y);
        let a_err = (dcm_body_gcrf(&quat_normalize(&q).unwrap()) - mat_of(&p["dcm_body_gcrf"]))
            .abs()
            .max();
        let w_ref = vec_of(&p["omega_body_rad_s"]);
        let w_err = (w - Vector3::new(w_ref[0], w_ref[1], w_ref[2])).norm();
        eprintln!("t = {t_ref}: dcm err {a_err:e}, omega err {w_err:e}");
        assert!(
            a_err < 1e-8 && w_err < 1e-10,
            "t = {t_ref}: dcm {a_err:e}, omega {w_err:e}"
        );
    }
}

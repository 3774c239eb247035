//! The coupled attitude–orbit equations of motion of P1 (docs/models.md#p1-dynamics) on the
//! force-model seam.
//!
//! State (14): r_gcrf_m (3), v_gcrf_m_s (3), q (4, [q1 q2 q3 q4] scalar last, ECI → body),
//! ω_body_rad_s (3), mass_kg (1). Inside one integration step the actuator commands are held
//! (zero-order hold of the duty cycle); the geomagnetic field in GCRF is interpolated linearly in
//! time between its values at the step's start and end, which the plant evaluates once per step
//! (the field changes by < 0.1 % over a 4 s step, and the interpolation error is below 1e-3 nT).
//! The Earth orientation (pole, rotation vector, ITRF rotation) is taken at the step start and
//! the ITRF rotation advanced by the Earth rotation rate inside it.

use crate::constants::OMEGA_EARTH_RAD_S;
use crate::dynamics::forces::{Actuation, ForceInput, ForceModel, ForceSet};
use crate::gnc::attitude::{dcm_body_gcrf, euler_omega_dot, quat_derivative};
use crate::integrate::OdeSystem;
use crate::sim::environment::Environment;
use crate::sim::p1::config::AttitudeMode;
use crate::spacecraft::MassProperties;
use crate::time::Epoch;
use crate::{Matrix3, Vector3};
use nalgebra::{SVector, Vector4};
use std::sync::Arc;

pub const P1_STATE_DIM: usize = 14;
pub type P1State = SVector<f64, P1_STATE_DIM>;

/// Per-step inputs of the environment, held over one integration step.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug)]
pub struct StepInputs {
    pub t_start: f64,
    pub t_end: f64,
    pub b_start_gcrf_T: Vector3,
    pub b_end_gcrf_T: Vector3,
    /// ITRF <- GCRF at t_start, the unit pole and the Earth rotation vector in GCRF.
    pub dcm_itrf_gcrf: Matrix3,
    pub pole_gcrf: Vector3,
    pub omega_earth_gcrf: Vector3,
    pub epoch_start: Epoch,
}

/// The dynamics with its force models `F` (a tuple in the run loop, a [`ForceSet`] where the list
/// is built at run time).
pub struct P1Dynamics<F: ForceModel = ForceSet> {
    pub env: Arc<Environment>,
    pub forces: F,
    pub mass: MassProperties,
    pub mode: AttitudeMode,
    pub step: StepInputs,
    pub actuation: Actuation,
}

/// A body frame whose +x is `x_gcrf` with a deterministic roll (y toward the orbit normal's
/// component perpendicular to x); returns the attitude matrix (GCRF → body). Used by the
/// ideal-tracking mode.
pub fn aligned_attitude(x_gcrf: &Vector3, r: &Vector3, v: &Vector3) -> Matrix3 {
    let x = x_gcrf.normalize();
    let h = r.cross(v);
    let mut y = h - x * x.dot(&h);
    if y.norm() < 1e-9 * h.norm().max(1.0) {
        y = x.cross(&Vector3::z());
        if y.norm() < 1e-9 {
            y = x.cross(&Vector3::x());
        }
    }
    let y = y.normalize();
    let z = x.cross(&y);
    Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()])
}

impl<F: ForceModel> P1Dynamics<F> {
    /// Field in GCRF at time t inside the current step.
    #[allow(non_snake_case)]
    #[inline]
    pub fn field_gcrf_T(&self, t: f64) -> Vector3 {
        let s = &self.step;
        let span = s.t_end - s.t_start;
        let w = if span > 0.0 {
            ((t - s.t_start) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        s.b_start_gcrf_T * (1.0 - w) + s.b_end_gcrf_T * w
    }

    /// Attitude matrix (GCRF → body) at a state.
    #[inline]
    pub fn attitude(&self, t: f64, y: &P1State) -> Matrix3 {
        match self.mode {
            AttitudeMode::Full => dcm_body_gcrf(&Vector4::new(y[6], y[7], y[8], y[9])),
            AttitudeMode::IdealTracking => {
                let r = Vector3::new(y[0], y[1], y[2]);
                let v = Vector3::new(y[3], y[4], y[5]);
                aligned_attitude(&self.field_gcrf_T(t), &r, &v)
            }
        }
    }

    fn rhs(&mut self, t: f64, y: &P1State) -> P1State {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let q = Vector4::new(y[6], y[7], y[8], y[9]);
        let w = Vector3::new(y[10], y[11], y[12]);
        let mass_kg = y[13];
        let s = self.step;
        let dcm_bg = self.attitude(t, y);
        let r_itrf = if self.env.atmosphere.is_some() {
            // Earth-fixed position: start-of-step rotation advanced by the rotation rate.
            let dth = OMEGA_EARTH_RAD_S * (t - s.t_start);
            let (sn, cs) = dth.sin_cos();
            let rot = Matrix3::new(cs, sn, 0.0, -sn, cs, 0.0, 0.0, 0.0, 1.0);
            rot * (s.dcm_itrf_gcrf * r)
        } else {
            Vector3::zeros()
        };
        let full = self.mode == AttitudeMode::Full;
        let x = ForceInput {
            t_s: t,
            epoch: s.epoch_start.plus_seconds(t - s.t_start),
            r_gcrf_m: r,
            v_gcrf_m_s: v,
            r_itrf_m: r_itrf,
            pole_gcrf: s.pole_gcrf,
            omega_earth_gcrf: s.omega_earth_gcrf,
            mass_kg,
            dcm_body_gcrf: Some(&dcm_bg),
            inertia_kg_m2: Some(self.mass.inertia_kg_m2()),
            b_gcrf_T: if full {
                Some(self.field_gcrf_T(t))
            } else {
                None
            },
            actuation: &self.actuation,
            env: &self.env,
        };
        let wrench = self.forces.evaluate(&x);
        let acc = wrench.accel_gcrf_m_s2;
        let mut out = P1State::zeros();
        out[0] = v.x;
        out[1] = v.y;
        out[2] = v.z;
        out[3] = acc.x;
        out[4] = acc.y;
        out[5] = acc.z;
        out[13] = if self.actuation.thrust_N > 0.0 {
            -self.actuation.mass_flow_kg_s
        } else {
            0.0
        };
        if full {
            let qd = quat_derivative(&q, &w);
            let wd = euler_omega_dot(&self.mass, &w, &wrench.torque_body_N_m);
            out[6] = qd[0];
            out[7] = qd[1];
            out[8] = qd[2];
            out[9] = qd[3];
            out[10] = wd.x;
            out[11] = wd.y;
            out[12] = wd.z;
        }
        out
    }
}

impl<F: ForceModel> OdeSystem<P1_STATE_DIM> for P1Dynamics<F> {
    #[inline]
    fn derivative(&mut self, t: f64, y: &P1State) -> P1State {
        self.rhs(t, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::gravity::GravityModel;
    use crate::gnc::attitude::quat_from_axis_angle;

    #[test]
    fn applied_magnetic_torque_is_m_cross_b_and_perpendicular_to_the_field() {
        let mass = MassProperties::from_principal(3.5, 0.01, 0.0506, 0.0506).unwrap();
        let b = Vector3::new(2.0e-5, -1.0e-5, 3.0e-5);
        let e = Epoch::from_iso("2018-01-01").unwrap();
        let env = Environment::build(
            &crate::sim::environment::EnvironmentConfig {
                gravity: GravityModel::PointMass,
                atmosphere: crate::environment::atmosphere::AtmosphereModel::None,
                ..Default::default()
            },
            &e,
            &e,
        )
        .unwrap();
        let mut sys = P1Dynamics {
            env: Arc::new(env),
            forces: ForceSet::new()
                .with(crate::dynamics::forces::MagneticTorque)
                .with(crate::dynamics::forces::GravityForce::default())
                .with(crate::dynamics::forces::ThrustForce::default()),
            mass: mass.clone(),
            mode: AttitudeMode::Full,
            step: StepInputs {
                t_start: 0.0,
                t_end: 4.0,
                b_start_gcrf_T: b,
                b_end_gcrf_T: b,
                dcm_itrf_gcrf: Matrix3::identity(),
                pole_gcrf: Vector3::z(),
                omega_earth_gcrf: Vector3::z() * OMEGA_EARTH_RAD_S,
                epoch_start: e,
            },
            actuation: Actuation {
                dipole_body_A_m2: Vector3::new(0.1, -0.2, 0.05),
                ..Default::default()
            },
        };
        for k in 0..20 {
            let q =
                quat_from_axis_angle(&Vector3::new(1.0, k as f64, 2.0), 0.3 * k as f64).unwrap();
            let w = Vector3::new(0.01, -0.02 * k as f64 / 20.0, 0.005);
            let mut y = P1State::zeros();
            y[0] = 7.0e6;
            y[4] = 7.5e3;
            y.fixed_rows_mut::<4>(6).copy_from(&q);
            y.fixed_rows_mut::<3>(10).copy_from(&w);
            y[13] = 3.5;
            let d = sys.derivative(1.0, &y);
            let wd = Vector3::new(d[10], d[11], d[12]);
            // recover the applied torque from Euler's equation
            let j = mass.inertia_kg_m2();
            let tau = j * wd + w.cross(&(j * w));
            let b_body = sys.attitude(1.0, &y) * b;
            assert!(
                tau.dot(&b_body).abs() < 1e-12 * tau.norm() * b_body.norm(),
                "τ·b ≠ 0"
            );
            assert!((tau - sys.actuation.dipole_body_A_m2.cross(&b_body)).norm() < 1e-15);
            // no thrust while OFF: translational acceleration is gravity only
            let a = Vector3::new(d[3], d[4], d[5]);
            assert!(
                (a - sys
                    .env
                    .gravity
                    .acceleration(&Vector3::new(7.0e6, 0.0, 0.0), &Vector3::z()))
                .norm()
                    < 1e-15
            );
            assert_eq!(d[13], 0.0);
        }
    }
}

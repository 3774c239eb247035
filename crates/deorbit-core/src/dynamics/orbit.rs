//! Cowell translational dynamics in GCRF on the force-model seam: gravity about the true pole and
//! drag in the co-rotating atmosphere (and whatever other [`ForceModel`]s the caller adds). The
//! state is `[r_gcrf_m (3), v_gcrf_m_s (3), drag_work_J_kg (1)]`; the 7th component is the
//! cumulative drag work per unit mass W_d = ∫ a_drag · v dt (P2 eq 11; ≤ 0, non-increasing;
//! docs/models.md#drag-work).
//!
//! [`ForceModel`]: crate::dynamics::forces::ForceModel

use crate::dynamics::forces::{
    geodetic_altitude_at_m, pole_gcrf, Actuation, ForceInput, ForceModel, ForceSet, Wrench,
};
use crate::frames::TerrestrialFrame;
use crate::integrate::OdeSystem;
use crate::sim::environment::Environment;
use crate::time::Epoch;
use crate::Vector3;
use nalgebra::SVector;
use std::sync::Arc;

pub use crate::dynamics::forces::geodetic_altitude_m;

pub const ORBIT_STATE_DIM: usize = 7;
pub type OrbitState = SVector<f64, ORBIT_STATE_DIM>;

/// The ODE system. `t` is seconds since `epoch0`; the Earth orientation is evaluated exactly at
/// every call (with the frame's interpolation cache).
pub struct OrbitDynamics<F: ForceModel = ForceSet> {
    pub epoch0: Epoch,
    pub env: Arc<Environment>,
    /// The force models (a tuple where the set is fixed, a [`ForceSet`] where it is built at
    /// run time).
    pub forces: F,
    pub frame: TerrestrialFrame,
    /// Held commands (e.g. a commanded C_b), set between integration calls.
    pub actuation: Actuation,
}

impl<F: ForceModel> OrbitDynamics<F> {
    pub fn new(epoch0: Epoch, env: Arc<Environment>, forces: F) -> OrbitDynamics<F> {
        let frame = env.frame();
        OrbitDynamics {
            epoch0,
            env,
            forces,
            frame,
            actuation: Actuation::default(),
        }
    }

    /// The summed wrench at (t, r, v).
    pub fn evaluate(&mut self, t: f64, r: &Vector3, v: &Vector3) -> Wrench {
        let epoch = self.epoch0.plus_seconds(t);
        let dcm = self.frame.dcm_itrf_gcrf(&epoch);
        let pole = pole_gcrf(&dcm);
        let with_air = self.env.atmosphere.is_some();
        let (r_itrf, omega) = if with_air {
            (dcm * r, self.frame.omega_earth_gcrf(&epoch))
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let x = ForceInput {
            t_s: t,
            epoch,
            r_gcrf_m: *r,
            v_gcrf_m_s: *v,
            r_itrf_m: r_itrf,
            pole_gcrf: pole,
            omega_earth_gcrf: omega,
            mass_kg: 1.0,
            dcm_body_gcrf: None,
            inertia_kg_m2: None,
            b_gcrf_T: None,
            actuation: &self.actuation,
            env: &self.env,
        };
        self.forces.evaluate(&x)
    }

    /// Unit vector of the true rotation axis (ITRF z) in GCRF at time t.
    pub fn pole_gcrf(&mut self, t: f64) -> Vector3 {
        pole_gcrf(&self.frame.dcm_itrf_gcrf(&self.epoch0.plus_seconds(t)))
    }

    /// Geodetic altitude of a state at time t.
    pub fn altitude_m(&mut self, t: f64, y: &OrbitState) -> f64 {
        let epoch = self.epoch0.plus_seconds(t);
        geodetic_altitude_at_m(&mut self.frame, &epoch, &Vector3::new(y[0], y[1], y[2]))
    }
}

impl<F: ForceModel> OdeSystem<ORBIT_STATE_DIM> for OrbitDynamics<F> {
    fn derivative(&mut self, t: f64, y: &OrbitState) -> OrbitState {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let w = self.evaluate(t, &r, &v);
        let a = w.accel_gcrf_m_s2;
        OrbitState::from_column_slice(&[v.x, v.y, v.z, a.x, a.y, a.z, w.drag_power_W_kg])
    }
}

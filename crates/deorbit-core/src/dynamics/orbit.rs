//! Cowell translational dynamics in GCRF with selectable forces: point-mass or zonal gravity about
//! the true pole, drag in a co-rotating atmosphere with a (possibly piecewise) ballistic
//! coefficient, and an optional extra acceleration (thrust). The state is
//! `[r_gcrf_m (3), v_gcrf_m_s (3), drag_work_j_kg (1)]`; the 7th component is the cumulative drag
//! work per unit mass W_d = ∫ a_drag · v dt (SPEC B.7 eq 11; ≤ 0, monotone non-increasing).

use crate::dynamics::ballistic::BallisticSchedule;
use crate::environment::atmosphere::Atmosphere;
use crate::environment::gravity::Gravity;
use crate::environment::space_weather::SpaceWeather;
use crate::frames::TerrestrialFrame;
use crate::integrate::OdeSystem;
use crate::time::Epoch;
use crate::Vector3;
use nalgebra::SVector;
use std::sync::Arc;

pub const ORBIT_STATE_DIM: usize = 7;

/// The force models of a translational propagation.
#[derive(Clone)]
pub struct OrbitForces {
    pub gravity: Gravity,
    pub atmosphere: Option<Arc<dyn Atmosphere>>,
    pub space_weather: Arc<dyn SpaceWeather>,
    pub ballistic: BallisticSchedule,
    /// Density multiplier applied to the model (1 = none); a hook for density-error studies.
    pub density_scale: f64,
}

/// Geodetic (WGS-84) height from the position's distance to the pole axis and along it.
#[inline]
pub fn geodetic_altitude_m(r_m: &Vector3, pole: &Vector3) -> f64 {
    let z = r_m.dot(pole);
    let p = (r_m.norm_squared() - z * z).max(0.0).sqrt();
    crate::frames::geodetic::geodetic_altitude_fast_m(p, z)
}

/// The ODE system. `t` is seconds since `epoch0`.
pub struct OrbitDynamics {
    pub epoch0: Epoch,
    pub forces: OrbitForces,
    pub frame: TerrestrialFrame,
}

/// Everything the right-hand side computes at one instant (also used for output).
#[derive(Clone, Copy, Debug)]
pub struct OrbitPoint {
    pub accel_gcrf_m_s2: Vector3,
    pub drag_power_w_kg: f64,
    pub density_kg_m3: f64,
    pub altitude_m: f64,
}

impl OrbitDynamics {
    pub fn new(epoch0: Epoch, forces: OrbitForces, use_eop: bool) -> OrbitDynamics {
        OrbitDynamics {
            epoch0,
            forces,
            frame: TerrestrialFrame::new(use_eop),
        }
    }

    /// Accelerations and drag power at (t, r, v).
    pub fn evaluate(&mut self, t: f64, r: &Vector3, v: &Vector3) -> OrbitPoint {
        let epoch = self.epoch0.plus_seconds(t);
        let dcm = self.frame.dcm_itrf_gcrf(&epoch);
        let pole = Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)]);
        let mut a = self.forces.gravity.acceleration(r, &pole);
        let mut power = 0.0;
        let mut rho = 0.0;
        let mut alt = f64::NAN;
        let cb = self.forces.ballistic.at(t);
        if let Some(atm) = &self.forces.atmosphere {
            let r_itrf = dcm * r;
            alt = geodetic_altitude_m(r, &pole);
            if cb > 0.0 {
                let sw = if atm.uses_space_weather() {
                    self.forces.space_weather.at(&epoch)
                } else {
                    Default::default()
                };
                rho = atm.density_kg_m3(&epoch, &r_itrf, alt, &sw) * self.forces.density_scale;
                let omega = self.frame.omega_earth_gcrf(&epoch);
                let v_rel = v - omega.cross(r);
                let a_drag = v_rel * (-cb * rho * v_rel.norm());
                power = a_drag.dot(v);
                a += a_drag;
            }
        }
        OrbitPoint {
            accel_gcrf_m_s2: a,
            drag_power_w_kg: power,
            density_kg_m3: rho,
            altitude_m: alt,
        }
    }

    /// Unit vector of the true rotation axis (ITRF z) in GCRF at time t.
    pub fn pole_gcrf(&mut self, t: f64) -> Vector3 {
        let epoch = self.epoch0.plus_seconds(t);
        let dcm = self.frame.dcm_itrf_gcrf(&epoch);
        Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)])
    }
}

impl OdeSystem<ORBIT_STATE_DIM> for OrbitDynamics {
    fn derivative(
        &mut self,
        t: f64,
        y: &SVector<f64, ORBIT_STATE_DIM>,
    ) -> SVector<f64, ORBIT_STATE_DIM> {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let p = self.evaluate(t, &r, &v);
        let a = p.accel_gcrf_m_s2;
        SVector::<f64, ORBIT_STATE_DIM>::from_column_slice(&[
            v.x,
            v.y,
            v.z,
            a.x,
            a.y,
            a.z,
            p.drag_power_w_kg,
        ])
    }
}

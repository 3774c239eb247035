//! Classical Keplerian elements <-> Cartesian state.

use crate::error::Result;
use crate::Vector3;

/// Osculating classical elements (angles in rad, a in m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeplerElements {
    pub a_m: f64,
    pub e: f64,
    pub i_rad: f64,
    pub raan_rad: f64,
    pub argp_rad: f64,
    /// True anomaly.
    pub ta_rad: f64,
}

impl KeplerElements {
    /// From a Cartesian state (any inertial frame). Handles circular/equatorial cases with the usual
    /// conventions (argp = 0 for e ≈ 0; raan = 0 for i ≈ 0). Errors on non-elliptic or degenerate states.
    pub fn from_state(_r_m: &Vector3, _v_m_s: &Vector3, _mu: f64) -> Result<KeplerElements> {
        todo!()
    }
    /// To a Cartesian state. Errors on a <= 0, e outside [0, 1).
    pub fn to_state(&self, _mu: f64) -> Result<(Vector3, Vector3)> {
        todo!()
    }
    /// Mean anomaly from the true anomaly (elliptic).
    pub fn mean_anomaly_rad(&self) -> f64 {
        todo!()
    }
    /// Elements with the true anomaly computed from a mean anomaly (Kepler's equation, Newton).
    pub fn with_mean_anomaly(self, _m_rad: f64) -> KeplerElements {
        todo!()
    }
    /// Argument of latitude u = argp + ta.
    pub fn arg_of_latitude_rad(&self) -> f64 {
        self.argp_rad + self.ta_rad
    }
    pub fn perigee_radius_m(&self) -> f64 {
        self.a_m * (1.0 - self.e)
    }
    pub fn apogee_radius_m(&self) -> f64 {
        self.a_m * (1.0 + self.e)
    }
}

//! Configuration pieces shared by every simulation kind (the initial state); the environment's
//! is in [`crate::sim::environment`].

use crate::error::{invalid, Result};
use crate::time::Epoch;
use crate::Vector3;
use serde::{Deserialize, Serialize};

/// Radius below which an initial position is refused as inside the Earth (m; above the polar
/// radius 6356.8 km, below the equatorial 6378.1 km plus the lowest orbits' altitude).
pub const MIN_INITIAL_RADIUS_M: f64 = 6.4e6;

/// The initial state: epoch (UTC) and GCRF position and velocity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    #[serde(with = "epoch_iso")]
    pub epoch: Epoch,
    pub r_gcrf_m: [f64; 3],
    pub v_gcrf_m_s: [f64; 3],
}

impl InitialState {
    pub fn new(epoch: Epoch, r_gcrf_m: Vector3, v_gcrf_m_s: Vector3) -> InitialState {
        InitialState {
            epoch,
            r_gcrf_m: r_gcrf_m.into(),
            v_gcrf_m_s: v_gcrf_m_s.into(),
        }
    }

    pub fn r(&self) -> Vector3 {
        Vector3::from(self.r_gcrf_m)
    }

    pub fn v(&self) -> Vector3 {
        Vector3::from(self.v_gcrf_m_s)
    }

    pub fn validate(&self) -> Result<()> {
        let r = self.r();
        if !r.iter().all(|x| x.is_finite()) || r.norm() < MIN_INITIAL_RADIUS_M {
            return Err(invalid(
                "orbit",
                "initial position must be finite and above the Earth's surface",
            ));
        }
        if !self.v().iter().all(|x| x.is_finite()) {
            return Err(invalid("orbit", "initial velocity must be finite"));
        }
        Ok(())
    }
}

/// Serde form of an epoch: its ISO 8601 UTC text.
pub mod epoch_iso {
    use crate::time::Epoch;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(e: &Epoch, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&e.to_iso_utc())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Epoch, D::Error> {
        let text = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        Epoch::from_iso(&text).map_err(|e| serde::de::Error::custom(e.to_string()))
    }
}

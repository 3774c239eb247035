//! Configuration pieces shared by every simulation kind (the initial state); the environment's
//! is in [`crate::sim::environment`].

use crate::error::{invalid, Result};
use crate::time::Epoch;
use crate::Vector3;
use serde::{Deserialize, Serialize};

/// Radius below which an initial position is refused as inside the Earth (m; above the polar
/// radius 6356.8 km, below the equatorial 6378.1 km plus the lowest orbits' altitude).
pub const MIN_INITIAL_RADIUS_M: f64 = 6.4e6;

/// Most output rows a run may record (duration / sampling interval): 10 million rows of a few
/// dozen columns are a few GB, more than a run should ever hold in memory.
pub const MAX_OUTPUT_SAMPLES: f64 = 1.0e7;

/// Errors unless `duration_s / interval_s` is within [`MAX_OUTPUT_SAMPLES`] (`field` names the
/// interval).
pub fn check_sample_count(field: &str, duration_s: f64, interval_s: f64) -> Result<()> {
    let n = duration_s / interval_s;
    if n > MAX_OUTPUT_SAMPLES {
        return Err(invalid(
            field,
            format!(
                "{interval_s} s over {duration_s} s gives {n:.3e} output rows, more than the {MAX_OUTPUT_SAMPLES:.0e} a run may hold; use a longer interval"
            ),
        ));
    }
    Ok(())
}

/// Errors unless the start is above the ground and above the stop altitude (geodetic, m).
pub fn check_start_altitude(start_altitude_m: f64, stop_altitude_m: f64) -> Result<()> {
    if start_altitude_m.is_nan() || start_altitude_m <= 0.0 {
        return Err(invalid(
            "orbit",
            format!(
                "the initial position is {:.1} km below the Earth's surface (geodetic altitude)",
                -start_altitude_m / 1000.0
            ),
        ));
    }
    if stop_altitude_m >= start_altitude_m {
        return Err(invalid(
            "simulation.stop_altitude_m",
            format!(
                "the stop altitude {:.1} km must be below the initial altitude {:.1} km",
                stop_altitude_m / 1000.0,
                start_altitude_m / 1000.0
            ),
        ));
    }
    Ok(())
}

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

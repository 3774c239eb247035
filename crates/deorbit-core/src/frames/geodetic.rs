//! WGS-84 geodetic coordinates.

use crate::error::Result;
use crate::{Matrix3, Vector3};

/// Geodetic latitude, longitude (rad) and height above the WGS-84 ellipsoid (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    pub lat_rad: f64,
    pub lon_rad: f64,
    pub alt_m: f64,
}

/// ITRF Cartesian -> geodetic (exact or iterated to < 1e-9 m). Longitude in (−π, π].
pub fn geodetic_from_itrf(_r_itrf_m: &Vector3) -> Geodetic {
    todo!()
}

/// Geodetic -> ITRF Cartesian. Errors if |lat| > π/2 or alt < −R_E/2 (names the field).
pub fn itrf_from_geodetic(_lat_rad: f64, _lon_rad: f64, _alt_m: f64) -> Result<Vector3> {
    todo!()
}

/// Rotation NED <- ITRF at a geodetic point (rows: north, east, down).
pub fn dcm_ned_itrf(_lat_rad: f64, _lon_rad: f64) -> Matrix3 {
    todo!()
}

//! Analytic low-precision Sun position (Astronomical Almanac / Vallado Alg. 29), GCRF, ~0.01°.
//! OWNER: env helper.

use crate::time::Epoch;
use crate::Vector3;

/// Sun position in GCRF (m).
pub fn sun_position_gcrf_m(_epoch: &Epoch) -> Vector3 {
    todo!()
}

/// Whether a point is in Earth's cylindrical shadow.
pub fn in_cylindrical_shadow(r_gcrf_m: &Vector3, sun_gcrf_m: &Vector3) -> bool {
    let s = sun_gcrf_m.normalize();
    let along = r_gcrf_m.dot(&s);
    along < 0.0 && (r_gcrf_m - along * s).norm() < crate::constants::R_EARTH_EQ_M
}

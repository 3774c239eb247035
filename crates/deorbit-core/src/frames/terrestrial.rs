//! GCRF -> ITRF rotation: IAU 2006/2000A CIO-based (via `sofars`), Earth rotation angle from UT1,
//! polar motion. `TerrestrialFrame` caches the expensive precession–nutation matrix (re-evaluated
//! at fixed nodes and interpolated) so that per-step cost is a few trig calls.

use crate::frames::eop::EarthOrientation;
use crate::time::Epoch;
use crate::{Matrix3, Vector3};

/// Full-accuracy rotation matrix ITRF <- GCRF (`r_itrf = dcm * r_gcrf`). `eop = None` means
/// UT1 = UTC and zero polar motion.
pub fn dcm_itrf_gcrf(_epoch: &Epoch, _eop: Option<&EarthOrientation>) -> Matrix3 {
    todo!()
}

/// Cached GCRF<->ITRF transformation for propagation: precession–nutation evaluated at most once
/// per `node_spacing_s` and interpolated in between; Earth rotation evaluated exactly.
#[derive(Clone, Debug)]
pub struct TerrestrialFrame {
    // helper: fields
}

impl TerrestrialFrame {
    /// `use_eop = false` uses UT1 = UTC and zero polar motion.
    pub fn new(_use_eop: bool) -> TerrestrialFrame {
        todo!()
    }
    /// ITRF <- GCRF at `epoch`.
    pub fn dcm_itrf_gcrf(&mut self, _epoch: &Epoch) -> Matrix3 {
        todo!()
    }
    /// Earth's angular-velocity vector expressed in GCRF (rad/s), for the co-rotating atmosphere.
    pub fn omega_earth_gcrf(&mut self, _epoch: &Epoch) -> Vector3 {
        todo!()
    }
}

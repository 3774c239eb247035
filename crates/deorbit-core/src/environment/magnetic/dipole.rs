//! Centred dipole fields: tilted (from the IGRF degree-1 terms at an epoch) or aligned with the
//! rotation axis (the SPEC A.8 check model, B0 = 29.87 µT by default). OWNER: env helper.

use crate::environment::magnetic::MagneticField;
use crate::time::Epoch;
use crate::Vector3;

#[derive(Clone, Debug)]
pub struct Dipole {
    // helper: fields
}

impl Dipole {
    /// Dipole aligned with −z (field points north at the equator), equatorial surface field `b0_t`
    /// at reference radius R_E = 6371.2 km.
    pub fn aligned(_b0_t: f64) -> Dipole {
        todo!()
    }
    /// Tilted centred dipole from IGRF-14's g10, g11, h11 at `epoch`.
    pub fn tilted_igrf(_epoch: &Epoch) -> Dipole {
        todo!()
    }
}

impl MagneticField for Dipole {
    fn field_itrf_T(&self, _epoch: &Epoch, _r_itrf_m: &Vector3) -> Vector3 {
        todo!()
    }
    fn name(&self) -> &'static str {
        "dipole"
    }
}

//! IGRF from the official IAGA coefficient files (`data/igrf/`): Schmidt semi-normalised
//! spherical harmonics, geocentric synthesis, secular variation beyond the last main-field epoch.
//! OWNER: env helper.

use crate::environment::magnetic::MagneticField;
use crate::error::Result;
use crate::time::Epoch;
use crate::Vector3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IgrfGeneration {
    Igrf12,
    Igrf13,
    Igrf14,
}

#[derive(Clone, Debug)]
pub struct Igrf {
    // helper: fields
}

impl Igrf {
    /// Loads (once per generation) the compiled-in coefficients.
    pub fn new(_generation: IgrfGeneration) -> Igrf {
        todo!()
    }
    /// Validity range in decimal years.
    pub fn validity_years(&self) -> (f64, f64) {
        todo!()
    }
    /// Errors if `epoch` lies outside the validity range (names `epoch`).
    pub fn check_epoch(&self, _epoch: &Epoch) -> Result<()> {
        todo!()
    }
    /// Field in geodetic NED (nT) at geodetic lat/lon (deg) and height (km) — the `deorbit env field`
    /// query. Validates inputs, naming the field.
    pub fn field_ned_nt(
        &self,
        _epoch: &Epoch,
        _lat_deg: f64,
        _lon_deg: f64,
        _alt_km: f64,
    ) -> Result<[f64; 3]> {
        todo!()
    }
}

impl MagneticField for Igrf {
    fn field_itrf_T(&self, _epoch: &Epoch, _r_itrf_m: &Vector3) -> Vector3 {
        todo!()
    }
    fn name(&self) -> &'static str {
        "igrf"
    }
}

//! Geomagnetic field models: IGRF-14/13/12 from the official IAGA coefficient files, and dipoles.

pub mod dipole;
pub mod igrf;

use crate::time::Epoch;
use crate::Vector3;

pub use dipole::Dipole;
pub use igrf::{Igrf, IgrfGeneration};

crate::tagged_enum! {
    /// Geomagnetic field model by scenario tag.
    pub enum FieldModel: "magnetic_field" {
        #[default]
        Igrf14 = "igrf14" | "igrf",
        Igrf13 = "igrf13",
        Igrf12 = "igrf12",
        /// Tilted dipole from the IGRF degree-1 terms at the epoch.
        Dipole = "dipole",
        /// Dipole aligned with the rotation axis, B0 = 29.87 µT (the Floquet analysis' model).
        AlignedDipole = "aligned_dipole",
    }
}

/// A main-field model.
#[allow(non_snake_case)]
pub trait MagneticField: Send + Sync {
    /// Field vector (tesla) in ITRF at an ITRF position (m).
    fn field_itrf_T(&self, epoch: &Epoch, r_itrf_m: &Vector3) -> Vector3;
    /// Short tag, as used in scenario files.
    fn name(&self) -> &'static str;
}

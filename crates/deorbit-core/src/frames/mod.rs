//! Reference frames: GCRF <-> ITRF (IAU 2006/2000A via `sofars`, optional EOP), WGS-84 geodetic,
//! the two LVLH conventions (P1 and P2), RSW, Keplerian elements, and TEME (SGP4 output) -> ITRF/GCRF.
//!
//! The signatures below are the contract other modules code against (see docs/models.md#frames).

pub mod elements;
pub mod eop;
pub mod geodetic;
pub mod lvlh;
pub mod teme;
pub mod terrestrial;

pub use elements::{
    eccentric_from_mean_anomaly, eccentric_from_true_anomaly, mean_from_eccentric_anomaly,
    true_from_eccentric_anomaly, KeplerElements,
};
pub use eop::{EarthOrientation, EopValues};
pub use geodetic::{
    dcm_ned_itrf, geodetic_from_itrf, geodetic_from_itrf_checked, itrf_from_geodetic, Geodetic,
};
pub use lvlh::{dcm_lvlh_p1_gcrf, dcm_lvlh_p2_gcrf, dcm_rsw_gcrf};
pub use terrestrial::{
    dcm_itrf_gcrf, dcm_itrf_gcrf_with, rotation_angle_between, TerrestrialFrame,
    DEFAULT_NODE_SPACING_S,
};

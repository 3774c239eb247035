//! Reference frames: GCRF <-> ITRF (IAU 2006/2000A via `sofars`, optional EOP), WGS-84 geodetic,
//! the two LVLH conventions (P1 and P2), RSW, and Keplerian elements.
//!
//! OWNER: frames helper. The signatures below are the contract other modules code against.

pub mod elements;
pub mod eop;
pub mod geodetic;
pub mod lvlh;
pub mod terrestrial;

pub use elements::KeplerElements;
pub use eop::{EarthOrientation, EopValues};
pub use geodetic::{dcm_ned_itrf, geodetic_from_itrf, itrf_from_geodetic, Geodetic};
pub use lvlh::{dcm_lvlh_p1_gcrf, dcm_lvlh_p2_gcrf, dcm_rsw_gcrf};
pub use terrestrial::{dcm_itrf_gcrf, TerrestrialFrame};

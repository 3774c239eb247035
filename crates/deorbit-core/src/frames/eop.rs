//! Earth-orientation parameters from a shipped IERS `finals2000A` snapshot (compiled in from
//! `data/eop/finals2000A.all`). Outside the table: UT1−UTC held at the nearest end value, polar
//! motion zero... (helper: document what you choose). Never downloaded.

use crate::error::Result;

/// EOP at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EopValues {
    pub ut1_minus_utc_s: f64,
    pub xp_rad: f64,
    pub yp_rad: f64,
}

/// An EOP table (daily values, linearly interpolated).
#[derive(Clone, Debug)]
pub struct EarthOrientation {
    // helper: fields
}

impl EarthOrientation {
    /// Parses finals2000A text (IERS fixed-column format).
    pub fn from_finals2000a(_text: &str) -> Result<EarthOrientation> {
        todo!()
    }
    /// The shipped snapshot (parsed once).
    pub fn shipped() -> &'static EarthOrientation {
        todo!()
    }
    /// Values at a UTC modified Julian date.
    pub fn at_mjd_utc(&self, _mjd_utc: f64) -> EopValues {
        todo!()
    }
}

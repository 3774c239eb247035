//! Space-weather indices for NRLMSISE-00: constant, a CelesTrak CSSI-format history table
//! (shipped: `data/space_weather/SpaceWeather-All-v1.2.txt`), and continuous-time cubic
//! interpolation of the indices (SPEC B.8). OWNER: msis helper.

use crate::error::Result;
use crate::time::Epoch;

/// The indices NRLMSISE-00 needs at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceWeatherAt {
    /// F10.7 of the previous day (sfu).
    pub f107: f64,
    /// 81-day centred average F10.7 (sfu).
    pub f107a: f64,
    /// Daily Ap.
    pub ap_daily: f64,
    /// Ap history for switch 9 = −1: [daily, 3h now, 3h −3h, −6h, −9h, mean 12–33 h, mean 36–57 h].
    pub ap_history: Option<[f64; 7]>,
}

impl Default for SpaceWeatherAt {
    fn default() -> Self {
        SpaceWeatherAt {
            f107: 150.0,
            f107a: 150.0,
            ap_daily: 4.0,
            ap_history: None,
        }
    }
}

/// A source of indices.
pub trait SpaceWeather: Send + Sync {
    fn at(&self, epoch: &Epoch) -> SpaceWeatherAt;
}

/// Constant indices.
#[derive(Clone, Copy, Debug)]
pub struct ConstantSpaceWeather(pub SpaceWeatherAt);

impl SpaceWeather for ConstantSpaceWeather {
    fn at(&self, _epoch: &Epoch) -> SpaceWeatherAt {
        self.0
    }
}

/// How a table is read between samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// As published: daily / 3-hourly steps (discontinuous).
    Step,
    /// Continuous-time cubic interpolation of each index series, clipped at physical minima.
    Cubic,
}

/// A CSSI-format table (observed + daily/monthly predicted sections).
#[derive(Clone, Debug)]
pub struct CssiTable {
    // helper: fields
}

impl CssiTable {
    pub fn parse(_text: &str) -> Result<CssiTable> {
        todo!()
    }
    /// The shipped table (parsed once).
    pub fn shipped() -> &'static CssiTable {
        todo!()
    }
    /// First and last covered UTC MJD.
    pub fn coverage_mjd(&self) -> (f64, f64) {
        todo!()
    }
    /// Indices at an epoch (errors outside the table, naming `epoch`).
    pub fn indices(
        &self,
        _epoch: &Epoch,
        _mode: Interpolation,
        _ap_history: bool,
    ) -> Result<SpaceWeatherAt> {
        todo!()
    }
}

//! NRLMSISE-00 (Picone, Hedin, Drob 2002). Coefficient tables are data, compiled in from
//! `data/nrlmsise00/` and parsed once. OWNER: msis helper.

use crate::environment::atmosphere::Atmosphere;
use crate::environment::space_weather::SpaceWeatherAt;
use crate::error::Result;
use crate::time::Epoch;
use crate::Vector3;

/// Inputs of one NRLMSISE-00 evaluation (the model's own argument list).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MsisInput {
    /// Day of year (1-based). A fractional value is allowed (continuous-time mode, SPEC B.8).
    pub doy: f64,
    /// Seconds of the UT day.
    pub sec: f64,
    pub alt_km: f64,
    pub g_lat_deg: f64,
    pub g_lon_deg: f64,
    /// Local apparent solar time, hours (usually sec/3600 + lon/15).
    pub lst_h: f64,
    pub f107a: f64,
    pub f107: f64,
    pub ap: f64,
    /// 3-hourly Ap history (switch 9 = −1) when present.
    pub ap_array: Option<[f64; 7]>,
}

/// Outputs: number densities (1/m^3), total mass density (kg/m^3) and temperatures (K).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MsisOutput {
    /// d[0..9] as in the C/Fortran model: He, O, N2, O2, Ar, total mass (gtd7 convention), H, N,
    /// anomalous O — number densities in 1/m^3, mass density in kg/m^3.
    pub d: [f64; 9],
    /// t[0] exospheric, t[1] at altitude.
    pub t: [f64; 2],
}

/// The model with its switches (all 1 except those set).
#[derive(Clone, Debug)]
pub struct Nrlmsise00 {
    // helper: fields
}

impl Nrlmsise00 {
    pub fn new() -> Nrlmsise00 {
        todo!()
    }
    /// gtd7: neutral densities; validates inputs (names the field).
    pub fn gtd7(&self, _input: &MsisInput) -> Result<MsisOutput> {
        todo!()
    }
    /// gtd7d: as gtd7 but total mass density d[5] includes anomalous oxygen (the drag density).
    pub fn gtd7d(&self, _input: &MsisInput) -> Result<MsisOutput> {
        todo!()
    }
}

impl Default for Nrlmsise00 {
    fn default() -> Self {
        Nrlmsise00::new()
    }
}

impl Atmosphere for Nrlmsise00 {
    fn density_kg_m3(&self, _epoch: &Epoch, _r: &Vector3, _alt_m: f64, _sw: &SpaceWeatherAt) -> f64 {
        todo!()
    }
    fn uses_space_weather(&self) -> bool {
        true
    }
    fn name(&self) -> &'static str {
        "nrlmsise00"
    }
}

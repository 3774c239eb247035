//! NRLMSISE-00 (Picone, Hedin, Drob 2002). Coefficient tables are data, compiled in from
//! `data/nrlmsise00/` and parsed once. See docs/models.md#nrlmsise-00.
//!
//! Our own implementation of the published algorithm; outputs in SI (1/m^3, kg/m^3, K).
//! Conventions:
//! * Switches 1–23 as in the model (1 on, 0 off, 2 = main effect off, cross terms on). Index 0
//!   (the reference releases' unit flag) is ignored: output is always SI.
//! * Switch 9: with `MsisInput::ap_array` present (and switch 9 not 0) the 3-hourly Ap history
//!   mode (switch 9 = −1) is used; setting switch 9 to −1 explicitly requires `ap_array`.
//! * `doy` may be fractional (continuous-time use, docs/models.md#nrlmsise-00-continuous-time); the
//!   classic convention is integer.

mod data;
mod harmonics;
mod model;
mod profile;

pub use data::parse_coefficients;

use crate::constants::{DAY_S, HOUR_S};
use crate::environment::atmosphere::Atmosphere;
use crate::environment::space_weather::SpaceWeatherAt;
use crate::error::{check_range, invalid, Result};
use crate::frames::geodetic::geodetic_latitude_sin_cos_fast;
use crate::time::Epoch;
use crate::Vector3;

use harmonics::{Context, SwitchFactors};

/// Highest altitude the model is evaluated at (km); it is fitted to 1000 km and extrapolates
/// smoothly above. `density_kg_m3` returns 0 above this.
pub const MAX_ALT_KM: f64 = 5000.0;

/// Inputs of one NRLMSISE-00 evaluation (the model's own argument list).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MsisInput {
    /// Day of year (1-based). A fractional value is allowed (continuous-time mode, see
    /// docs/models.md#nrlmsise-00-continuous-time).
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

/// The model switches 0..23 (see the module notes). Default: all on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Switches(pub [i32; 24]);

impl Default for Switches {
    fn default() -> Self {
        let mut v = [1; 24];
        v[0] = 0;
        Switches(v)
    }
}

/// The model with its switches (all 1 except those set).
#[derive(Clone, Debug)]
pub struct Nrlmsise00 {
    switches: Switches,
    factors: SwitchFactors,
    /// Use doy + sec/86400 in `density_kg_m3` (no jump at UTC midnight).
    continuous_doy: bool,
}

impl Nrlmsise00 {
    pub fn new() -> Nrlmsise00 {
        Nrlmsise00::with_switches(Switches::default()).expect("default switches are valid")
    }

    /// A model with the given switches (each 0, 1 or 2; switch 9 also −1).
    pub fn with_switches(switches: Switches) -> Result<Nrlmsise00> {
        for (i, &v) in switches.0.iter().enumerate().skip(1) {
            let ok = (0..=2).contains(&v) || (i == 9 && v == -1);
            if !ok {
                return Err(invalid(
                    format!("switches[{i}]"),
                    format!("must be 0, 1 or 2 (switch 9 also -1), got {v}"),
                ));
            }
        }
        // Force the model to parse its tables now rather than on the first call.
        let _ = data::coefficients();
        Ok(Nrlmsise00 {
            switches,
            factors: SwitchFactors::from_values(&switches.0),
            continuous_doy: false,
        })
    }

    /// Makes `density_kg_m3` pass a continuous day of year (doy + UT seconds/86400).
    pub fn with_continuous_doy(mut self, on: bool) -> Nrlmsise00 {
        self.continuous_doy = on;
        self
    }

    pub fn switches(&self) -> Switches {
        self.switches
    }

    /// gtd7: neutral densities; validates inputs (names the field).
    pub fn gtd7(&self, input: &MsisInput) -> Result<MsisOutput> {
        let raw = self.evaluate(input)?;
        Ok(to_si(&raw, raw.d[5]))
    }

    /// gtd7d: as gtd7 but total mass density d[5] includes anomalous oxygen (the drag density).
    pub fn gtd7d(&self, input: &MsisInput) -> Result<MsisOutput> {
        let raw = self.evaluate(input)?;
        Ok(to_si(&raw, model::mass_density_with_anomalous_o(&raw.d)))
    }

    fn evaluate(&self, input: &MsisInput) -> Result<model::Raw> {
        check_range("doy", input.doy, 1.0, 367.0)?;
        check_range("sec", input.sec, 0.0, DAY_S + 1.0)?;
        check_range("alt_km", input.alt_km, 0.0, MAX_ALT_KM)?;
        check_range("g_lat_deg", input.g_lat_deg, -90.0, 90.0)?;
        check_range("g_lon_deg", input.g_lon_deg, -360.0, 360.0)?;
        check_range("lst_h", input.lst_h, -48.0, 48.0)?;
        check_range("f107a", input.f107a, 0.0, 1000.0)?;
        check_range("f107", input.f107, 0.0, 1000.0)?;
        check_range("ap", input.ap, 0.0, 1000.0)?;
        let mut factors = self.factors;
        let history = match (input.ap_array, self.switches.0[9]) {
            (_, 0) => [0.0; 7],
            (Some(a), _) => {
                for (i, v) in a.iter().enumerate() {
                    if !(v.is_finite() && (0.0..=1000.0).contains(v)) {
                        check_range(&format!("ap_array[{i}]"), *v, 0.0, 1000.0)?;
                    }
                }
                factors.sw[9] = -1.0;
                factors.swc[9] = -1.0;
                a
            }
            (None, -1) => {
                return Err(invalid(
                    "ap_array",
                    "required when switch 9 is -1 (Ap history mode)",
                ))
            }
            (None, _) => [0.0; 7],
        };
        let ctx = Context::new(
            input.doy,
            input.sec,
            input.g_lat_deg,
            input.g_lon_deg,
            input.lst_h,
            input.f107a,
            input.f107,
            input.ap,
            history,
            factors,
        );
        Ok(model::evaluate(&ctx, input.alt_km))
    }
}

/// Model units (cm^-3, g/cm^3) to SI (m^-3, kg/m^3), with the chosen total mass density.
fn to_si(raw: &model::Raw, mass_g_cm3: f64) -> MsisOutput {
    let mut d = raw.d.map(|v| v * 1.0e6);
    d[5] = mass_g_cm3 * 1.0e3;
    MsisOutput { d, t: raw.t }
}

impl Default for Nrlmsise00 {
    fn default() -> Self {
        Nrlmsise00::new()
    }
}

/// Geodetic (WGS-84) latitude and longitude, degrees, of an ITRF position (Bowring's algebraic
/// latitude: two trigonometric calls in all).
fn geodetic_lat_lon_deg(r_itrf_m: &Vector3) -> (f64, f64) {
    let p = r_itrf_m.x.hypot(r_itrf_m.y);
    let (sl, cl) = geodetic_latitude_sin_cos_fast(p, r_itrf_m.z);
    let lat = sl.atan2(cl);
    let lon = r_itrf_m.y.atan2(r_itrf_m.x);
    (lat.to_degrees(), lon.to_degrees())
}

impl Atmosphere for Nrlmsise00 {
    fn density_kg_m3(&self, epoch: &Epoch, r: &Vector3, alt_m: f64, sw: &SpaceWeatherAt) -> f64 {
        let alt_km = alt_m / 1000.0;
        if !alt_km.is_finite()
            || alt_km > MAX_ALT_KM
            || !(r.x.is_finite() && r.y.is_finite() && r.z.is_finite())
        {
            return 0.0;
        }
        let (lat, lon) = geodetic_lat_lon_deg(r);
        let (_, doy, sec) = epoch.utc_year_doy_seconds();
        let doy = if self.continuous_doy {
            doy as f64 + sec / DAY_S
        } else {
            doy as f64
        };
        let input = MsisInput {
            doy: doy.min(366.999_999),
            sec: sec.min(DAY_S),
            alt_km: alt_km.max(0.0),
            g_lat_deg: lat,
            g_lon_deg: lon,
            lst_h: sec / HOUR_S + lon / 15.0,
            f107a: sw.f107a,
            f107: sw.f107,
            ap: sw.ap_daily,
            ap_array: sw.ap_history,
        };
        match self.gtd7d(&input) {
            Ok(out) if out.d[5].is_finite() && out.d[5] > 0.0 => out.d[5],
            _ => 0.0,
        }
    }
    fn uses_space_weather(&self) -> bool {
        true
    }
    fn name(&self) -> &'static str {
        "nrlmsise00"
    }
}

#[cfg(test)]
mod tests;

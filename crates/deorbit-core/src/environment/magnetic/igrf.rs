//! IGRF from the official IAGA coefficient files (`data/igrf/`): Schmidt semi-normalised
//! spherical harmonics, geocentric synthesis, secular variation beyond the last main-field epoch
//! (docs/models.md#igrf).
//!
//! Design: the coefficient tables are parsed once per generation (`OnceLock`). Evaluation goes
//! through an [`IgrfSnapshot`] — the coefficients interpolated to one decimal year — whose
//! [`IgrfSnapshot::field_itrf_T`] is a pure Cartesian synthesis (recursive solid harmonics, no
//! trigonometry, no allocation). The [`MagneticField`] impl of [`Igrf`] keeps one snapshot per
//! thread and generation (`thread_local!`, so no locking and nothing shared between threads) and
//! rebuilds it when the epoch moved by more than [`SNAPSHOT_REUSE_S`] (1 hour). The largest
//! secular variation of any field component on or above the surface is below 300 nT/yr
//! (IGRF-14, 1900–2030, 4°×5° grid at sea level: 295 nT/yr), so reusing a snapshot for up to an
//! hour costs at most 300 / 8766 ≈ 0.034 nT (a 1-day reuse would allow 0.8 nT, too much).

mod coeffs;
mod synthesis;

use crate::constants::{HOUR_S, WGS84_F};
use crate::environment::magnetic::MagneticField;
use crate::error::{check_range, invalid, Result};
use crate::time::Epoch;
use crate::Vector3;
use std::cell::RefCell;
use std::sync::OnceLock;

pub use coeffs::{CoefficientTable, GaussSet, N_MAX};

/// IGRF reference radius, m.
pub const IGRF_REFERENCE_RADIUS_M: f64 = 6_371_200.0;
/// How far (s) a cached snapshot may be from the requested epoch before it is rebuilt.
pub const SNAPSHOT_REUSE_S: f64 = HOUR_S;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IgrfGeneration {
    Igrf12,
    Igrf13,
    Igrf14,
}

impl IgrfGeneration {
    fn index(self) -> usize {
        match self {
            IgrfGeneration::Igrf12 => 0,
            IgrfGeneration::Igrf13 => 1,
            IgrfGeneration::Igrf14 => 2,
        }
    }
}

static TABLES: [OnceLock<CoefficientTable>; 3] =
    [OnceLock::new(), OnceLock::new(), OnceLock::new()];

fn table(generation: IgrfGeneration) -> &'static CoefficientTable {
    TABLES[generation.index()].get_or_init(|| {
        // The files are compiled in and covered by unit tests, so a parse failure is a build defect.
        let parsed = match generation {
            IgrfGeneration::Igrf12 => {
                coeffs::parse_iaga_table(include_str!("../../../../../data/igrf/igrf12coeffs.txt"))
            }
            IgrfGeneration::Igrf13 => {
                coeffs::parse_shc(include_str!("../../../../../data/igrf/IGRF13.shc"))
            }
            IgrfGeneration::Igrf14 => {
                coeffs::parse_shc(include_str!("../../../../../data/igrf/IGRF14.shc"))
            }
        };
        parsed.expect("compiled-in IGRF coefficient file is valid")
    })
}

#[derive(Clone, Debug)]
pub struct Igrf {
    generation: IgrfGeneration,
    table: &'static CoefficientTable,
}

/// IGRF coefficients at one decimal year, ready for fast synthesis.
#[derive(Clone, Debug)]
pub struct IgrfSnapshot {
    year: f64,
    gauss: GaussSet,
    synth: synthesis::Synthesis,
}

impl IgrfSnapshot {
    /// Snapshot from explicit Schmidt semi-normalised coefficients (nT) — for tests and dipoles.
    pub fn from_gauss(year: f64, gauss: GaussSet) -> IgrfSnapshot {
        IgrfSnapshot {
            year,
            gauss,
            synth: synthesis::Synthesis::new(&gauss),
        }
    }
    /// Decimal year the coefficients belong to.
    pub fn year(&self) -> f64 {
        self.year
    }
    /// Schmidt semi-normalised Gauss coefficients (g, h) in nT.
    pub fn gauss(&self, n: usize, m: usize) -> (f64, f64) {
        if n == 0 || n > N_MAX || m > n {
            return (0.0, 0.0);
        }
        (self.gauss.g[n][m], self.gauss.h[n][m])
    }
    /// Field (nT) in ITRF Cartesian at an ITRF position (m). Returns zero at the origin or for a
    /// non-finite position (the expansion is meaningless there).
    pub fn field_itrf_nT(&self, r_itrf_m: &Vector3) -> Vector3 {
        let s = r_itrf_m / IGRF_REFERENCE_RADIUS_M;
        let r2 = s.norm_squared();
        if !(r2.is_finite() && r2 > 1e-12) {
            return Vector3::zeros();
        }
        self.synth.field(s.x, s.y, s.z)
    }
    /// Field (T) in ITRF Cartesian at an ITRF position (m).
    #[allow(non_snake_case)]
    pub fn field_itrf_T(&self, r_itrf_m: &Vector3) -> Vector3 {
        self.field_itrf_nT(r_itrf_m) * 1e-9
    }
}

thread_local! {
    static CACHE: RefCell<[Option<(f64, IgrfSnapshot)>; 3]> = const { RefCell::new([None, None, None]) };
}

impl Igrf {
    /// Loads (once per generation) the compiled-in coefficients.
    pub fn new(generation: IgrfGeneration) -> Igrf {
        Igrf {
            generation,
            table: table(generation),
        }
    }
    pub fn generation(&self) -> IgrfGeneration {
        self.generation
    }
    /// Validity range in decimal years.
    pub fn validity_years(&self) -> (f64, f64) {
        let e = &self.table.epochs;
        (e[0], e[e.len() - 1])
    }
    /// Errors if `epoch` lies outside the validity range (names `epoch`).
    pub fn check_epoch(&self, epoch: &Epoch) -> Result<()> {
        let (lo, hi) = self.validity_years();
        let y = epoch.decimal_year_utc();
        if y.is_finite() && y >= lo && y <= hi {
            Ok(())
        } else {
            Err(invalid(
                "epoch",
                format!(
                    "{:?} is valid from {lo:.1} to {hi:.1} (decimal year), got {y:.4} ({epoch})",
                    self.generation
                ),
            ))
        }
    }
    /// Coefficients at a decimal year, clamped to the validity range.
    pub fn snapshot_at_year(&self, year: f64) -> IgrfSnapshot {
        let (lo, hi) = self.validity_years();
        let y = if year.is_finite() {
            year.clamp(lo, hi)
        } else {
            lo
        };
        IgrfSnapshot::from_gauss(y, self.table.at_year(y))
    }
    /// Coefficients at `epoch`; errors outside the validity range (names `epoch`).
    pub fn snapshot(&self, epoch: &Epoch) -> Result<IgrfSnapshot> {
        self.check_epoch(epoch)?;
        Ok(self.snapshot_at_year(epoch.decimal_year_utc()))
    }
    /// Field in geodetic NED (nT) at geodetic lat/lon (deg) and height (km) — the `deorbit env field`
    /// query. Validates inputs, naming the field.
    pub fn field_ned_nT(
        &self,
        epoch: &Epoch,
        lat_deg: f64,
        lon_deg: f64,
        alt_km: f64,
    ) -> Result<[f64; 3]> {
        check_range("lat_deg", lat_deg, -90.0, 90.0)?;
        check_range("lon_deg", lon_deg, -360.0, 360.0)?;
        check_range("alt_km", alt_km, -1.0, 100_000.0)?;
        let snap = self.snapshot(epoch)?;
        let (sp, cp) = lat_deg.to_radians().sin_cos();
        let (sl, cl) = lon_deg.to_radians().sin_cos();
        let r = itrf_from_geodetic_m(sp, cp, sl, cl, alt_km * 1e3);
        let b = snap.field_itrf_nT(&r);
        let north = -sp * cl * b.x - sp * sl * b.y + cp * b.z;
        let east = -sl * b.x + cl * b.y;
        let down = -cp * cl * b.x - cp * sl * b.y - sp * b.z;
        Ok([north, east, down])
    }
}

/// WGS-84 geodetic (sines/cosines of latitude and longitude, height in m) to ITRF Cartesian (m).
/// Kept local so this module does not depend on the frames module.
fn itrf_from_geodetic_m(
    sin_lat: f64,
    cos_lat: f64,
    sin_lon: f64,
    cos_lon: f64,
    h_m: f64,
) -> Vector3 {
    let a = crate::constants::R_EARTH_EQ_M;
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let n = a / (1.0 - e2 * sin_lat * sin_lat).sqrt();
    Vector3::new(
        (n + h_m) * cos_lat * cos_lon,
        (n + h_m) * cos_lat * sin_lon,
        (n * (1.0 - e2) + h_m) * sin_lat,
    )
}

impl MagneticField for Igrf {
    /// Field (T). Epochs outside the validity range are clamped to it (use
    /// [`Igrf::check_epoch`] to refuse them up front).
    fn field_itrf_T(&self, epoch: &Epoch, r_itrf_m: &Vector3) -> Vector3 {
        let t = epoch.tai_seconds_j2000();
        let k = self.generation.index();
        CACHE.with(|c| {
            let mut c = c.borrow_mut();
            let fresh = matches!(&c[k], Some((t0, _)) if (t - t0).abs() <= SNAPSHOT_REUSE_S);
            if !fresh {
                c[k] = Some((t, self.snapshot_at_year(epoch.decimal_year_utc())));
            }
            match &c[k] {
                Some((_, snap)) => snap.field_itrf_T(r_itrf_m),
                None => Vector3::zeros(),
            }
        })
    }
    fn name(&self) -> &'static str {
        "igrf"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::DAY_S;
    use crate::time::TimeScale;

    fn epoch(y: i64, m: u32, d: u32) -> Epoch {
        Epoch::from_calendar(TimeScale::Utc, y, m, d, 0, 0, 0.0).unwrap()
    }

    #[test]
    fn validity_ranges() {
        assert_eq!(
            Igrf::new(IgrfGeneration::Igrf12).validity_years(),
            (1900.0, 2020.0)
        );
        assert_eq!(
            Igrf::new(IgrfGeneration::Igrf13).validity_years(),
            (1900.0, 2025.0)
        );
        assert_eq!(
            Igrf::new(IgrfGeneration::Igrf14).validity_years(),
            (1900.0, 2030.0)
        );
        let e = Igrf::new(IgrfGeneration::Igrf12)
            .check_epoch(&epoch(2021, 1, 1))
            .unwrap_err();
        assert!(e.to_string().contains("epoch"));
        assert!(Igrf::new(IgrfGeneration::Igrf14)
            .check_epoch(&epoch(2029, 6, 1))
            .is_ok());
    }

    #[test]
    fn inputs_are_validated_by_name() {
        let m = Igrf::new(IgrfGeneration::Igrf14);
        let t = epoch(2020, 1, 1);
        assert!(m
            .field_ned_nT(&t, 91.0, 0.0, 0.0)
            .unwrap_err()
            .to_string()
            .contains("lat_deg"));
        assert!(m
            .field_ned_nT(&t, 0.0, 400.0, 0.0)
            .unwrap_err()
            .to_string()
            .contains("lon_deg"));
        assert!(m
            .field_ned_nT(&t, 0.0, 0.0, -5.0)
            .unwrap_err()
            .to_string()
            .contains("alt_km"));
        assert!(m.field_ned_nT(&t, 0.0, f64::NAN, 0.0).is_err());
        assert!(m
            .field_ned_nT(&epoch(1899, 1, 1), 0.0, 0.0, 0.0)
            .unwrap_err()
            .to_string()
            .contains("epoch"));
    }

    #[test]
    fn trait_matches_snapshot_and_ned_rotation() {
        let m = Igrf::new(IgrfGeneration::Igrf14);
        let t = epoch(2024, 3, 1);
        let snap = m.snapshot(&t).unwrap();
        let r = Vector3::new(3.1e6, -4.2e6, 4.4e6);
        let a = m.field_itrf_T(&t, &r);
        let b = snap.field_itrf_T(&r);
        assert!((a - b).norm() < 1e-15);
        // At the north pole on the ellipsoid the field is almost straight down (> 50000 nT).
        let ned = m.field_ned_nT(&t, 90.0, 0.0, 0.0).unwrap();
        assert!(ned[2] > 50_000.0 && ned[0].abs() < 5_000.0, "{ned:?}");
        // Total intensity is a rotation invariant.
        let ned = m.field_ned_nT(&t, 30.0, 40.0, 500.0).unwrap();
        let (sp, cp) = 30f64.to_radians().sin_cos();
        let (sl, cl) = 40f64.to_radians().sin_cos();
        let f = snap
            .field_itrf_nT(&itrf_from_geodetic_m(sp, cp, sl, cl, 500e3))
            .norm();
        assert!((f - (ned[0] * ned[0] + ned[1] * ned[1] + ned[2] * ned[2]).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn cache_is_rebuilt_when_the_epoch_moves() {
        let m = Igrf::new(IgrfGeneration::Igrf14);
        let r = Vector3::new(6.8e6, 0.0, 0.0);
        let t0 = epoch(2015, 1, 1);
        let b0 = m.field_itrf_T(&t0, &r);
        let t1 = t0.plus_seconds(10.0 * 365.25 * DAY_S);
        let b1 = m.field_itrf_T(&t1, &r);
        assert!(
            (b1 - b0).norm() > 100e-9,
            "ten years of secular variation must show"
        );
        assert!((b1 - m.snapshot(&t1).unwrap().field_itrf_T(&r)).norm() < 1e-15);
    }

    #[test]
    fn origin_and_nan_give_zero() {
        let snap = Igrf::new(IgrfGeneration::Igrf14).snapshot_at_year(2020.0);
        assert_eq!(snap.field_itrf_T(&Vector3::zeros()), Vector3::zeros());
        assert_eq!(
            snap.field_itrf_T(&Vector3::new(f64::NAN, 0.0, 0.0)),
            Vector3::zeros()
        );
    }
}

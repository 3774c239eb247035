//! WGS-84 geodetic coordinates.
//!
//! Cartesian -> geodetic uses Bowring's parametric-latitude iteration (three rounds; each round
//! roughly cubes the error), with the height from the projection formula
//! `h = p cos φ + z sin φ − a √(1 − e² sin² φ)`, which is well conditioned at every latitude,
//! the poles included. Accuracy is far below 1 mm from the Earth's surface to beyond 100 000 km.

use crate::constants::{R_EARTH_EQ_M, WGS84_F};
use crate::error::{invalid, Result};
use crate::{Matrix3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// Geodetic latitude, longitude (rad) and height above the WGS-84 ellipsoid (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    pub lat_rad: f64,
    pub lon_rad: f64,
    pub alt_m: f64,
}

const A: f64 = R_EARTH_EQ_M;
const B: f64 = R_EARTH_EQ_M * (1.0 - WGS84_F);
/// First eccentricity squared.
const E2: f64 = WGS84_F * (2.0 - WGS84_F);
/// Second eccentricity squared.
const EP2: f64 = E2 / (1.0 - E2);

/// ITRF Cartesian -> geodetic (exact or iterated to < 1e-9 m). Longitude in (−π, π].
///
/// A non-finite input gives all zeros (never NaN); use [`geodetic_from_itrf_checked`] to get an
/// error instead.
pub fn geodetic_from_itrf(r_itrf_m: &Vector3) -> Geodetic {
    if !r_itrf_m.iter().all(|c| c.is_finite()) {
        return Geodetic {
            lat_rad: 0.0,
            lon_rad: 0.0,
            alt_m: 0.0,
        };
    }
    let (x, y, z) = (r_itrf_m.x, r_itrf_m.y, r_itrf_m.z);
    let p = x.hypot(y);
    let mut lon = y.atan2(x);
    if lon <= -PI {
        lon += 2.0 * PI;
    }
    // Parametric (reduced) latitude start, then Bowring's update.
    let mut beta = z.atan2((1.0 - WGS84_F) * p);
    let mut lat = 0.0;
    for _ in 0..3 {
        let (sb, cb) = beta.sin_cos();
        lat = (z + EP2 * B * sb * sb * sb).atan2(p - E2 * A * cb * cb * cb);
        let (sl, cl) = lat.sin_cos();
        beta = ((1.0 - WGS84_F) * sl).atan2(cl);
    }
    let (sl, cl) = lat.sin_cos();
    let n_over = (1.0 - E2 * sl * sl).sqrt();
    let alt = p * cl + z * sl - A * n_over;
    Geodetic {
        lat_rad: lat,
        lon_rad: lon,
        alt_m: alt,
    }
}

/// (sin φ, cos φ) of the geodetic latitude, from the distance to the polar axis `p_m` (≥ 0) and
/// the height above the equatorial plane `z_m`: two algebraic Bowring updates from the parametric
/// latitude, no trigonometric calls.
#[inline]
pub fn geodetic_latitude_sin_cos_fast(p_m: f64, z_m: f64) -> (f64, f64) {
    let (p, z) = (p_m.abs(), z_m);
    if p < 1e-9 * A {
        return (z.signum(), 0.0);
    }
    // tan(beta) = z / ((1 - f) p)
    let (mut sb, mut cb) = {
        let (u, v) = (z, (1.0 - WGS84_F) * p);
        let n = (u * u + v * v).sqrt();
        (u / n, v / n)
    };
    let (mut sl, mut cl) = (0.0, 1.0);
    for _ in 0..2 {
        let num = z + EP2 * B * sb * sb * sb;
        let den = p - E2 * A * cb * cb * cb;
        let n = (num * num + den * den).sqrt();
        sl = num / n;
        cl = den / n;
        // tan(beta) = (1 - f) tan(lat)
        let (u, v) = ((1.0 - WGS84_F) * sl, cl);
        let m = (u * u + v * v).sqrt();
        sb = u / m;
        cb = v / m;
    }
    (sl, cl)
}

/// Geodetic height only, from the distance to the polar axis `p_m` and the height above the
/// equatorial plane `z_m`, through [`geodetic_latitude_sin_cos_fast`] (the hot path of drag and
/// altitude events). Agrees with [`geodetic_from_itrf`] to < 1 µm from −100 km to 5000 km (tested).
#[inline]
pub fn geodetic_altitude_fast_m(p_m: f64, z_m: f64) -> f64 {
    let (p, z) = (p_m.abs(), z_m);
    if p < 1e-9 * A {
        return z.abs() - B;
    }
    let (sl, cl) = geodetic_latitude_sin_cos_fast(p, z);
    p * cl + z * sl - A * (1.0 - E2 * sl * sl).sqrt()
}

/// Like [`geodetic_from_itrf`], but errors on non-finite input (field `r_itrf_m`).
pub fn geodetic_from_itrf_checked(r_itrf_m: &Vector3) -> Result<Geodetic> {
    if r_itrf_m.iter().all(|c| c.is_finite()) {
        Ok(geodetic_from_itrf(r_itrf_m))
    } else {
        Err(invalid("r_itrf_m", "all components must be finite"))
    }
}

/// Geodetic -> ITRF Cartesian. Errors if |lat| > π/2 or alt < −R_E/2 (names the field).
pub fn itrf_from_geodetic(lat_rad: f64, lon_rad: f64, alt_m: f64) -> Result<Vector3> {
    if !(lat_rad.is_finite() && lat_rad.abs() <= FRAC_PI_2) {
        return Err(invalid(
            "lat_rad",
            format!(
                "geodetic latitude must be in [-pi/2, pi/2] rad ([-90, 90] deg), got {lat_rad}"
            ),
        ));
    }
    if !lon_rad.is_finite() {
        return Err(invalid(
            "lon_rad",
            format!("longitude must be finite, got {lon_rad}"),
        ));
    }
    if !(alt_m.is_finite() && alt_m >= -0.5 * A) {
        return Err(invalid(
            "alt_m",
            format!(
                "height above the ellipsoid must be finite and >= {} m, got {alt_m}",
                -0.5 * A
            ),
        ));
    }
    let (sl, cl) = lat_rad.sin_cos();
    let (so, co) = lon_rad.sin_cos();
    let n = A / (1.0 - E2 * sl * sl).sqrt();
    Ok(Vector3::new(
        (n + alt_m) * cl * co,
        (n + alt_m) * cl * so,
        (n * (1.0 - E2) + alt_m) * sl,
    ))
}

/// Rotation NED <- ITRF at a geodetic point (rows: north, east, down).
pub fn dcm_ned_itrf(lat_rad: f64, lon_rad: f64) -> Matrix3 {
    let (sl, cl) = lat_rad.sin_cos();
    let (so, co) = lon_rad.sin_cos();
    Matrix3::new(
        -sl * co,
        -sl * so,
        cl,
        -so,
        co,
        0.0,
        -cl * co,
        -cl * so,
        -sl,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_altitude_matches_the_full_conversion() {
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            let lat = (FRAC_PI_2 - 1e-4) * (2.0 * k as f64 / 1999.0 - 1.0);
            let alt = -100.0e3 + 5100.0e3 * ((k * 7919 % 2000) as f64 / 1999.0);
            let r = itrf_from_geodetic(lat, 0.3, alt).unwrap();
            let p = r.x.hypot(r.y);
            let fast = geodetic_altitude_fast_m(p, r.z);
            worst = worst.max((fast - alt).abs());
        }
        assert!(worst < 1e-6, "worst {worst} m");
        assert!((geodetic_altitude_fast_m(0.0, 7.0e6) - (7.0e6 - B)).abs() < 1e-9);
    }

    fn sofa_gc2gd(r: &Vector3) -> (f64, f64, f64) {
        // sofars: (elong, phi, height) for WGS-84 (n = 1)
        sofars::coords::gc2gd(1, [r.x, r.y, r.z]).unwrap()
    }

    #[test]
    fn round_trip_and_sofa_agreement_on_a_grid() {
        let mut worst_rt: f64 = 0.0;
        let mut worst_sofa: f64 = 0.0;
        for lat_deg in [
            -90.0, -89.999, -60.0, -1e-7, 0.0, 12.5, 45.0, 80.0, 89.9999, 90.0,
        ] {
            for alt_m in [-4.0e5, -100.0, 0.0, 400e3, 35_786e3, 1.0e8] {
                let lat = f64::to_radians(lat_deg);
                let lon = f64::to_radians(37.0);
                let r = itrf_from_geodetic(lat, lon, alt_m).unwrap();
                let g = geodetic_from_itrf(&r);
                let back = itrf_from_geodetic(g.lat_rad, g.lon_rad, g.alt_m).unwrap();
                worst_rt = worst_rt.max((back - r).norm());
                assert!(
                    (g.alt_m - alt_m).abs() < 1e-6,
                    "{lat_deg} {alt_m}: {}",
                    g.alt_m
                );
                assert!((g.lat_rad - lat).abs() * (A + alt_m.max(0.0)) < 1e-6);
                // Forward formula against SOFA's gd2gc (independent implementation).
                let fwd = sofars::coords::gd2gc(1, lon, lat, alt_m).unwrap();
                assert!((Vector3::new(fwd[0], fwd[1], fwd[2]) - r).norm() < 1e-6);
                // Inverse against SOFA's gc2gd (Fukushima's method). Above ~10 000 km that method
                // itself drifts (≈ 1 mm at GEO), so there compare residuals through the exact
                // forward formula instead: ours must be the smaller.
                let (_, phi, h) = sofa_gc2gd(&r);
                let d = if alt_m < 1.0e7 {
                    ((phi - g.lat_rad).abs() * r.norm()).max((h - g.alt_m).abs())
                } else {
                    let sofa_resid = (itrf_from_geodetic(phi, lon, h).unwrap() - r).norm();
                    let ours = (back - r).norm();
                    assert!(
                        ours <= sofa_resid + 1e-7,
                        "{lat_deg} {alt_m}: ours {ours} sofa {sofa_resid}"
                    );
                    ours
                };
                worst_sofa = worst_sofa.max(d);
            }
        }
        assert!(worst_rt < 1e-6, "round trip {worst_rt} m");
        assert!(worst_sofa < 1e-6, "vs SOFA gc2gd {worst_sofa} m");
    }

    #[test]
    fn poles_centre_and_longitude_range() {
        let g = geodetic_from_itrf(&Vector3::new(0.0, 0.0, B + 1000.0));
        assert_eq!(g.lat_rad, FRAC_PI_2);
        assert!((g.alt_m - 1000.0).abs() < 1e-9);
        let g = geodetic_from_itrf(&Vector3::new(0.0, 0.0, -B));
        assert_eq!(g.lat_rad, -FRAC_PI_2);
        assert!(g.alt_m.abs() < 1e-9);
        let g = geodetic_from_itrf(&Vector3::zeros());
        assert!(g.alt_m.is_finite() && g.lat_rad.is_finite());
        let g = geodetic_from_itrf(&Vector3::new(-7e6, -0.0, 0.0));
        assert_eq!(g.lon_rad, PI);
        let g = geodetic_from_itrf(&Vector3::new(f64::NAN, 0.0, 0.0));
        assert!(g.alt_m.is_finite());
        assert!(geodetic_from_itrf_checked(&Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
    }

    #[test]
    fn invalid_inputs_name_the_field() {
        let e = itrf_from_geodetic(1.6, 0.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("lat_rad"));
        let e = itrf_from_geodetic(0.0, f64::INFINITY, 0.0).unwrap_err();
        assert!(e.to_string().contains("lon_rad"));
        let e = itrf_from_geodetic(0.0, 0.0, -4.0e6).unwrap_err();
        assert!(e.to_string().contains("alt_m"));
        assert!(itrf_from_geodetic(0.0, 0.0, f64::NAN).is_err());
    }

    #[test]
    fn ned_axes() {
        let (lat, lon) = (0.7_f64, -1.2_f64);
        let m = dcm_ned_itrf(lat, lon);
        assert!((m * m.transpose() - Matrix3::identity()).abs().max() < 1e-15);
        assert!((m.determinant() - 1.0).abs() < 1e-15);
        // Down is minus the ellipsoid normal: moving up along it raises only the height.
        let r0 = itrf_from_geodetic(lat, lon, 100.0).unwrap();
        let r1 = itrf_from_geodetic(lat, lon, 200.0).unwrap();
        let down = m.transpose() * Vector3::z();
        assert!(((r0 - r1).normalize() - down).norm() < 1e-9);
        // North points to increasing latitude.
        let r2 = itrf_from_geodetic(lat + 1e-7, lon, 100.0).unwrap();
        assert!((m * (r2 - r0)).x > 0.0 && (m * (r2 - r0)).y.abs() < 1e-6);
        // At the equator on the prime meridian: north = +z, east = +y, down = -x.
        let m0 = dcm_ned_itrf(0.0, 0.0);
        assert!(
            (m0 - Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0))
                .abs()
                .max()
                < 1e-15
        );
    }
}

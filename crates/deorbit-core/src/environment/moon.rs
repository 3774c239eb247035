//! Analytic low-precision Moon position and the gravitational parameters of the Moon and the Sun
//! (the third bodies of the lifetime propagators; docs/models.md, "Lunisolar perturbations").
//!
//! The series is the short trigonometric expansion of the lunar theory given by Montenbruck &
//! Gill (Satellite Orbits, 2000, §3.3.2, eqs. 3.47–3.49): the Moon's mean longitude L0, its mean
//! anomaly l, the Sun's mean anomaly l', the mean argument of latitude F and the mean elongation
//! D (degrees, T in Julian centuries of TT from J2000; the −1.3972° T term of L0 refers the
//! longitude to the ecliptic and equinox of J2000), fourteen terms in longitude, the latitude
//! series and nine terms in distance. Accuracy: a few arcminutes in direction and about 500 km in
//! distance (of 385 000 km), ample for a perturbation of 1e-6 of the Earth's gravity in LEO. The
//! ecliptic of J2000 is turned to the mean equator of J2000 by the obliquity ε0 = 23.43929111°;
//! that frame differs from the GCRF by the frame bias (≈ 0.02″), which is neglected here.

use crate::time::Epoch;
use crate::Vector3;

/// Gravitational parameter of the Moon, m³/s² (DE440: 4902.800 km³/s²).
pub const MU_MOON_M3_S2: f64 = 4.902_800_1e12;
/// Gravitational parameter of the Sun, m³/s² (IAU 2015 nominal solar mass parameter).
pub const MU_SUN_M3_S2: f64 = 1.327_124_4e20;

/// Obliquity of the ecliptic at J2000 (IAU 1976 value, as the series uses it), degrees.
const OBLIQUITY_J2000_DEG: f64 = 23.439_291_11;

/// The Moon's geocentric position (m) in the mean equator and equinox of J2000 (≈ GCRF).
pub fn moon_position_gcrf_m(epoch: &Epoch) -> Vector3 {
    let t = epoch.centuries_tt_j2000();
    let deg = |x: f64| x.rem_euclid(360.0).to_radians();
    let l0 = 218.316_17 + 481_267.880_88 * t - 1.3972 * t;
    let l = deg(134.962_92 + 477_198.867_53 * t);
    let lp = deg(357.525_43 + 35_999.049_44 * t);
    let f = deg(93.272_83 + 483_202.018_73 * t);
    let d = deg(297.850_27 + 445_267.111_35 * t);
    let arcsec = 1.0 / 3600.0;
    let dlambda = 22_640.0 * l.sin() + 769.0 * (2.0 * l).sin() - 4_586.0 * (l - 2.0 * d).sin()
        + 2_370.0 * (2.0 * d).sin()
        - 668.0 * lp.sin()
        - 412.0 * (2.0 * f).sin()
        - 212.0 * (2.0 * l - 2.0 * d).sin()
        - 206.0 * (l + lp - 2.0 * d).sin()
        + 192.0 * (l + 2.0 * d).sin()
        - 165.0 * (lp - 2.0 * d).sin()
        + 148.0 * (l - lp).sin()
        - 125.0 * d.sin()
        - 110.0 * (l + lp).sin()
        - 55.0 * (2.0 * f - 2.0 * d).sin();
    let lambda_deg = l0 + dlambda * arcsec;
    // the argument of the main latitude term: F plus the longitude perturbations that matter
    let arg = f
        + ((lambda_deg - l0) + (412.0 * (2.0 * f).sin() + 541.0 * lp.sin()) * arcsec).to_radians();
    let beta_arcsec = 18_520.0 * arg.sin() - 526.0 * (f - 2.0 * d).sin()
        + 44.0 * (l + f - 2.0 * d).sin()
        - 31.0 * (-l + f - 2.0 * d).sin()
        - 25.0 * (-2.0 * l + f).sin()
        - 23.0 * (lp + f - 2.0 * d).sin()
        + 21.0 * (-l + f).sin()
        + 11.0 * (-lp + f - 2.0 * d).sin();
    let r_km = 385_000.0
        - 20_905.0 * l.cos()
        - 3_699.0 * (2.0 * d - l).cos()
        - 2_956.0 * (2.0 * d).cos()
        - 570.0 * (2.0 * l).cos()
        + 246.0 * (2.0 * l - 2.0 * d).cos()
        - 205.0 * (lp - 2.0 * d).cos()
        - 171.0 * (l + 2.0 * d).cos()
        - 152.0 * (l + lp - 2.0 * d).cos();
    let (sl, cl) = lambda_deg.rem_euclid(360.0).to_radians().sin_cos();
    let (sb, cb) = (beta_arcsec * arcsec).to_radians().sin_cos();
    let ecl = Vector3::new(cb * cl, cb * sl, sb) * (r_km * 1.0e3);
    let (se, ce) = OBLIQUITY_J2000_DEG.to_radians().sin_cos();
    Vector3::new(ecl.x, ce * ecl.y - se * ecl.z, se * ecl.y + ce * ecl.z)
}

/// The acceleration (m/s²) of a satellite at `r` relative to the Earth from a third body of
/// gravitational parameter `mu` at `s` (both geocentric, m): the direct pull less the pull on the
/// Earth, μ ((s − r)/|s − r|³ − s/|s|³).
pub fn third_body_acceleration(r: &Vector3, s: &Vector3, mu: f64) -> Vector3 {
    let d = s - r;
    let dn = d.norm();
    let sn = s.norm();
    d * (mu / (dn * dn * dn)) - s * (mu / (sn * sn * sn))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_moon_is_where_an_independent_ephemeris_puts_it() {
        // GCRS positions from astropy 8.0.3 `get_body("moon", t)` (ERFA's moon98 series, an
        // independent and more precise theory), computed once with the test-only oracle
        let cases = [
            (
                "2024-01-01T00:00:00Z",
                [-367_953_193.0, 142_708_702.0, 89_306_072.0],
            ),
            (
                "2021-05-09T02:14:00Z",
                [380_795_335.0, 131_865_620.0, 25_622_303.0],
            ),
            (
                "2030-07-15T12:00:00Z",
                [172_624_790.0, -304_158_697.0, -107_329_010.0],
            ),
        ];
        for (iso, xyz) in cases {
            let truth = Vector3::new(xyz[0], xyz[1], xyz[2]);
            let ours = moon_position_gcrf_m(&Epoch::from_iso(iso).unwrap());
            let angle_arcmin = ours.angle(&truth).to_degrees() * 60.0;
            let dist_km = (ours.norm() - truth.norm()) / 1e3;
            assert!(angle_arcmin < 4.0, "{iso}: {angle_arcmin:.2}′ off");
            assert!(dist_km.abs() < 500.0, "{iso}: {dist_km:.0} km off");
        }
    }

    #[test]
    fn the_third_body_pull_is_the_tidal_difference() {
        // far from the perturber's line, the tidal acceleration is about −μ r/|s|³
        let s = Vector3::new(3.84e8, 0.0, 0.0);
        let r = Vector3::new(0.0, 7.0e6, 0.0);
        let a = third_body_acceleration(&r, &s, MU_MOON_M3_S2);
        let expect = -MU_MOON_M3_S2 / 3.84e8f64.powi(3) * 7.0e6;
        assert!((a.y / expect - 1.0).abs() < 1e-3, "{} vs {expect}", a.y);
        // along the line: +2 μ r/|s|³ (stretching)
        let r = Vector3::new(7.0e6, 0.0, 0.0);
        let a = third_body_acceleration(&r, &s, MU_MOON_M3_S2);
        let expect = 2.0 * MU_MOON_M3_S2 / 3.84e8f64.powi(3) * 7.0e6;
        assert!((a.x / expect - 1.0).abs() < 0.05, "{} vs {expect}", a.x);
    }
}

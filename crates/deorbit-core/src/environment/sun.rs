//! Analytic low-precision Sun position (Astronomical Almanac / Vallado Alg. 29), GCRF, ~0.01°.
//!
//! The almanac series gives the geocentric Sun in the mean equator and equinox of date (MOD):
//! mean longitude and anomaly, ecliptic longitude with the two equation-of-centre terms, the
//! distance series and the mean obliquity. It is rotated to GCRF with the IAU 2006
//! bias-precession matrix (`sofars::pnp::pmat06`), which matters at this accuracy: precession
//! moves the equinox by 0.014° per year. Approximations: UT1 = UTC (the Sun moves 0.04″/s),
//! TDB = TT. Accuracy of the series: about 0.01° in direction, 1e-5 AU in distance (1950–2050).
//!
//! Earth's shadow, two models: a cylinder of the Earth's equatorial radius behind the Earth (lit or
//! not), and the conical model, which gives the fraction of the solar disc seen from the point
//! (umbra 0, penumbra between, full sun 1) from the apparent radii of Sun and Earth and their
//! angular separation, as the overlap of two discs (Montenbruck & Gill, Satellite Orbits, §3.4.2).

use crate::constants::R_EARTH_EQ_M;
use crate::error::{invalid, Result};
use crate::time::{Epoch, TimeScale};
use crate::{Matrix3, Vector3};

/// Astronomical unit, m (IAU 2012).
pub const AU_M: f64 = 149_597_870_700.0;

/// Sun position in the mean equator and equinox of date (m).
pub fn sun_position_mod_m(epoch: &Epoch) -> Vector3 {
    let (u1, u2) = epoch.jd(TimeScale::Utc);
    let t_ut1 = ((u1 - 2_451_545.0) + u2) / 36_525.0;
    let t_tdb = epoch.centuries_tt_j2000();
    let lambda_m = (280.460 + 36_000.771 * t_ut1).rem_euclid(360.0);
    let m = (357.529_109_2 + 35_999.050_34 * t_tdb)
        .rem_euclid(360.0)
        .to_radians();
    let lambda =
        (lambda_m + 1.914_666_471 * m.sin() + 0.019_994_643 * (2.0 * m).sin()).to_radians();
    let r_au = 1.000_140_612 - 0.016_708_617 * m.cos() - 0.000_139_589 * (2.0 * m).cos();
    let eps = (23.439_291 - 0.013_004_2 * t_tdb).to_radians();
    let (sl, cl) = lambda.sin_cos();
    Vector3::new(cl, eps.cos() * sl, eps.sin() * sl) * (r_au * AU_M)
}

/// Rotation GCRF -> mean of date (IAU 2006 bias-precession) at `epoch`.
pub fn dcm_mod_gcrf(epoch: &Epoch) -> Matrix3 {
    let (t1, t2) = epoch.jd(TimeScale::Tt);
    let p = sofars::pnp::pmat06(t1, t2);
    Matrix3::new(
        p[0][0], p[0][1], p[0][2], p[1][0], p[1][1], p[1][2], p[2][0], p[2][1], p[2][2],
    )
}

/// Sun position in GCRF (m).
pub fn sun_position_gcrf_m(epoch: &Epoch) -> Vector3 {
    dcm_mod_gcrf(epoch).transpose() * sun_position_mod_m(epoch)
}

/// Nominal solar radius, m (IAU 2015 Resolution B3).
pub const R_SUN_M: f64 = 695_700_000.0;

/// Whether a point is in Earth's cylindrical shadow.
pub fn in_cylindrical_shadow(r_gcrf_m: &Vector3, sun_gcrf_m: &Vector3) -> bool {
    let s = sun_gcrf_m.normalize();
    let along = r_gcrf_m.dot(&s);
    along < 0.0 && (r_gcrf_m - along * s).norm() < R_EARTH_EQ_M
}

/// Fraction of the solar disc seen from `r_gcrf_m` past the Earth (a sphere of the equatorial
/// radius): 1 in full sun, 0 in the umbra, between in the penumbra (and 1 - (b/a)^2 in an
/// antumbra, where the Earth's disc lies inside the Sun's). Positions are geocentric, m.
pub fn illuminated_fraction_conical(r_gcrf_m: &Vector3, sun_gcrf_m: &Vector3) -> Result<f64> {
    let r = r_gcrf_m.norm();
    if !(r.is_finite() && r > R_EARTH_EQ_M) {
        return Err(invalid(
            "r_gcrf_m",
            format!("must lie outside the Earth (|r| > {R_EARTH_EQ_M} m), got |r| = {r} m"),
        ));
    }
    let to_sun = sun_gcrf_m - r_gcrf_m;
    let d = to_sun.norm();
    if !(d.is_finite() && d > R_SUN_M) {
        return Err(invalid(
            "sun_gcrf_m",
            format!("must be farther than one solar radius from the point, got {d} m"),
        ));
    }
    let a = (R_SUN_M / d).asin(); // apparent radius of the Sun
    let b = (R_EARTH_EQ_M / r).asin(); // apparent radius of the Earth
    let c = (-r_gcrf_m.dot(&to_sun) / (r * d)).clamp(-1.0, 1.0).acos(); // separation of centres
    if c >= a + b {
        return Ok(1.0);
    }
    if c <= b - a {
        return Ok(0.0);
    }
    if c <= a - b {
        return Ok(1.0 - (b / a).powi(2));
    }
    // Two overlapping discs: x is the distance from the Sun's centre to the common chord.
    let x = (c * c + a * a - b * b) / (2.0 * c);
    let y = (a * a - x * x).max(0.0).sqrt();
    let overlap = a * a * (x / a).clamp(-1.0, 1.0).acos()
        + b * b * ((c - x) / b).clamp(-1.0, 1.0).acos()
        - c * y;
    Ok((1.0 - overlap / (std::f64::consts::PI * a * a)).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn angle_deg(a: &Vector3, b: &Vector3) -> f64 {
        a.cross(b).norm().atan2(a.dot(b)).to_degrees()
    }

    /// Vallado, Fundamentals of Astrodynamics and Applications, Example 5-1:
    /// 2006-04-02 00:00 UTC -> r_MOD = (0.9771945, 0.1924424, 0.0834308) AU.
    #[test]
    fn vallado_example_5_1() {
        let t = Epoch::from_calendar(TimeScale::Utc, 2006, 4, 2, 0, 0, 0.0).unwrap();
        let published = Vector3::new(0.977_194_5, 0.192_442_4, 0.083_430_8);
        let ours_mod = sun_position_mod_m(&t) / AU_M;
        assert!(angle_deg(&ours_mod, &published) < 1e-3, "{ours_mod}");
        assert!((ours_mod.norm() - published.norm()).abs() < 1e-6);
        // GCRF: the published MOD vector rotated to GCRF, to 0.01°; and the rotation must show
        // (the 2006 equinox is ~0.08° from J2000's).
        let gcrf = sun_position_gcrf_m(&t);
        let published_gcrf = dcm_mod_gcrf(&t).transpose() * published;
        assert!(angle_deg(&gcrf, &published_gcrf) < 0.01);
        let shift = angle_deg(&gcrf, &(ours_mod * AU_M));
        assert!(
            shift > 0.05 && shift < 0.12,
            "precession 2000->2006: {shift} deg"
        );
    }

    #[test]
    fn march_equinox_2000_and_distance_range() {
        // USNO: March equinox 2000-03-20 07:35 UTC; declination ~0 and RA ~0 in GCRF.
        let t = Epoch::from_calendar(TimeScale::Utc, 2000, 3, 20, 7, 35, 0.0).unwrap();
        let s = sun_position_gcrf_m(&t);
        let dec = (s.z / s.norm()).asin().to_degrees();
        let ra = s.y.atan2(s.x).to_degrees();
        assert!(dec.abs() < 0.01 && ra.abs() < 0.03, "dec {dec} ra {ra}");
        // Perihelion early January (0.9833 AU), aphelion early July (1.0167 AU).
        let jan = sun_position_gcrf_m(
            &Epoch::from_calendar(TimeScale::Utc, 2020, 1, 5, 0, 0, 0.0).unwrap(),
        );
        let jul = sun_position_gcrf_m(
            &Epoch::from_calendar(TimeScale::Utc, 2020, 7, 4, 0, 0, 0.0).unwrap(),
        );
        assert!(
            (jan.norm() / AU_M - 0.9833).abs() < 2e-4 && (jul.norm() / AU_M - 1.0167).abs() < 2e-4
        );
    }

    #[test]
    fn shadow() {
        let sun = Vector3::new(AU_M, 0.0, 0.0);
        assert!(in_cylindrical_shadow(&Vector3::new(-7.0e6, 0.0, 0.0), &sun));
        assert!(!in_cylindrical_shadow(&Vector3::new(7.0e6, 0.0, 0.0), &sun));
        assert!(!in_cylindrical_shadow(
            &Vector3::new(-7.0e6, 7.0e6, 0.0),
            &sun
        ));
    }

    /// A point at `radius_m` from the Earth's centre, `angle_rad` from the anti-sun direction, in
    /// the plane through the Sun-Earth line.
    fn behind(radius_m: f64, angle_rad: f64) -> Vector3 {
        Vector3::new(-angle_rad.cos(), angle_rad.sin(), 0.0) * radius_m
    }

    #[test]
    fn conical_full_sun_umbra_and_penumbra() {
        let sun = Vector3::new(AU_M, 0.0, 0.0);
        let r = R_EARTH_EQ_M + 400.0e3;
        // Day side and the sub-solar point: full sun.
        assert_eq!(
            illuminated_fraction_conical(&Vector3::new(r, 0.0, 0.0), &sun).unwrap(),
            1.0
        );
        assert_eq!(
            illuminated_fraction_conical(&Vector3::new(0.0, r, 0.0), &sun).unwrap(),
            1.0
        );
        // Deep in the umbra (anti-sun point).
        assert_eq!(
            illuminated_fraction_conical(&behind(r, 0.0), &sun).unwrap(),
            0.0
        );
        // Across the shadow edge: rises from 0 to 1, strictly between inside the penumbra, never
        // falling, over a band whose width is about the Sun's apparent diameter (0.53 deg).
        let edge = (R_EARTH_EQ_M / r).asin();
        let mut last = 0.0;
        let mut between = 0;
        for k in 0..=400 {
            let angle = edge + (k as f64 - 200.0) * 1.0e-4;
            let nu = illuminated_fraction_conical(&behind(r, angle), &sun).unwrap();
            assert!(nu >= last - 1e-15, "not monotone at {angle}: {nu} < {last}");
            assert!((0.0..=1.0).contains(&nu));
            if nu > 0.0 && nu < 1.0 {
                between += 1;
            }
            last = nu;
        }
        assert_eq!(last, 1.0);
        assert!(
            between > 60 && between < 120,
            "{between} samples in the penumbra"
        );
        // Half the disc near the cylinder's edge (the shadow's cone angle is tiny at 400 km).
        let mid = illuminated_fraction_conical(&behind(r, edge), &sun).unwrap();
        assert!(mid > 0.3 && mid < 0.7, "{mid}");
    }

    #[test]
    fn conical_agrees_with_cylinder_away_from_the_edge() {
        let sun = Vector3::new(0.3 * AU_M, 0.9 * AU_M, 0.1 * AU_M);
        let s = sun.normalize();
        let r = R_EARTH_EQ_M + 400.0e3;
        let edge = (R_EARTH_EQ_M / r).asin();
        let anti = -s;
        let side = s.cross(&Vector3::z()).normalize();
        for k in 0..360 {
            let angle = (k as f64).to_radians();
            if (angle - edge).abs() < 0.02 || (angle - (std::f64::consts::TAU - edge)).abs() < 0.02
            {
                continue;
            }
            let p = (anti * angle.cos() + side * angle.sin()) * r;
            let nu = illuminated_fraction_conical(&p, &sun).unwrap();
            let lit = if in_cylindrical_shadow(&p, &sun) {
                0.0
            } else {
                1.0
            };
            assert_eq!(nu, lit, "angle {k} deg");
        }
    }

    #[test]
    fn conical_refuses_points_inside_the_earth() {
        let sun = Vector3::new(AU_M, 0.0, 0.0);
        let e = illuminated_fraction_conical(&Vector3::new(1.0e6, 0.0, 0.0), &sun).unwrap_err();
        assert!(e.to_string().contains("r_gcrf_m"));
        assert!(
            illuminated_fraction_conical(&Vector3::new(7.0e6, 0.0, 0.0), &Vector3::zeros())
                .is_err()
        );
    }
}

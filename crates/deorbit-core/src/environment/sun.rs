//! Analytic low-precision Sun position (Astronomical Almanac / Vallado Alg. 29), GCRF, ~0.01°.
//!
//! The almanac series gives the geocentric Sun in the mean equator and equinox of date (MOD):
//! mean longitude and anomaly, ecliptic longitude with the two equation-of-centre terms, the
//! distance series and the mean obliquity. It is rotated to GCRF with the IAU 2006
//! bias-precession matrix (`sofars::pnp::pmat06`), which matters at this accuracy: precession
//! moves the equinox by 0.014° per year. Approximations: UT1 = UTC (the Sun moves 0.04″/s),
//! TDB = TT. Accuracy of the series: about 0.01° in direction, 1e-5 AU in distance (1950–2050).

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

/// Whether a point is in Earth's cylindrical shadow.
pub fn in_cylindrical_shadow(r_gcrf_m: &Vector3, sun_gcrf_m: &Vector3) -> bool {
    let s = sun_gcrf_m.normalize();
    let along = r_gcrf_m.dot(&s);
    along < 0.0 && (r_gcrf_m - along * s).norm() < crate::constants::R_EARTH_EQ_M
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
}

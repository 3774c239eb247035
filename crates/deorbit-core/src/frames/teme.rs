//! TEME (the "true equator, mean equinox" frame of SGP4 output) -> ITRF and GCRF, as Vallado,
//! Crawford, Hujsak & Kelso (2006, AIAA 2006-6753, §"TEME" and eqs. of their Appendix C)
//! recommend: TEME is turned into the pseudo-Earth-fixed frame (PEF) by the Greenwich mean
//! sidereal time of the IAU 1982 model (`gmst82` of UT1), then polar motion W (x_p, y_p; the TIO
//! locator s′ is not part of their reduction and is left out, < 0.1 mm at LEO) gives ITRF:
//!
//! `r_itrf = W · R3(GMST82) · r_teme`,
//! `v_itrf = W · (R3(GMST82) · v_teme − ω⊕ × r_pef)`.
//!
//! GCRF then follows from ITRF through the core's full IAU 2006/2000A chain
//! ([`dcm_itrf_gcrf`], same EOP), `r_gcrf = Mᵀ r_itrf`, `v_gcrf = Mᵀ v_itrf + ω⊕ × r_gcrf`
//! (ω⊕ along the celestial intermediate pole). UT1−UTC and polar motion come from the shipped
//! EOP table (or zeros with `eop = None`). docs/models.md#teme.

use crate::constants::{DAY_S, OMEGA_EARTH_RAD_S};
use crate::error::{invalid, Result};
use crate::frames::eop::{EarthOrientation, EopValues};
use crate::frames::terrestrial::dcm_itrf_gcrf_with;
use crate::time::{Epoch, TimeScale};
use crate::{Matrix3, Vector3};

fn mat(a: [[f64; 3]; 3]) -> Matrix3 {
    Matrix3::new(
        a[0][0], a[0][1], a[0][2], a[1][0], a[1][1], a[1][2], a[2][0], a[2][1], a[2][2],
    )
}

/// R3(θ): rotation of the axes by θ about z.
fn r3(theta: f64) -> Matrix3 {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

fn eop_at(epoch: &Epoch, eop: Option<&EarthOrientation>) -> EopValues {
    eop.map(|t| t.at_mjd_utc(epoch.mjd_utc()))
        .unwrap_or_default()
}

/// GMST (IAU 1982, rad) at `epoch` with UT1 = UTC + `ut1_minus_utc_s`.
fn gmst82_rad(epoch: &Epoch, ut1_minus_utc_s: f64) -> f64 {
    let (u1, u2) = epoch.jd(TimeScale::Utc);
    sofars::erst::gmst82(u1, u2 + ut1_minus_utc_s / DAY_S)
}

/// PEF <- TEME and ITRF <- PEF (polar motion, s′ = 0) at `epoch`.
fn teme_matrices(epoch: &Epoch, eop: &EopValues) -> (Matrix3, Matrix3) {
    let pef_teme = r3(gmst82_rad(epoch, eop.ut1_minus_utc_s));
    let itrf_pef = mat(sofars::pnp::pom00(eop.xp_rad, eop.yp_rad, 0.0));
    (pef_teme, itrf_pef)
}

/// ITRF <- TEME rotation at `epoch` (`r_itrf = dcm · r_teme`).
pub fn dcm_itrf_teme(epoch: &Epoch, eop: Option<&EarthOrientation>) -> Matrix3 {
    let (pef_teme, itrf_pef) = teme_matrices(epoch, &eop_at(epoch, eop));
    itrf_pef * pef_teme
}

/// GCRF <- TEME rotation at `epoch` (`r_gcrf = dcm · r_teme`).
pub fn dcm_gcrf_teme(epoch: &Epoch, eop: Option<&EarthOrientation>) -> Matrix3 {
    let values = eop_at(epoch, eop);
    let (pef_teme, itrf_pef) = teme_matrices(epoch, &values);
    dcm_itrf_gcrf_with(epoch, &values).transpose() * itrf_pef * pef_teme
}

fn check_state(r_teme_m: &Vector3, v_teme_m_s: &Vector3) -> Result<()> {
    if !r_teme_m.iter().all(|x| x.is_finite()) {
        return Err(invalid("r_teme_m", "position must be finite"));
    }
    if !v_teme_m_s.iter().all(|x| x.is_finite()) {
        return Err(invalid("v_teme_m_s", "velocity must be finite"));
    }
    Ok(())
}

/// A TEME state (m, m/s) in ITRF (the Earth-fixed velocity, ω⊕ × r removed), with the shipped
/// (or no) EOP table.
pub fn teme_to_itrf(
    epoch: &Epoch,
    r_teme_m: &Vector3,
    v_teme_m_s: &Vector3,
    eop: Option<&EarthOrientation>,
) -> Result<(Vector3, Vector3)> {
    teme_to_itrf_with(epoch, r_teme_m, v_teme_m_s, &eop_at(epoch, eop))
}

/// [`teme_to_itrf`] with explicitly given Earth-orientation values.
pub fn teme_to_itrf_with(
    epoch: &Epoch,
    r_teme_m: &Vector3,
    v_teme_m_s: &Vector3,
    eop: &EopValues,
) -> Result<(Vector3, Vector3)> {
    check_state(r_teme_m, v_teme_m_s)?;
    let (pef_teme, itrf_pef) = teme_matrices(epoch, eop);
    let r_pef = pef_teme * r_teme_m;
    let omega = Vector3::new(0.0, 0.0, OMEGA_EARTH_RAD_S);
    let v_pef = pef_teme * v_teme_m_s - omega.cross(&r_pef);
    Ok((itrf_pef * r_pef, itrf_pef * v_pef))
}

/// A TEME state (m, m/s) in GCRF, with the shipped (or no) EOP table.
pub fn teme_to_gcrf(
    epoch: &Epoch,
    r_teme_m: &Vector3,
    v_teme_m_s: &Vector3,
    eop: Option<&EarthOrientation>,
) -> Result<(Vector3, Vector3)> {
    teme_to_gcrf_with(epoch, r_teme_m, v_teme_m_s, &eop_at(epoch, eop))
}

/// [`teme_to_gcrf`] with explicitly given Earth-orientation values.
pub fn teme_to_gcrf_with(
    epoch: &Epoch,
    r_teme_m: &Vector3,
    v_teme_m_s: &Vector3,
    eop: &EopValues,
) -> Result<(Vector3, Vector3)> {
    let (r_itrf, v_itrf) = teme_to_itrf_with(epoch, r_teme_m, v_teme_m_s, eop)?;
    let gcrf_itrf = dcm_itrf_gcrf_with(epoch, eop).transpose();
    // Earth's rotation axis in GCRF: the CIP, i.e. the TIRS z axis (polar motion removed).
    let itrf_pef = teme_matrices(epoch, eop).1;
    let pole_gcrf = gcrf_itrf * (itrf_pef * Vector3::z());
    let r_gcrf = gcrf_itrf * r_itrf;
    let v_gcrf = gcrf_itrf * v_itrf + (pole_gcrf * OMEGA_EARTH_RAD_S).cross(&r_gcrf);
    Ok((r_gcrf, v_gcrf))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::terrestrial::rotation_angle_between;

    #[test]
    fn the_reduction_is_a_rotation_and_the_gcrf_and_itrf_routes_agree() {
        let e = Epoch::from_iso("2021-03-04T05:06:07.5Z").unwrap();
        let eop = Some(EarthOrientation::shipped());
        let m = dcm_gcrf_teme(&e, eop);
        assert!((m * m.transpose() - Matrix3::identity()).abs().max() < 1e-14);
        // TEME and GCRF differ by precession since J2000 (≈ 21 years · 50″/yr ≈ 0.3°)
        let angle = rotation_angle_between(&m, &Matrix3::identity()).to_degrees();
        assert!((0.25..0.35).contains(&angle), "{angle} deg");
        let r = Vector3::new(-2.0e6, 6.1e6, 1.9e6);
        let v = Vector3::new(-5.0e3, -2.5e3, 4.9e3);
        let (r_g, v_g) = teme_to_gcrf(&e, &r, &v, eop).unwrap();
        let (r_i, v_i) = teme_to_itrf(&e, &r, &v, eop).unwrap();
        assert!((r_g - m * r).norm() < 1e-6);
        // Earth-fixed position from GCRF with the full matrix equals the direct route
        let values = eop_at(&e, eop);
        let itrf_gcrf = dcm_itrf_gcrf_with(&e, &values);
        assert!((itrf_gcrf * r_g - r_i).norm() < 1e-6);
        // Inertial speed kept (the frames only rotate, up to precession rates ~1e-4 m/s)
        assert!((v_g.norm() - v.norm()).abs() < 1e-3);
        // the ITRF velocity of a point fixed on the Earth is zero: r fixed in ITRF -> TEME
        let r_fixed_teme = dcm_itrf_teme(&e, eop).transpose() * r_i;
        let omega_teme = dcm_itrf_teme(&e, eop).transpose()
            * (teme_matrices(&e, &values).1 * Vector3::new(0.0, 0.0, OMEGA_EARTH_RAD_S));
        let (_, v0) =
            teme_to_itrf(&e, &r_fixed_teme, &omega_teme.cross(&r_fixed_teme), eop).unwrap();
        assert!(v0.norm() < 1e-9, "{}", v0.norm());
        assert!(v_i.norm() < v.norm());
    }

    /// Vallado et al. (2006), the worked example of their TEME section (also Vallado 2013,
    /// example 3-15): 2004-04-06 07:51:28.386009 UTC, ΔUT1 = −0.4399619 s, x_p = −0.140682″,
    /// y_p = 0.333309″; TEME and ITRF states as printed there (km, km/s).
    #[test]
    fn vallado_2006_worked_example_teme_to_itrf() {
        let e = Epoch::from_iso("2004-04-06T07:51:28.386009Z").unwrap();
        let arcsec = std::f64::consts::PI / (180.0 * 3600.0);
        let eop = EopValues {
            ut1_minus_utc_s: -0.439_961_9,
            xp_rad: -0.140_682 * arcsec,
            yp_rad: 0.333_309 * arcsec,
        };
        let km = |x: f64, y: f64, z: f64| Vector3::new(x, y, z) * 1000.0;
        let r_teme = km(5094.180_162_10, 6127.644_659_50, 6380.344_532_70);
        let v_teme = km(-4.746_131_487, 0.785_818_041, 5.531_931_288);
        let (r, v) = teme_to_itrf_with(&e, &r_teme, &v_teme, &eop).unwrap();
        let r_ref = km(-1033.479_383_0, 7901.295_275_4, 6380.356_595_8);
        let v_ref = km(-3.225_636_520, -2.872_451_450, 5.531_924_446);
        // printed to 0.1 mm and 1e-6 m/s
        assert!((r - r_ref).norm() < 1e-2, "{} m", (r - r_ref).norm());
        assert!((v - v_ref).norm() < 1e-4, "{} m/s", (v - v_ref).norm());
    }

    #[test]
    fn non_finite_states_are_refused_by_name() {
        let e = Epoch::from_iso("2021-03-04T05:06:07.5Z").unwrap();
        let bad = Vector3::new(f64::NAN, 0.0, 0.0);
        let err = teme_to_gcrf(&e, &bad, &Vector3::zeros(), None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("r_teme_m"), "{err}");
        let err = teme_to_itrf(&e, &Vector3::x(), &bad, None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("v_teme_m_s"), "{err}");
    }
}

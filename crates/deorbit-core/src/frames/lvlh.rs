//! Local orbital frames. Each returns the rotation FRAME <- GCRF whose rows are the frame's axes
//! expressed in GCRF. Errors on degenerate (r ∥ v or zero) states.
//!
//! * LVLH_P1 (P1 §II.A; docs/models.md#lvlh-p1): z = −r̂ (nadir), y = −ĥ, x = y × z.
//! * LVLH_P2 (P2 §3.2, Fig 7; docs/models.md#lvlh-p2): x = r̂ (zenith), z = ĥ, y = z × x.
//! * RSW: R = r̂, W = ĥ, S = W × R (identical axes to LVLH_P2, kept as its own name).

use crate::error::{invalid, Result};
use crate::{Matrix3, Vector3};

/// r̂ and ĥ = (r × v)/|r × v|, or an error naming the offending input.
fn radial_and_normal(r: &Vector3, v: &Vector3) -> Result<(Vector3, Vector3)> {
    if !(r.iter().chain(v.iter()).all(|c| c.is_finite())) {
        return Err(invalid(
            "r_gcrf_m/v_gcrf_m_s",
            "state components must be finite",
        ));
    }
    let rn = r.norm();
    if rn <= 0.0 {
        return Err(invalid("r_gcrf_m", "position must be non-zero"));
    }
    let h = r.cross(v);
    let hn = h.norm();
    // Relative test: |r × v| must not vanish against |r||v| (r parallel to v, or v = 0).
    if hn <= 1e-12 * rn * v.norm() || hn == 0.0 {
        return Err(invalid(
            "v_gcrf_m_s",
            "velocity must be non-zero and not parallel to the position",
        ));
    }
    Ok((r / rn, h / hn))
}

fn rows(x: &Vector3, y: &Vector3, z: &Vector3) -> Matrix3 {
    Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()])
}

pub fn dcm_lvlh_p1_gcrf(r_gcrf_m: &Vector3, v_gcrf_m_s: &Vector3) -> Result<Matrix3> {
    let (r_hat, h_hat) = radial_and_normal(r_gcrf_m, v_gcrf_m_s)?;
    let z = -r_hat;
    let y = -h_hat;
    let x = y.cross(&z);
    Ok(rows(&x, &y, &z))
}

pub fn dcm_lvlh_p2_gcrf(r_gcrf_m: &Vector3, v_gcrf_m_s: &Vector3) -> Result<Matrix3> {
    let (r_hat, h_hat) = radial_and_normal(r_gcrf_m, v_gcrf_m_s)?;
    let x = r_hat;
    let z = h_hat;
    let y = z.cross(&x);
    Ok(rows(&x, &y, &z))
}

pub fn dcm_rsw_gcrf(r_gcrf_m: &Vector3, v_gcrf_m_s: &Vector3) -> Result<Matrix3> {
    let (r_hat, w_hat) = radial_and_normal(r_gcrf_m, v_gcrf_m_s)?;
    let s_hat = w_hat.cross(&r_hat);
    Ok(rows(&r_hat, &s_hat, &w_hat))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_rotation(m: &Matrix3) {
        assert!((m * m.transpose() - Matrix3::identity()).abs().max() < 1e-14);
        assert!((m.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn circular_equatorial_orbit_axes() {
        // r along +x, v along +y: h = +z.
        let r = Vector3::new(7.0e6, 0.0, 0.0);
        let v = Vector3::new(0.0, 7.5e3, 0.0);
        let p1 = dcm_lvlh_p1_gcrf(&r, &v).unwrap();
        check_rotation(&p1);
        // P1: x along-track (+y), y = -h (-z), z nadir (-x).
        assert!(
            (p1 - Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.0))
                .abs()
                .max()
                < 1e-15
        );
        let p2 = dcm_lvlh_p2_gcrf(&r, &v).unwrap();
        check_rotation(&p2);
        // P2: x zenith (+x), y along-track (+y), z = h (+z).
        assert!((p2 - Matrix3::identity()).abs().max() < 1e-15);
        assert_eq!(dcm_rsw_gcrf(&r, &v).unwrap(), p2);
    }

    #[test]
    fn general_state_is_orthonormal_and_frames_relate() {
        let r = Vector3::new(-2.1e6, 5.3e6, 3.9e6);
        let v = Vector3::new(-6.1e3, -1.2e3, -2.4e3);
        let p1 = dcm_lvlh_p1_gcrf(&r, &v).unwrap();
        let p2 = dcm_lvlh_p2_gcrf(&r, &v).unwrap();
        check_rotation(&p1);
        check_rotation(&p2);
        // P1 = M * P2 with M fixed: x1 = y2, y1 = -z2, z1 = -x2.
        let m = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.0);
        assert!((p1 - m * p2).abs().max() < 1e-15);
        // Position in P2 is (|r|, 0, 0); velocity has no normal component.
        let rp = p2 * r;
        assert!((rp.x - r.norm()).abs() < 1e-6 && rp.y.abs() < 1e-6 && rp.z.abs() < 1e-6);
        assert!((p2 * v).z.abs() < 1e-9);
        assert!((p2 * v).y > 0.0);
    }

    #[test]
    fn degenerate_states_error() {
        let r = Vector3::new(7.0e6, 0.0, 0.0);
        assert!(dcm_lvlh_p1_gcrf(&r, &Vector3::new(3.0, 0.0, 0.0)).is_err());
        assert!(dcm_lvlh_p2_gcrf(&r, &Vector3::zeros()).is_err());
        assert!(dcm_rsw_gcrf(&Vector3::zeros(), &Vector3::new(0.0, 1.0, 0.0)).is_err());
        assert!(dcm_rsw_gcrf(&r, &Vector3::new(f64::NAN, 1.0, 0.0)).is_err());
    }
}

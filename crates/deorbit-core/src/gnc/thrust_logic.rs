//! P1 thrust on/off rule (P1 §III.A, Figs 1–2; docs/models.md#p1-thrust-rule): thruster ON ⇔ b_x^LVLH > 0, where
//! b^LVLH = C_LVLH_P1←GCRF · b_GCRF and b_GCRF is the field MODEL evaluated onboard at the GPS
//! position (no attitude knowledge needed). The caller evaluates the field model; this module
//! only forms the frame and applies the rule.

use crate::error::Result;
use crate::frames::dcm_lvlh_p1_gcrf;
use crate::Vector3;

/// Field (any unit) in the P1 LVLH frame from the GCRF field and the (GPS) state.
pub fn b_lvlh_p1(b_gcrf: &Vector3, r_gcrf_m: &Vector3, v_gcrf_m_s: &Vector3) -> Result<Vector3> {
    Ok(dcm_lvlh_p1_gcrf(r_gcrf_m, v_gcrf_m_s)? * b_gcrf)
}

/// The rule itself: ON iff the LVLH x component is strictly positive.
#[inline]
pub fn thrust_on_from_lvlh(b_lvlh: &Vector3) -> bool {
    b_lvlh.x > 0.0
}

/// ON/OFF decision from the modelled GCRF field at the GPS state.
pub fn thrust_on(b_gcrf: &Vector3, r_gcrf_m: &Vector3, v_gcrf_m_s: &Vector3) -> Result<bool> {
    Ok(thrust_on_from_lvlh(&b_lvlh_p1(
        b_gcrf, r_gcrf_m, v_gcrf_m_s,
    )?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Matrix3;

    #[test]
    fn lvlh_axes() {
        let r = Vector3::new(7.0e6, 1.0e5, -2.0e5);
        let v = Vector3::new(-100.0, 5000.0, 5500.0);
        let c = dcm_lvlh_p1_gcrf(&r, &v).unwrap();
        assert!((c * c.transpose() - Matrix3::identity()).abs().max() < 1e-14);
        assert!((c.determinant() - 1.0).abs() < 1e-14);
        assert!((c * r.normalize() - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-14);
        let h = r.cross(&v).normalize();
        assert!((c * h - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-14);
        // x is the in-plane direction ⊥ r on the side of v
        let v_l = c * v;
        assert!(v_l.x > 0.0 && v_l.y.abs() < 1e-9);
        assert!(dcm_lvlh_p1_gcrf(&r, &(r * 2.0)).is_err());
        assert!(dcm_lvlh_p1_gcrf(&Vector3::zeros(), &v).is_err());
    }

    #[test]
    fn on_when_moving_toward_the_field_direction() {
        // At the equator the dipole field points north (+z). Inclined orbit, ascending node.
        let inc = 65f64.to_radians();
        let r = Vector3::new(7.278e6, 0.0, 0.0);
        let v_asc = Vector3::new(0.0, inc.cos(), inc.sin()) * 7400.0;
        let v_desc = Vector3::new(0.0, inc.cos(), -inc.sin()) * 7400.0;
        let b = Vector3::new(0.0, 0.0, 2.5e-5);
        assert!(thrust_on(&b, &r, &v_asc).unwrap());
        assert!(!thrust_on(&b, &r, &v_desc).unwrap());
        let bl = b_lvlh_p1(&b, &r, &v_asc).unwrap();
        assert!((bl.x - 2.5e-5 * inc.sin()).abs() < 1e-18);
        assert!(!thrust_on_from_lvlh(&Vector3::new(0.0, 1.0, 1.0)));
    }
}

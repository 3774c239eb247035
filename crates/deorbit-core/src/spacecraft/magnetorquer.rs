//! Three orthogonal magnetorquers along the body axes with per-axis dipole saturation
//! (docs/models.md#magnetorquer-limit: 0.2 A·m² per axis by default). Torque τ = m × b (P1 eq 1).

use crate::error::{check_positive, Result};
use crate::Vector3;

/// Default per-axis dipole limit (A·m², docs/models.md#magnetorquer-limit).
pub const DEFAULT_MAX_DIPOLE_A_M2: f64 = 0.2;

/// A set of three torquers along body x, y, z.
#[derive(Clone, Debug, PartialEq)]
pub struct Magnetorquers {
    max_dipole_A_m2: Vector3,
}

impl Default for Magnetorquers {
    fn default() -> Self {
        Self {
            max_dipole_A_m2: Vector3::repeat(DEFAULT_MAX_DIPOLE_A_M2),
        }
    }
}

impl Magnetorquers {
    /// Same limit (A·m², > 0) on every axis.
    pub fn new(max_dipole_A_m2: f64) -> Result<Self> {
        check_positive("magnetorquer.max_dipole_A_m2", max_dipole_A_m2)?;
        Ok(Self {
            max_dipole_A_m2: Vector3::repeat(max_dipole_A_m2),
        })
    }

    /// Individual per-axis limits (A·m², each > 0).
    pub fn per_axis(max_dipole_A_m2: Vector3) -> Result<Self> {
        for (i, name) in ["x", "y", "z"].iter().enumerate() {
            check_positive(
                &format!("magnetorquer.max_dipole_A_m2[{name}]"),
                max_dipole_A_m2[i],
            )?;
        }
        Ok(Self { max_dipole_A_m2 })
    }

    pub fn max_dipole_A_m2(&self) -> &Vector3 {
        &self.max_dipole_A_m2
    }

    /// Per-axis clipping of a commanded dipole (A·m², body). Non-finite components become 0.
    pub fn clip(&self, m_cmd_A_m2: &Vector3) -> Vector3 {
        Vector3::from_fn(|i, _| {
            let m = m_cmd_A_m2[i];
            if m.is_finite() {
                m.clamp(-self.max_dipole_A_m2[i], self.max_dipole_A_m2[i])
            } else {
                0.0
            }
        })
    }

    /// Which axes of a command exceed their limit.
    pub fn saturated_axes(&self, m_cmd_A_m2: &Vector3) -> [bool; 3] {
        [0, 1, 2].map(|i| m_cmd_A_m2[i].abs() > self.max_dipole_A_m2[i])
    }

    /// Torque (N·m, body) of the clipped command in the body-frame field `b_body_T` (T).
    pub fn torque_body_N_m(&self, m_cmd_A_m2: &Vector3, b_body_T: &Vector3) -> Vector3 {
        magnetic_torque_N_m(&self.clip(m_cmd_A_m2), b_body_T)
    }
}

/// τ = m × b (N·m) for dipole m (A·m²) and field b (T), both in the same frame.
#[inline]
pub fn magnetic_torque_N_m(m_A_m2: &Vector3, b_T: &Vector3) -> Vector3 {
    m_A_m2.cross(b_T)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_axis_clipping() {
        let mt = Magnetorquers::default();
        let m = mt.clip(&Vector3::new(0.49, -0.05, -0.3));
        assert_eq!(m, Vector3::new(0.2, -0.05, -0.2));
        assert_eq!(
            mt.saturated_axes(&Vector3::new(0.49, -0.05, -0.3)),
            [true, false, true]
        );
        // per-axis clipping changes the direction (it is not a norm scaling)
        let mt2 = Magnetorquers::per_axis(Vector3::new(0.1, 0.2, 0.3)).unwrap();
        assert_eq!(mt2.clip(&Vector3::repeat(1.0)), Vector3::new(0.1, 0.2, 0.3));
        assert_eq!(
            mt.clip(&Vector3::new(f64::NAN, 0.1, f64::INFINITY)),
            Vector3::new(0.0, 0.1, 0.0)
        );
    }

    #[test]
    fn torque_is_m_cross_b() {
        let mt = Magnetorquers::default();
        let b = Vector3::new(0.0, 3e-5, 0.0);
        // x dipole in a y field gives a +z torque
        let t = mt.torque_body_N_m(&Vector3::new(0.1, 0.0, 0.0), &b);
        assert!((t - Vector3::new(0.0, 0.0, 3e-6)).norm() < 1e-20);
        // the clipped dipole is used
        let t = mt.torque_body_N_m(&Vector3::new(1.0, 0.0, 0.0), &b);
        assert!((t.z - 0.2 * 3e-5).abs() < 1e-20);
        assert!(t.dot(&b).abs() < 1e-25);
    }

    #[test]
    fn validation() {
        assert!(Magnetorquers::new(0.0).is_err());
        assert!(Magnetorquers::new(f64::NAN).is_err());
        let e = Magnetorquers::per_axis(Vector3::new(0.2, -0.1, 0.2)).unwrap_err();
        assert!(e.to_string().contains("[y]"));
    }
}

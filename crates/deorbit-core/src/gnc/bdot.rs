//! B-dot detumbling: m = −k ḃ_B with ḃ_B the finite difference of successive magnetometer
//! samples, clipped per axis by the magnetorquers. For an inertially fixed field ḃ_B = b_B × ω,
//! so the torque m × b = −k (b × ω) × b has τ·ω = −k |b × ω|² <= 0: it only removes energy.

use crate::error::{check_positive, invalid, Result};
use crate::spacecraft::magnetorquer::Magnetorquers;
use crate::Vector3;

fn check_gain(k: f64) -> Result<()> {
    if !(k.is_finite() && k >= 0.0) {
        return Err(invalid(
            "bdot.k",
            format!("must be finite and >= 0, got {k}"),
        ));
    }
    Ok(())
}

/// B-dot controller with its finite-difference memory.
#[derive(Clone, Debug, PartialEq)]
pub struct BDot {
    /// Gain k (A·m² per T/s).
    pub k: f64,
    /// Sample interval of the finite difference (s).
    pub dt_s: f64,
    pub torquers: Magnetorquers,
    prev_b_T: Option<Vector3>,
}

impl BDot {
    /// Gain (finite, >= 0), sample interval (> 0) and the torquers that saturate the command.
    pub fn new(k: f64, dt_s: f64, torquers: Magnetorquers) -> Result<Self> {
        check_gain(k)?;
        check_positive("bdot.dt_s", dt_s)?;
        Ok(Self {
            k,
            dt_s,
            torquers,
            prev_b_T: None,
        })
    }

    /// Unsaturated command −k ḃ for a given derivative (A·m²).
    pub fn dipole_for_rate(&self, b_dot_body_t_s: &Vector3) -> Vector3 {
        -self.k * b_dot_body_t_s
    }

    /// Saturated dipole (A·m², body) from the new sample `b_body_T` (T). The first sample (and
    /// any non-finite one) gives zero; a non-finite sample leaves the memory unchanged.
    pub fn command(&mut self, b_body_T: &Vector3) -> Vector3 {
        if b_body_T.iter().any(|x| !x.is_finite()) {
            return Vector3::zeros();
        }
        let m = match self.prev_b_T {
            Some(prev) => self.dipole_for_rate(&((b_body_T - prev) / self.dt_s)),
            None => Vector3::zeros(),
        };
        self.prev_b_T = Some(*b_body_T);
        self.torquers.clip(&m)
    }

    /// A new gain (finite, >= 0; the memory is kept): a gain uplinked during the detumble.
    pub fn set_gain(&mut self, k: f64) -> Result<()> {
        check_gain(k)?;
        self.k = k;
        Ok(())
    }

    pub fn reset(&mut self) {
        self.prev_b_T = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_difference_sign_and_saturation() {
        let mut c = BDot::new(1e5, 1.0, Magnetorquers::default()).unwrap();
        assert_eq!(c.command(&Vector3::new(1e-5, 0.0, 0.0)), Vector3::zeros());
        let m = c.command(&Vector3::new(1.1e-5, 0.0, -1e-5));
        // ḃ = (1e-6, 0, −1e-5); −k ḃ = (−0.1, 0, 1.0) → clipped z
        assert!((m - Vector3::new(-0.1, 0.0, 0.2)).norm() < 1e-12, "{m}");
        assert_eq!(
            c.command(&Vector3::new(f64::NAN, 0.0, 0.0)),
            Vector3::zeros()
        );
        c.reset();
        assert_eq!(c.command(&Vector3::new(5e-5, 0.0, 0.0)), Vector3::zeros());
    }

    #[test]
    fn dissipative_for_fixed_field() {
        let c = BDot::new(2e5, 1.0, Magnetorquers::default()).unwrap();
        let b = Vector3::new(1e-5, -2e-5, 3e-5);
        for w in [Vector3::new(0.1, 0.0, 0.0), Vector3::new(-0.05, 0.2, 0.1)] {
            let m = c.dipole_for_rate(&b.cross(&w));
            assert!(m.cross(&b).dot(&w) < 0.0);
        }
    }

    #[test]
    fn validation() {
        assert!(BDot::new(-1.0, 1.0, Magnetorquers::default()).is_err());
        assert!(BDot::new(1.0, 0.0, Magnetorquers::default()).is_err());
    }
}

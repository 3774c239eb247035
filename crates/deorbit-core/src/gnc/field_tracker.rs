//! Geomagnetic field tracker of P1 (P1 eqs 4–7; docs/models.md#p1-field-tracker): align body +x with the local field direction.
//!
//!   e = i × b̂                                   (eq 5), i = [1 0 0]ᵀ, b̂ = b_B / ‖b_B‖
//!   m = k1 [b̂×] e − k2 [b̂×] ω                   (eq 7, rate gyro; the default)
//!   m = k1 [b̂×] e − k2 (b̂_k − b̂_{k−1}) / Δt     (eq 6, magnetometer only; finite difference)
//!
//! The command is returned before saturation (clip it with `spacecraft::Magnetorquers`).
//! With e ⊥ b̂ the k1 term gives the torque m × b = k1 ‖b‖ e, which turns +x toward b̂; the k2
//! term gives −k2 ‖b‖ (ω − (ω·b̂) b̂), damping the rate across the field. For an inertially
//! fixed field, d b̂/dt = b̂ × ω, so eq 6 approximates eq 7.

use super::attitude::angle_between_rad;
use crate::error::{check_positive, invalid, Result};
use crate::Vector3;

/// Which damping term is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TrackerMode {
    /// Eq 7: damping from the rate gyro.
    #[default]
    Gyro,
    /// Eq 6: damping from the finite-difference derivative of the sampled b̂.
    MagnetometerOnly,
}

impl TrackerMode {
    /// Parses `gyro` / `magnetometer_only` (also `magnetometer`).
    pub fn from_tag(tag: &str) -> Result<Self> {
        match tag.to_ascii_lowercase().as_str() {
            "gyro" => Ok(Self::Gyro),
            "magnetometer_only" | "magnetometer" | "magnetometer-only" => {
                Ok(Self::MagnetometerOnly)
            }
            _ => Err(invalid(
                "tracker.mode",
                format!("unknown {tag:?}; allowed: gyro, magnetometer_only"),
            )),
        }
    }
}

/// Tracking error vector e = i × b̂ (eq 5). Zero for a zero field.
pub fn tracking_error_vector(b_body: &Vector3) -> Vector3 {
    match unit(b_body) {
        Some(b_hat) => Vector3::x().cross(&b_hat),
        None => Vector3::zeros(),
    }
}

/// Angle between body +x and the field direction, degrees in [0, 180].
pub fn tracking_error_deg(b_body: &Vector3) -> f64 {
    angle_between_rad(&Vector3::x(), b_body).to_degrees()
}

/// Eq 7 with unit field direction `b_hat`: m = k1 [b̂×] e − k2 [b̂×] ω.
pub fn tracker_dipole_gyro(
    k1: f64,
    k2: f64,
    b_hat: &Vector3,
    omega_body_rad_s: &Vector3,
) -> Vector3 {
    let e = Vector3::x().cross(b_hat);
    b_hat.cross(&e) * k1 - b_hat.cross(omega_body_rad_s) * k2
}

/// Eq 6 with unit field direction `b_hat` and its body-frame derivative `b_hat_dot` (1/s).
pub fn tracker_dipole_fd(k1: f64, k2: f64, b_hat: &Vector3, b_hat_dot: &Vector3) -> Vector3 {
    let e = Vector3::x().cross(b_hat);
    b_hat.cross(&e) * k1 - b_hat_dot * k2
}

fn unit(v: &Vector3) -> Option<Vector3> {
    let n = v.norm();
    (n.is_finite() && n > 0.0).then(|| v / n)
}

/// The field tracker with its finite-difference memory.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldTracker {
    pub k1: f64,
    pub k2: f64,
    pub mode: TrackerMode,
    /// Sample interval used by the eq-6 finite difference (s; the 5 s duty cycle by default).
    pub dt_fd_s: f64,
    prev_b_hat: Option<Vector3>,
}

impl Default for FieldTracker {
    /// P1 values: k1 = 0.5, k2 = 25, gyro mode, 5 s sample interval.
    fn default() -> Self {
        Self {
            k1: 0.5,
            k2: 25.0,
            mode: TrackerMode::Gyro,
            dt_fd_s: 5.0,
            prev_b_hat: None,
        }
    }
}

impl FieldTracker {
    /// Gains k1, k2 (finite, >= 0) and the finite-difference interval (> 0).
    pub fn new(k1: f64, k2: f64, mode: TrackerMode, dt_fd_s: f64) -> Result<Self> {
        for (f, v) in [("tracker.k1", k1), ("tracker.k2", k2)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(f, format!("must be finite and >= 0, got {v}")));
            }
        }
        check_positive("tracker.dt_fd_s", dt_fd_s)?;
        Ok(Self {
            k1,
            k2,
            mode,
            dt_fd_s,
            prev_b_hat: None,
        })
    }

    /// Forgets the previous sample (the next eq-6 command uses zero rate).
    pub fn reset(&mut self) {
        self.prev_b_hat = None;
    }

    /// Commanded dipole (A·m², body, before saturation) from a magnetometer sample `b_body`
    /// (any unit; only the direction is used) and, in gyro mode, the measured rate. Call once per
    /// sample. A zero or non-finite field gives a zero command and leaves the memory unchanged.
    pub fn command(&mut self, b_body: &Vector3, omega_body_rad_s: &Vector3) -> Vector3 {
        let Some(b_hat) = unit(b_body) else {
            return Vector3::zeros();
        };
        match self.mode {
            TrackerMode::Gyro => {
                self.prev_b_hat = Some(b_hat);
                tracker_dipole_gyro(self.k1, self.k2, &b_hat, omega_body_rad_s)
            }
            TrackerMode::MagnetometerOnly => {
                let b_hat_dot = match self.prev_b_hat {
                    Some(prev) => (b_hat - prev) / self.dt_fd_s,
                    None => Vector3::zeros(),
                };
                self.prev_b_hat = Some(b_hat);
                tracker_dipole_fd(self.k1, self.k2, &b_hat, &b_hat_dot)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spacecraft::rng::Rng;

    fn rand_vec(rng: &mut Rng) -> Vector3 {
        Vector3::new(
            rng.normal(0.0, 1.0),
            rng.normal(0.0, 1.0),
            rng.normal(0.0, 1.0),
        )
    }

    #[test]
    fn torque_perpendicular_to_field_and_k1_torque_is_k1_b_e() {
        let mut rng = Rng::new(3);
        for _ in 0..500 {
            let b = rand_vec(&mut rng) * 3e-5;
            let w = rand_vec(&mut rng) * 0.1;
            let b_hat = b.normalize();
            let m = tracker_dipole_gyro(0.5, 25.0, &b_hat, &w);
            let tau = m.cross(&b);
            assert!(tau.dot(&b).abs() <= 1e-12 * tau.norm() * b.norm() + 1e-30);
            let m1 = tracker_dipole_gyro(0.5, 0.0, &b_hat, &w);
            let expected = tracking_error_vector(&b) * (0.5 * b.norm());
            assert!((m1.cross(&b) - expected).norm() < 1e-12 * expected.norm() + 1e-25);
            // the damping torque removes energy: τ_d·ω = −k2 ‖b‖ |ω⊥|² <= 0
            let md = tracker_dipole_gyro(0.0, 25.0, &b_hat, &w);
            assert!(md.cross(&b).dot(&w) <= 0.0);
        }
    }

    #[test]
    fn aligned_field_leaves_only_damping() {
        let w = Vector3::new(0.01, -0.02, 0.03);
        let m = tracker_dipole_gyro(0.5, 25.0, &Vector3::x(), &w);
        let damping = -Vector3::x().cross(&w) * 25.0;
        assert!((m - damping).norm() < 1e-15);
        assert_eq!(
            tracking_error_vector(&Vector3::new(2.0, 0.0, 0.0)),
            Vector3::zeros()
        );
        assert!(tracking_error_deg(&Vector3::new(1e-5, 0.0, 0.0)).abs() < 1e-12);
        assert!((tracking_error_deg(&Vector3::new(-1.0, 1.0, 0.0)) - 135.0).abs() < 1e-12);
    }

    #[test]
    fn magnetometer_mode_finite_difference() {
        let mut t = FieldTracker::new(0.5, 25.0, TrackerMode::MagnetometerOnly, 5.0).unwrap();
        let b0 = Vector3::new(1.0, 1.0, 0.0) * 2e-5;
        let b1 = Vector3::new(1.0, 0.8, 0.2) * 2e-5;
        let w = Vector3::new(9.0, 9.0, 9.0); // ignored in this mode
        let m0 = t.command(&b0, &w);
        assert!((m0 - tracker_dipole_gyro(0.5, 0.0, &b0.normalize(), &w)).norm() < 1e-15);
        let m1 = t.command(&b1, &w);
        let bd = (b1.normalize() - b0.normalize()) / 5.0;
        assert!((m1 - tracker_dipole_fd(0.5, 25.0, &b1.normalize(), &bd)).norm() < 1e-15);
        // zero field: zero command, memory untouched
        assert_eq!(t.command(&Vector3::zeros(), &w), Vector3::zeros());
        t.reset();
        let m2 = t.command(&b1, &w);
        assert!((m2 - tracker_dipole_gyro(0.5, 0.0, &b1.normalize(), &w)).norm() < 1e-15);
    }

    #[test]
    fn fd_derivative_approximates_gyro_damping_for_fixed_field() {
        // body rotating at ω in a fixed inertial field: d b̂/dt = b̂ × ω
        let b_hat = Vector3::new(0.6, 0.0, 0.8);
        let w = Vector3::new(0.0, 0.01, 0.0);
        let m7 = tracker_dipole_gyro(0.5, 25.0, &b_hat, &w);
        let m6 = tracker_dipole_fd(0.5, 25.0, &b_hat, &b_hat.cross(&w));
        assert!((m6 - m7).norm() < 1e-15);
    }

    #[test]
    fn validation_and_defaults() {
        let d = FieldTracker::default();
        assert_eq!(
            (d.k1, d.k2, d.mode, d.dt_fd_s),
            (0.5, 25.0, TrackerMode::Gyro, 5.0)
        );
        assert!(FieldTracker::new(-0.5, 25.0, TrackerMode::Gyro, 5.0).is_err());
        assert!(FieldTracker::new(0.5, f64::NAN, TrackerMode::Gyro, 5.0).is_err());
        assert!(FieldTracker::new(0.5, 25.0, TrackerMode::Gyro, 0.0).is_err());
        assert_eq!(
            TrackerMode::from_tag("magnetometer_only").unwrap(),
            TrackerMode::MagnetometerOnly
        );
        assert!(TrackerMode::from_tag("sun").is_err());
    }
}

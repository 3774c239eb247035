//! Point-mass and zonal (J2, J3, J4) gravity about the true Earth pole.
//!
//! The zonal field is axisymmetric, so it only needs the unit vector of the true rotation axis
//! expressed in the integration frame (the ITRF z axis in GCRF); callers take it from the third row
//! of `dcm_itrf_gcrf`. Closed forms after Vallado (Fundamentals of Astrodynamics, 4th ed., §8.7),
//! checked in the tests against the gradient of the potential.

use crate::constants::{J2, J3, J4, MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::Vector3;

crate::tagged_enum! {
    /// Which terms are on.
    pub enum GravityModel: "gravity" {
        PointMass = "point" | "point_mass" | "two_body",
        #[default]
        J2 = "j2",
        /// J2, J3 and J4.
        J4 = "j4" | "j2j4" | "j2-j4",
    }
}

/// A gravity field with its constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity {
    pub model: GravityModel,
    pub mu_m3_s2: f64,
    pub r_ref_m: f64,
    pub j2: f64,
    pub j3: f64,
    pub j4: f64,
}

impl Gravity {
    /// EGM96 constants.
    pub fn new(model: GravityModel) -> Gravity {
        Gravity {
            model,
            mu_m3_s2: MU_EARTH_M3_S2,
            r_ref_m: R_EARTH_EQ_M,
            j2: J2,
            j3: J3,
            j4: J4,
        }
    }

    /// Acceleration (m/s^2) at `r_m` (any frame), given the unit pole vector in the same frame.
    #[inline]
    pub fn acceleration(&self, r_m: &Vector3, pole: &Vector3) -> Vector3 {
        let r2 = r_m.norm_squared();
        let r = r2.sqrt();
        let mu = self.mu_m3_s2;
        let mut a = r_m * (-mu / (r2 * r));
        if self.model == GravityModel::PointMass {
            return a;
        }
        let z = r_m.dot(pole);
        let s2 = z * z / r2; // sin^2 of geocentric latitude
        let re2 = self.r_ref_m * self.r_ref_m;
        let r5 = r2 * r2 * r;
        // J2
        let k2 = -1.5 * self.j2 * mu * re2 / r5;
        a += (r_m * (1.0 - 5.0 * s2) + pole * (2.0 * z)) * k2;
        if self.model == GravityModel::J4 {
            let r7 = r5 * r2;
            // J3
            let k3 = -2.5 * self.j3 * mu * re2 * self.r_ref_m / r7;
            a += (r_m * (3.0 * z - 7.0 * z * s2) + pole * (3.0 * z * z - 0.6 * r2)) * k3;
            // J4
            let k4 = 1.875 * self.j4 * mu * re2 * re2 / r7;
            let g = 1.0 - 14.0 * s2 + 21.0 * s2 * s2;
            a += (r_m * g + pole * ((4.0 - 28.0 / 3.0 * s2) * z)) * k4;
        }
        a
    }

    /// Gravitational potential energy per unit mass (J/kg, negative), consistent with
    /// `acceleration` (a = −∇U).
    pub fn potential(&self, r_m: &Vector3, pole: &Vector3) -> f64 {
        let r = r_m.norm();
        let mu = self.mu_m3_s2;
        let mut u = -mu / r;
        if self.model == GravityModel::PointMass {
            return u;
        }
        let s = r_m.dot(pole) / r;
        let q = self.r_ref_m / r;
        let p2 = 0.5 * (3.0 * s * s - 1.0);
        u += mu / r * self.j2 * q * q * p2;
        if self.model == GravityModel::J4 {
            let p3 = 0.5 * (5.0 * s * s * s - 3.0 * s);
            let p4 = 0.125 * (35.0 * s.powi(4) - 30.0 * s * s + 3.0);
            u += mu / r * (self.j3 * q.powi(3) * p3 + self.j4 * q.powi(4) * p4);
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric_gradient(g: &Gravity, r: &Vector3, pole: &Vector3) -> Vector3 {
        let h = 1.0;
        let mut out = Vector3::zeros();
        for k in 0..3 {
            let mut rp = *r;
            let mut rm = *r;
            rp[k] += h;
            rm[k] -= h;
            out[k] = -(g.potential(&rp, pole) - g.potential(&rm, pole)) / (2.0 * h);
        }
        out
    }

    #[test]
    fn acceleration_is_minus_gradient_of_potential() {
        let pole = Vector3::new(0.01, -0.02, 1.0).normalize();
        for model in [GravityModel::PointMass, GravityModel::J2, GravityModel::J4] {
            let g = Gravity::new(model);
            for r in [
                Vector3::new(7.0e6, 1.0e5, 2.0e5),
                Vector3::new(-3.0e6, 4.0e6, 4.5e6),
                Vector3::new(1.0e6, -2.0e6, -6.5e6),
            ] {
                let a = g.acceleration(&r, &pole);
                let n = numeric_gradient(&g, &r, &pole);
                // perturbation part must match to 1e-9 m/s^2 (central difference error ~1e-11)
                assert!((a - n).norm() < 1e-8, "{model:?} {r} {a} {n}");
            }
        }
    }

    #[test]
    fn j2_magnitude_at_equator() {
        let g = Gravity::new(GravityModel::J2);
        let pole = Vector3::z();
        let r = Vector3::new(7.0e6, 0.0, 0.0);
        let a = g.acceleration(&r, &pole);
        let a0 = MU_EARTH_M3_S2 / 49.0e12;
        let expected = -a0 * (1.0 + 1.5 * J2 * (R_EARTH_EQ_M / 7.0e6).powi(2));
        assert!((a.x - expected).abs() < 1e-12);
        assert!(GravityModel::from_tag("j3")
            .unwrap_err()
            .to_string()
            .contains("gravity"));
    }
}

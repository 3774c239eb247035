//! Rigid-body mass properties: mass and inertia tensor about the centre of mass, in body axes.
//!
//! Validation: mass finite and > 0; inertia finite, symmetric (relative tolerance 1e-9), positive
//! definite, and its principal moments satisfy the triangle inequalities J_i <= J_j + J_k (a real
//! mass distribution cannot violate them). The inverse is computed once at construction.

use crate::error::{check_positive, invalid, Result};
use crate::Matrix3;

/// Relative tolerance on symmetry and on the triangle inequalities.
const REL_TOL: f64 = 1e-9;

/// Mass (kg) and inertia tensor about the centre of mass in body axes (kg·m²), with its inverse.
#[derive(Clone, Debug, PartialEq)]
pub struct MassProperties {
    mass_kg: f64,
    inertia_kg_m2: Matrix3,
    inertia_inv_kg_m2: Matrix3,
}

impl MassProperties {
    /// Validated mass properties. Errors name `spacecraft.mass_kg` or `spacecraft.inertia_kg_m2`.
    pub fn new(mass_kg: f64, inertia_kg_m2: Matrix3) -> Result<Self> {
        check_positive("spacecraft.mass_kg", mass_kg)?;
        validate_inertia(&inertia_kg_m2)?;
        // Symmetrise exactly (the tolerance allows round-off asymmetry).
        let j = (inertia_kg_m2 + inertia_kg_m2.transpose()) * 0.5;
        let inv = j
            .try_inverse()
            .ok_or_else(|| invalid("spacecraft.inertia_kg_m2", "must be invertible"))?;
        Ok(Self {
            mass_kg,
            inertia_kg_m2: j,
            inertia_inv_kg_m2: inv,
        })
    }

    /// Diagonal inertia from principal moments (Jxx, Jyy, Jzz).
    pub fn from_principal(mass_kg: f64, jxx: f64, jyy: f64, jzz: f64) -> Result<Self> {
        Self::new(
            mass_kg,
            Matrix3::from_diagonal(&crate::Vector3::new(jxx, jyy, jzz)),
        )
    }

    /// The P1 3U CubeSat (P1 §III.A): 3.5 kg, J = diag(0.01, 0.0506, 0.0506) kg·m².
    pub fn p1_3u() -> Self {
        Self::from_principal(3.5, 0.01, 0.0506, 0.0506).expect("valid constant")
    }

    /// Same inertia, new mass (e.g. after propellant use). The inertia is not rescaled.
    pub fn with_mass(&self, mass_kg: f64) -> Result<Self> {
        check_positive("spacecraft.mass_kg", mass_kg)?;
        Ok(Self {
            mass_kg,
            ..self.clone()
        })
    }

    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Inertia tensor J (kg·m², body axes, about the CoM).
    pub fn inertia_kg_m2(&self) -> &Matrix3 {
        &self.inertia_kg_m2
    }

    /// Cached J⁻¹.
    pub fn inertia_inv(&self) -> &Matrix3 {
        &self.inertia_inv_kg_m2
    }

    /// Principal moments, ascending.
    pub fn principal_moments_kg_m2(&self) -> [f64; 3] {
        let mut ev: Vec<f64> = self
            .inertia_kg_m2
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        ev.sort_by(|a, b| a.total_cmp(b));
        [ev[0], ev[1], ev[2]]
    }
}

/// Checks an inertia tensor: finite, symmetric, positive definite, triangle inequalities.
pub fn validate_inertia(j: &Matrix3) -> Result<()> {
    const FIELD: &str = "spacecraft.inertia_kg_m2";
    if j.iter().any(|x| !x.is_finite()) {
        return Err(invalid(FIELD, "all entries must be finite"));
    }
    let scale = j.abs().max();
    if scale <= 0.0 {
        return Err(invalid(
            FIELD,
            "must be positive definite, got the zero matrix",
        ));
    }
    let asym = (j - j.transpose()).abs().max();
    if asym > REL_TOL * scale {
        return Err(invalid(
            FIELD,
            format!("must be symmetric (J_ij = J_ji), asymmetry {asym:e}"),
        ));
    }
    let sym = (j + j.transpose()) * 0.5;
    let ev = sym.symmetric_eigenvalues();
    let (e0, e1, e2) = (ev[0], ev[1], ev[2]);
    if ev.iter().any(|&e| e <= 0.0) {
        return Err(invalid(
            FIELD,
            format!("must be positive definite, principal moments {e0:e}, {e1:e}, {e2:e}"),
        ));
    }
    let tol = REL_TOL * scale;
    if e0 > e1 + e2 + tol || e1 > e0 + e2 + tol || e2 > e0 + e1 + tol {
        return Err(invalid(
            FIELD,
            format!(
                "principal moments must satisfy the triangle inequalities (each <= sum of the \
                 other two), got {e0:e}, {e1:e}, {e2:e}"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::DeorbitError;

    fn field_of(e: DeorbitError) -> String {
        match e {
            DeorbitError::InvalidInput { field, .. } => field,
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn p1_defaults_and_inverse() {
        let mp = MassProperties::p1_3u();
        assert_eq!(mp.mass_kg(), 3.5);
        let prod = mp.inertia_kg_m2() * mp.inertia_inv();
        assert!((prod - Matrix3::identity()).abs().max() < 1e-12);
        assert!((mp.inertia_inv()[(0, 0)] - 100.0).abs() < 1e-9);
        let p = mp.principal_moments_kg_m2();
        assert!((p[0] - 0.01).abs() < 1e-15 && (p[2] - 0.0506).abs() < 1e-15);
    }

    #[test]
    fn accepts_products_of_inertia_from_the_monte_carlo_ranges() {
        let mut j = Matrix3::from_diagonal(&crate::Vector3::new(0.04, 0.0455, 0.0557));
        for (a, b) in [(0, 1), (0, 2), (1, 2)] {
            j[(a, b)] = -0.001;
            j[(b, a)] = -0.001;
        }
        let mp = MassProperties::new(3.15, j).unwrap();
        assert!(
            (mp.inertia_kg_m2() * mp.inertia_inv() - Matrix3::identity())
                .abs()
                .max()
                < 1e-12
        );
    }

    #[test]
    fn rejects_bad_mass() {
        for m in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = MassProperties::from_principal(m, 0.01, 0.05, 0.05).unwrap_err();
            assert_eq!(field_of(e), "spacecraft.mass_kg");
        }
        assert!(MassProperties::p1_3u().with_mass(-2.0).is_err());
        assert_eq!(
            MassProperties::p1_3u().with_mass(3.0).unwrap().mass_kg(),
            3.0
        );
    }

    #[test]
    fn rejects_bad_inertia() {
        let bad = [
            Matrix3::zeros(),
            Matrix3::from_diagonal(&crate::Vector3::new(0.01, -0.05, 0.05)),
            // triangle inequality violated: 0.2 > 0.05 + 0.05
            Matrix3::from_diagonal(&crate::Vector3::new(0.2, 0.05, 0.05)),
            // asymmetric
            Matrix3::new(0.05, 0.001, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.05),
            // symmetric but indefinite
            Matrix3::new(0.05, 0.06, 0.0, 0.06, 0.05, 0.0, 0.0, 0.0, 0.05),
            Matrix3::from_diagonal(&crate::Vector3::new(0.05, f64::NAN, 0.05)),
        ];
        for j in bad {
            let e = MassProperties::new(1.0, j).unwrap_err();
            assert_eq!(field_of(e), "spacecraft.inertia_kg_m2", "{j}");
        }
        // The boundary of the triangle inequality (a flat plate) is physical and accepted.
        assert!(MassProperties::from_principal(1.0, 0.1, 0.04, 0.06).is_ok());
    }
}

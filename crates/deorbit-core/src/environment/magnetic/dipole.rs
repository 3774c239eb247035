//! Centred dipole fields: tilted (from the IGRF degree-1 terms at an epoch) or aligned with the
//! rotation axis (the check model of the P1 Floquet analysis, B0 = 29.87 µT by default; see
//! docs/models.md#dipole).
//!
//! A centred dipole with unit moment direction `m̂` and equatorial surface field `B0` at the
//! reference radius `R` is `B(r) = B0 (R/r)³ [3 (m̂·r̂) r̂ − m̂]`, so `‖B‖ = B0 (R/r)³ sqrt(1 + 3 cos²ψ)`
//! with ψ the angle between `r̂` and `m̂` (for the aligned dipole, `cos²ψ = sin²(latitude)`).
//! The IGRF degree-1 potential `a (a/r)² [g10 cos θ + (g11 cos λ + h11 sin λ) sin θ]` is exactly
//! this with `B0 m̂ = (g11, h11, g10)`.

use crate::environment::magnetic::igrf::{Igrf, IgrfGeneration, IGRF_REFERENCE_RADIUS_M};
use crate::environment::magnetic::MagneticField;
use crate::time::Epoch;
use crate::Vector3;

/// Equatorial surface field of the IGRF-2015 dipole, T (docs/models.md#dipole).
pub const B0_IGRF2015_T: f64 = 29.87e-6;

#[derive(Clone, Debug)]
pub struct Dipole {
    /// Equatorial field at the reference radius, T.
    b0_T: f64,
    /// Unit moment direction in ITRF (points to the southern geomagnetic pole region).
    m_hat_itrf: Vector3,
    /// Reference radius, m.
    radius_m: f64,
}

impl Dipole {
    /// Dipole aligned with −z (field points north at the equator), equatorial surface field `b0_T`
    /// at reference radius R_E = 6371.2 km.
    pub fn aligned(b0_T: f64) -> Dipole {
        Dipole {
            b0_T,
            m_hat_itrf: Vector3::new(0.0, 0.0, -1.0),
            radius_m: IGRF_REFERENCE_RADIUS_M,
        }
    }
    /// Tilted centred dipole from IGRF-14's g10, g11, h11 at `epoch` (clamped to 1900–2030).
    pub fn tilted_igrf(epoch: &Epoch) -> Dipole {
        let snap = Igrf::new(IgrfGeneration::Igrf14).snapshot_at_year(epoch.decimal_year_utc());
        let (g10, _) = snap.gauss(1, 0);
        let (g11, h11) = snap.gauss(1, 1);
        let m = Vector3::new(g11, h11, g10);
        let b0_nT = m.norm();
        Dipole {
            b0_T: b0_nT * 1e-9,
            m_hat_itrf: m / b0_nT,
            radius_m: IGRF_REFERENCE_RADIUS_M,
        }
    }
    /// Equatorial surface field, T.
    pub fn b0_T(&self) -> f64 {
        self.b0_T
    }
    /// Unit moment direction in ITRF.
    pub fn moment_direction_itrf(&self) -> Vector3 {
        self.m_hat_itrf
    }
}

impl MagneticField for Dipole {
    /// Field (T); zero at the origin or for a non-finite position.
    fn field_itrf_T(&self, _epoch: &Epoch, r_itrf_m: &Vector3) -> Vector3 {
        let r = r_itrf_m.norm();
        if !(r.is_finite() && r > 1.0) {
            return Vector3::zeros();
        }
        let u = r_itrf_m / r;
        let k = self.b0_T * (self.radius_m / r).powi(3);
        (3.0 * self.m_hat_itrf.dot(&u) * u - self.m_hat_itrf) * k
    }
    fn name(&self) -> &'static str {
        "dipole"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::R_EARTH_EQ_M;
    use crate::environment::magnetic::igrf::{GaussSet, IgrfSnapshot};
    use crate::time::TimeScale;

    fn t2015() -> Epoch {
        Epoch::from_calendar(TimeScale::Utc, 2015, 1, 1, 0, 0, 0.0).unwrap()
    }

    #[test]
    fn aligned_dipole_magnitude_and_direction() {
        let d = Dipole::aligned(B0_IGRF2015_T);
        let t = t2015();
        let eq = d.field_itrf_T(&t, &Vector3::new(IGRF_REFERENCE_RADIUS_M, 0.0, 0.0));
        assert!(
            (eq - Vector3::new(0.0, 0.0, B0_IGRF2015_T)).norm() < 1e-15,
            "north at the equator"
        );
        let r = 7_271_200.0;
        for lat_deg in [-80.0f64, -30.0, 0.0, 10.0, 45.0, 65.0, 90.0] {
            let (s, c) = lat_deg.to_radians().sin_cos();
            for lon in [0.0f64, 1.0, 2.5] {
                let p = Vector3::new(r * c * lon.cos(), r * c * lon.sin(), r * s);
                let b = d.field_itrf_T(&t, &p).norm();
                let want = B0_IGRF2015_T
                    * (IGRF_REFERENCE_RADIUS_M / r).powi(3)
                    * (1.0 + 3.0 * s * s).sqrt();
                assert!(
                    (b - want).abs() < 1e-12 * want.max(1e-9) + 1e-18,
                    "lat {lat_deg}: {b} vs {want}"
                );
            }
        }
        // B0 is given at the IGRF reference radius 6371.2 km and this 65° orbit is at R_E + 900 km,
        // so it sees 20.04–37.29 µT; at 6371.2 km + 900 km it would be 20.1–37.4 µT
        // (docs/models.md#p1-floquet-checks).
        let r900 = R_EARTH_EQ_M + 900e3;
        let lo = d.field_itrf_T(&t, &Vector3::new(r900, 0.0, 0.0)).norm();
        let (s, c) = 65f64.to_radians().sin_cos();
        let hi = d
            .field_itrf_T(&t, &Vector3::new(r900 * c, 0.0, r900 * s))
            .norm();
        assert!(
            (lo * 1e6 - 20.04).abs() < 0.01 && (hi * 1e6 - 37.29).abs() < 0.01,
            "{lo} {hi}"
        );
    }

    #[test]
    fn tilted_dipole_equals_igrf_degree_one() {
        let t = t2015();
        let d = Dipole::tilted_igrf(&t);
        assert!(
            (d.b0_T() * 1e6 - 29.87).abs() < 0.01,
            "B0 2015 = {}",
            d.b0_T()
        );
        assert!(d.moment_direction_itrf().z < -0.9, "moment points south");
        let full = Igrf::new(IgrfGeneration::Igrf14).snapshot_at_year(2015.0);
        let mut gs = GaussSet::ZERO;
        (gs.g[1][0], _) = full.gauss(1, 0);
        (gs.g[1][1], gs.h[1][1]) = full.gauss(1, 1);
        let deg1 = IgrfSnapshot::from_gauss(2015.0, gs);
        for p in [
            Vector3::new(7.0e6, 1.0e6, -2.0e6),
            Vector3::new(-3.0e6, 4.0e6, 5.5e6),
        ] {
            let a = d.field_itrf_T(&t, &p);
            let b = deg1.field_itrf_T(&p);
            assert!((a - b).norm() < 1e-9 * b.norm(), "{a} vs {b}");
        }
    }

    #[test]
    fn origin_is_zero() {
        let d = Dipole::aligned(3e-5);
        assert_eq!(
            d.field_itrf_T(&t2015(), &Vector3::zeros()),
            Vector3::zeros()
        );
    }
}

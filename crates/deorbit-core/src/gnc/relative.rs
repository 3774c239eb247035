//! Relative state of the spacecraft with respect to the guidance trajectory of the drag re-entry
//! targeting, in the guidance's LVLH frame (Omar & Bevilacqua 2019, eq 13 and Fig 7; docs/models.md,
//! relative motion): x̂ = r̂_g (zenith), ẑ = ĥ_g (orbit normal), ŷ = ẑ × x̂ (along-track).
//!
//! With C the rotation LVLH ← GCRF (rows x̂, ŷ, ẑ) and ω_f = (r_g × v_g)/|r_g|² the frame's rate
//! about ĥ_g,
//!
//! ```text
//! δr = C (r_sc − r_g),     δv = C [(v_sc − v_g) − ω_f × (r_sc − r_g)]
//! ```
//!
//! (δv is the derivative of δr seen in the rotating frame). The inverse is
//! r_sc = r_g + Cᵀδr, v_sc = v_g + Cᵀδv + ω_f × Cᵀδr. ω_f neglects the frame's rotation about x̂
//! caused by perturbations (J2 moves ĥ by ≈ 1e-3 of the orbital rate): both directions use the same
//! ω_f, so the round trip is exact.

use crate::error::Result;
use crate::frames::lvlh::dcm_lvlh_p2_gcrf;
use crate::{Matrix3, Vector3};
use nalgebra::Vector4;

/// Relative position and velocity (LVLH_P2 components, m and m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelativeState {
    /// [δx δy δz]: radial (up), along-track, orbit normal.
    pub dr_m: Vector3,
    /// [δẋ δẏ δż] in the rotating frame.
    pub dv_m_s: Vector3,
}

impl RelativeState {
    /// The in-plane state [δx δy δẋ δẏ] of the tracking and navigation (eq 14).
    pub fn in_plane(&self) -> Vector4<f64> {
        Vector4::new(self.dr_m.x, self.dr_m.y, self.dv_m_s.x, self.dv_m_s.y)
    }

    /// A relative state from an in-plane one and the out-of-plane pair (δz, δż).
    pub fn from_in_plane(x: &Vector4<f64>, dz_m: f64, dzdot_m_s: f64) -> RelativeState {
        RelativeState {
            dr_m: Vector3::new(x[0], x[1], dz_m),
            dv_m_s: Vector3::new(x[2], x[3], dzdot_m_s),
        }
    }
}

/// The LVLH_P2 frame of a guidance state: its rotation and rate, built once per guidance instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidanceFrame {
    pub r_g_gcrf_m: Vector3,
    pub v_g_gcrf_m_s: Vector3,
    /// LVLH_P2 ← GCRF.
    pub dcm_lvlh_gcrf: Matrix3,
    /// ω_f = (r_g × v_g)/|r_g|² (GCRF, rad/s).
    pub omega_gcrf_rad_s: Vector3,
}

impl GuidanceFrame {
    /// Errors on a degenerate guidance state (zero or non-finite r, v ∥ r).
    pub fn new(r_g_gcrf_m: &Vector3, v_g_gcrf_m_s: &Vector3) -> Result<GuidanceFrame> {
        let dcm = dcm_lvlh_p2_gcrf(r_g_gcrf_m, v_g_gcrf_m_s)?;
        let omega = r_g_gcrf_m.cross(v_g_gcrf_m_s) / r_g_gcrf_m.norm_squared();
        Ok(GuidanceFrame {
            r_g_gcrf_m: *r_g_gcrf_m,
            v_g_gcrf_m_s: *v_g_gcrf_m_s,
            dcm_lvlh_gcrf: dcm,
            omega_gcrf_rad_s: omega,
        })
    }

    /// The spacecraft's state relative to the guidance (eq 13 and the rotating-frame derivative).
    pub fn relative(&self, r_sc_gcrf_m: &Vector3, v_sc_gcrf_m_s: &Vector3) -> RelativeState {
        let dr = r_sc_gcrf_m - self.r_g_gcrf_m;
        let dv = v_sc_gcrf_m_s - self.v_g_gcrf_m_s - self.omega_gcrf_rad_s.cross(&dr);
        RelativeState {
            dr_m: self.dcm_lvlh_gcrf * dr,
            dv_m_s: self.dcm_lvlh_gcrf * dv,
        }
    }

    /// The inverse of [`GuidanceFrame::relative`]: the spacecraft's GCRF position and velocity.
    pub fn absolute(&self, rel: &RelativeState) -> (Vector3, Vector3) {
        let ct = self.dcm_lvlh_gcrf.transpose();
        let dr = ct * rel.dr_m;
        let r = self.r_g_gcrf_m + dr;
        let v = self.v_g_gcrf_m_s + ct * rel.dv_m_s + self.omega_gcrf_rad_s.cross(&dr);
        (r, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::MU_EARTH_M3_S2;
    use crate::frames::KeplerElements;

    fn guidance() -> GuidanceFrame {
        let (r, v) = KeplerElements {
            a_m: 6_678_137.0,
            e: 0.002,
            i_rad: 0.9,
            raan_rad: 0.4,
            argp_rad: 1.1,
            ta_rad: 2.0,
        }
        .to_state(MU_EARTH_M3_S2)
        .unwrap();
        GuidanceFrame::new(&r, &v).unwrap()
    }

    #[test]
    fn round_trip_and_co_location() {
        let g = guidance();
        let rel = RelativeState {
            dr_m: Vector3::new(-350.0, 1234.5, 80.0),
            dv_m_s: Vector3::new(0.3, -1.7, 0.05),
        };
        let (r, v) = g.absolute(&rel);
        let back = g.relative(&r, &v);
        assert!(
            (back.dr_m - rel.dr_m).norm() < 1e-9,
            "{:?}",
            back.dr_m - rel.dr_m
        );
        assert!((back.dv_m_s - rel.dv_m_s).norm() < 1e-12);
        let same = g.relative(&g.r_g_gcrf_m, &g.v_g_gcrf_m_s);
        assert_eq!(same.dr_m, Vector3::zeros());
        assert_eq!(same.dv_m_s, Vector3::zeros());
        // GCRF round trip too
        let r_sc = g.r_g_gcrf_m + Vector3::new(100.0, -200.0, 300.0);
        let v_sc = g.v_g_gcrf_m_s + Vector3::new(0.1, 0.2, -0.3);
        let (r2, v2) = g.absolute(&g.relative(&r_sc, &v_sc));
        assert!((r2 - r_sc).norm() < 1e-9 && (v2 - v_sc).norm() < 1e-12);
    }

    #[test]
    fn ahead_along_track_is_positive_y_and_a_radial_offset_is_x() {
        let g = guidance();
        let n = g.omega_gcrf_rad_s.norm();
        // 60 s further along the same orbit (two-body, small eccentricity): ahead
        let (r_ahead, v_ahead) = {
            let el =
                KeplerElements::from_state(&g.r_g_gcrf_m, &g.v_g_gcrf_m_s, MU_EARTH_M3_S2).unwrap();
            let m = el.mean_anomaly_rad() + 60.0 * (MU_EARTH_M3_S2 / el.a_m.powi(3)).sqrt();
            el.with_mean_anomaly(m).to_state(MU_EARTH_M3_S2).unwrap()
        };
        let ahead = g.relative(&r_ahead, &v_ahead);
        assert!(ahead.dr_m.y > 400e3, "δy = {}", ahead.dr_m.y);
        assert!(ahead.dr_m.z.abs() < 1e-6 * ahead.dr_m.y);
        // 100 m straight up, moving with the frame: pure δx, zero relative velocity
        let up = g.r_g_gcrf_m / g.r_g_gcrf_m.norm() * 100.0;
        let rel = g.relative(
            &(g.r_g_gcrf_m + up),
            &(g.v_g_gcrf_m_s + g.omega_gcrf_rad_s.cross(&up)),
        );
        assert!((rel.dr_m - Vector3::new(100.0, 0.0, 0.0)).norm() < 1e-9);
        assert!(rel.dv_m_s.norm() < 1e-12);
        // the frame rate is the orbital rate of the guidance
        assert!(n > 1e-3 && n < 1.3e-3);
        // in-plane packing
        let x = rel.in_plane();
        assert_eq!(
            RelativeState::from_in_plane(&x, rel.dr_m.z, rel.dv_m_s.z),
            rel
        );
    }
}

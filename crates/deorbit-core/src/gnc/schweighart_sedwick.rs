//! In-plane Schweighart–Sedwick relative motion with differential drag as the input (Omar &
//! Bevilacqua 2019, eq 14; docs/models.md, relative motion):
//!
//! ```text
//! d/dt [δx δy δẋ δẏ]ᵀ = A [δx δy δẋ δẏ]ᵀ + B (C_b,sc − C_b,guid)
//! A = [0 0 1 0; 0 0 0 1; b 0 0 d; 0 0 −d 0],   B = [0 0 0 −ρ v²]ᵀ
//! d = 2 n c,  b = (5c² − 2) n²,  c = sqrt(1 + 3 J2 R²/(8 a²) (1 + 3 cos 2i)),  n = sqrt(μ/a³)
//! ```
//!
//! evaluated on the guidance state (a, i, ρ, v = |v∞|). The J2 forcing terms of the full model are
//! left out: the guidance and the spacecraft feel the same J2. The free motion has the eigenvalues
//! 0, 0 (along-track drift) and ±i n sqrt(2 − c²) (the characteristic polynomial is
//! s²(s² − b + d²)); for J2 → 0, c → 1 and A is the Clohessy–Wiltshire matrix.
//!
//! The model is integrated by the matrix exponential ([`SsModel::discretise`]), not by published
//! closed-form forced solutions (some carry a secular along-track error under a tangential force).

use crate::constants::{J2, MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::error::{check_positive, invalid, Result};
use crate::linalg::expm;
use crate::Vector3;
use nalgebra::{DMatrix, Matrix4, Vector4};

/// Where the model is linearised: the guidance state's semi-major axis, inclination, density
/// and speed relative to the atmosphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuidancePoint {
    pub a_m: f64,
    pub i_rad: f64,
    pub density_kg_m3: f64,
    pub v_inf_m_s: f64,
}

impl GuidancePoint {
    /// From a GCRF guidance state: a by vis-viva (point mass), i from the angular momentum about
    /// the GCRF z-axis; density and |v∞| as evaluated on the guidance by the caller.
    pub fn from_state(
        r_gcrf_m: &Vector3,
        v_gcrf_m_s: &Vector3,
        density_kg_m3: f64,
        v_inf_m_s: f64,
    ) -> Result<GuidancePoint> {
        let r = r_gcrf_m.norm();
        let energy = 0.5 * v_gcrf_m_s.norm_squared() - MU_EARTH_M3_S2 / r;
        if !energy.is_finite() || energy >= 0.0 {
            return Err(invalid("guidance state", "must be a bound orbit"));
        }
        let h = r_gcrf_m.cross(v_gcrf_m_s);
        let i = (h.z / h.norm()).clamp(-1.0, 1.0).acos();
        Ok(GuidancePoint {
            a_m: -MU_EARTH_M3_S2 / (2.0 * energy),
            i_rad: i,
            density_kg_m3,
            v_inf_m_s,
        })
    }
}

/// The Schweighart–Sedwick J2 factor c(a, i) for a given J2 (0 gives 1).
pub fn ss_c_with_j2(a_m: f64, i_rad: f64, j2: f64) -> f64 {
    let s = 3.0 * j2 * R_EARTH_EQ_M * R_EARTH_EQ_M / (8.0 * a_m * a_m);
    (1.0 + s * (1.0 + 3.0 * (2.0 * i_rad).cos())).sqrt()
}

/// The linear model at one guidance point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SsModel {
    /// Mean motion n (rad/s).
    pub n_rad_s: f64,
    /// J2 factor c.
    pub c: f64,
    /// ρ v² (kg/m/s²): the along-track acceleration per unit ΔC_b is −ρv².
    pub rho_v2: f64,
}

impl SsModel {
    /// The model with the Earth's J2.
    pub fn new(p: &GuidancePoint) -> Result<SsModel> {
        SsModel::with_j2(p, J2)
    }

    /// The model with a chosen J2 (0: Clohessy–Wiltshire with the drag input).
    pub fn with_j2(p: &GuidancePoint, j2: f64) -> Result<SsModel> {
        check_positive("guidance.a_m", p.a_m)?;
        if !(p.i_rad.is_finite() && p.density_kg_m3.is_finite() && p.density_kg_m3 >= 0.0) {
            return Err(invalid(
                "guidance point",
                "inclination and density must be finite, density >= 0",
            ));
        }
        check_positive("guidance.v_inf_m_s", p.v_inf_m_s)?;
        Ok(SsModel {
            n_rad_s: (MU_EARTH_M3_S2 / p.a_m.powi(3)).sqrt(),
            c: ss_c_with_j2(p.a_m, p.i_rad, j2),
            rho_v2: p.density_kg_m3 * p.v_inf_m_s * p.v_inf_m_s,
        })
    }

    /// d = 2nc.
    pub fn d(&self) -> f64 {
        2.0 * self.n_rad_s * self.c
    }

    /// b = (5c² − 2) n².
    pub fn b(&self) -> f64 {
        (5.0 * self.c * self.c - 2.0) * self.n_rad_s * self.n_rad_s
    }

    /// A of eq 14 (SI: s⁻¹, s⁻²).
    pub fn a_matrix(&self) -> Matrix4<f64> {
        let (b, d) = (self.b(), self.d());
        Matrix4::new(
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, //
            b, 0.0, 0.0, d, //
            0.0, 0.0, -d, 0.0,
        )
    }

    /// B of eq 14 (input ΔC_b in m²/kg).
    pub fn b_vector(&self) -> Vector4<f64> {
        Vector4::new(0.0, 0.0, 0.0, -self.rho_v2)
    }

    /// Frequency of the free oscillation, n sqrt(2 − c²) (rad/s).
    pub fn oscillation_rad_s(&self) -> f64 {
        self.n_rad_s * (2.0 - self.c * self.c).sqrt()
    }

    /// Zero-order-hold discretisation over dt: (Φ, Γ) with x(t+dt) = Φ x(t) + Γ ΔC_b for a held
    /// ΔC_b, from one matrix exponential of [[A, B], [0, 0]] dt.
    pub fn discretise(&self, dt_s: f64) -> Result<(Matrix4<f64>, Vector4<f64>)> {
        let a = self.a_matrix();
        let bv = self.b_vector();
        let m = DMatrix::from_fn(5, 5, |i, j| {
            if i < 4 && j < 4 {
                a[(i, j)] * dt_s
            } else if i < 4 && j == 4 {
                bv[i] * dt_s
            } else {
                0.0
            }
        });
        let e = expm(&m)?;
        let phi = Matrix4::from_fn(|i, j| e[(i, j)]);
        let gamma = Vector4::from_fn(|i, _| e[(i, 4)]);
        Ok((phi, gamma))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::atmosphere::AtmosphereModel;
    use crate::environment::gravity::GravityModel;
    use crate::frames::KeplerElements;
    use crate::gnc::relative::GuidanceFrame;
    use crate::linalg::eigenvalues;
    use crate::sim::propagate::{propagate, PropagationConfig};
    use crate::time::Epoch;

    fn point(alt_km: f64) -> GuidancePoint {
        GuidancePoint {
            a_m: R_EARTH_EQ_M + alt_km * 1e3,
            i_rad: 51.6f64.to_radians(),
            density_kg_m3: 2e-11,
            v_inf_m_s: 7.3e3,
        }
    }

    #[test]
    fn without_j2_it_is_clohessy_wiltshire() {
        let m = SsModel::with_j2(&point(300.0), 0.0).unwrap();
        assert_eq!(m.c, 1.0);
        let n = m.n_rad_s;
        let cw = Matrix4::new(
            0.0,
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            1.0, //
            3.0 * n * n,
            0.0,
            0.0,
            2.0 * n, //
            0.0,
            0.0,
            -2.0 * n,
            0.0,
        );
        assert!((m.a_matrix() - cw).abs().max() < 1e-18);
        // with J2, c − 1 ≈ (3/4) J2 R²/a² at i = 0 (7.4e-4 at 300 km), and c → 1 as J2 → 0
        let mut equatorial = point(300.0);
        equatorial.i_rad = 0.0;
        let full = SsModel::new(&equatorial).unwrap();
        let first_order = 0.75 * J2 * (R_EARTH_EQ_M / equatorial.a_m).powi(2);
        assert!((full.c - 1.0 - first_order).abs() < 1e-6, "c = {}", full.c);
        let tiny = SsModel::with_j2(&point(300.0), 1e-9).unwrap();
        assert!((tiny.c - 1.0).abs() < 1e-9);
        // cos 2i = −1/3 (i ≈ 54.7°) makes the J2 term vanish
        let magic = ss_c_with_j2(7e6, 0.5 * (-1.0f64 / 3.0).acos(), J2);
        assert!((magic - 1.0).abs() < 1e-15);
        assert_eq!(
            m.b_vector(),
            Vector4::new(0.0, 0.0, 0.0, -2e-11 * 7.3e3 * 7.3e3)
        );
    }

    #[test]
    fn free_motion_eigenvalues_are_zero_zero_and_the_oscillation() {
        for inc_deg in [0.0, 51.6, 97.0] {
            let mut p = point(250.0);
            p.i_rad = f64::to_radians(inc_deg);
            let m = SsModel::new(&p).unwrap();
            let w = m.oscillation_rad_s();
            let mut ev = eigenvalues(&m.a_matrix()).unwrap().to_vec();
            ev.sort_by(|a, b| a.im.partial_cmp(&b.im).unwrap());
            let n = m.n_rad_s;
            // the double zero is defective: its computed pair is split by ≈ 5e-7 n (√ε-sized)
            assert!(ev[1].norm() < 2e-6 * n && ev[2].norm() < 2e-6 * n, "{ev:?}");
            assert!((ev[0].im + w).abs() < 1e-12 * n && ev[0].re.abs() < 1e-12 * n);
            assert!((ev[3].im - w).abs() < 1e-12 * n && ev[3].re.abs() < 1e-12 * n);
        }
    }

    #[test]
    fn discretisation_matches_the_closed_form_cw_drift() {
        // CW, pure along-track velocity offset: x(t) = (4/n) ẏ0 ... use the ZOH identity instead:
        // Φ(2dt) = Φ(dt)², Γ(2dt) = Φ(dt) Γ(dt) + Γ(dt).
        let m = SsModel::new(&point(200.0)).unwrap();
        let (p1, g1) = m.discretise(60.0).unwrap();
        let (p2, g2) = m.discretise(120.0).unwrap();
        assert!((p2 - p1 * p1).abs().max() < 1e-12);
        assert!((g2 - (p1 * g1 + g1)).abs().max() < 1e-12 * g2.abs().max());
        // a positive ΔC_b first slows the spacecraft (δẏ < 0)
        assert!(g1[3] < 0.0);
    }

    /// Two nearby orbits propagated with J2 (no drag) for 10 minutes: the linear model, started from
    /// the true relative state, predicts the true relative state at the end.
    #[test]
    fn linear_model_predicts_two_propagated_orbits() {
        let epoch = Epoch::from_iso("2018-03-01T00:00:00Z").unwrap();
        let (r_g, v_g) = KeplerElements {
            a_m: R_EARTH_EQ_M + 300e3,
            e: 0.0005,
            i_rad: 51.6f64.to_radians(),
            raan_rad: 0.7,
            argp_rad: 0.3,
            ta_rad: 1.0,
        }
        .to_state(MU_EARTH_M3_S2)
        .unwrap();
        let f0 = GuidanceFrame::new(&r_g, &v_g).unwrap();
        // 200 m up, 1 km ahead, drifting: a generic in-plane offset
        let x0 = Vector4::new(200.0, 1000.0, 0.1, -0.4);
        let (r_s, v_s) = f0.absolute(&crate::gnc::relative::RelativeState::from_in_plane(
            &x0, 0.0, 0.0,
        ));
        let span = 600.0;
        let run = |r: Vector3, v: Vector3| {
            let mut cfg = PropagationConfig::new(epoch, r, v, span);
            cfg.gravity = GravityModel::J2;
            cfg.atmosphere = AtmosphereModel::None;
            cfg.rtol = 1e-12;
            cfg.atol_m = 1e-6;
            let s = propagate(&cfg).unwrap().final_state;
            (
                Vector3::new(s[0], s[1], s[2]),
                Vector3::new(s[3], s[4], s[5]),
            )
        };
        let (rg1, vg1) = run(r_g, v_g);
        let (rs1, vs1) = run(r_s, v_s);
        let truth = GuidanceFrame::new(&rg1, &vg1)
            .unwrap()
            .relative(&rs1, &vs1)
            .in_plane();
        let p = GuidancePoint::from_state(&r_g, &v_g, 0.0, 7.7e3).unwrap();
        let (phi, _) = SsModel::new(&p).unwrap().discretise(span).unwrap();
        let pred = phi * x0;
        let motion = (truth - x0).fixed_rows::<2>(0).norm();
        let err_pos = (pred - truth).fixed_rows::<2>(0).norm();
        let err_vel = (pred - truth).fixed_rows::<2>(2).norm();
        let (ecw, _) = SsModel::with_j2(&p, 0.0).unwrap().discretise(span).unwrap();
        let err_cw = (ecw * x0 - truth).fixed_rows::<2>(0).norm();
        eprintln!("SS vs propagation: motion {motion:.1} m, error {err_pos:.3} m, {err_vel:.2e} m/s (CW {err_cw:.3} m)");
        // relative motion over the span ≈ 270 m; the model predicts it to < 1.2 m and < 5 mm/s
        // (observed 0.79 m: the instantaneous J2 gradient, which the model averages over an orbit;
        // Clohessy–Wiltshire does as well over 10 min because c − 1 ≈ 6e-5 at 51.6°)
        assert!(motion > 100.0, "motion {motion}");
        assert!(
            err_pos < 1.2,
            "position error {err_pos} m of {motion} m; {pred} vs {truth}"
        );
        assert!(err_vel < 5e-3, "velocity error {err_vel} m/s");
        // and does better than not modelling the motion at all by two orders of magnitude
        assert!(err_pos < 1e-2 * motion);
    }
}

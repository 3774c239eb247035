//! LQR tracking of the drag guidance (Omar & Bevilacqua 2019, eq 15; docs/models.md, tracking):
//!
//! ```text
//! C_b,sc = sat[C_b,min, C_b,max](C_b,guid − K x),    K = lqr(A, B, Q, R)
//! ```
//!
//! with (A, B) the Schweighart–Sedwick model of eq 14 at the guidance's current point and
//! x = [δx δy δẋ δẏ]. B = −ρv² grows by four orders of magnitude between 300 km and 120 km, so the
//! Riccati equation is solved on a non-dimensional system: length L = 1 km, time T = 1/n, the input
//! an along-track acceleration u = −ρv² ΔC_b in units of L/T². With S = diag(L, L, L/T, L/T),
//! x = S x̃ and ΔC_b = −(L/(T² ρv²)) ũ:
//!
//! ```text
//! Ã = T S⁻¹ A S  (entries 0, 1, 5c² − 2, ±2c),   B̃ = [0 0 0 1]ᵀ,
//! Q̃ = S Q S,   R̃ = R (L/(T² ρv²))²,      K = −(L/(T² ρv²)) K̃ S⁻¹
//! ```
//!
//! (the cost ∫ xᵀQx + R ΔC_b² dt is the same up to the factor T, which does not change the gain;
//! Q̃ and R̃ are further divided by tr Q̃). The gain is recomputed when asked (the tracker reports
//! when its gain is older than `recompute_interval_s`).

use crate::error::{check_positive, invalid, Result};
use crate::gnc::schweighart_sedwick::SsModel;
use crate::linalg::care;
use nalgebra::{DMatrix, Matrix4, RowVector4, Vector4};

/// Length unit of the non-dimensional solve (m).
pub const LQR_LENGTH_UNIT_M: f64 = 1e3;

/// Weights and limits of the tracking.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingSettings {
    /// Diagonal of Q: δx, δy (m⁻²), δẋ, δẏ ((m/s)⁻²).
    pub q_diag: [f64; 4],
    /// R ((m²/kg)⁻²).
    pub r: f64,
    pub cb_min_m2_kg: f64,
    pub cb_max_m2_kg: f64,
    /// The gain counts as stale after this long (s).
    pub recompute_interval_s: f64,
}

impl Default for TrackingSettings {
    /// Q = diag(0, 1, 0, 0), R = 1e8, the D3 range of C_b, 10 min.
    fn default() -> Self {
        TrackingSettings {
            q_diag: [0.0, 1.0, 0.0, 0.0],
            r: 1e8,
            cb_min_m2_kg: 0.0042,
            cb_max_m2_kg: 0.215,
            recompute_interval_s: 600.0,
        }
    }
}

impl TrackingSettings {
    pub fn validate(&self) -> Result<()> {
        if !self.q_diag.iter().all(|q| q.is_finite() && *q >= 0.0)
            || self.q_diag.iter().sum::<f64>() <= 0.0
        {
            return Err(invalid(
                "tracking.q_diag",
                "entries must be finite and >= 0, not all zero",
            ));
        }
        check_positive("tracking.r", self.r)?;
        check_positive("tracking.cb_min_m2_kg", self.cb_min_m2_kg)?;
        if !(self.cb_max_m2_kg.is_finite() && self.cb_max_m2_kg > self.cb_min_m2_kg) {
            return Err(invalid(
                "tracking.cb_max_m2_kg",
                "must be finite and above cb_min_m2_kg",
            ));
        }
        check_positive("tracking.recompute_interval_s", self.recompute_interval_s)?;
        Ok(())
    }
}

/// An LQR gain in SI: ΔC_b = −K x (K in m²/kg per m and per m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingGain {
    pub k: RowVector4<f64>,
    /// A − BK (SI).
    pub closed_loop: Matrix4<f64>,
    /// Relative residual of the non-dimensional Riccati solution.
    pub residual_rel: f64,
}

fn to_dmatrix(m: &Matrix4<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(4, 4, m.as_slice())
}

/// The LQR gain of eq 15 from the non-dimensional solve (module docs).
pub fn lqr_gain(model: &SsModel, q_diag: &[f64; 4], r: f64) -> Result<TrackingGain> {
    check_positive("tracking.r", r)?;
    check_positive("guidance ρv²", model.rho_v2)?;
    let l = LQR_LENGTH_UNIT_M;
    let t = 1.0 / model.n_rad_s;
    let s = [l, l, l / t, l / t];
    let a = model.a_matrix();
    let a_nd = Matrix4::from_fn(|i, j| t * a[(i, j)] * s[j] / s[i]);
    let u_scale = l / (t * t * model.rho_v2); // ΔC_b per unit ũ
    let q_nd: Vec<f64> = (0..4).map(|i| q_diag[i] * s[i] * s[i]).collect();
    let norm = q_nd.iter().sum::<f64>();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(invalid("tracking.q_diag", "must have a positive entry"));
    }
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        4,
        q_nd.iter().map(|v| v / norm),
    ));
    let rr = DMatrix::from_element(1, 1, r * u_scale * u_scale / norm);
    let b = DMatrix::from_column_slice(4, 1, &[0.0, 0.0, 0.0, 1.0]);
    let sol = care(&to_dmatrix(&a_nd), &b, &q, &rr)?;
    let k = RowVector4::from_fn(|_, j| -u_scale * sol.k[(0, j)] / s[j]);
    let closed_loop = a - model.b_vector() * k;
    Ok(TrackingGain {
        k,
        closed_loop,
        residual_rel: sol.residual_rel,
    })
}

/// The raw-SI LQR solve of the same problem (A, B of eq 14 as they stand): a reference, poorly
/// conditioned at low altitude.
pub fn lqr_gain_si(model: &SsModel, q_diag: &[f64; 4], r: f64) -> Result<RowVector4<f64>> {
    let a = to_dmatrix(&model.a_matrix());
    let b = DMatrix::from_column_slice(4, 1, model.b_vector().as_slice());
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(q_diag));
    let sol = care(&a, &b, &q, &DMatrix::from_element(1, 1, r))?;
    Ok(RowVector4::from_fn(|_, j| sol.k[(0, j)]))
}

/// C_b,guid − K x clipped to [cb_min, cb_max]; whether it was clipped.
pub fn commanded_cb(
    cb_guid_m2_kg: f64,
    k: &RowVector4<f64>,
    x: &Vector4<f64>,
    cb_min_m2_kg: f64,
    cb_max_m2_kg: f64,
) -> (f64, bool) {
    let raw = cb_guid_m2_kg - (k * x)[0];
    let cb = raw.clamp(cb_min_m2_kg, cb_max_m2_kg);
    (cb, cb != raw)
}

/// The tracking controller: its settings and the current gain with the time it was computed.
#[derive(Clone, Debug)]
pub struct LqrTracker {
    pub settings: TrackingSettings,
    gain: Option<(f64, TrackingGain)>,
}

impl LqrTracker {
    pub fn new(settings: TrackingSettings) -> Result<LqrTracker> {
        settings.validate()?;
        Ok(LqrTracker {
            settings,
            gain: None,
        })
    }

    /// Whether the gain is missing or older than the recompute interval at time `t_s`.
    pub fn needs_update(&self, t_s: f64) -> bool {
        match &self.gain {
            None => true,
            Some((t0, _)) => t_s - t0 >= self.settings.recompute_interval_s || t_s < *t0,
        }
    }

    /// Recomputes K on the model of the guidance's current point.
    pub fn update_gain(&mut self, t_s: f64, model: &SsModel) -> Result<&TrackingGain> {
        let g = lqr_gain(model, &self.settings.q_diag, self.settings.r)?;
        self.gain = Some((t_s, g));
        Ok(&self.gain.as_ref().expect("just set").1)
    }

    pub fn gain(&self) -> Option<&TrackingGain> {
        self.gain.as_ref().map(|(_, g)| g)
    }

    /// The saturated C_b command for the estimated relative state; errors before the first gain.
    pub fn command(&self, cb_guid_m2_kg: f64, x: &Vector4<f64>) -> Result<(f64, bool)> {
        let g = self
            .gain()
            .ok_or_else(|| invalid("tracking", "no gain computed yet"))?;
        Ok(commanded_cb(
            cb_guid_m2_kg,
            &g.k,
            x,
            self.settings.cb_min_m2_kg,
            self.settings.cb_max_m2_kg,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::{DAY_S, R_EARTH_EQ_M};
    use crate::gnc::schweighart_sedwick::GuidancePoint;
    use crate::linalg::eigenvalues;

    /// Guidance points from 300 km to 120 km with roughly US76-like densities.
    const DESCENT: [(f64, f64); 5] = [
        (300.0, 2e-11),
        (250.0, 6e-11),
        (200.0, 2.5e-10),
        (150.0, 2e-9),
        (120.0, 2e-8),
    ];

    fn model(alt_km: f64, rho: f64) -> SsModel {
        SsModel::new(&GuidancePoint {
            a_m: R_EARTH_EQ_M + alt_km * 1e3,
            i_rad: 51.6f64.to_radians(),
            density_kg_m3: rho,
            v_inf_m_s: 7.4e3,
        })
        .unwrap()
    }

    #[test]
    fn closed_loop_is_hurwitz_down_to_120_km() {
        let s = TrackingSettings::default();
        for r in [1e6, 1e8, 1e12] {
            for (alt, rho) in DESCENT {
                let m = model(alt, rho);
                let g = lqr_gain(&m, &s.q_diag, r).unwrap();
                let ev = eigenvalues(&g.closed_loop).unwrap();
                let worst = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
                assert!(worst < 0.0, "{alt} km, R {r:e}: {ev:?}");
                assert!(
                    g.residual_rel < 1e-10,
                    "{alt} km: residual {}",
                    g.residual_rel
                );
                // ahead of the guidance (δy > 0) the command lowers C_b: less drag keeps the
                // spacecraft higher and slower, so the guidance catches up (more drag would lower
                // the orbit and speed it up further)
                assert!(g.k[1] > 0.0, "{alt} km: K = {}", g.k);
            }
        }
    }

    #[test]
    fn non_dimensional_gain_equals_the_raw_si_gain_where_that_is_solvable() {
        let s = TrackingSettings::default();
        let mut compared = 0;
        for (alt, rho) in DESCENT {
            let m = model(alt, rho);
            let nd = lqr_gain(&m, &s.q_diag, s.r).unwrap().k;
            if let Ok(si) = lqr_gain_si(&m, &s.q_diag, s.r) {
                let rel = (nd - si).abs().max() / si.abs().max();
                eprintln!("{alt} km: raw-SI gain agrees to {rel:.1e}");
                assert!(rel < 1e-6, "{alt} km: {nd} vs {si}");
                compared += 1;
            }
        }
        assert!(compared >= 1, "no altitude where the raw-SI solve succeeds");
    }

    #[test]
    fn saturation_and_recompute_schedule() {
        let mut t = LqrTracker::new(TrackingSettings::default()).unwrap();
        assert!(t.needs_update(0.0));
        assert!(t.command(0.1, &Vector4::zeros()).is_err());
        t.update_gain(0.0, &model(200.0, 2.5e-10)).unwrap();
        assert!(!t.needs_update(599.0) && t.needs_update(600.0));
        // on the guidance: the guidance's C_b, unclipped
        assert_eq!(t.command(0.1, &Vector4::zeros()).unwrap(), (0.1, false));
        // 100 km ahead / behind: saturated at the bottom / top
        let ahead = t.command(0.1, &Vector4::new(0.0, 1e5, 0.0, 0.0)).unwrap();
        let behind = t.command(0.1, &Vector4::new(0.0, -1e5, 0.0, 0.0)).unwrap();
        assert_eq!(ahead, (0.0042, true));
        assert_eq!(behind, (0.215, true));
        // a small error is not clipped and moves the command linearly
        let k = t.gain().unwrap().k;
        let x = Vector4::new(0.0, 1.0, 0.0, 0.0);
        let (cb, sat) = t.command(0.1, &x).unwrap();
        assert!(!sat && (cb - (0.1 - k[1])).abs() < 1e-15);
        let bad = TrackingSettings {
            cb_max_m2_kg: 0.001,
            ..TrackingSettings::default()
        };
        assert!(LqrTracker::new(bad).is_err());
    }

    /// Linear closed loop on the SS model, 60 s zero-order hold, saturated command, from a 1 km
    /// along-track error (and a 30 km one that saturates): the error decays to under 1 m in 2 days.
    #[test]
    fn linear_closed_loop_from_one_km_along_track_converges() {
        let s = TrackingSettings::default();
        for (alt, rho, dy0) in [(250.0, 6e-11, 1e3), (150.0, 2e-9, 1e3), (250.0, 6e-11, 3e4)] {
            let m = model(alt, rho);
            let g = lqr_gain(&m, &s.q_diag, s.r).unwrap();
            let dt = 60.0;
            let (phi, gamma) = m.discretise(dt).unwrap();
            let cb_guid = 0.11;
            let mut x = Vector4::new(0.0, dy0, 0.0, 0.0);
            let mut settle_s = None;
            let mut saturated = 0;
            let steps = (2.0 * DAY_S / dt) as usize;
            let mut peak = 0.0f64;
            for i in 0..steps {
                let (cb, sat) = commanded_cb(cb_guid, &g.k, &x, s.cb_min_m2_kg, s.cb_max_m2_kg);
                assert!((s.cb_min_m2_kg..=s.cb_max_m2_kg).contains(&cb));
                saturated += sat as usize;
                x = phi * x + gamma * (cb - cb_guid);
                peak = peak.max(x[1].abs());
                if x[1].abs() >= 10.0 {
                    settle_s = None;
                } else if settle_s.is_none() {
                    settle_s = Some((i + 1) as f64 * dt);
                }
            }
            assert!(x[1].abs() < 1.0 && x[0].abs() < 1.0, "{alt} km: final {x}");
            assert!(peak < 1.5 * dy0, "{alt} km: peak along-track error {peak}");
            eprintln!(
                "{alt} km from {dy0} m: saturated {saturated}/{steps} steps, peak {peak:.0} m, \
                 within 10 m after {:.1} h, final δy {:.2e} m",
                settle_s.unwrap_or(f64::NAN) / 3600.0,
                x[1]
            );
            if dy0 > 1e4 {
                assert!(saturated > 0, "the large error should saturate the command");
            }
        }
    }
}

//! Navigation filter of the drag tracking: an extended Kalman filter on the in-plane relative state
//! x = [δx δy δẋ δẏ] (Omar & Bevilacqua 2019, eqs 16–19; docs/models.md, navigation), optionally
//! augmented with a fractional density error ε (5th state, random walk).
//!
//! Predict (eqs 16–18): Φ = exp(F Δt) with F = A − BK (the paper's closed-loop transition) or F = A
//! with the applied ΔC_b as a known input (consistent with a saturated command); the state is
//! predicted by the caller's numerical propagation x⁻ = f(x⁺) when given, else by the linear model;
//! P⁻ = Φ P⁺ Φᵀ + Q_kf. Update (eq 19) with G = [I₄ 0], S = G P⁻ Gᵀ + W, K = P⁻ Gᵀ S⁻¹,
//! x⁺ = x⁻ + K (z − G x⁻), P⁺ = Λ (I − KG) P⁻ in the Joseph form (symmetric by construction),
//! Λ ≥ 1 the "anti-smugness" factor.
//!
//! Process noise: a white along-track/radial acceleration held over each step (σ_a =
//! `accel_noise_fraction` · ρv² C_b,sc), discretised per axis as σ_a² [[Δt⁴/4, Δt³/2], [Δt³/2, Δt²]]
//! on (δx, δẋ) and (δy, δẏ); the density error adds q_ε Δt.
//!
//! Density error: the truth's along-track drag differs from the guidance's by
//! −ρv² [(1 + ε) C_b,sc − C_b,guid] = −ρv² ΔC_b − ρv² C_b,sc ε, so ε enters through the column
//! [0 0 0 −ρv² C_b,sc]ᵀ evaluated at the applied C_b (the linearisation of the bilinear term).

use crate::error::{check_positive, invalid, Result};
use crate::gnc::schweighart_sedwick::SsModel;
use crate::linalg::expm;
use nalgebra::{DMatrix, DVector, RowVector4, Vector4};

/// The fractional density-error state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DensityErrorSettings {
    /// Initial standard deviation of ε.
    pub sigma0: f64,
    /// Random-walk intensity (1/√s): var(ε) grows by q² Δt per step.
    pub random_walk_per_sqrt_s: f64,
}

/// Noise models and tuning of the filter.
#[derive(Clone, Debug, PartialEq)]
pub struct EkfSettings {
    /// Measurement noise W = diag(σp², σp², σv², σv²) of the GPS-derived relative state.
    pub sigma_pos_m: f64,
    pub sigma_vel_m_s: f64,
    /// σ_a as a fraction of the drag acceleration ρv² C_b,sc.
    pub accel_noise_fraction: f64,
    /// Anti-smugness factor Λ (≥ 1).
    pub lambda: f64,
    pub density_error: Option<DensityErrorSettings>,
}

impl Default for EkfSettings {
    /// 10 m / 0.1 m/s GPS, σ_a = ρv²C_b, Λ = 1.01, no density state.
    fn default() -> Self {
        EkfSettings {
            sigma_pos_m: 10.0,
            sigma_vel_m_s: 0.1,
            accel_noise_fraction: 1.0,
            lambda: 1.01,
            density_error: None,
        }
    }
}

impl EkfSettings {
    pub fn validate(&self) -> Result<()> {
        check_positive("ekf.sigma_pos_m", self.sigma_pos_m)?;
        check_positive("ekf.sigma_vel_m_s", self.sigma_vel_m_s)?;
        if !(self.accel_noise_fraction.is_finite() && self.accel_noise_fraction >= 0.0) {
            return Err(invalid(
                "ekf.accel_noise_fraction",
                "must be finite and >= 0",
            ));
        }
        if !(self.lambda.is_finite() && self.lambda >= 1.0) {
            return Err(invalid("ekf.lambda", "must be finite and >= 1"));
        }
        if let Some(d) = &self.density_error {
            check_positive("ekf.density_error.sigma0", d.sigma0)?;
            if !(d.random_walk_per_sqrt_s.is_finite() && d.random_walk_per_sqrt_s >= 0.0) {
                return Err(invalid(
                    "ekf.density_error.random_walk_per_sqrt_s",
                    "must be finite and >= 0",
                ));
            }
        }
        Ok(())
    }

    /// W (4×4).
    pub fn measurement_noise(&self) -> DMatrix<f64> {
        let (p, v) = (self.sigma_pos_m.powi(2), self.sigma_vel_m_s.powi(2));
        DMatrix::from_diagonal(&DVector::from_column_slice(&[p, p, v, v]))
    }
}

/// Which transition the covariance (and the linear state prediction) uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transition {
    /// Φ = exp((A − BK)Δt), eq 16 (the command is the unsaturated feedback).
    ClosedLoop(RowVector4<f64>),
    /// Φ = exp(AΔt) and the applied ΔC_b = C_b,sc − C_b,guid as a known input.
    KnownInput,
}

/// Discrete model of one step: x⁻ = Φ x + γ (γ: the known input's effect), Q_kf.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteStep {
    pub phi: DMatrix<f64>,
    pub gamma: DVector<f64>,
    pub q: DMatrix<f64>,
}

/// The discrete model over `dt_s` for a filter of dimension 4 or 5 (module docs).
pub fn discrete_step(
    settings: &EkfSettings,
    model: &SsModel,
    transition: &Transition,
    cb_guid_m2_kg: f64,
    cb_sc_m2_kg: f64,
    dt_s: f64,
) -> Result<DiscreteStep> {
    check_positive("ekf.dt_s", dt_s)?;
    let n = if settings.density_error.is_some() {
        5
    } else {
        4
    };
    let a = model.a_matrix();
    let b = model.b_vector();
    let (f4, input) = match transition {
        Transition::ClosedLoop(k) => (a - b * k, Vector4::zeros()),
        Transition::KnownInput => (a, b * (cb_sc_m2_kg - cb_guid_m2_kg)),
    };
    // [[F, g], [0, 0]] Δt, one extra column for the known input
    let mut m = DMatrix::<f64>::zeros(n + 1, n + 1);
    for i in 0..4 {
        for j in 0..4 {
            m[(i, j)] = f4[(i, j)] * dt_s;
        }
        m[(i, n)] = input[i] * dt_s;
    }
    if n == 5 {
        m[(3, 4)] = -model.rho_v2 * cb_sc_m2_kg * dt_s;
    }
    let e = expm(&m)?;
    let phi = e.view((0, 0), (n, n)).into_owned();
    let gamma = e.view((0, n), (n, 1)).column(0).into_owned();
    let sigma_a = settings.accel_noise_fraction * model.rho_v2 * cb_sc_m2_kg;
    let s2 = sigma_a * sigma_a;
    let mut q = DMatrix::<f64>::zeros(n, n);
    for (p, v) in [(0, 2), (1, 3)] {
        q[(p, p)] = s2 * dt_s.powi(4) / 4.0;
        q[(p, v)] = s2 * dt_s.powi(3) / 2.0;
        q[(v, p)] = q[(p, v)];
        q[(v, v)] = s2 * dt_s * dt_s;
    }
    if let Some(d) = &settings.density_error {
        q[(4, 4)] = d.random_walk_per_sqrt_s.powi(2) * dt_s;
    }
    Ok(DiscreteStep { phi, gamma, q })
}

/// The filter: estimate and covariance.
#[derive(Clone, Debug)]
pub struct Ekf {
    pub settings: EkfSettings,
    x: DVector<f64>,
    p: DMatrix<f64>,
}

/// Symmetrised copy.
fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

impl Ekf {
    /// Starts at x0 (ε = 0) with P0 = blockdiag(W, σ_ε0²) unless `p0` is given.
    pub fn new(settings: EkfSettings, x0: &Vector4<f64>, p0: Option<DMatrix<f64>>) -> Result<Ekf> {
        settings.validate()?;
        let n = if settings.density_error.is_some() {
            5
        } else {
            4
        };
        let p = match p0 {
            Some(p) => {
                if p.shape() != (n, n) || p.iter().any(|v| !v.is_finite()) {
                    return Err(invalid(
                        "ekf.p0",
                        format!("must be a finite {n}×{n} matrix"),
                    ));
                }
                if sym(&p).cholesky().is_none() {
                    return Err(invalid("ekf.p0", "must be positive definite"));
                }
                sym(&p)
            }
            None => {
                let mut p = DMatrix::<f64>::zeros(n, n);
                p.view_mut((0, 0), (4, 4))
                    .copy_from(&settings.measurement_noise());
                if let Some(d) = &settings.density_error {
                    p[(4, 4)] = d.sigma0 * d.sigma0;
                }
                p
            }
        };
        let mut x = DVector::<f64>::zeros(n);
        x.rows_mut(0, 4).copy_from(x0);
        Ok(Ekf { settings, x, p })
    }

    /// The full estimate (4 or 5 states).
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// [δx δy δẋ δẏ].
    pub fn in_plane(&self) -> Vector4<f64> {
        Vector4::new(self.x[0], self.x[1], self.x[2], self.x[3])
    }

    /// The estimated fractional density error, if the filter has that state.
    /// Sets the density-error estimate (no effect without that state).
    pub fn set_density_error(&mut self, eps: f64) {
        if self.x.len() == 5 {
            self.x[4] = eps;
        }
    }

    pub fn density_error(&self) -> Option<f64> {
        (self.x.len() == 5).then(|| self.x[4])
    }

    /// Predict over `dt_s` (eqs 16–18). `propagated` is the caller's numerical prediction of the
    /// in-plane state (eq 18); None uses the linear model. ε is carried unchanged.
    #[allow(clippy::too_many_arguments)]
    pub fn predict(
        &mut self,
        model: &SsModel,
        transition: &Transition,
        cb_guid_m2_kg: f64,
        cb_sc_m2_kg: f64,
        dt_s: f64,
        propagated: Option<&Vector4<f64>>,
    ) -> Result<()> {
        let step = discrete_step(
            &self.settings,
            model,
            transition,
            cb_guid_m2_kg,
            cb_sc_m2_kg,
            dt_s,
        )?;
        let mut x = &step.phi * &self.x + &step.gamma;
        if let Some(xp) = propagated {
            x.rows_mut(0, 4).copy_from(xp);
        }
        let p = sym(&(&step.phi * &self.p * step.phi.transpose() + &step.q));
        if x.iter().chain(p.iter()).any(|v| !v.is_finite()) {
            return Err(invalid("ekf", "prediction is not finite"));
        }
        self.x = x;
        self.p = p;
        Ok(())
    }

    /// Update with a measured relative state z (eq 19); returns the normalised innovation squared
    /// νᵀS⁻¹ν.
    pub fn update(&mut self, z: &Vector4<f64>) -> Result<f64> {
        let n = self.x.len();
        let w = self.settings.measurement_noise();
        let pg = self.p.columns(0, 4).into_owned(); // P Gᵀ
        let s = sym(&(self.p.view((0, 0), (4, 4)) + &w));
        let chol = s
            .clone()
            .cholesky()
            .ok_or_else(|| invalid("ekf", "innovation covariance is not positive definite"))?;
        let nu = DVector::from_iterator(4, (0..4).map(|i| z[i] - self.x[i]));
        let k = chol.solve(&pg.transpose()).transpose(); // n×4
        let nis = nu.dot(&chol.solve(&nu));
        self.x += &k * &nu;
        let mut ikg = DMatrix::<f64>::identity(n, n);
        for j in 0..4 {
            for i in 0..n {
                ikg[(i, j)] -= k[(i, j)];
            }
        }
        let joseph = &ikg * &self.p * ikg.transpose() + &k * &w * k.transpose();
        self.p = sym(&joseph) * self.settings.lambda;
        Ok(nis)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::R_EARTH_EQ_M;
    use crate::gnc::schweighart_sedwick::GuidancePoint;
    use crate::spacecraft::rng::Rng;

    const DT_S: f64 = 60.0;
    const CB_GUID: f64 = 0.11;

    fn model(alt_km: f64, rho: f64) -> SsModel {
        SsModel::new(&GuidancePoint {
            a_m: R_EARTH_EQ_M + alt_km * 1e3,
            i_rad: 51.6f64.to_radians(),
            density_kg_m3: rho,
            v_inf_m_s: 7.4e3,
        })
        .unwrap()
    }

    /// Wilson–Hilferty approximation of the χ² quantile with k degrees of freedom at standard
    /// normal quantile z (relative error < 1e-3 for k ≥ 100).
    fn chi2_quantile(k: f64, z: f64) -> f64 {
        let h = 2.0 / (9.0 * k);
        k * (1.0 - h + z * h.sqrt()).powi(3)
    }

    /// The applied C_b of the test runs: a known, varying command.
    fn cb_sc(step: usize) -> f64 {
        CB_GUID + 0.05 * (step as f64 * 0.01).sin()
    }

    /// Truth sample: the filter's own discrete model with its process noise drawn explicitly.
    fn truth_step(
        rng: &mut Rng,
        st: &DiscreteStep,
        x: &DVector<f64>,
        sigma_a: f64,
    ) -> DVector<f64> {
        let mut next = &st.phi * x + &st.gamma;
        for (p, v) in [(0, 2), (1, 3)] {
            let a = rng.normal(0.0, sigma_a);
            next[p] += 0.5 * DT_S * DT_S * a;
            next[v] += DT_S * a;
        }
        next
    }

    fn measure(rng: &mut Rng, s: &EkfSettings, x: &DVector<f64>) -> Vector4<f64> {
        Vector4::new(
            rng.normal(x[0], s.sigma_pos_m),
            rng.normal(x[1], s.sigma_pos_m),
            rng.normal(x[2], s.sigma_vel_m_s),
            rng.normal(x[3], s.sigma_vel_m_s),
        )
    }

    /// Per-step NEES averaged over `runs` seeded runs; also checks P symmetric positive definite.
    fn mean_nees(settings: &EkfSettings, runs: usize, steps: usize) -> Vec<f64> {
        let m = model(300.0, 2e-11);
        let mut sum = vec![0.0; steps];
        for run in 0..runs {
            let mut rng = Rng::derive(2019, run as u64);
            let mut ekf = Ekf::new(settings.clone(), &Vector4::zeros(), None).unwrap();
            // truth starts at a draw from P0 around the filter's initial estimate
            let mut x = DVector::from_iterator(
                4,
                [
                    settings.sigma_pos_m,
                    settings.sigma_pos_m,
                    settings.sigma_vel_m_s,
                    settings.sigma_vel_m_s,
                ]
                .iter()
                .map(|s| rng.normal(0.0, *s)),
            );
            for (k, acc) in sum.iter_mut().enumerate() {
                let cb = cb_sc(k);
                let st = discrete_step(settings, &m, &Transition::KnownInput, CB_GUID, cb, DT_S)
                    .unwrap();
                let sigma_a = settings.accel_noise_fraction * m.rho_v2 * cb;
                x = truth_step(&mut rng, &st, &x, sigma_a);
                ekf.predict(&m, &Transition::KnownInput, CB_GUID, cb, DT_S, None)
                    .unwrap();
                ekf.update(&measure(&mut rng, settings, &x)).unwrap();
                let p = ekf.covariance();
                assert!((p - p.transpose()).norm() <= 1e-14 * p.norm());
                let chol = p.clone().cholesky().expect("P positive definite");
                let e = &x - ekf.state();
                *acc += e.dot(&chol.solve(&e)) / runs as f64;
            }
        }
        sum
    }

    /// NEES consistency with Λ = 1 (the filter's model is the truth's): 100 runs of 240 steps
    /// (4 h at 60 s, 300 km). Per step, 100·NEES̄ ~ χ²(400): the two-sided 95 % interval of NEES̄ is
    /// [3.47, 4.57]; at least 90 % of the steps must lie in it (95 % expected) and the mean over all
    /// steps too. Λ = 1.01 makes the filter conservative (smaller NEES on the same seeds).
    #[test]
    fn nees_lies_within_its_chi_square_bounds() {
        let runs = 100;
        let steps = 240;
        let dof = 4.0 * runs as f64;
        let lo = chi2_quantile(dof, -1.959_964) / runs as f64;
        let hi = chi2_quantile(dof, 1.959_964) / runs as f64;
        assert!(
            (lo - 3.47).abs() < 0.01 && (hi - 4.57).abs() < 0.01,
            "{lo} {hi}"
        );
        let consistent = EkfSettings {
            lambda: 1.0,
            ..EkfSettings::default()
        };
        let nees = mean_nees(&consistent, runs, steps);
        let inside = nees.iter().filter(|v| (lo..=hi).contains(*v)).count() as f64 / steps as f64;
        let mean = nees.iter().sum::<f64>() / steps as f64;
        eprintln!(
            "NEES mean {mean:.3}, bounds [{lo:.3}, {hi:.3}], inside {:.1} %",
            100.0 * inside
        );
        assert!(inside >= 0.9, "only {inside} of the steps inside");
        assert!((lo..=hi).contains(&mean), "mean NEES {mean}");
        // the same 20 seeds with Λ = 1 and Λ = 1.01
        let avg = |s: &EkfSettings| mean_nees(s, 20, steps).iter().sum::<f64>() / steps as f64;
        let (plain, smug) = (avg(&consistent), avg(&EkfSettings::default()));
        eprintln!("20 runs: NEES mean {plain:.3} with Λ = 1, {smug:.3} with Λ = 1.01");
        assert!(smug < 0.98 * plain, "Λ = 1.01 NEES {smug} vs {plain}");
    }

    #[test]
    fn density_error_state_converges_to_a_constant_bias() {
        let m = model(250.0, 6e-11);
        let bias = 0.3;
        let settings = EkfSettings {
            accel_noise_fraction: 0.05,
            density_error: Some(DensityErrorSettings {
                sigma0: 0.5,
                random_walk_per_sqrt_s: 1e-5,
            }),
            ..EkfSettings::default()
        };
        let steps = (6.0 * 3600.0 / DT_S) as usize;
        for run in 0..5u64 {
            let mut rng = Rng::derive(16, run);
            let mut ekf = Ekf::new(settings.clone(), &Vector4::zeros(), None).unwrap();
            let mut x = DVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, bias]);
            let truth_settings = EkfSettings {
                density_error: Some(DensityErrorSettings {
                    sigma0: 1.0,
                    random_walk_per_sqrt_s: 0.0,
                }),
                ..settings.clone()
            };
            for k in 0..steps {
                let cb = cb_sc(k);
                let st = discrete_step(
                    &truth_settings,
                    &m,
                    &Transition::KnownInput,
                    CB_GUID,
                    cb,
                    DT_S,
                )
                .unwrap();
                let sigma_a = settings.accel_noise_fraction * m.rho_v2 * cb;
                x = truth_step(&mut rng, &st, &x, sigma_a);
                ekf.predict(&m, &Transition::KnownInput, CB_GUID, cb, DT_S, None)
                    .unwrap();
                ekf.update(&measure(&mut rng, &settings, &x)).unwrap();
            }
            let eps = ekf.density_error().unwrap();
            let sd = ekf.covariance()[(4, 4)].sqrt();
            eprintln!("run {run}: ε̂ = {eps:.4} ± {sd:.4} (truth {bias})");
            assert!((eps - bias).abs() < 0.02, "run {run}: ε̂ = {eps}");
            assert!((eps - bias).abs() < 4.0 * sd && sd < 0.02);
        }
    }

    #[test]
    fn prediction_uses_the_ss_model_or_the_propagated_state() {
        let m = model(200.0, 2.5e-10);
        let s = EkfSettings::default();
        let x0 = Vector4::new(50.0, -300.0, 0.2, 0.05);
        let mut ekf = Ekf::new(s.clone(), &x0, None).unwrap();
        ekf.predict(&m, &Transition::KnownInput, CB_GUID, 0.15, DT_S, None)
            .unwrap();
        let (phi, gamma) = m.discretise(DT_S).unwrap();
        let expect = phi * x0 + gamma * (0.15 - CB_GUID);
        assert!((ekf.in_plane() - expect).norm() < 1e-9 * expect.norm());
        // the covariance grew by ΦWΦᵀ + Q_kf: larger than W in position
        assert!(ekf.covariance()[(1, 1)] > s.sigma_pos_m.powi(2));
        // a numerically propagated state (eq 18) replaces the linear prediction
        let f = Vector4::new(1.0, 2.0, 3.0, 4.0);
        ekf.predict(&m, &Transition::KnownInput, CB_GUID, 0.15, DT_S, Some(&f))
            .unwrap();
        assert_eq!(ekf.in_plane(), f);
        // with the density state, ε is carried and the drag column couples it to δẏ
        let d = EkfSettings {
            density_error: Some(DensityErrorSettings {
                sigma0: 0.2,
                random_walk_per_sqrt_s: 1e-6,
            }),
            ..s
        };
        let st = discrete_step(&d, &m, &Transition::KnownInput, CB_GUID, 0.15, DT_S).unwrap();
        assert_eq!(st.phi[(4, 4)], 1.0);
        assert!(st.phi[(3, 4)] < 0.0 && (st.q[(4, 4)] - 1e-12 * DT_S).abs() < 1e-24);
    }

    #[test]
    fn closed_loop_transition_and_bad_input() {
        let m = model(200.0, 2.5e-10);
        let k = crate::gnc::tracking::lqr_gain(&m, &[0.0, 1.0, 0.0, 0.0], 1e8)
            .unwrap()
            .k;
        let s = EkfSettings::default();
        let cl = discrete_step(&s, &m, &Transition::ClosedLoop(k), CB_GUID, CB_GUID, DT_S).unwrap();
        let (phi_ol, _) = m.discretise(DT_S).unwrap();
        // closed loop differs from open loop only through the feedback; no input term
        assert!(cl.gamma.norm() == 0.0);
        let acl = m.a_matrix() - m.b_vector() * k;
        let expect = crate::linalg::expm4(&(acl * DT_S));
        assert!(
            (cl.phi.clone() - DMatrix::from_column_slice(4, 4, expect.as_slice())).norm() < 1e-12
        );
        assert!((DMatrix::from_column_slice(4, 4, phi_ol.as_slice()) - &cl.phi).norm() > 0.0);
        // a measurement pulls the estimate towards it; NIS finite
        let mut ekf = Ekf::new(s.clone(), &Vector4::zeros(), None).unwrap();
        let nis = ekf.update(&Vector4::new(10.0, 0.0, 0.0, 0.0)).unwrap();
        assert!((nis - 0.5).abs() < 1e-12, "{nis}");
        assert!((ekf.in_plane()[0] - 5.0).abs() < 1e-12);
        assert!(Ekf::new(
            EkfSettings {
                lambda: 0.9,
                ..s.clone()
            },
            &Vector4::zeros(),
            None
        )
        .is_err());
        assert!(Ekf::new(s, &Vector4::zeros(), Some(DMatrix::zeros(4, 4))).is_err());
    }
}

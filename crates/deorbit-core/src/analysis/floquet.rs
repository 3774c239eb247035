//! Floquet stability of P1's linearised field-tracking loop (P1 §III.B eqs 8–21; see
//! docs/models.md#p1-floquet-analysis).
//!
//! The reduced closed loop ẋ = A_CL(t) x, x = [e_y e_z ω_y ω_z]ᵀ, has
//! A_CL(t) = A_r(ωx) + b_x(t)·M with M = B̃_r K_r (B_r = b_x B̃_r), b_x(t) the T-periodic field
//! magnitude along the orbit. The monodromy matrix Φ(T, 0) is integrated with a fourth-order
//! Magnus scheme (two Gauss–Legendre nodes per step, one 4×4 exponential), which is exact for the
//! constant part A_r however fast ωx spins; its error comes only from the slow variation of b_x.
//! The step count is doubled until the Richardson estimate ‖Φ_N − Φ_2N‖/15 meets `rtol`.
//!
//! Resolution of small multipliers: Φ(T) of this damped loop is ill-conditioned (at ωx = 10°/s
//! as printed the moduli are ≈0.76 and ≈1e-34), so eig(Φ) resolves only multipliers within ~1e-6
//! of the largest; the others are rounding noise. The inverse Φ(T)⁻¹ is accumulated alongside
//! (product of the inverse step propagators) and resolves the smallest multipliers. Combining both
//! gives all four whenever the moduli form at most two clusters (always so for P1's parameters);
//! `multipliers_resolved` says whether this worked. Liouville's formula gives the exact sum of the
//! real exponents, (1/T)∫tr A_CL dt, reported for cross-checking.

use crate::analysis::floquet_signal::PeriodicSignal;
use crate::error::{check_positive, invalid, DeorbitError, Result};
use crate::integrate::OdeSystem;
use crate::linalg::{eigenvalues, real_logm};
use nalgebra::{Complex, Matrix4, SVector, Vector4};

/// Which rows 1–2 of A_r (eq 11) to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AcVariant {
    /// Eq (11) exactly as printed in P1: ė_y = −ωx e_z − ω_y, ė_z = ωx e_y − ω_z.
    AsPrinted,
    /// First-principles signs (docs/models.md#p1-sign-variants): ė_y = +ωx e_z − ω_y,
    /// ė_z = −ωx e_y − ω_z.
    FirstPrinciples,
}

/// Parameters of the Floquet analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct FloquetConfig {
    pub j_xx_kg_m2: f64,
    pub j_yy_kg_m2: f64,
    pub j_zz_kg_m2: f64,
    /// Proportional gain k1 (eq 7), A·m² per unit error.
    pub k1: f64,
    /// Rate gain k2 (eq 7), A·m² s/rad.
    pub k2: f64,
    pub variant: AcVariant,
    /// Period T of b_x(t) (the orbital period), s.
    pub period_s: f64,
    /// Initial number of Magnus steps per period (doubled until `rtol` is met).
    pub steps_per_period: usize,
    /// Relative (norm-wise) accuracy goal for the monodromy matrix.
    pub rtol: f64,
}

/// Largest number of steps per period the step doubling may reach.
pub const MAX_STEPS_PER_PERIOD: usize = 1 << 22;

impl FloquetConfig {
    /// P1's values: J = diag(0.01, 0.0506, 0.0506) kg m², k1 = 0.5, k2 = 25, eq 11 as printed,
    /// 1024 initial steps, rtol 1e-10.
    pub fn p1(period_s: f64) -> FloquetConfig {
        FloquetConfig {
            j_xx_kg_m2: 0.01,
            j_yy_kg_m2: 0.0506,
            j_zz_kg_m2: 0.0506,
            k1: 0.5,
            k2: 25.0,
            variant: AcVariant::AsPrinted,
            period_s,
            steps_per_period: 1024,
            rtol: 1e-10,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        check_positive("j_xx_kg_m2", self.j_xx_kg_m2)?;
        check_positive("j_yy_kg_m2", self.j_yy_kg_m2)?;
        check_positive("j_zz_kg_m2", self.j_zz_kg_m2)?;
        check_positive("period_s", self.period_s)?;
        for (name, v) in [("k1", self.k1), ("k2", self.k2)] {
            if !v.is_finite() {
                return Err(invalid(name, format!("must be finite, got {v}")));
            }
        }
        if !(4..=MAX_STEPS_PER_PERIOD).contains(&self.steps_per_period) {
            return Err(invalid(
                "steps_per_period",
                format!(
                    "must be between 4 and {MAX_STEPS_PER_PERIOD}, got {}",
                    self.steps_per_period
                ),
            ));
        }
        if !(self.rtol.is_finite() && (1e-14..=1e-2).contains(&self.rtol)) {
            return Err(invalid(
                "rtol",
                format!("must be between 1e-14 and 1e-2, got {}", self.rtol),
            ));
        }
        Ok(())
    }

    fn check_signal(&self, bx: &PeriodicSignal) -> Result<()> {
        let tp = bx.period_s();
        if (tp - self.period_s).abs() > 1e-9 * self.period_s {
            return Err(invalid(
                "bx",
                format!(
                    "signal period {tp} s differs from period_s {} s",
                    self.period_s
                ),
            ));
        }
        Ok(())
    }
}

/// A_CL(t) = a0 + b_x(t) m, split into its constant and field-proportional parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedLoop {
    /// A_r of eq (11) for the chosen ωx and variant, 1/s.
    pub a0: Matrix4<f64>,
    /// B_r K_r per tesla of b_x (eqs 12–13), 1/(s T).
    pub m: Matrix4<f64>,
}

impl ClosedLoop {
    /// Builds the split for a validated configuration and spin rate ωx (rad/s).
    pub fn new(cfg: &FloquetConfig, wx_rad_s: f64) -> Result<ClosedLoop> {
        cfg.validate()?;
        if !wx_rad_s.is_finite() {
            return Err(invalid(
                "wx_rad_s",
                format!("must be finite, got {wx_rad_s}"),
            ));
        }
        let (jx, jy, jz) = (cfg.j_xx_kg_m2, cfg.j_yy_kg_m2, cfg.j_zz_kg_m2);
        let sigma2 = (jz - jx) / jy;
        let sigma3 = (jx - jy) / jz;
        let w = match cfg.variant {
            AcVariant::AsPrinted => wx_rad_s,
            AcVariant::FirstPrinciples => -wx_rad_s,
        };
        #[rustfmt::skip]
        let a0 = Matrix4::new(
            0.0, -w, -1.0, 0.0,
            w, 0.0, 0.0, -1.0,
            0.0, 0.0, 0.0, sigma2 * wx_rad_s,
            0.0, 0.0, sigma3 * wx_rad_s, 0.0,
        );
        let (k1, k2) = (cfg.k1, cfg.k2);
        // ω̇_y = (b/J_yy) m_z, ω̇_z = −(b/J_zz) m_y; m_y = −k1 e_z + k2 ω_z, m_z = k1 e_y − k2 ω_y.
        #[rustfmt::skip]
        let m = Matrix4::new(
            0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0,
            k1 / jy, 0.0, -k2 / jy, 0.0,
            0.0, k1 / jz, 0.0, -k2 / jz,
        );
        Ok(ClosedLoop { a0, m })
    }

    /// A_CL for a field magnitude `bx_T` (tesla).
    #[inline]
    pub fn matrix(&self, bx_T: f64) -> Matrix4<f64> {
        self.a0 + self.m * bx_T
    }
}

/// The closed loop with its periodic input, as an ODE: 4-dimensional (x' = A x) and
/// 16-dimensional (Φ' = A Φ, Φ stored column-major) for the fixed-step integrators of
/// `crate::integrate`.
pub struct ClosedLoopOde<'a> {
    pub cl: ClosedLoop,
    pub bx: &'a PeriodicSignal,
}

impl OdeSystem<4> for ClosedLoopOde<'_> {
    fn derivative(&mut self, t: f64, y: &SVector<f64, 4>) -> SVector<f64, 4> {
        self.cl.matrix(self.bx.eval(t)) * y
    }
}

impl OdeSystem<16> for ClosedLoopOde<'_> {
    fn derivative(&mut self, t: f64, y: &SVector<f64, 16>) -> SVector<f64, 16> {
        let a = self.cl.matrix(self.bx.eval(t));
        let phi = Matrix4::from_column_slice(y.as_slice());
        SVector::<f64, 16>::from_column_slice((a * phi).as_slice())
    }
}

/// Monodromy matrix Φ(T, 0), its inverse, and how it was obtained.
#[derive(Clone, Debug, PartialEq)]
pub struct Monodromy {
    pub phi: Matrix4<f64>,
    pub phi_inv: Matrix4<f64>,
    /// Magnus steps per period of the returned (finer) pass.
    pub steps: usize,
    /// Richardson estimate of the norm-wise relative error of `phi` and `phi_inv` (larger one).
    pub rel_error_estimate: f64,
}

/// ‖·‖₁.
fn norm1(a: &Matrix4<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Largest h‖A_CL‖₁ of the first Magnus pass.
const MAX_STEP_NORM: f64 = 2.0;

/// One fourth-order Magnus pass over [0, T] with n steps: (Φ, Φ⁻¹).
fn magnus_pass(
    cl: &ClosedLoop,
    bx: &PeriodicSignal,
    n: usize,
) -> Result<(Matrix4<f64>, Matrix4<f64>)> {
    let period = bx.period_s();
    let h = period / n as f64;
    let d = 3f64.sqrt() / 6.0;
    let (c1, c2) = (0.5 - d, 0.5 + d);
    let comm = 3f64.sqrt() / 12.0 * h * h;
    let mut phi = Matrix4::<f64>::identity();
    let mut phi_inv = Matrix4::<f64>::identity();
    for k in 0..n {
        let t0 = period * k as f64 / n as f64;
        let a1 = cl.matrix(bx.eval(t0 + c1 * h));
        let a2 = cl.matrix(bx.eval(t0 + c2 * h));
        let omega = (a1 + a2) * (0.5 * h) + (a2 * a1 - a1 * a2) * comm;
        let p = omega.exp();
        // cond(P) ≤ exp(2 h‖A‖) ≈ e⁴ at most, so the explicit inverse loses nothing.
        let p_inv = p.try_inverse().ok_or_else(|| {
            DeorbitError::Integration("monodromy: singular step propagator".into())
        })?;
        phi = p * phi;
        phi_inv *= p_inv;
    }
    if phi.iter().chain(phi_inv.iter()).any(|v| !v.is_finite()) {
        return Err(DeorbitError::Integration(
            "monodromy: non-finite state transition matrix".into(),
        ));
    }
    Ok((phi, phi_inv))
}

/// Φ(T, 0) and Φ(T, 0)⁻¹ to the configured accuracy (step doubling with a Richardson check).
pub fn monodromy_with_inverse(
    cfg: &FloquetConfig,
    bx: &PeriodicSignal,
    wx_rad_s: f64,
) -> Result<Monodromy> {
    let cl = ClosedLoop::new(cfg, wx_rad_s)?;
    cfg.check_signal(bx)?;
    // The Magnus series converges for h‖A‖ < π in any norm; measure A in the balanced
    // coordinates (e, ω/s) with s² = k1 b/J, where the slow closed loop has a small norm, and start
    // with h‖A‖₁ ≤ MAX_STEP_NORM. The Richardson check below decides the final step count.
    let b_max = bx.sample_range().1.abs().max(bx.sample_range().0.abs());
    let j_min = cfg.j_yy_kg_m2.min(cfg.j_zz_kg_m2);
    let s = (cfg.k1.abs() * b_max / j_min).sqrt().clamp(1e-6, 1.0);
    let d = Matrix4::from_diagonal(&Vector4::new(1.0, 1.0, s, s));
    let d_inv = Matrix4::from_diagonal(&Vector4::new(1.0, 1.0, 1.0 / s, 1.0 / s));
    let a_norm = norm1(&(d_inv * cl.a0 * d)) + norm1(&(d_inv * cl.m * d)) * b_max;
    let needed = (cfg.period_s * a_norm / MAX_STEP_NORM).ceil();
    if needed > MAX_STEPS_PER_PERIOD as f64 {
        return Err(invalid(
            "wx_rad_s",
            format!("|ωx| {wx_rad_s} rad/s too large for the step limit"),
        ));
    }
    let mut n = cfg.steps_per_period.max(needed as usize).max(4);
    let mut coarse = magnus_pass(&cl, bx, n)?;
    loop {
        let n2 = 2 * n;
        if n2 > MAX_STEPS_PER_PERIOD {
            return Err(DeorbitError::Integration(format!(
                "monodromy: rtol {} not reached with {MAX_STEPS_PER_PERIOD} steps",
                cfg.rtol
            )));
        }
        let fine = magnus_pass(&cl, bx, n2)?;
        let e_phi = norm1(&(fine.0 - coarse.0)) / norm1(&fine.0) / 15.0;
        let e_inv = norm1(&(fine.1 - coarse.1)) / norm1(&fine.1) / 15.0;
        let err = e_phi.max(e_inv);
        if err <= cfg.rtol {
            return Ok(Monodromy {
                phi: fine.0,
                phi_inv: fine.1,
                steps: n2,
                rel_error_estimate: err,
            });
        }
        coarse = fine;
        n = n2;
    }
}

/// The monodromy matrix Φ(T, 0) of ẋ = A_CL(t) x.
pub fn monodromy(cfg: &FloquetConfig, bx: &PeriodicSignal, wx_rad_s: f64) -> Result<Matrix4<f64>> {
    Ok(monodromy_with_inverse(cfg, bx, wx_rad_s)?.phi)
}

/// Floquet multipliers and exponents at one spin rate.
#[derive(Clone, Debug, PartialEq)]
pub struct FloquetResult {
    pub wx_rad_s: f64,
    /// Eigenvalues of Φ(T, 0), by decreasing modulus.
    pub multipliers: [Complex<f64>; 4],
    /// λ_k = ln(μ_k)/T (principal complex log), same order, 1/s.
    pub exponents_per_s: [Complex<f64>; 4],
    /// max_k ln|μ_k| / T, 1/s (Fig 4 of P1).
    pub max_real_exponent_per_s: f64,
    /// All |μ_k| < 1.
    pub stable: bool,
    /// Exact Σ_k Re λ_k from Liouville's formula, (1/T)∫ tr A_CL dt, 1/s.
    pub sum_real_exponents_per_s: f64,
    /// Whether every multiplier was resolved above rounding (see the module docs).
    pub multipliers_resolved: bool,
    /// Magnus steps per period used.
    pub steps: usize,
}

/// Largest modulus ratio between two multiplier clusters at which `floquet_matrix` splits Φ.
const SPLIT_MAX_GAP: f64 = 1e-3;

/// Relative modulus below which an eigenvalue of a computed matrix is treated as unresolved.
const RESOLVE_RATIO: f64 = 1e-6;

fn sorted_by_modulus_desc(mut v: [Complex<f64>; 4]) -> [Complex<f64>; 4] {
    v.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    v
}

/// Combines the well-resolved large multipliers of Φ with the well-resolved small ones of Φ⁻¹.
fn combine_multipliers(
    phi: &Matrix4<f64>,
    phi_inv: &Matrix4<f64>,
) -> Result<([Complex<f64>; 4], bool)> {
    let big = sorted_by_modulus_desc(eigenvalues(phi)?);
    // Multipliers from Φ⁻¹: μ = 1/ν, sorted by increasing |μ|.
    // An unresolved ν (rounding can make it exactly 0) maps to an infinite μ, sorted last.
    let mut small = eigenvalues(phi_inv)?.map(|nu| {
        let mu = Complex::new(1.0, 0.0) / nu;
        if mu.re.is_finite() && mu.im.is_finite() {
            mu
        } else {
            Complex::new(f64::INFINITY, 0.0)
        }
    });
    small.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    let big_max = big[0].norm();
    let small_min = small[0].norm();
    let mut m = big
        .iter()
        .filter(|e| e.norm() >= RESOLVE_RATIO * big_max)
        .count();
    // Keep clusters (conjugate pairs) together.
    while m < 4 && big[m].norm() >= 0.999 * big[m - 1].norm() {
        m += 1;
    }
    let mut out = big;
    let mut resolved = true;
    for k in m..4 {
        // k-th largest overall = (3 − k)-th smallest from Φ⁻¹.
        let mu = small[3 - k];
        resolved &= mu.norm() <= small_min / RESOLVE_RATIO;
        out[k] = mu;
    }
    if out
        .iter()
        .any(|e| !(e.re.is_finite() && e.im.is_finite()) || e.norm() == 0.0)
    {
        return Err(DeorbitError::Integration(
            "floquet: non-finite or zero multiplier".into(),
        ));
    }
    Ok((sorted_by_modulus_desc(out), resolved))
}

/// Floquet analysis at one spin rate ωx (rad/s).
pub fn floquet(cfg: &FloquetConfig, bx: &PeriodicSignal, wx_rad_s: f64) -> Result<FloquetResult> {
    let mono = monodromy_with_inverse(cfg, bx, wx_rad_s)?;
    let (multipliers, resolved) = combine_multipliers(&mono.phi, &mono.phi_inv)?;
    let t = cfg.period_s;
    let exponents_per_s = multipliers.map(|mu| mu.ln() / t);
    let max_real_exponent_per_s = multipliers[0].norm().ln() / t;
    let cl = ClosedLoop::new(cfg, wx_rad_s)?;
    let sum_real_exponents_per_s = cl.a0.trace() + cl.m.trace() * bx.mean();
    Ok(FloquetResult {
        wx_rad_s,
        multipliers,
        exponents_per_s,
        max_real_exponent_per_s,
        stable: max_real_exponent_per_s < 0.0,
        sum_real_exponents_per_s,
        multipliers_resolved: resolved,
        steps: mono.steps,
    })
}

/// Floquet analysis over a grid of spin rates (rad/s).
pub fn floquet_sweep(
    cfg: &FloquetConfig,
    bx: &PeriodicSignal,
    wx_grid_rad_s: &[f64],
) -> Result<Vec<FloquetResult>> {
    floquet_sweep_with(cfg, bx, wx_grid_rad_s, &mut |_| true)
}

/// As [`floquet_sweep`]; `progress(fraction)` is called before every grid point and returning
/// `false` cancels the sweep with an error.
pub fn floquet_sweep_with(
    cfg: &FloquetConfig,
    bx: &PeriodicSignal,
    wx_grid_rad_s: &[f64],
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Vec<FloquetResult>> {
    cfg.validate()?;
    cfg.check_signal(bx)?;
    let n = wx_grid_rad_s.len().max(1) as f64;
    let mut out = Vec::with_capacity(wx_grid_rad_s.len());
    for (k, &w) in wx_grid_rad_s.iter().enumerate() {
        if !progress(k as f64 / n) {
            return Err(crate::error::DeorbitError::Integration("cancelled".into()));
        }
        out.push(floquet(cfg, bx, w)?);
    }
    progress(1.0);
    Ok(out)
}

/// The real Floquet matrix F = logm(Φ(2T, 0))/(2T), 1/s (P1 eqs 18–21;
/// docs/models.md#p1-monodromy-and-multipliers).
///
/// When the multipliers form two clusters far apart in modulus (the usual case, see the module
/// docs), Φ is split along its invariant subspaces: the dominant one from Φ, the other from Φ⁻¹
/// (each by subspace iteration and column-pivoted QR), whenever the gap is below 1e-3, Φ is block-diagonal in that basis V, and each
/// block's logarithm is taken from the matrix that resolves it:
/// F = V diag(log G₁₁², −log H₂₂²) V⁻¹ / (2T), G = V⁻¹ΦV, H = V⁻¹Φ⁻¹V. Otherwise F is the real
/// logarithm of Φ(2T) = Φ(T)² directly. exp(2T F) ≈ Φ(2T) and exp(−2T F) ≈ Φ(2T)⁻¹.
pub fn floquet_matrix(
    cfg: &FloquetConfig,
    bx: &PeriodicSignal,
    wx_rad_s: f64,
) -> Result<Matrix4<f64>> {
    let mono = monodromy_with_inverse(cfg, bx, wx_rad_s)?;
    let two_t = 2.0 * cfg.period_s;
    let (mult, resolved) = combine_multipliers(&mono.phi, &mono.phi_inv)?;
    // Split at the widest gap in modulus (multipliers are sorted by decreasing modulus).
    let (mut big, mut gap) = (4, 1.0);
    for k in 1..4 {
        let r = mult[k].norm() / mult[k - 1].norm();
        if r < gap {
            gap = r;
            big = k;
        }
    }
    if gap > SPLIT_MAX_GAP || !resolved {
        return Ok(real_logm(&(mono.phi * mono.phi))? / two_t);
    }
    // Subspace iteration: range(Φᵖ) is the dominant subspace to within gapᵖ ≤ 1e-17.
    let power = ((-17.0 / gap.log10()).ceil() as usize).clamp(1, 64);
    let dominant_basis = |a: &Matrix4<f64>| {
        let mut x = Matrix4::<f64>::identity();
        for _ in 0..power {
            x = a * x;
            x /= norm1(&x);
        }
        nalgebra::linalg::ColPivQR::new(x).q()
    };
    let q1 = dominant_basis(&mono.phi);
    let q2 = dominant_basis(&mono.phi_inv);
    let mut v = Matrix4::<f64>::zeros();
    for c in 0..big {
        v.set_column(c, &q1.column(c));
    }
    for c in big..4 {
        v.set_column(c, &q2.column(c - big));
    }
    let v_inv = v.try_inverse().ok_or_else(|| {
        DeorbitError::Integration("floquet_matrix: invariant subspaces not complementary".into())
    })?;
    let g = v_inv * mono.phi * v;
    let h = v_inv * mono.phi_inv * v;
    let l1 = block_log_of_square(&g, 0, big)?;
    let l2 = block_log_of_square(&h, big, 4 - big)?;
    let mut l = Matrix4::<f64>::zeros();
    for r in 0..big {
        for c in 0..big {
            l[(r, c)] = l1[(r, c)];
        }
    }
    for r in 0..4 - big {
        for c in 0..4 - big {
            l[(big + r, big + c)] = -l2[(r, c)];
        }
    }
    Ok(v * l * v_inv / two_t)
}

/// log(B²) of the diagonal block B = a[start.., start..] of size n (≤ 3), padded to 4×4 with an
/// identity after scaling B² to unit determinant (top-left n×n of the result is meaningful).
fn block_log_of_square(a: &Matrix4<f64>, start: usize, n: usize) -> Result<Matrix4<f64>> {
    let mut b = Matrix4::<f64>::identity();
    for r in 0..n {
        for c in 0..n {
            b[(r, c)] = a[(start + r, start + c)];
        }
    }
    let b2 = b * b;
    let det = b2.determinant();
    if !(det.is_finite() && det > 0.0) {
        return Err(DeorbitError::Integration(
            "floquet_matrix: singular block".into(),
        ));
    }
    let ln_rho = det.ln() / n as f64;
    let mut scaled = b2 * (-ln_rho).exp();
    for k in n..4 {
        scaled[(k, k)] = 1.0;
    }
    let mut l = real_logm(&scaled)?;
    for k in 0..n {
        l[(k, k)] += ln_rho;
    }
    Ok(l)
}

/// Convenience: state vector of the reduced loop.
pub type ReducedState = Vector4<f64>;

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> FloquetConfig {
        FloquetConfig::p1(6170.5)
    }

    #[test]
    fn validation_names_fields() {
        let mut c = cfg();
        c.j_yy_kg_m2 = -1.0;
        assert!(c.validate().unwrap_err().to_string().contains("j_yy_kg_m2"));
        let mut c = cfg();
        c.k2 = f64::INFINITY;
        assert!(c.validate().unwrap_err().to_string().contains("k2"));
        let mut c = cfg();
        c.period_s = 0.0;
        assert!(c.validate().is_err());
        let bx = PeriodicSignal::constant(100.0, 2e-5).unwrap();
        assert!(monodromy(&cfg(), &bx, 0.0)
            .unwrap_err()
            .to_string()
            .contains("bx"));
        let bx = PeriodicSignal::constant(6170.5, 2e-5).unwrap();
        assert!(monodromy(&cfg(), &bx, f64::NAN).is_err());
    }

    #[test]
    fn closed_loop_rows_follow_the_equations() {
        let c = cfg();
        let cl = ClosedLoop::new(&c, 0.1).unwrap();
        let a = cl.matrix(3e-5);
        // ė_y = −ωx e_z − ω_y (as printed)
        assert_eq!(
            a.row(0).iter().copied().collect::<Vec<_>>(),
            vec![0.0, -0.1, -1.0, 0.0]
        );
        assert!((a[(2, 2)] + 3e-5 * 25.0 / 0.0506).abs() < 1e-15);
        assert!((a[(3, 2)] - (0.01 - 0.0506) / 0.0506 * 0.1).abs() < 1e-15);
        let mut c2 = c.clone();
        c2.variant = AcVariant::FirstPrinciples;
        let b = ClosedLoop::new(&c2, 0.1).unwrap().matrix(3e-5);
        assert_eq!(b[(0, 1)], 0.1);
        assert_eq!(b[(1, 0)], -0.1);
        assert_eq!((a - b).iter().filter(|v| **v != 0.0).count(), 2);
    }

    #[test]
    fn rk4_cross_check_of_the_monodromy() {
        // A short period keeps the fine RK4 cheap; b varies strongly.
        let tp = 300.0;
        let mut c = cfg();
        c.period_s = tp;
        let bx = PeriodicSignal::from_fn(tp, 64, |t| {
            3e-5 * (1.0 + 0.4 * (std::f64::consts::TAU * t / tp).sin())
        })
        .unwrap();
        let w = 0.15;
        let phi = monodromy(&c, &bx, w).unwrap();
        let mut ode = ClosedLoopOde {
            cl: ClosedLoop::new(&c, w).unwrap(),
            bx: &bx,
        };
        let n = 30_000;
        let h = tp / n as f64;
        let mut y = SVector::<f64, 16>::from_column_slice(Matrix4::<f64>::identity().as_slice());
        for k in 0..n {
            y = crate::integrate::rk4_step(&mut ode, k as f64 * h, &y, h);
        }
        let phi_rk4 = Matrix4::from_column_slice(y.as_slice());
        let err = norm1(&(phi - phi_rk4)) / norm1(&phi);
        assert!(err < 1e-10, "{err}");
    }
}

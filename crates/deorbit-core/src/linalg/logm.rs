//! Real logarithm of a real 4×4 matrix (for the real Floquet matrix F = logm(Φ(2T))/(2T) of the
//! Floquet analysis, see docs/models.md (Floquet analysis)). Well-separated eigenvalues use the
//! Schur–Parlett recurrence; otherwise inverse scaling and squaring:
//!
//! 1. scale by ρ = |det A|^{1/4} (log(A) = ln ρ·I + log(A/ρ)), which removes the enormous common
//!    decay of a monodromy matrix;
//! 2. take s Denman–Beavers square roots until ‖X − I‖₁ ≤ 1/4;
//! 3. sum the Gregory series log X = 2 Σ_{j odd} Z^j / j, Z = (X − I)(X + I)⁻¹ (‖Z‖ ≲ 0.15);
//! 4. log A = 2^s log X + ln ρ·I.
//!
//! The principal real logarithm exists iff no eigenvalue lies on the closed negative real axis;
//! otherwise an error is returned. The matrix exponential is [`super::expm`].

use crate::error::{DeorbitError, Result};
use nalgebra::{Complex, Matrix4};

/// ‖·‖₁ (largest absolute column sum).
fn norm1(a: &Matrix4<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn inverse(a: &Matrix4<f64>) -> Result<Matrix4<f64>> {
    a.try_inverse()
        .ok_or_else(|| DeorbitError::Integration("logm: singular matrix".into()))
}

/// Principal square root by the product form of the Denman–Beavers iteration
/// (M₀ = Y₀ = A; M ← (I + (M + M⁻¹)/2)/2, Y ← Y (I + M⁻¹)/2; M → I, Y → A^{1/2}).
fn sqrtm(a: &Matrix4<f64>) -> Result<Matrix4<f64>> {
    let id = Matrix4::<f64>::identity();
    let mut m = *a;
    let mut y = *a;
    let mut last = f64::INFINITY;
    for _ in 0..100 {
        let m_inv = inverse(&m)?;
        y = y * (id + m_inv) * 0.5;
        m = (id + (m + m_inv) * 0.5) * 0.5;
        let dist = norm1(&(m - id));
        // Converged, or stagnating at the rounding level after quadratic convergence.
        if dist <= 1e-15 || (dist <= 1e-10 && dist >= 0.5 * last) {
            return Ok(y);
        }
        last = dist;
    }
    Err(DeorbitError::Integration(
        "logm: square-root iteration did not converge".into(),
    ))
}

/// The eigenvalues of a real 4×4 matrix (complex, unordered), or an error if the Schur iteration
/// fails.
pub fn eigenvalues(a: &Matrix4<f64>) -> Result<[Complex<f64>; 4]> {
    let schur = nalgebra::linalg::Schur::try_new(*a, f64::EPSILON, 10_000)
        .ok_or_else(|| DeorbitError::Integration("eigenvalues: Schur iteration failed".into()))?;
    let ev = schur.complex_eigenvalues();
    Ok([ev[0], ev[1], ev[2], ev[3]])
}

/// Smallest relative eigenvalue separation for which the Schur–Parlett path is used.
const PARLETT_MIN_SEPARATION: f64 = 1e-3;

/// Principal real matrix logarithm of a real 4×4 matrix.
///
/// Well-separated eigenvalues (relative gaps ≥ 1e-3): complex Schur form and the Parlett
/// recurrence, which stays accurate when the eigenvalue moduli span many decades (a monodromy
/// matrix of a damped loop). Otherwise (e.g. repeated eigenvalues): inverse scaling and squaring.
pub fn real_logm(a: &Matrix4<f64>) -> Result<Matrix4<f64>> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(DeorbitError::Integration("logm: non-finite matrix".into()));
    }
    let ev = eigenvalues(a)?;
    for e in &ev {
        if e.re <= 0.0 && e.im.abs() <= 1e-14 * e.norm() {
            return Err(DeorbitError::Integration(format!(
                "logm: eigenvalue {e} on the closed negative real axis, no real logarithm"
            )));
        }
    }
    let mut min_sep = f64::INFINITY;
    for i in 0..4 {
        for j in i + 1..4 {
            let gap = (ev[i] - ev[j]).norm() / ev[i].norm().max(ev[j].norm());
            min_sep = min_sep.min(gap);
        }
    }
    if min_sep >= PARLETT_MIN_SEPARATION {
        logm_schur_parlett(a)
    } else {
        logm_inverse_scaling_squaring(a)
    }
}

type CMatrix4 = Matrix4<Complex<f64>>;

/// Complex Schur form A = U T Uᴴ (T upper triangular) from nalgebra's real Schur form, by
/// triangularising each 2×2 diagonal block with a unitary rotation.
fn complex_schur(a: &Matrix4<f64>) -> Result<(CMatrix4, CMatrix4)> {
    let schur = nalgebra::linalg::Schur::try_new(*a, f64::EPSILON, 10_000)
        .ok_or_else(|| DeorbitError::Integration("logm: Schur iteration failed".into()))?;
    let (q, t) = schur.unpack();
    let mut u: CMatrix4 = q.map(|v| Complex::new(v, 0.0));
    let mut tc: CMatrix4 = t.map(|v| Complex::new(v, 0.0));
    let mut k = 0;
    while k < 3 {
        if t[(k + 1, k)] == 0.0 {
            k += 1;
            continue;
        }
        let (b11, b12, b21, b22) = (
            tc[(k, k)],
            tc[(k, k + 1)],
            tc[(k + 1, k)],
            tc[(k + 1, k + 1)],
        );
        let tr = b11 + b22;
        let det = b11 * b22 - b12 * b21;
        let lambda = tr / 2.0 + (tr * tr / 4.0 - det).sqrt();
        // Eigenvector of the block for λ, normalised, and its unitary complement.
        let (v1, v2) = if b12.norm() >= b21.norm() {
            (b12, lambda - b11)
        } else {
            (lambda - b22, b21)
        };
        let nv = (v1.norm_sqr() + v2.norm_sqr()).sqrt();
        let (v1, v2) = (v1 / nv, v2 / nv);
        let mut g = CMatrix4::identity();
        g[(k, k)] = v1;
        g[(k + 1, k)] = v2;
        g[(k, k + 1)] = -v2.conj();
        g[(k + 1, k + 1)] = v1.conj();
        tc = g.adjoint() * tc * g;
        tc[(k + 1, k)] = Complex::new(0.0, 0.0);
        u *= g;
        k += 2;
    }
    Ok((u, tc))
}

/// Logarithm through the complex Schur form and the Parlett recurrence (distinct eigenvalues).
fn logm_schur_parlett(a: &Matrix4<f64>) -> Result<Matrix4<f64>> {
    let (u, t) = complex_schur(a)?;
    let mut f = CMatrix4::zeros();
    for i in 0..4 {
        f[(i, i)] = t[(i, i)].ln();
    }
    for d in 1..4 {
        for i in 0..4 - d {
            let j = i + d;
            let mut num = t[(i, j)] * (f[(j, j)] - f[(i, i)]);
            for k in i + 1..j {
                num += t[(i, k)] * f[(k, j)] - f[(i, k)] * t[(k, j)];
            }
            f[(i, j)] = num / (t[(j, j)] - t[(i, i)]);
        }
    }
    let full = u * f * u.adjoint();
    let out = full.map(|z| z.re);
    let imag = full.iter().map(|z| z.im.abs()).fold(0.0, f64::max);
    if !(out.iter().all(|v| v.is_finite()) && imag <= 1e-8 * norm1(&out).max(f64::MIN_POSITIVE)) {
        return Err(DeorbitError::Integration(
            "logm: Schur–Parlett result not real".into(),
        ));
    }
    Ok(out)
}

/// Logarithm by inverse scaling and squaring (see the module docs).
fn logm_inverse_scaling_squaring(a: &Matrix4<f64>) -> Result<Matrix4<f64>> {
    let det = a.determinant();
    if !(det.is_finite() && det > 0.0) {
        return Err(DeorbitError::Integration(format!(
            "logm: determinant {det} not > 0"
        )));
    }
    let ln_rho = det.ln() / 4.0;
    let mut x = a * (-ln_rho).exp();
    let mut s = 0u32;
    while norm1(&(x - Matrix4::identity())) > 0.25 {
        if s >= 64 {
            return Err(DeorbitError::Integration(
                "logm: too many square roots".into(),
            ));
        }
        x = sqrtm(&x)?;
        s += 1;
    }
    let id = Matrix4::identity();
    let z = (x - id) * inverse(&(x + id))?;
    let z2 = z * z;
    let mut term = z;
    let mut sum = z;
    for j in (3..200).step_by(2) {
        term *= z2;
        let add = term / j as f64;
        sum += add;
        if norm1(&add) <= 1e-18 * norm1(&sum).max(f64::MIN_POSITIVE) {
            break;
        }
    }
    Ok(sum * (2.0 * 2f64.powi(s as i32)) + id * ln_rho)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::expm4 as expm;

    fn rel(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
        norm1(&(a - b)) / norm1(b)
    }

    #[test]
    fn round_trip_with_rotations_and_decay() {
        // Block-diagonal: a rotation by 2.5 rad with decay, a real pair; then a similarity.
        let f = Matrix4::new(
            -0.3, -2.5, 0.0, 0.0, //
            2.5, -0.3, 0.0, 0.0, //
            0.0, 0.0, -1.2, 0.4, //
            0.0, 0.0, 0.0, -0.7,
        );
        let v = Matrix4::new(
            1.0, 0.2, -0.3, 0.1, //
            0.0, 1.0, 0.5, -0.2, //
            0.3, 0.0, 1.0, 0.4, //
            -0.1, 0.2, 0.0, 1.0,
        );
        let g = v * f * v.try_inverse().unwrap();
        let a = expm(&g);
        let l = real_logm(&a).unwrap();
        assert!(rel(&l, &g) < 1e-12, "{}", rel(&l, &g));
        assert!(rel(&expm(&l), &a) < 1e-13);
    }

    #[test]
    fn tiny_scale_matrix() {
        // A decayed monodromy-like matrix: exp(G) with G ≈ −40 I + rotation.
        let g = Matrix4::new(
            -40.0, 3.0, 0.0, 0.0, //
            -3.0, -40.0, 0.1, 0.0, //
            0.0, 0.0, -41.0, 1.0, //
            0.0, 0.0, -1.0, -41.0,
        );
        let a = expm(&g);
        assert!(norm1(&a) < 1e-16);
        let l = real_logm(&a).unwrap();
        assert!(rel(&l, &g) < 1e-12, "{}", rel(&l, &g));
    }

    #[test]
    fn both_paths_agree_on_a_generic_matrix() {
        let g = Matrix4::new(
            -0.2, 1.1, 0.3, 0.0, //
            -1.4, -0.5, 0.2, 0.1, //
            0.05, 0.0, -2.0, 0.7, //
            0.3, -0.2, -0.9, -1.1,
        );
        let a = expm(&g);
        let l1 = logm_schur_parlett(&a).unwrap();
        let l2 = logm_inverse_scaling_squaring(&a).unwrap();
        assert!(rel(&l1, &g) < 1e-13, "{}", rel(&l1, &g));
        assert!(rel(&l2, &g) < 1e-12, "{}", rel(&l2, &g));
    }

    #[test]
    fn widely_spread_eigenvalues() {
        // Moduli e^{-80} and e^{-100} with rotations, made non-normal: the monodromy situation.
        let g = Matrix4::new(
            -80.0, 2.0, 0.0, 0.0, //
            -2.0, -80.0, 0.0, 0.0, //
            0.0, 0.0, -100.0, 1.5, //
            0.0, 0.0, -1.5, -100.0,
        );
        let v = Matrix4::new(
            1.0, 0.4, -0.3, 0.6, //
            0.1, 1.0, 0.5, -0.2, //
            0.3, -0.5, 1.0, 0.4, //
            -0.1, 0.2, 0.7, 1.0,
        );
        let g = v * g * v.try_inverse().unwrap();
        let a = expm(&g);
        let l = real_logm(&a).unwrap();
        // exp(g) itself is only norm-wise accurate (small directions carry ~eps·e^20 errors),
        // so g is recovered to ~1e-9; the round trip is the sharp check.
        assert!(rel(&l, &g) < 1e-8, "{}", rel(&l, &g));
        assert!(rel(&expm(&l), &a) < 1e-10, "{}", rel(&expm(&l), &a));
    }

    #[test]
    fn rejects_negative_real_eigenvalue() {
        let a = Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0, -2.0, 0.5, 3.0));
        assert!(real_logm(&a).is_err());
        let mut b = Matrix4::<f64>::identity();
        b[(0, 0)] = f64::NAN;
        assert!(real_logm(&b).is_err());
        let d = Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0, 2.0, 0.5, 3.0));
        let l = real_logm(&d).unwrap();
        assert!((l[(1, 1)] - 2f64.ln()).abs() < 1e-15 && l[(0, 1)].abs() < 1e-15);
    }
}

//! Real logarithm of a real 4×4 matrix (for the real Floquet matrix F = logm(Φ(2T))/(2T),
//! SPEC A.8 step 5) by inverse scaling and squaring:
//!
//! 1. scale by ρ = |det A|^{1/4} (log(A) = ln ρ·I + log(A/ρ)), which removes the enormous common
//!    decay of a monodromy matrix;
//! 2. take s Denman–Beavers square roots until ‖X − I‖₁ ≤ 1/4;
//! 3. sum the Gregory series log X = 2 Σ_{j odd} Z^j / j, Z = (X − I)(X + I)⁻¹ (‖Z‖ ≲ 0.15);
//! 4. log A = 2^s log X + ln ρ·I.
//!
//! The principal real logarithm exists iff no eigenvalue lies on the closed negative real axis;
//! otherwise an error is returned. Matrix exponential: nalgebra's Padé scaling-and-squaring.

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

/// Principal square root by the Denman–Beavers iteration.
fn sqrtm(a: &Matrix4<f64>) -> Result<Matrix4<f64>> {
    let mut y = *a;
    let mut z = Matrix4::identity();
    for _ in 0..100 {
        let y_inv = inverse(&y)?;
        let z_inv = inverse(&z)?;
        let y_next = (y + z_inv) * 0.5;
        z = (z + y_inv) * 0.5;
        let change = norm1(&(y_next - y));
        y = y_next;
        if change <= 1e-15 * norm1(&y) {
            return Ok(y);
        }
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

/// Principal real matrix logarithm of a real 4×4 matrix.
pub fn real_logm(a: &Matrix4<f64>) -> Result<Matrix4<f64>> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(DeorbitError::Integration("logm: non-finite matrix".into()));
    }
    let ev = eigenvalues(a)?;
    let scale = ev.iter().map(|e| e.norm()).fold(0.0, f64::max);
    for e in &ev {
        if e.re <= 0.0 && e.im.abs() <= 1e-12 * scale {
            return Err(DeorbitError::Integration(format!(
                "logm: eigenvalue {e} on the closed negative real axis, no real logarithm"
            )));
        }
    }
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

/// Matrix exponential (nalgebra, Padé scaling and squaring).
pub fn expm(a: &Matrix4<f64>) -> Matrix4<f64> {
    a.exp()
}

#[cfg(test)]
mod tests {
    use super::*;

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

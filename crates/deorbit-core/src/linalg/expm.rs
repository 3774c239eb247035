//! Matrix exponential of a real square matrix by scaling and squaring with a diagonal Padé
//! approximant (Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26 (2005) 1179–1193, Algorithm 2.3):
//!
//! * if ‖A‖₁ ≤ θ_m for m ∈ {3, 5, 7, 9}, exp(A) ≈ r_m(A) directly;
//! * otherwise A is scaled by 2^−s so that ‖A/2^s‖₁ ≤ θ₁₃, exp(A/2^s) ≈ r₁₃(A/2^s), and the result
//!   is squared s times.
//!
//! r_m = q_m⁻¹ p_m is the [m/m] Padé approximant, p_m(A) = V + U, q_m(A) = V − U with U the odd and
//! V the even part. θ_m is the largest ‖A‖₁ for which the backward error of r_m is below the unit
//! roundoff 2⁻⁵³ (Higham 2005, Table 2.3). No balancing is applied.

use super::norm1;
use crate::error::{invalid, DeorbitError, Result};
use nalgebra::{DMatrix, Matrix4};

/// θ_m of Higham 2005 Table 2.3 for m = 3, 5, 7, 9, 13.
const THETA_3: f64 = 1.495_585_217_958_292e-2;
const THETA_5: f64 = 2.539_398_330_063_23e-1;
const THETA_7: f64 = 9.504_178_996_162_932e-1;
const THETA_9: f64 = 2.097_847_961_257_068;
const THETA_13: f64 = 5.371_920_351_148_152;

/// Coefficients b_j of the [m/m] Padé numerator, p_m(x) = Σ b_j x^j, scaled to integers
/// (b_j ∝ (2m − j)! m! / ((2m)! j! (m − j)!)).
const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17_297_280.0,
    8_648_640.0,
    1_995_840.0,
    277_200.0,
    25_200.0,
    1512.0,
    56.0,
    1.0,
];
const B9: [f64; 10] = [
    17_643_225_600.0,
    8_821_612_800.0,
    2_075_673_600.0,
    302_702_400.0,
    30_270_240.0,
    2_162_160.0,
    110_880.0,
    3960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// U (odd part) and V (even part) of the Padé approximant of degree m ≤ 9, from the even powers.
fn uv_low(a: &DMatrix<f64>, b: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let a2 = a * a;
    let mut power = id.clone();
    let mut u_inner = &id * b[1];
    let mut v = &id * b[0];
    for k in 1..b.len() / 2 {
        power = &power * &a2;
        u_inner += &power * b[2 * k + 1];
        v += &power * b[2 * k];
    }
    (a * u_inner, v)
}

/// U and V of the degree-13 approximant with Higham's 6-multiplication evaluation.
fn uv_13(a: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let b = &B13;
    let n = a.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let a2 = a * a;
    let a4 = &a2 * &a2;
    let a6 = &a2 * &a4;
    let u_hi = &a6 * (&a6 * b[13] + &a4 * b[11] + &a2 * b[9]);
    let u = a * (u_hi + &a6 * b[7] + &a4 * b[5] + &a2 * b[3] + &id * b[1]);
    let v_hi = &a6 * (&a6 * b[12] + &a4 * b[10] + &a2 * b[8]);
    let v = v_hi + &a6 * b[6] + &a4 * b[4] + &a2 * b[2] + &id * b[0];
    (u, v)
}

/// r_m = (V − U)⁻¹ (V + U).
fn pade_solve(u: DMatrix<f64>, v: DMatrix<f64>) -> Result<DMatrix<f64>> {
    let q = &v - &u;
    let p = v + u;
    q.lu().solve(&p).ok_or_else(|| {
        DeorbitError::Integration("expm: singular Padé denominator (non-finite input?)".into())
    })
}

/// exp(A) of a real square matrix (see the module docs). Errors on a non-square or non-finite
/// matrix. The 0×0 matrix maps to itself.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    if !a.is_square() {
        return Err(invalid(
            "A",
            format!(
                "expm needs a square matrix, got {}×{}",
                a.nrows(),
                a.ncols()
            ),
        ));
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(invalid("A", "expm: matrix has a non-finite entry"));
    }
    if a.nrows() == 0 {
        return Ok(a.clone());
    }
    let norm = norm1(a);
    for (theta, b) in [
        (THETA_3, &B3[..]),
        (THETA_5, &B5[..]),
        (THETA_7, &B7[..]),
        (THETA_9, &B9[..]),
    ] {
        if norm <= theta {
            let (u, v) = uv_low(a, b);
            return pade_solve(u, v);
        }
    }
    let s = (norm / THETA_13).log2().ceil().max(0.0) as i32;
    let scaled = a * 2f64.powi(-s);
    let (u, v) = uv_13(&scaled);
    let mut r = pade_solve(u, v)?;
    for _ in 0..s {
        r = &r * &r;
    }
    Ok(r)
}

/// exp(A) of a 4×4 matrix ([`expm`] on a copy). A non-finite input gives an all-NaN result.
pub fn expm4(a: &Matrix4<f64>) -> Matrix4<f64> {
    let d = DMatrix::from_column_slice(4, 4, a.as_slice());
    match expm(&d) {
        Ok(e) => Matrix4::from_column_slice(e.as_slice()),
        Err(_) => Matrix4::from_element(f64::NAN),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// b_{j+1}/b_j = (m − j)/((2m − j)(j + 1)) for the [m/m] Padé numerator of exp.
    #[test]
    fn pade_coefficients_follow_the_closed_form() {
        for b in [&B3[..], &B5[..], &B7[..], &B9[..], &B13[..]] {
            let m = (b.len() - 1) as f64;
            for j in 0..b.len() - 1 {
                let jf = j as f64;
                let want = (m - jf) / ((2.0 * m - jf) * (jf + 1.0));
                assert!(
                    ((b[j + 1] / b[j]) - want).abs() <= 1e-15 * want,
                    "m={m} j={j}"
                );
            }
        }
    }

    #[test]
    fn every_degree_is_reached_and_accurate() {
        // Scalar exp(x) through each branch (x just under each θ), and through squaring. The
        // backward error is ≤ u·|x| by the choice of θ; evaluating q_m(y) = V − U at the scaled
        // y = x/2^s loses up to p_m(|y|)/|q_m(y)| ≈ e^|y| ulps to cancellation (x > 0), and the s
        // squarings multiply a relative error by 2^s.
        for x in [0.01, 0.2, 0.9, 2.0, 5.0, 40.0, -40.0] {
            let e = expm(&DMatrix::from_element(1, 1, x)).unwrap()[(0, 0)];
            let s = (x.abs() / THETA_13).log2().ceil().max(0.0);
            let y = x.abs() / 2f64.powf(s);
            let tol = (8.0 + x.abs() + 2f64.powf(s) * y.exp()) * f64::EPSILON * x.exp();
            assert!((e - x.exp()).abs() <= tol, "x={x}: {e}");
        }
    }

    #[test]
    fn rejects_bad_input() {
        assert!(expm(&DMatrix::zeros(2, 3)).is_err());
        let mut a = DMatrix::<f64>::identity(3, 3);
        a[(1, 2)] = f64::NAN;
        assert!(expm(&a).is_err());
        assert!(expm4(&Matrix4::from_element(f64::INFINITY))[(0, 0)].is_nan());
        assert_eq!(expm(&DMatrix::zeros(0, 0)).unwrap().nrows(), 0);
    }
}

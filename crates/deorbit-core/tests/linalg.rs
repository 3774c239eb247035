//! Matrix exponential, logarithm and continuous Riccati solver of `deorbit_core::linalg` against
//! closed forms, algebraic identities and scipy (tests/validation/PROVENANCE_linalg.md).
//! Methods: docs/models.md (linear algebra).

use deorbit_core::linalg::{care, care_residual, expm, expm4, lqr, lyap, real_logm};
use deorbit_core::DeorbitError;
use nalgebra::{Complex, DMatrix, Matrix4};
use proptest::prelude::*;

const REFERENCE: &str = include_str!("../../../tests/validation/linalg_reference.json");

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

fn dm(rows: usize, cols: usize, row_major: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, row_major)
}

fn max_re_eig(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|l: &Complex<f64>| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

// ---------------------------------------------------------------- expm

#[test]
fn expm_rotation_generator() {
    // exp(θ [0 −1; 1 0]) = [cos θ −sin θ; sin θ cos θ]; θ up to 20 rad goes through squaring.
    for theta in [1e-3, 0.5, 2.0, 7.0, 20.0] {
        let e = expm(&dm(2, 2, &[0.0, -theta, theta, 0.0])).unwrap();
        let want = dm(2, 2, &[theta.cos(), -theta.sin(), theta.sin(), theta.cos()]);
        // Backward error ≤ u‖A‖ (Higham 2005), exp is orthogonal: error ≲ θ·u plus rounding.
        let err = (&e - &want).amax();
        assert!(err <= (10.0 + theta) * f64::EPSILON, "θ={theta}: {err:e}");
    }
}

#[test]
fn expm_nilpotent_jordan_block() {
    // J = λI + N with N nilpotent (N⁴ = 0): exp(J) = e^λ (I + N + N²/2 + N³/6), exactly.
    let lambda = -0.7;
    let n4 = DMatrix::from_fn(4, 4, |i, j| if j == i + 1 { 3.0 } else { 0.0 });
    let j = DMatrix::<f64>::identity(4, 4) * lambda + &n4;
    let n2 = &n4 * &n4;
    let n3 = &n2 * &n4;
    let want = (DMatrix::<f64>::identity(4, 4) + &n4 + &n2 / 2.0 + &n3 / 6.0) * lambda.exp();
    let e = expm(&j).unwrap();
    // ‖J‖₁ ≈ 3.7: one Padé-13 evaluation; entries up to 27 e^λ, rounding ~1e-15 relative.
    assert!(rel(&e, &want) < 1e-14, "{:e}", rel(&e, &want));
    // The pure nilpotent part: exp(N) is a polynomial, exact in a few ulps.
    let e0 = expm(&n4).unwrap();
    let want0 = DMatrix::<f64>::identity(4, 4) + &n4 + &n2 / 2.0 + &n3 / 6.0;
    assert!(rel(&e0, &want0) < 1e-14, "{:e}", rel(&e0, &want0));
}

#[test]
fn expm_diagonalisable_matrix() {
    // A = V diag(d) V⁻¹ with a well-conditioned V: exp(A) = V diag(e^d) V⁻¹.
    let v = dm(
        4,
        4,
        &[
            1.0, 0.3, -0.2, 0.1, //
            0.2, 1.0, 0.4, -0.3, //
            -0.1, 0.5, 1.0, 0.2, //
            0.3, -0.2, 0.1, 1.0,
        ],
    );
    let vinv = v.clone().try_inverse().unwrap();
    let d = [-3.0, -0.5, 0.25, 1.5];
    let a = &v * DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&d)) * &vinv;
    let ed: Vec<f64> = d.iter().map(|x| x.exp()).collect();
    let want = &v * DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&ed)) * &vinv;
    let e = expm(&a).unwrap();
    // κ(V) ≈ 2: the reference itself carries ~1e-15 relative rounding.
    assert!(rel(&e, &want) < 1e-13, "{:e}", rel(&e, &want));
}

#[test]
fn expm_large_norm_squaring() {
    // ‖A‖₁ ≈ 100 (s = 5 squarings): a rotation block ω = 60 plus a decaying real pair. The
    // closed form is block-wise; the squarings amplify the backward error u‖A‖ to ≈ 2e-14.
    let (w, s1, s2) = (60.0, -2.0, -35.0);
    let a = dm(
        4,
        4,
        &[
            0.0, -w, 0.0, 0.0, //
            w, 0.0, 0.0, 0.0, //
            0.0, 0.0, s1, 0.0, //
            0.0, 0.0, 0.0, s2,
        ],
    );
    let e = expm(&a).unwrap();
    let want = dm(
        4,
        4,
        &[
            w.cos(),
            -w.sin(),
            0.0,
            0.0,
            w.sin(),
            w.cos(),
            0.0,
            0.0,
            0.0,
            0.0,
            s1.exp(),
            0.0,
            0.0,
            0.0,
            0.0,
            s2.exp(),
        ],
    );
    let err = (&e - &want).amax();
    assert!(err < 1e-12, "{err:e}");
    // Relative accuracy of the tiny decay e^−35 ≈ 6e−16 (the diagonal stays decoupled).
    assert!((e[(3, 3)] / s2.exp() - 1.0).abs() < 1e-12);
}

#[test]
fn expm_inverse_and_log_round_trip() {
    let g = Matrix4::new(
        -0.2, 1.1, 0.3, 0.0, //
        -1.4, -0.5, 0.2, 0.1, //
        0.05, 0.0, -2.0, 0.7, //
        0.3, -0.2, -0.9, -1.1,
    );
    for scale in [0.1, 1.0, 6.0] {
        let a = g * scale;
        let ea = expm4(&a);
        let ema = expm4(&(-a));
        // exp(A)·exp(−A) = I; the error grows with κ(exp(A)) ≈ e^{2‖A‖}·u.
        let err = (ea * ema - Matrix4::identity()).amax();
        assert!(err < 1e-12, "scale {scale}: {err:e}");
        // expm(logm(M)) = M for M = exp(A).
        let back = expm4(&real_logm(&ea).unwrap());
        let r = (back - ea).norm() / ea.norm();
        assert!(r < 1e-12, "scale {scale}: {r:e}");
    }
}

// ---------------------------------------------------------------- CARE

#[test]
fn care_scalar_closed_form() {
    // 2ax − (b²/r)x² + q = 0 → x = r(a + √(a² + b²q/r))/b² (the positive, stabilising root).
    for (a, b, q, r) in [
        (1.0f64, 1.0f64, 1.0f64, 1.0f64),
        (-2.0, 0.5, 3.0, 0.1),
        (0.3, 2.0, 1e-4, 10.0),
    ] {
        let x_exact: f64 = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        let (k, x) = lqr(
            &dm(1, 1, &[a]),
            &dm(1, 1, &[b]),
            &dm(1, 1, &[q]),
            &dm(1, 1, &[r]),
        )
        .unwrap();
        assert!(
            (x[(0, 0)] - x_exact).abs() <= 1e-14 * x_exact,
            "{a} {b} {q} {r}"
        );
        assert!((k[(0, 0)] - b * x_exact / r).abs() <= 1e-14 * (b * x_exact / r).abs());
    }
}

#[test]
fn care_double_integrator_closed_form() {
    // ẍ = u, Q = I, R = 1: X = [√3 1; 1 √3], K = [1 √3] (solve the three scalar equations).
    let s3 = 3f64.sqrt();
    let c = care(
        &dm(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        &dm(2, 1, &[0.0, 1.0]),
        &DMatrix::identity(2, 2),
        &DMatrix::identity(1, 1),
    )
    .unwrap();
    let want_x = dm(2, 2, &[s3, 1.0, 1.0, s3]);
    let want_k = dm(1, 2, &[1.0, s3]);
    assert!(rel(&c.x, &want_x) < 1e-14, "{:e}", rel(&c.x, &want_x));
    assert!(rel(&c.k, &want_k) < 1e-14, "{:e}", rel(&c.k, &want_k));
    assert!(c.residual_rel < 1e-15);
}

#[test]
fn lyapunov_closed_form_and_residual() {
    // a = −1/2 scalar: −x·1 + 1 = 0 → x = 1 with q = 1.
    let x = lyap(&dm(1, 1, &[-0.5]), &dm(1, 1, &[1.0])).unwrap();
    assert!((x[(0, 0)] - 1.0).abs() < 1e-15);
    let a = dm(3, 3, &[-1.0, 2.0, 0.0, 0.0, -3.0, 1.0, 0.5, 0.0, -2.0]);
    let q = dm(3, 3, &[2.0, 0.1, 0.0, 0.1, 1.0, 0.3, 0.0, 0.3, 4.0]);
    let x = lyap(&a, &q).unwrap();
    let res = a.transpose() * &x + &x * &a + &q;
    assert!(res.norm() < 1e-14 * q.norm(), "{:e}", res.norm());
    // A with eigenvalues ±1: λ₁ + λ₂ = 0, the operator is singular.
    assert!(lyap(&dm(2, 2, &[1.0, 0.0, 0.0, -1.0]), &DMatrix::identity(2, 2)).is_err());
}

/// The relative-motion LQR against scipy (tests/validation/PROVENANCE_linalg.md).
#[test]
fn care_schweighart_sedwick_against_scipy() {
    let v: serde_json::Value = serde_json::from_str(REFERENCE).unwrap();
    let mat = |c: &serde_json::Value, key: &str| -> DMatrix<f64> {
        let rows = c[key].as_array().unwrap();
        let data: Vec<f64> = rows
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect();
        dm(rows.len(), data.len() / rows.len(), &data)
    };
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 8);
    for pair in cases.chunks(2) {
        let (si, nd) = (&pair[0], &pair[1]);
        assert_eq!(
            (si["units"].as_str(), nd["units"].as_str()),
            (Some("si"), Some("nondim"))
        );
        let alt = si["altitude_m"].as_f64().unwrap();
        let n = si["mean_motion_rad_s"].as_f64().unwrap();
        let l = si["length_unit_m"].as_f64().unwrap();
        let t = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[l, l, l * n, l * n]));
        let tinv = t.clone().try_inverse().unwrap();

        // Non-dimensional units: well conditioned; scipy's own residual is ≤ 1e-9 there, and
        // X, K agree with it to that level.
        let (a, b, q, r) = (mat(nd, "A"), mat(nd, "B"), mat(nd, "Q"), mat(nd, "R"));
        let c_nd = care(&a, &b, &q, &r).unwrap();
        let ex = rel(&c_nd.x, &mat(nd, "X"));
        let ek = rel(&c_nd.k, &mat(nd, "K"));
        assert!(c_nd.residual_rel < 1e-12, "{alt}: {:e}", c_nd.residual_rel);
        assert!(ex < 1e-8 && ek < 1e-8, "{alt} m nondim: X {ex:e} K {ek:e}");
        assert!(max_re_eig(&(&a - &b * &c_nd.k)) < 0.0);
        // The along-track gain of Q = diag(0, q_y, 0, 0) is √(q_y/R) (ẏ-free cost on y alone:
        // the y-row of the CARE gives K_y² R = q_y). A structural check independent of scipy.
        let ky = (q[(1, 1)] / r[(0, 0)]).sqrt();
        assert!(
            (c_nd.k[(0, 1)].abs() - ky).abs() < 1e-10 * ky,
            "{alt}: {}",
            c_nd.k[(0, 1)]
        );

        // Raw SI units (B = −ρv² ~ 1e-3…1e-1 against A ~ 1e-6…1): our solution must be the
        // same controller, K_SI = K_nd T⁻¹ and X_SI = T⁻¹ X_nd T⁻¹ / n. scipy's SI solution
        // has relative residuals up to 1e-7 (see the JSON), so the non-dimensional one is the
        // reference here; its residual bound 1e-10 transfers as ~1e-8 through T (κ(T) ≈ 900).
        let (a, b, q, r) = (mat(si, "A"), mat(si, "B"), mat(si, "Q"), mat(si, "R"));
        let c_si = care(&a, &b, &q, &r).unwrap();
        let k_ref = &c_nd.k * &tinv;
        let x_ref = &tinv * &c_nd.x * &tinv / n;
        let ek = rel(&c_si.k, &k_ref);
        let ex = rel(&c_si.x, &x_ref);
        assert!(ek < 1e-8 && ex < 1e-8, "{alt} m SI: K {ek:e} X {ex:e}");
        assert!(
            c_si.residual_rel < 1e-10,
            "{alt} m SI: {:e}",
            c_si.residual_rel
        );
        // And scipy's SI K to its own accuracy (its residual, up to 1e-7).
        assert!(rel(&c_si.k, &mat(si, "K")) < 1e-6);
    }
}

#[test]
fn care_rejects_non_stabilisable_and_bad_input() {
    let id2 = DMatrix::<f64>::identity(2, 2);
    let r1 = DMatrix::<f64>::identity(1, 1);
    // Unstable mode (λ = +1) with no input on it: not stabilisable.
    let a = dm(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let b = dm(2, 1, &[0.0, 1.0]);
    let e = care(&a, &b, &id2, &r1).unwrap_err();
    assert!(
        matches!(e, DeorbitError::InvalidInput { ref field, .. } if field == "A, B"),
        "{e}"
    );
    assert!(e.to_string().contains("not stabilisable"), "{e}");
    // The same pair, but the uncontrollable mode stable (λ = −1): stabilisable, solvable.
    let a_ok = dm(2, 2, &[-1.0, 0.0, 0.0, 1.0]);
    let c = care(&a_ok, &b, &id2, &r1).unwrap();
    assert!(max_re_eig(&(&a_ok - &b * &c.k)) < 0.0);
    // Marginal (λ = 0) uncontrollable mode: not stabilisable either.
    let a0 = dm(2, 2, &[0.0, 0.0, 0.0, -1.0]);
    assert!(care(&a0, &b, &id2, &r1).is_err());
    // Undamped oscillator, Q = 0 (unobservable modes on the imaginary axis): no stabilising X.
    let osc = dm(2, 2, &[0.0, 1.0, -1.0, 0.0]);
    let e = care(&osc, &b, &DMatrix::zeros(2, 2), &r1).unwrap_err();
    assert!(e.to_string().contains("imaginary axis"), "{e}");
    // Dimension mismatches.
    assert!(care(&dm(2, 3, &[0.0; 6]), &b, &id2, &r1).is_err());
    assert!(care(&a_ok, &dm(3, 1, &[0.0; 3]), &id2, &r1).is_err());
    assert!(care(&a_ok, &b, &DMatrix::identity(3, 3), &r1).is_err());
    assert!(care(&a_ok, &b, &id2, &id2).is_err());
    // R not symmetric, R indefinite, Q not symmetric, NaN.
    let b2 = dm(2, 2, &[1.0, 0.0, 0.0, 1.0]);
    assert!(care(&a_ok, &b2, &id2, &dm(2, 2, &[1.0, 0.5, 0.0, 1.0])).is_err());
    let e = care(&a_ok, &b2, &id2, &dm(2, 2, &[1.0, 0.0, 0.0, -1.0])).unwrap_err();
    assert!(e.to_string().contains("positive definite"), "{e}");
    assert!(care(&a_ok, &b, &dm(2, 2, &[1.0, 0.3, 0.0, 1.0]), &r1).is_err());
    assert!(care(&dm(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]), &b, &id2, &r1).is_err());
    assert!(care(&a_ok, &b, &id2, &dm(1, 1, &[f64::INFINITY])).is_err());
    assert!(care_residual(&a_ok, &b, &id2, &r1, &DMatrix::zeros(3, 3)).is_err());
}

// ---------------------------------------------------------------- properties

fn random_system() -> impl Strategy<Value = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)>
{
    (2usize..=6, 1usize..=3).prop_flat_map(|(n, m)| {
        let m = m.min(n);
        (
            prop::collection::vec(-2.0f64..2.0, n * n),
            prop::collection::vec(-1.0f64..1.0, n * m),
            prop::collection::vec(-1.0f64..1.0, n * n),
            prop::collection::vec(-1.0f64..1.0, m * m),
        )
            .prop_map(move |(a, b, lq, lr)| {
                let a = DMatrix::from_vec(n, n, a);
                let b = DMatrix::from_vec(n, m, b);
                // Q = LLᵀ + 0.1 I and R = MMᵀ + 0.1 I: positive definite, so (Q, A) is
                // observable and a generic (A, B) is controllable.
                let lq = DMatrix::from_vec(n, n, lq);
                let lr = DMatrix::from_vec(m, m, lr);
                let q = &lq * lq.transpose() + DMatrix::identity(n, n) * 0.1;
                let r = &lr * lr.transpose() + DMatrix::identity(m, m) * 0.1;
                (a, b, q, r)
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random stabilisable systems of size 2–6: the returned X satisfies the CARE to 1e-10
    /// relative when the problem is well conditioned (the solver refines to rounding level,
    /// ~1e-15 typically; worst of 400 seeded 4×4/6×6 draws 2.4e-13), is symmetric, and A − BK is
    /// Hurwitz.
    #[test]
    fn care_residual_and_stability(sys in random_system()) {
        let (a, b, q, r) = sys;
        let c = care(&a, &b, &q, &r).unwrap();
        let rel_res = care_residual(&a, &b, &q, &r, &c.x).unwrap();
        // Every accepted solution meets the solver's own bound.
        prop_assert!(rel_res <= deorbit_core::linalg::care::MAX_RESIDUAL, "residual {rel_res:e}");
        // ‖X‖ ≫ ‖Q‖/‖A‖ marks a nearly uncontrollable unstable mode (e.g. Q = 0.1 I giving
        // ‖X‖ ≈ 3e7 for a PBH margin of 2e-2): A − GX then has entries ~1e8 with O(1) eigenvalues,
        // the Newton–Lyapunov refinement is ill-conditioned and residuals of ~1e-9 are the
        // conditioning limit. Well-conditioned draws must reach 1e-10.
        if c.x.norm() < 1e4 {
            prop_assert!(rel_res < 1e-10, "residual {rel_res:e}, ‖X‖ {:e}", c.x.norm());
        }
        prop_assert!((&c.x - c.x.transpose()).amax() <= 1e-14 * c.x.amax());
        prop_assert!(max_re_eig(&(&a - &b * &c.k)) < 0.0);
        // The stabilising solution with Q > 0 is positive definite.
        prop_assert!(c.x.clone().cholesky().is_some());
    }

    /// exp(A)·exp(−A) = I for random 2–6 square matrices with ‖A‖∞ ≤ 2n; the bound follows
    /// from κ(exp(A)) ≤ e^{2‖A‖} times the unit roundoff.
    #[test]
    fn expm_inverse_property(n in 2usize..=6, data in prop::collection::vec(-1.0f64..1.0, 36)) {
        let a = DMatrix::from_vec(n, n, data[..n * n].to_vec());
        let e = expm(&a).unwrap();
        let ei = expm(&(-&a)).unwrap();
        let err = (&e * &ei - DMatrix::<f64>::identity(n, n)).amax();
        let norm = a.norm();
        prop_assert!(err <= 100.0 * f64::EPSILON * (2.0 * norm).exp(), "{err:e}");
    }
}

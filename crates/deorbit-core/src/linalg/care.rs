//! Continuous algebraic Riccati equation
//!
//! ```text
//! A'X + XA − X B R⁻¹ B' X + Q = 0,        X = X',  A − B R⁻¹ B' X Hurwitz (stabilising),
//! ```
//!
//! the LQR gain K = R⁻¹ B' X of the drag re-entry guidance tracking (Omar & Bevilacqua 2019,
//! eq 15; K = lqr(A, B, Q, R) with no cross term), and the continuous Lyapunov equation.
//!
//! Method (see docs/models.md, linear algebra):
//!
//! 1. input checks: dimensions, finiteness, Q and R symmetric, R positive definite (Cholesky);
//!    (A, B) stabilisable by the PBH test — rank [A − λI, B] = n for every eigenvalue λ of A with
//!    Re λ ≥ 0; no mode of A on the imaginary axis unobservable from Q (rank [A − λI; Q] = n),
//!    which would put an eigenvalue of the Hamiltonian on the axis;
//! 2. the matrix sign function W = sign(H) of the Hamiltonian H = [A, −G; −Q, −A'], G = B R⁻¹ B',
//!    by the Newton iteration Z ← (μZ + (μZ)⁻¹)/2 with determinant scaling μ = |det Z|^(−1/2n)
//!    (Byers 1987; Kenney & Laub 1995). The stable invariant subspace [I; X] of H is the null space
//!    of W + I, so X solves the overdetermined system [W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁] (least
//!    squares by SVD);
//! 3. Newton–Kleinman refinement X ← X + Δ, (A − GX)'Δ + Δ(A − GX) = −Res(X), while the residual
//!    decreases (at most a few steps; each is a Lyapunov solve);
//! 4. output checks: X finite, A − GX Hurwitz, relative residual ≤ [`MAX_RESIDUAL`].
//!
//! Relative residual: ‖Res(X)‖_F / (‖Q‖_F + 2‖A'X‖_F + ‖XGX‖_F), each term of the equation
//! measured separately so that cancellation does not hide an error.
//!
//! The Lyapunov solver uses the Kronecker form (n² unknowns, LU): meant for the small systems of
//! guidance and control (n ≲ 20), not for large ones.

use super::norm1;
use crate::error::{invalid, DeorbitError, Result};
use nalgebra::{Complex, DMatrix};

/// Largest accepted relative residual of the returned solution. A larger one means the equation is
/// too ill-conditioned in the units given (rescale the states, time and input).
pub const MAX_RESIDUAL: f64 = 1e-8;

/// Relative asymmetry allowed in Q and R (they are symmetrised before use).
const SYMMETRY_TOL: f64 = 1e-10;
/// Relative smallest singular value below which a PBH matrix counts as rank-deficient.
const PBH_TOL: f64 = 1e-10;
/// Sign iteration: most iterations, and the step below which scaling is switched off.
const SIGN_MAX_ITER: usize = 100;
const SIGN_UNSCALED_BELOW: f64 = 1e-2;
/// Newton–Kleinman refinement steps at most.
const NEWTON_MAX_STEPS: usize = 5;

/// The stabilising solution of a CARE and how it was obtained.
#[derive(Debug, Clone)]
pub struct Care {
    /// X (n×n, symmetric).
    pub x: DMatrix<f64>,
    /// K = R⁻¹ B' X (m×n), so that u = −K x is the LQR law.
    pub k: DMatrix<f64>,
    /// Relative residual (module docs).
    pub residual_rel: f64,
    /// Sign-function iterations used.
    pub sign_iterations: usize,
    /// Newton–Kleinman steps accepted.
    pub newton_steps: usize,
}

fn dims(name: &str, m: &DMatrix<f64>) -> String {
    format!("{name} is {}×{}", m.nrows(), m.ncols())
}

fn check_finite(name: &str, m: &DMatrix<f64>) -> Result<()> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(invalid(name, "has a non-finite entry"))
    }
}

/// Symmetrised copy, or an error if the matrix is not symmetric to [`SYMMETRY_TOL`].
fn symmetric(name: &str, m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let asym = (m - m.transpose()).norm();
    if asym > SYMMETRY_TOL * m.norm() {
        return Err(invalid(
            name,
            format!(
                "must be symmetric (‖{name} − {name}'‖/‖{name}‖ = {:.2e})",
                asym / m.norm()
            ),
        ));
    }
    Ok((m + m.transpose()) * 0.5)
}

fn complex(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|v| Complex::new(v, 0.0))
}

/// Eigenvalues of a real square matrix (complex, unordered), read from the blocks of its real
/// Schur form (nalgebra's `complex_eigenvalues` can return NaN for a 2×2 block whose
/// discriminant rounds to a tiny negative number).
fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let schur = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 10_000)
        .ok_or_else(|| DeorbitError::Integration("care: Schur iteration failed".into()))?;
    let (_, t) = schur.unpack();
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let sub = if i + 1 < n { t[(i + 1, i)] } else { 0.0 };
        if sub == 0.0 {
            out.push(Complex::new(t[(i, i)], 0.0));
            i += 1;
            continue;
        }
        let (p, q, r, u) = (t[(i, i)], t[(i, i + 1)], sub, t[(i + 1, i + 1)]);
        let mean = 0.5 * (p + u);
        let disc = 0.25 * (p - u) * (p - u) + q * r;
        if disc >= 0.0 {
            let s = disc.sqrt();
            out.push(Complex::new(mean + s, 0.0));
            out.push(Complex::new(mean - s, 0.0));
        } else {
            let s = (-disc).sqrt();
            out.push(Complex::new(mean, s));
            out.push(Complex::new(mean, -s));
        }
        i += 2;
    }
    if out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(DeorbitError::Integration(
            "care: non-finite eigenvalue of A".into(),
        ));
    }
    Ok(out)
}

/// Smallest singular value of a complex matrix relative to `scale`.
/// Non-finite input, or an SVD that does not converge, gives NaN (the caller's test then fails):
/// nalgebra's uncapped SVD can spin forever on such input.
fn rel_sigma_min(m: &DMatrix<Complex<f64>>, scale: f64) -> f64 {
    if m.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return f64::NAN;
    }
    match m.clone().try_svd(false, false, f64::EPSILON, 10_000) {
        Some(svd) => {
            svd.singular_values
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
                / scale.max(f64::MIN_POSITIVE)
        }
        None => f64::NAN,
    }
}

/// PBH tests of step 1 (module docs).
fn check_pbh(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<()> {
    let n = a.nrows();
    let scale_a = norm1(a).max(f64::MIN_POSITIVE);
    let scale_b = (a.norm() + b.norm()).max(f64::MIN_POSITIVE);
    let scale_q = (a.norm() + q.norm()).max(f64::MIN_POSITIVE);
    let ac = complex(a);
    let id = DMatrix::<Complex<f64>>::identity(n, n);
    // The PBH tests are a diagnosis ahead of the solve; if the Schur iteration does not converge
    // (it can stall on the defective double zero of a drift model), the solve itself still
    // refuses a system without a stabilising solution.
    let Ok(eigs) = eigenvalues(a) else {
        return Ok(());
    };
    for lambda in eigs {
        let shifted = &ac - &id * lambda;
        if lambda.re >= -PBH_TOL * scale_a {
            let m = DMatrix::from_fn(n, n + b.ncols(), |i, j| {
                if j < n {
                    shifted[(i, j)]
                } else {
                    Complex::new(b[(i, j - n)], 0.0)
                }
            });
            let s = rel_sigma_min(&m, scale_b);
            if s.is_nan() || s <= PBH_TOL {
                return Err(invalid(
                    "A, B",
                    format!(
                        "(A, B) is not stabilisable: the mode λ = {lambda:.6e} (Re λ ≥ 0) is \
                         uncontrollable (PBH σ_min/‖[A B]‖ = {s:.1e}); no stabilising solution"
                    ),
                ));
            }
        }
        if lambda.re.abs() <= PBH_TOL * scale_a {
            let m = DMatrix::from_fn(2 * n, n, |i, j| {
                if i < n {
                    shifted[(i, j)]
                } else {
                    Complex::new(q[(i - n, j)], 0.0)
                }
            });
            let s = rel_sigma_min(&m, scale_q);
            if s.is_nan() || s <= PBH_TOL {
                return Err(invalid(
                    "Q, A",
                    format!(
                        "the mode λ = {lambda:.6e} of A on the imaginary axis is unobservable from \
                         Q (PBH σ_min = {s:.1e}): the Hamiltonian has an eigenvalue on the axis and \
                         there is no stabilising solution"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Validated, symmetrised inputs and G = B R⁻¹ B', R⁻¹ B'.
struct Prepared {
    q: DMatrix<f64>,
    g: DMatrix<f64>,
    rinv_bt: DMatrix<f64>,
}

fn prepare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Prepared> {
    let n = a.nrows();
    let m = b.ncols();
    if n == 0 || !a.is_square() {
        return Err(invalid(
            "A",
            format!("must be square and non-empty; {}", dims("A", a)),
        ));
    }
    if b.nrows() != n || m == 0 {
        return Err(invalid(
            "B",
            format!("must be n×m with n = {n} and m ≥ 1; {}", dims("B", b)),
        ));
    }
    if q.nrows() != n || q.ncols() != n {
        return Err(invalid("Q", format!("must be {n}×{n}; {}", dims("Q", q))));
    }
    if r.nrows() != m || r.ncols() != m {
        return Err(invalid("R", format!("must be {m}×{m}; {}", dims("R", r))));
    }
    for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        check_finite(name, mat)?;
    }
    let q = symmetric("Q", q)?;
    let r = symmetric("R", r)?;
    let chol = r.clone().cholesky().ok_or_else(|| {
        invalid(
            "R",
            "must be positive definite (Cholesky factorisation failed)",
        )
    })?;
    let rinv_bt = chol.solve(&b.transpose());
    let g = b * &rinv_bt;
    let g = (&g + g.transpose()) * 0.5;
    Ok(Prepared { q, g, rinv_bt })
}

/// Res(X) = A'X + XA − XGX + Q and the relative residual of the module docs.
fn residual(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> (DMatrix<f64>, f64) {
    let atx = a.transpose() * x;
    let xgx = x * g * x;
    let res = &atx + atx.transpose() - &xgx + q;
    let denom = q.norm() + 2.0 * atx.norm() + xgx.norm();
    let rel = if denom > 0.0 {
        res.norm() / denom
    } else {
        res.norm()
    };
    (res, rel)
}

/// Relative residual of a candidate solution X of the CARE (module docs), after the same input
/// checks as [`care`] (without the PBH tests).
pub fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<f64> {
    let p = prepare(a, b, q, r)?;
    if x.shape() != a.shape() {
        return Err(invalid("X", format!("must match A; {}", dims("X", x))));
    }
    Ok(residual(a, &p.g, &p.q, x).1)
}

/// ln|det M| by LU, or None if M is singular.
fn ln_abs_det(lu: &nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>) -> Option<f64> {
    let u = lu.u();
    let mut s = 0.0;
    for i in 0..u.nrows() {
        let d = u[(i, i)].abs();
        if d == 0.0 || !d.is_finite() {
            return None;
        }
        s += d.ln();
    }
    Some(s)
}

/// sign(H) by the scaled Newton iteration; the number of iterations.
fn matrix_sign(h: &DMatrix<f64>) -> Result<(DMatrix<f64>, usize)> {
    let dim = h.nrows();
    let fail = || {
        invalid(
            "A, B, Q",
            "the Hamiltonian matrix has eigenvalues on (or numerically at) the imaginary axis: \
             no stabilising solution",
        )
    };
    let mut z = h.clone();
    let mut scaling = true;
    let mut last = f64::INFINITY;
    for it in 1..=SIGN_MAX_ITER {
        let lu = z.clone().lu();
        let ln_det = ln_abs_det(&lu).ok_or_else(fail)?;
        let inv = lu.try_inverse().ok_or_else(fail)?;
        let mu = if scaling {
            (-ln_det / dim as f64).exp()
        } else {
            1.0
        };
        let next = (&z * mu + inv / mu) * 0.5;
        if next.iter().any(|v| !v.is_finite()) {
            return Err(fail());
        }
        let diff = norm1(&(&next - &z)) / norm1(&next).max(f64::MIN_POSITIVE);
        z = next;
        if diff <= SIGN_UNSCALED_BELOW {
            scaling = false;
        }
        // Converged, or stagnating at the rounding level after quadratic convergence.
        if diff <= 1e-14 || (!scaling && diff <= 1e-9 && diff >= 0.5 * last) {
            return Ok((z, it));
        }
        last = diff;
    }
    Err(fail())
}

/// Continuous Lyapunov equation A'X + XA + Q = 0 (Kronecker form, LU). Errors on dimension
/// mismatch, non-finite input, or a singular operator (λᵢ + λⱼ = 0 for two eigenvalues of A).
/// Q need not be symmetric; X is symmetric when Q is.
pub fn lyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if n == 0 || !a.is_square() {
        return Err(invalid(
            "A",
            format!("must be square and non-empty; {}", dims("A", a)),
        ));
    }
    if q.shape() != a.shape() {
        return Err(invalid("Q", format!("must be {n}×{n}; {}", dims("Q", q))));
    }
    check_finite("A", a)?;
    check_finite("Q", q)?;
    // vec(A'X + XA) = (I ⊗ A' + A' ⊗ I) vec(X), column-major vec.
    let nn = n * n;
    let mut op = DMatrix::<f64>::zeros(nn, nn);
    for j in 0..n {
        for i in 0..n {
            let row = i + n * j;
            for k in 0..n {
                // (A'X)_{ij} = Σ_k A_{ki} X_{kj};  (XA)_{ij} = Σ_k X_{ik} A_{kj}.
                op[(row, k + n * j)] += a[(k, i)];
                op[(row, i + n * k)] += a[(k, j)];
            }
        }
    }
    let rhs = -DMatrix::from_column_slice(nn, 1, q.as_slice());
    let sol = op.lu().solve(&rhs).ok_or_else(|| {
        invalid(
            "A",
            "Lyapunov operator is singular (two eigenvalues of A sum to zero)",
        )
    })?;
    if sol.iter().any(|v| !v.is_finite()) {
        return Err(invalid(
            "A",
            "Lyapunov solution is not finite (near-singular operator)",
        ));
    }
    Ok(DMatrix::from_column_slice(n, n, sol.as_slice()))
}

/// Whether every eigenvalue of `m` has a negative real part.
fn hurwitz(m: &DMatrix<f64>) -> Result<bool> {
    Ok(eigenvalues(m)?.iter().all(|l| l.re < 0.0))
}

/// The stabilising solution of A'X + XA − XBR⁻¹B'X + Q = 0 (module docs). A: n×n, B: n×m,
/// Q: n×n symmetric, R: m×m symmetric positive definite.
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Care> {
    let p = prepare(a, b, q, r)?;
    check_pbh(a, b, &p.q)?;
    let n = a.nrows();
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&p.g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-&p.q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let (w, sign_iterations) = matrix_sign(&h)?;
    let id = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &id));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + &id)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-w.view((n, 0), (n, n))));
    // nalgebra's SVD does not return on non-finite input: refuse it first.
    if lhs.iter().chain(rhs.iter()).any(|v| !v.is_finite()) {
        return Err(invalid(
            "A, B, Q",
            "the matrix sign iteration of the Hamiltonian diverged (ill-conditioned in these units)",
        ));
    }
    // The plain `svd` iterates without bound (it can spin forever on some inputs); cap it.
    let svd = lhs
        .clone()
        .try_svd(true, true, f64::EPSILON, 10_000)
        .ok_or_else(|| {
            invalid(
                "A, B, Q",
                "the SVD of the stable invariant subspace did not converge",
            )
        })?;
    let sv = &svd.singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    if smin.is_nan() || smin <= 1e-12 * smax {
        return Err(invalid(
            "A, B, Q",
            "the stable invariant subspace of the Hamiltonian is not a graph [I; X] \
             (no stabilising solution, or too ill-conditioned in these units)",
        ));
    }
    let x = svd
        .solve(&rhs, 0.0)
        .map_err(|e| DeorbitError::Integration(format!("care: least-squares solve: {e}")))?;
    let mut x = (&x + x.transpose()) * 0.5;
    let (mut res, mut rel) = residual(a, &p.g, &p.q, &x);
    let mut newton_steps = 0;
    for _ in 0..NEWTON_MAX_STEPS {
        if rel <= 4.0 * f64::EPSILON {
            break;
        }
        let acl = a - &p.g * &x;
        let Ok(delta) = lyap(&acl, &res) else { break };
        let cand = &x + (&delta + delta.transpose()) * 0.5;
        let (cres, crel) = residual(a, &p.g, &p.q, &cand);
        if crel.is_nan() || crel >= rel {
            break;
        }
        x = cand;
        res = cres;
        rel = crel;
        newton_steps += 1;
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(DeorbitError::Integration(
            "care: non-finite solution".into(),
        ));
    }
    if !hurwitz(&(a - &p.g * &x))? {
        return Err(invalid(
            "A, B, Q",
            "the solution found does not stabilise A − BK: no stabilising solution",
        ));
    }
    if rel.is_nan() || rel > MAX_RESIDUAL {
        return Err(DeorbitError::Integration(format!(
            "care: relative residual {rel:.2e} > {MAX_RESIDUAL:.0e}: the equation is too \
             ill-conditioned in these units (rescale states, time and input)"
        )));
    }
    let k = &p.rinv_bt * &x;
    Ok(Care {
        x,
        k,
        residual_rel: rel,
        sign_iterations,
        newton_steps,
    })
}

/// Continuous-time LQR: the gain K = R⁻¹B'X (m×n) of u = −Kx minimising ∫ x'Qx + u'Ru dt for
/// ẋ = Ax + Bu, and the stabilising CARE solution X. Errors as [`care`].
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let c = care(a, b, q, r)?;
    Ok((c.k, c.x))
}

//! Validation of the Floquet analysis of P1's linearised tracker (P1 eqs 8–21; docs/models.md,
//! P1 Floquet analysis and P1 Floquet checks) with an aligned dipole.
//! Reference values: tests/validation/floquet_reference.json (scipy DOP853, see
//! tests/validation/PROVENANCE_floquet.md) and the sanity table we were given with the task (not
//! paper values: P1 Fig 4 prints no numbers).

use deorbit_core::analysis::floquet::{
    floquet, floquet_matrix, floquet_sweep, monodromy, AcVariant, ClosedLoop, ClosedLoopOde,
    FloquetConfig,
};
use deorbit_core::analysis::floquet_orbit::{
    circular_period_s, field_magnitude_along_frozen_orbit, frozen_orbit_signal,
};
use deorbit_core::analysis::floquet_signal::PeriodicSignal;
use deorbit_core::environment::MagneticField;
use deorbit_core::integrate::rk4_step;
use deorbit_core::linalg::{eigenvalues, expm4 as expm};
use deorbit_core::time::{Epoch, TimeScale};
use deorbit_core::Vector3;
use nalgebra::{Complex, Vector4};

const B0_T: f64 = 29.87e-6;
const R_REF_M: f64 = 6_371_200.0;
const A_M: f64 = R_REF_M + 900e3;

/// Centred dipole aligned with −z (field points north at the equator).
struct AlignedDipole;

impl MagneticField for AlignedDipole {
    fn field_itrf_T(&self, _epoch: &Epoch, r: &Vector3) -> Vector3 {
        let rn = r.norm();
        let rhat = r / rn;
        let m = Vector3::new(0.0, 0.0, -1.0);
        (rhat * (3.0 * m.dot(&rhat)) - m) * (B0_T * (R_REF_M / rn).powi(3))
    }
    fn name(&self) -> &'static str {
        "test-aligned-dipole"
    }
}

fn epoch() -> Epoch {
    Epoch::from_calendar(TimeScale::Utc, 2019, 3, 1, 6, 30, 0.0).unwrap()
}

fn p1_signal() -> PeriodicSignal {
    frozen_orbit_signal(&AlignedDipole, &epoch(), A_M, 65f64.to_radians(), 0.7, 512).unwrap()
}

fn cfg(variant: AcVariant) -> FloquetConfig {
    let mut c = FloquetConfig::p1(circular_period_s(A_M).unwrap());
    c.variant = variant;
    c
}

fn reference() -> serde_json::Value {
    serde_json::from_str(include_str!(
        "../../../tests/validation/floquet_reference.json"
    ))
    .unwrap()
}

#[test]
fn x1_period_at_900_km() {
    let t = circular_period_s(A_M).unwrap();
    assert!((t - 6170.5).abs() < 0.05, "{t}");
    assert!((t - reference()["period_s"].as_f64().unwrap()).abs() < 1e-6);
}

#[test]
fn x2_aligned_dipole_field_range() {
    let b = field_magnitude_along_frozen_orbit(
        &AlignedDipole,
        &epoch(),
        A_M,
        65f64.to_radians(),
        1.9,
        1024,
    )
    .unwrap();
    let lo = b.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = b.iter().copied().fold(0.0, f64::max);
    eprintln!("X2: |B| range {:.4} .. {:.4} uT", lo * 1e6, hi * 1e6);
    assert!(
        (lo * 1e6 - 20.1).abs() < 0.05 && (hi * 1e6 - 37.4).abs() < 0.05,
        "{lo} {hi}"
    );
    // Closed form B0 (R/r)^3 sqrt(1 + 3 sin^2 i sin^2 u) sample by sample (u = 0 at t = 0).
    let s2 = 65f64.to_radians().sin().powi(2);
    for (j, bj) in b.iter().enumerate() {
        let u = std::f64::consts::TAU * j as f64 / 1024.0;
        let exact = B0_T * (R_REF_M / A_M).powi(3) * (1.0 + 3.0 * s2 * u.sin().powi(2)).sqrt();
        assert!((bj - exact).abs() < 1e-12 * exact);
    }
    assert!(
        field_magnitude_along_frozen_orbit(&AlignedDipole, &epoch(), -1.0, 1.0, 0.0, 64).is_err()
    );
    assert!(
        field_magnitude_along_frozen_orbit(&AlignedDipole, &epoch(), A_M, 4.0, 0.0, 64).is_err()
    );
    assert!(
        field_magnitude_along_frozen_orbit(&AlignedDipole, &epoch(), A_M, 1.0, 0.0, 3).is_err()
    );
}

/// Sanity table: (ωx °/s, as printed, reproduced?, first principles, reproduced?).
/// Entries marked `false` are not reproduced by our computation nor by scipy: see
/// `sanity_table_zero_spin_discrepancy` and the provenance notes.
const SANITY_TABLE: [(f64, f64, bool, f64, bool); 5] = [
    (0.0, -6.25e-3, false, -6.25e-3, false),
    (1.0, -2.23e-3, true, -5.39e-3, false),
    (2.0, -8.7e-4, true, -5.25e-3, false),
    (5.0, -1.70e-4, true, -3.80e-3, true),
    (10.0, -4.4e-5, true, -2.01e-3, true),
];

#[test]
fn sanity_table_both_variants() {
    let bx = p1_signal();
    for variant in [AcVariant::AsPrinted, AcVariant::FirstPrinciples] {
        let c = cfg(variant);
        for &(wd, printed, printed_ok, fp, fp_ok) in &SANITY_TABLE {
            for sign in [1.0, -1.0] {
                let r = floquet(&c, &bx, (sign * wd).to_radians()).unwrap();
                let (table, ok) = match variant {
                    AcVariant::AsPrinted => (printed, printed_ok),
                    AcVariant::FirstPrinciples => (fp, fp_ok),
                };
                eprintln!(
                    "{variant:?} wx={:+5.1} deg/s: max Re lambda = {:.6e} 1/s (table {table:.3e}), steps {}",
                    sign * wd,
                    r.max_real_exponent_per_s,
                    r.steps
                );
                assert!(r.stable && r.multipliers_resolved);
                if ok {
                    // The table prints 2–3 significant figures (≤ 0.6 % rounding); observed
                    // agreement ≤ 0.2 % on the reproduced entries.
                    let rel = (r.max_real_exponent_per_s - table).abs() / table.abs();
                    assert!(
                        rel < 0.03,
                        "{variant:?} {wd}: {} vs {table}",
                        r.max_real_exponent_per_s
                    );
                }
            }
        }
    }
}

#[test]
fn agrees_with_scipy_reference() {
    let bx = p1_signal();
    let refs = reference();
    for row in refs["max_real_exponent_per_s"].as_array().unwrap() {
        let wx = row["wx_deg_s"].as_f64().unwrap().to_radians();
        for (variant, key) in [
            (AcVariant::AsPrinted, "as_printed"),
            (AcVariant::FirstPrinciples, "first_principles"),
        ] {
            let want = row[key].as_f64().unwrap();
            let got = floquet(&cfg(variant), &bx, wx)
                .unwrap()
                .max_real_exponent_per_s;
            // 1e-6 relative in λ; far tighter than any table (observed ≈ 1e-9: the Magnus
            // tolerance 1e-10 against scipy's rtol 1e-12; PROVENANCE_floquet.md).
            assert!(
                (got - want).abs() < 1e-6 * want.abs(),
                "{key} {wx}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn sanity_table_zero_spin_discrepancy() {
    // At ωx = 0 the two axes decouple and (J_yy = J_zz) are identical 2-D systems. Liouville:
    // ln|μ1 μ2| = −(k2/J) ∫ b dt, and the pair is complex, so Re λ = −k2 <b> / (2 J) exactly.
    let bx = p1_signal();
    let c = cfg(AcVariant::AsPrinted);
    let r = floquet(&c, &bx, 0.0).unwrap();
    let exact = -c.k2 * bx.mean() / (2.0 * c.j_yy_kg_m2);
    eprintln!(
        "wx=0: {:.8e} vs Liouville {:.8e}; sanity table -6.25e-3",
        r.max_real_exponent_per_s, exact
    );
    assert!((r.max_real_exponent_per_s - exact).abs() < 1e-9 * exact.abs());
    assert!(
        r.multipliers.iter().all(|m| m.im.abs() > 0.0),
        "complex pair expected"
    );
    // <b> from the closed-form field: mean of sqrt(1 + 3 sin²i sin²u) by a fine midpoint rule.
    let s2 = 65f64.to_radians().sin().powi(2);
    let n = 20_000;
    let mean_shape: f64 = (0..n)
        .map(|j| {
            (1.0 + 3.0
                * s2
                * (std::f64::consts::TAU * (j as f64 + 0.5) / n as f64)
                    .sin()
                    .powi(2))
            .sqrt()
        })
        .sum::<f64>()
        / n as f64;
    let b_mean = B0_T * (R_REF_M / A_M).powi(3) * mean_shape;
    assert!((bx.mean() - b_mean).abs() < 1e-12 * b_mean);
    assert!((exact - (-7.2635e-3)).abs() < 1e-7);
}

#[test]
fn closed_form_constant_field() {
    // Constant b, ωx = 0, J_yy ≠ J_zz: each axis s² + (b k2/J) s + b k1/J = 0, μ = exp(T s).
    let t = 3000.0;
    let b = 2.5e-5;
    for variant in [AcVariant::AsPrinted, AcVariant::FirstPrinciples] {
        let mut c = cfg(variant);
        c.period_s = t;
        c.j_zz_kg_m2 = 0.031;
        c.k1 = 0.3;
        let bx = PeriodicSignal::constant(t, b).unwrap();
        let r = floquet(&c, &bx, 0.0).unwrap();
        let mut want: Vec<Complex<f64>> = Vec::new();
        for j in [c.j_yy_kg_m2, c.j_zz_kg_m2] {
            let p = b * c.k2 / j;
            let q = b * c.k1 / j;
            let disc = Complex::new(p * p - 4.0 * q, 0.0).sqrt();
            for s in [(-p + disc) / 2.0, (-p - disc) / 2.0] {
                want.push((s * t).exp());
            }
        }
        want.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(a.im.total_cmp(&b.im)));
        let mut got = r.multipliers.to_vec();
        got.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(a.im.total_cmp(&b.im)));
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-9 * w.norm(), "{variant:?}: {g} vs {w}");
        }
        // Exponents: Re λ = −b k2/(2J) for each (underdamped) axis.
        let max_re = -b * c.k2 / (2.0 * c.j_yy_kg_m2);
        assert!((r.max_real_exponent_per_s - max_re).abs() < 1e-12);
    }
}

#[test]
fn monodromy_matches_direct_simulation_over_five_periods() {
    let bx = p1_signal();
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut rand = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for (variant, wd) in [
        (AcVariant::AsPrinted, 5.0),
        (AcVariant::FirstPrinciples, -3.0),
    ] {
        let c = cfg(variant);
        let wx = f64::to_radians(wd);
        let phi = monodromy(&c, &bx, wx).unwrap();
        let x0 = Vector4::new(rand(), rand(), rand() * 0.01, rand() * 0.01);
        let mut ode = ClosedLoopOde {
            cl: ClosedLoop::new(&c, wx).unwrap(),
            bx: &bx,
        };
        // RK4 at h ≈ 0.13 s and 0.064 s, Richardson-extrapolated (error ≈ 1e-9 relative).
        let mut run = |n: usize| {
            let h = 5.0 * c.period_s / n as f64;
            let mut x = x0;
            for k in 0..n {
                x = rk4_step::<4, _>(&mut ode, k as f64 * h, &x, h);
            }
            x
        };
        let (x1, x2) = (run(240_000), run(480_000));
        let x = x2 + (x2 - x1) / 15.0;
        let want = phi.pow(5) * x0;
        let rel = (x - want).norm() / want.norm();
        eprintln!(
            "{variant:?} wx={wd}: |x(5T)|/|x0| = {:.3e}, rel diff {rel:.2e}",
            want.norm() / x0.norm()
        );
        assert!(rel < 1e-8, "{rel}");
    }
}

#[test]
fn stable_over_the_whole_range_both_variants() {
    let bx = p1_signal();
    let grid: Vec<f64> = (-100..=100)
        .map(|k| (k as f64 * 0.1).to_radians())
        .collect();
    for variant in [AcVariant::AsPrinted, AcVariant::FirstPrinciples] {
        let start = std::time::Instant::now();
        let res = floquet_sweep(&cfg(variant), &bx, &grid).unwrap();
        eprintln!(
            "{variant:?}: 201-point sweep {:.2} s (test profile)",
            start.elapsed().as_secs_f64()
        );
        assert_eq!(res.len(), 201);
        let worst = res
            .iter()
            .map(|r| r.max_real_exponent_per_s)
            .fold(f64::NEG_INFINITY, f64::max);
        eprintln!("{variant:?}: least stable max Re lambda over +-10 deg/s = {worst:.4e}");
        for r in &res {
            assert!(
                r.stable && r.max_real_exponent_per_s < 0.0,
                "{variant:?} {}",
                r.wx_rad_s
            );
            assert!(r.multipliers_resolved);
            // All four multipliers, including those ~30 decades below the largest, satisfy
            // Liouville's formula.
            let sum: f64 =
                r.multipliers.iter().map(|m| m.norm().ln()).sum::<f64>() / cfg(variant).period_s;
            assert!(
                (sum - r.sum_real_exponents_per_s).abs() < 1e-7 * r.sum_real_exponents_per_s.abs(),
                "{variant:?} {}: {sum} vs {}",
                r.wx_rad_s,
                r.sum_real_exponents_per_s
            );
        }
        // Symmetry in ωx (the loop is invariant under ωx → −ωx with e_z, ω_z → −e_z, −ω_z).
        for k in 0..100 {
            let (a, b) = (
                res[k].max_real_exponent_per_s,
                res[200 - k].max_real_exponent_per_s,
            );
            assert!((a - b).abs() < 1e-8 * a.abs());
        }
    }
}

#[test]
fn real_floquet_matrix_reproduces_two_period_monodromy() {
    let bx = p1_signal();
    for (variant, wd) in [
        (AcVariant::AsPrinted, 0.0),
        (AcVariant::FirstPrinciples, 1.0),
        (AcVariant::AsPrinted, 0.2),
        (AcVariant::AsPrinted, 10.0),
        (AcVariant::FirstPrinciples, 10.0),
        (AcVariant::AsPrinted, 2.0),
    ] {
        let c = cfg(variant);
        let wx = f64::to_radians(wd);
        let phi = monodromy(&c, &bx, wx).unwrap();
        let phi2 = phi * phi;
        let f = floquet_matrix(&c, &bx, wx).unwrap();
        let back = expm(&(f * (2.0 * c.period_s)));
        let rel = (back - phi2).norm() / phi2.norm();
        let r = floquet(&c, &bx, wx).unwrap();
        let ev = eigenvalues(&f).unwrap();
        let max_re = ev.iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
        eprintln!("{variant:?} wx={wd}: |exp(2TF) - Phi(2T)|/|Phi(2T)| = {rel:.2e}; max Re eig F = {max_re:.6e}");
        assert!(rel < 1e-8, "{rel}");
        assert!((max_re - r.max_real_exponent_per_s).abs() < 1e-8 * max_re.abs());
        // The small directions too: exp(−2TF) ≈ Φ(2T)⁻¹, and every eigenvalue of F matches a
        // resolved Floquet exponent (real parts, sorted).
        let inv = deorbit_core::analysis::floquet::monodromy_with_inverse(&c, &bx, wx)
            .unwrap()
            .phi_inv;
        let inv2 = inv * inv;
        let rel_inv = (expm(&(f * (-2.0 * c.period_s))) - inv2).norm() / inv2.norm();
        assert!(rel_inv < 1e-8, "{rel_inv}");
        let mut re_f: Vec<f64> = ev.iter().map(|e| e.re).collect();
        let mut re_mu: Vec<f64> = r.exponents_per_s.iter().map(|e| e.re).collect();
        re_f.sort_by(f64::total_cmp);
        re_mu.sort_by(f64::total_cmp);
        for (a, b) in re_f.iter().zip(&re_mu) {
            assert!((a - b).abs() < 1e-8 * b.abs(), "{re_f:?} vs {re_mu:?}");
        }
        assert!(f.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn a_sweep_can_be_cancelled_between_grid_points() {
    let bx = p1_signal();
    let grid = [0.0, 0.01, 0.02];
    let mut calls = Vec::new();
    let err = deorbit_core::analysis::floquet::floquet_sweep_with(
        &cfg(AcVariant::AsPrinted),
        &bx,
        &grid,
        &mut |f| {
            calls.push(f);
            calls.len() < 2
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("cancelled"), "{err}");
    assert_eq!(calls, vec![0.0, 1.0 / 3.0]);
}

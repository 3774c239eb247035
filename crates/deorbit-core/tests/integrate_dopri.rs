//! Validation of the adaptive Dormand–Prince integrators against analytic solutions: order of
//! convergence, the Kepler problem over 10 revolutions, dense-output accuracy, efficiency.

mod integrate_support;

use deorbit_core::integrate::{integrate, AdaptiveOptions, DenseSegment, Method, Outcome};
use integrate_support::{leo, log_slope, rel_pos_err, sci, Kepler, Orbit, State6};

const METHODS: [(Method, f64); 3] = [
    (Method::BogackiShampine32, 3.0),
    (Method::DormandPrince54, 5.0),
    (Method::DormandPrince853, 8.0),
];

fn run_kepler(orbit: &Orbit, t_end: f64, opts: &AdaptiveOptions) -> Outcome<6> {
    let mut sys = Kepler { mu: orbit.mu };
    integrate(
        &mut sys,
        0.0,
        orbit.state(0.0),
        t_end,
        opts,
        &mut [],
        &mut |_| true,
    )
    .unwrap()
}

/// Options forcing constant steps of `h`: tolerances so loose that every step is accepted.
fn fixed_step(method: Method, h: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        method,
        rtol: 1e3,
        atol: 1e3,
        h_init: Some(h),
        h_max: h,
        ..Default::default()
    }
}

/// Canonical units (mu = 1, a = 1): a nonlinear problem exercising every order condition.
fn eccentric(e: f64) -> Orbit {
    Orbit::new(1.0, 1.0, e, 0.4, 0.2, 0.7)
}

#[test]
fn fixed_step_order_of_convergence() {
    let orbit = eccentric(0.1);
    let t_end = orbit.period();
    for (method, order) in METHODS {
        // In the asymptotic range, above the rounding floor (~1e-13).
        let ns: &[usize] = if order > 6.0 {
            &[20, 30, 40, 60]
        } else {
            &[100, 150, 200, 300]
        };
        let mut hs = Vec::new();
        let mut errs = Vec::new();
        for &n in ns {
            let h = t_end / n as f64;
            let out = run_kepler(&orbit, t_end, &fixed_step(method, h));
            assert_eq!(out.n_steps, n, "{method:?}: fixed steps");
            assert_eq!(out.n_rejected, 0);
            hs.push(h);
            errs.push(rel_pos_err(&out.y, &orbit.state(t_end)));
        }
        let slope = log_slope(&hs, &errs);
        println!(
            "{method:?}: errors {}, observed order {slope:.2}",
            sci(&errs)
        );
        assert!(
            (slope - order).abs() < 0.5,
            "{method:?}: order {slope}, expected {order}"
        );
    }
}

#[test]
fn adaptive_error_follows_tolerance_and_work_follows_order() {
    let orbit = eccentric(0.3);
    let t_end = 3.0 * orbit.period();
    for (method, order) in METHODS {
        let tols = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
        let (mut errs, mut evals) = (Vec::new(), Vec::new());
        for rtol in tols {
            let opts = AdaptiveOptions {
                method,
                rtol,
                atol: rtol,
                ..Default::default()
            };
            let out = run_kepler(&orbit, t_end, &opts);
            errs.push(rel_pos_err(&out.y, &orbit.state(t_end)));
            evals.push(out.n_evals as f64);
        }
        let tol_slope = log_slope(&tols, &errs);
        let work_slope = -log_slope(&evals, &errs);
        println!("{method:?}: err {}, evals {evals:?}, d log err / d log tol {tol_slope:.2}, order from work {work_slope:.2}", sci(&errs));
        // Error per step is controlled, so the global error scales about linearly with tol.
        assert!(
            (0.7..1.3).contains(&tol_slope),
            "{method:?}: tol slope {tol_slope}"
        );
        // err ~ evals^-p only asymptotically; the high-order method is still pre-asymptotic here.
        assert!(
            work_slope > order - 1.0 && work_slope < order + 3.0,
            "{method:?}: work slope {work_slope}"
        );
    }
}

#[test]
fn kepler_ten_revolutions_dop853() {
    let orbit = leo();
    let t_end = 10.0 * orbit.period();
    let opts = AdaptiveOptions {
        rtol: 1e-12,
        atol: 1e-9,
        ..Default::default()
    };
    let out = run_kepler(&orbit, t_end, &opts);
    let y0 = orbit.state(0.0);
    let y_ref = orbit.state(t_end);
    let pos = rel_pos_err(&out.y, &y_ref);
    let de = ((orbit.energy(&out.y) - orbit.energy(&y0)) / orbit.energy(&y0)).abs();
    let h0 = Orbit::angular_momentum(&y0);
    let dh = (Orbit::angular_momentum(&out.y) - h0).norm() / h0.norm();
    println!(
        "DOP853 10 rev: pos rel err {pos:.2e}, energy {de:.2e}, ang. mom. {dh:.2e}, steps {}, evals {}",
        out.n_steps, out.n_evals
    );
    assert_eq!(out.t, t_end);
    assert!(pos < 1e-8, "position relative error {pos}");
    assert!(de < 1e-10, "relative energy drift {de}");
    assert!(dh < 1e-10, "relative angular momentum drift {dh}");
}

#[test]
fn kepler_ten_revolutions_dopri5() {
    let orbit = leo();
    let t_end = 10.0 * orbit.period();
    let opts = AdaptiveOptions {
        method: Method::DormandPrince54,
        rtol: 1e-11,
        atol: 1e-8,
        ..Default::default()
    };
    let out = run_kepler(&orbit, t_end, &opts);
    let pos = rel_pos_err(&out.y, &orbit.state(t_end));
    println!(
        "DOPRI5 10 rev: pos rel err {pos:.2e}, evals {}",
        out.n_evals
    );
    assert!(pos < 1e-7, "position relative error {pos}");
}

/// Max error of the dense output at interior points and at the step ends.
fn dense_errors(orbit: &Orbit, t_end: f64, opts: &AdaptiveOptions) -> (f64, f64, usize) {
    let mut sys = Kepler { mu: orbit.mu };
    let (mut at_ends, mut inside, mut n) = (0.0f64, 0.0f64, 0usize);
    let mut check = |seg: &DenseSegment<6>| {
        n += 1;
        at_ends = at_ends.max(rel_pos_err(&seg.eval(seg.t1), &orbit.state(seg.t1)));
        for theta in [0.1, 0.25, 0.5, 0.75, 0.9] {
            let t = seg.t0 + theta * (seg.t1 - seg.t0);
            inside = inside.max(rel_pos_err(&seg.eval(t), &orbit.state(t)));
        }
        true
    };
    integrate(
        &mut sys,
        0.0,
        orbit.state(0.0),
        t_end,
        opts,
        &mut [],
        &mut check,
    )
    .unwrap();
    (at_ends, inside, n)
}

#[test]
fn dense_output_as_accurate_as_the_steps() {
    let orbit = leo();
    let t_end = 2.0 * orbit.period();
    for (method, factor) in [
        (Method::DormandPrince853, 3.0),
        (Method::DormandPrince54, 30.0),
        (Method::BogackiShampine32, 30.0),
    ] {
        let opts = AdaptiveOptions {
            method,
            rtol: 1e-10,
            atol: 1e-7,
            ..Default::default()
        };
        let (ends, inside, n) = dense_errors(&orbit, t_end, &opts);
        println!("{method:?}: {n} segments, max err at step ends {ends:.2e}, inside {inside:.2e}");
        assert!(
            inside < factor * ends,
            "{method:?}: dense {inside} vs steps {ends}"
        );
        assert!(inside < 1e-7);
    }
}

#[test]
fn dense_output_local_order() {
    // One step of size h from the exact state: the interpolant's local error at mid-step is
    // O(h^5) for DOPRI5's 4th-order extension and O(h^8) for DOP853's 7th-order one.
    let orbit = eccentric(0.1);
    for (method, expected) in [
        (Method::BogackiShampine32, 4.0),
        (Method::DormandPrince54, 5.0),
        (Method::DormandPrince853, 8.0),
    ] {
        let hs = [0.4, 0.2, 0.1];
        let errs: Vec<f64> = hs
            .iter()
            .map(|&h| {
                let mut sys = Kepler { mu: orbit.mu };
                let mut mid = f64::NAN;
                let mut probe = |seg: &DenseSegment<6>| {
                    mid = rel_pos_err(&seg.eval(0.5 * h), &orbit.state(0.5 * h));
                    true
                };
                let opts = fixed_step(method, h);
                integrate(
                    &mut sys,
                    0.0,
                    orbit.state(0.0),
                    h,
                    &opts,
                    &mut [],
                    &mut probe,
                )
                .unwrap();
                mid
            })
            .collect();
        let order = log_slope(&hs, &errs);
        println!(
            "{method:?}: mid-step dense errors {}, local order {order:.2}",
            sci(&errs)
        );
        assert!(
            (order - expected).abs() < 0.6,
            "{method:?}: dense local order {order}"
        );
    }
}

#[test]
fn hermite_segments_when_dense_output_is_off() {
    let orbit = leo();
    let t_end = orbit.period();
    let full = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-7,
        ..Default::default()
    };
    let cheap = AdaptiveOptions {
        dense_output: false,
        ..full.clone()
    };
    let a = run_kepler(&orbit, t_end, &full);
    let b = run_kepler(&orbit, t_end, &cheap);
    // Same steps, 3 evaluations fewer per step.
    assert_eq!(a.n_steps, b.n_steps);
    assert_eq!(a.y, b.y);
    assert_eq!(a.n_evals - b.n_evals, 3 * a.n_steps);
    let (ends, inside, _) = dense_errors(&orbit, t_end, &cheap);
    println!("cubic Hermite: ends {ends:.2e}, inside {inside:.2e}");
    assert!(inside > ends && inside < 1e-3);
}

#[test]
fn efficiency_dopri5_vs_dop853() {
    let orbit = leo();
    let t_end = 10.0 * orbit.period();
    let y_ref: State6 = orbit.state(t_end);
    let mut table = Vec::new();
    for (method, _) in METHODS {
        for k in 5..=12 {
            let rtol = 10f64.powi(-k);
            // No dense output: DOP853's 3 extra evaluations per step are not needed here.
            let opts = AdaptiveOptions {
                method,
                rtol,
                atol: rtol * 1e3,
                dense_output: false,
                ..Default::default()
            };
            let out = run_kepler(&orbit, t_end, &opts);
            let err = rel_pos_err(&out.y, &y_ref);
            println!("{method:?} rtol 1e-{k:02}: evals {:7}, steps {:6}, rejected {:4}, pos err {err:.2e}", out.n_evals, out.n_steps, out.n_rejected);
            table.push((method, out.n_evals, err));
        }
    }
    // Work needed for a 1e-7 relative position error over 10 revolutions.
    let cheapest = |m: Method| {
        table
            .iter()
            .filter(|r| r.0 == m && r.2 < 1e-7)
            .map(|r| r.1)
            .min()
            .unwrap()
    };
    let (w5, w8) = (
        cheapest(Method::DormandPrince54),
        cheapest(Method::DormandPrince853),
    );
    println!("evaluations for 1e-7: DOPRI5 {w5}, DOP853 {w8}");
    assert!(
        w8 < w5,
        "DOP853 {w8} should beat DOPRI5 {w5} at tight tolerance"
    );
}

/// Restricted three-body problem (Arenstorf orbit), Hairer, Nørsett & Wanner, Solving ODEs I,
/// Sec. II.0: y = (x, y, x', y').
struct Arenstorf;

const ARENSTORF_MU: f64 = 0.012277471;
/// Period of the orbit started at `arenstorf_y0()` (published digits kept as printed).
#[allow(clippy::excessive_precision)]
const ARENSTORF_T: f64 = 17.0652165601579625588917206249;

#[allow(clippy::excessive_precision)]
fn arenstorf_y0() -> nalgebra::Vector4<f64> {
    nalgebra::Vector4::new(0.994, 0.0, 0.0, -2.00158510637908252240537862224)
}

impl deorbit_core::integrate::OdeSystem<4> for Arenstorf {
    fn derivative(&mut self, _t: f64, y: &nalgebra::Vector4<f64>) -> nalgebra::Vector4<f64> {
        let (m, m1) = (ARENSTORF_MU, 1.0 - ARENSTORF_MU);
        let d1 = ((y[0] + m).powi(2) + y[1] * y[1]).powf(1.5);
        let d2 = ((y[0] - m1).powi(2) + y[1] * y[1]).powf(1.5);
        nalgebra::Vector4::new(
            y[2],
            y[3],
            y[0] + 2.0 * y[3] - m1 * (y[0] + m) / d1 - m * (y[0] - m1) / d2,
            y[1] - 2.0 * y[2] - m1 * y[1] / d1 - m * y[1] / d2,
        )
    }
}

#[test]
fn arenstorf_orbit_closes_after_one_period() {
    // Close approaches to the Moon make the step size vary by orders of magnitude.
    for (method, rtol, tol) in [
        (Method::DormandPrince853, 1e-12, 1e-8),
        (Method::DormandPrince54, 1e-12, 1e-7),
    ] {
        let opts = AdaptiveOptions {
            method,
            rtol,
            atol: rtol,
            ..Default::default()
        };
        let y0 = arenstorf_y0();
        let out = integrate(
            &mut Arenstorf,
            0.0,
            y0,
            ARENSTORF_T,
            &opts,
            &mut [],
            &mut |_| true,
        )
        .unwrap();
        let err = (out.y - y0).norm();
        println!(
            "{method:?} Arenstorf rtol {rtol:e}: |y(T) - y0| = {err:.2e}, steps {}, rejected {}, evals {}",
            out.n_steps, out.n_rejected, out.n_evals
        );
        assert!(err < tol, "{method:?}: {err}");
    }
}

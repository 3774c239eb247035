//! The adaptive integrators against an independent oracle: the Van der Pol oscillator (no closed
//! form) solved by scipy's DOP853 at rtol = atol = 1e-13 (tests/validation/generate_integrate.py,
//! provenance in tests/validation/PROVENANCE_integrate.md). Our solution is sampled on the dense
//! output of each step.

use deorbit_core::integrate::{integrate, AdaptiveOptions, DenseSegment, Method, OdeSystem};
use nalgebra::Vector2;

const REFERENCE: &str = include_str!("../../../tests/validation/integrate_vanderpol.json");

struct VanDerPol {
    mu: f64,
}

impl OdeSystem<2> for VanDerPol {
    fn derivative(&mut self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0])
    }
}

struct Reference {
    mu: f64,
    y0: Vector2<f64>,
    t: Vec<f64>,
    y: Vec<Vector2<f64>>,
}

fn reference() -> Reference {
    let v: serde_json::Value = serde_json::from_str(REFERENCE).unwrap();
    let num = |x: &serde_json::Value| x.as_f64().unwrap();
    let pair = |x: &serde_json::Value| Vector2::new(num(&x[0]), num(&x[1]));
    Reference {
        mu: num(&v["mu"]),
        y0: pair(&v["y0"]),
        t: v["t"].as_array().unwrap().iter().map(num).collect(),
        y: v["y"].as_array().unwrap().iter().map(pair).collect(),
    }
}

/// Max over the reference samples of |y - y_ref| / max(1, |y_ref|), per component.
fn max_error(method: Method, rtol: f64) -> (f64, usize) {
    let r = reference();
    let mut sys = VanDerPol { mu: r.mu };
    let opts = AdaptiveOptions {
        method,
        rtol,
        atol: rtol,
        ..Default::default()
    };
    let mut worst = 0.0f64;
    let mut next = 1; // sample 0 is the initial state
    let mut sample = |seg: &DenseSegment<2>| {
        while next < r.t.len() && r.t[next] <= seg.t1 {
            let y = seg.eval(r.t[next]);
            for i in 0..2 {
                worst = worst.max((y[i] - r.y[next][i]).abs() / r.y[next][i].abs().max(1.0));
            }
            next += 1;
        }
        true
    };
    let t_end = *r.t.last().unwrap();
    let out = integrate(&mut sys, 0.0, r.y0, t_end, &opts, &mut [], &mut sample).unwrap();
    assert_eq!(next, r.t.len(), "all samples visited");
    (worst, out.n_evals)
}

#[test]
fn van_der_pol_matches_scipy_dop853() {
    for (method, rtol, tol) in [
        // Measured: 1.4e-11, 1.3e-8, 2.9e-11, 4.2e-8 (reference itself good to ~5e-12).
        (Method::DormandPrince853, 1e-12, 1e-10),
        (Method::DormandPrince853, 1e-9, 1e-7),
        (Method::DormandPrince54, 1e-12, 2e-10),
        (Method::DormandPrince54, 1e-9, 3e-7),
    ] {
        let (err, evals) = max_error(method, rtol);
        println!("{method:?} rtol {rtol:e}: max rel error vs scipy {err:.2e}, {evals} evaluations");
        assert!(err < tol, "{method:?} rtol {rtol}: {err}");
    }
}

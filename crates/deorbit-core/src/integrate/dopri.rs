//! Adaptive embedded Dormand–Prince 5(4) (DOPRI5) and 8(5,3) (DOP853) after Hairer, Nørsett &
//! Wanner, with dense output, events and breakpoints.
//!
//! Step-size control as in Hairer's codes: error norm RMS of err_i / (atol + rtol·max(|y_i|,
//! |y_new,i|)); h_new = h / clamp(err^q / err_old^β / 0.9, 1/fac_max, 1/fac_min) (DOPRI5:
//! q = 0.17, β = 0.04 (Lund stabilisation), 0.2..10; DOP853: q = 1/8, β = 0, 0.333..6); no growth
//! right after a rejection; Hairer's starting-step heuristic when `h_init` is None.
//!
//! Breakpoints: a step that reaches a breakpoint lands on it exactly; its stages with c = 1 are
//! evaluated at the float just before the breakpoint and the method restarts (new FSAL
//! derivative) at the float just after it, so each side of the discontinuity is sampled only by
//! the steps on that side, whichever way the right-hand side's `t < t_b` test is written.
//!
//! A trial step whose stages are not finite is rejected and retried 10x shorter; after
//! [`MAX_NON_FINITE_RETRIES`] such retries without [`CLEAN_STEPS_TO_FORGET`] accepted steps in
//! between, the integration fails with `DeorbitError::Integration` (as it does on step-size
//! underflow, e.g. when creeping up to a time from which the right-hand side is NaN).

#[path = "dopri_schemes.rs"]
mod schemes;
#[path = "dopri_tableau.rs"]
mod tableau;

use super::dense::DenseSegment;
use super::events::{Event, EventHit, EventTracker};
use super::OdeSystem;
use crate::error::{invalid, DeorbitError, Result};
use nalgebra::SVector;
use schemes::{Bs3, Counted, Dp5, Dp853, Scheme, StepAt, Tol};

/// Non-finite trial steps (each 10x shorter) tolerated before giving up.
pub const MAX_NON_FINITE_RETRIES: usize = 12;
/// Accepted steps after which earlier non-finite trials are forgotten.
pub const CLEAN_STEPS_TO_FORGET: usize = 10;

const SAFETY: f64 = 0.9;

crate::tagged_enum! {
    /// Adaptive Runge–Kutta scheme.
    pub enum Method: "method" {
        /// Bogacki–Shampine 3(2).
        BogackiShampine32 = "bs3",
        /// Dormand–Prince 5(4).
        DormandPrince54 = "dopri5",
        /// Dormand–Prince 8(5,3).
        #[default]
        DormandPrince853 = "dop853",
    }
}

#[derive(Clone, Debug)]
pub struct AdaptiveOptions {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
    /// Initial step; None = automatic (Hairer's starting-step heuristic).
    pub h_init: Option<f64>,
    pub h_max: f64,
    pub max_steps: usize,
    /// Times (inside the interval) where the right-hand side is discontinuous: the integrator
    /// lands exactly on each one and restarts there (no step straddles a breakpoint).
    pub breakpoints: Vec<f64>,
    /// DOP853 only: build the 7th-order dense output (3 more evaluations per step) for the
    /// segments passed to `on_step`; when false they are cubic Hermite interpolants, and with
    /// events the 7th-order output is built only for a step in which an event changes sign
    /// (events are always located on it). DOPRI5's 4th-order dense output costs no evaluations
    /// and is always built.
    pub dense_output: bool,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        AdaptiveOptions {
            method: Method::DormandPrince853,
            rtol: 1e-10,
            atol: 1e-10,
            h_init: None,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            breakpoints: Vec::new(),
            dense_output: true,
        }
    }
}

/// Result of one integration.
#[derive(Clone, Debug)]
pub struct Outcome<const N: usize> {
    pub t: f64,
    pub y: SVector<f64, N>,
    pub events: Vec<EventHit<N>>,
    /// Index of the terminal event that stopped the integration, if any.
    pub terminated_by: Option<usize>,
    pub n_steps: usize,
    pub n_rejected: usize,
    pub n_evals: usize,
    /// The step size the controller proposes after the last accepted step (not shortened by
    /// the end of the interval): pass it as `h_init` to continue an integration that was cut
    /// into pieces (for instance at the control instants of a sampled-data loop) without
    /// starting every piece from the cautious starting-step heuristic.
    pub h_next: f64,
}

/// Integrates from (t0, y0) to t_end (t_end > t0 or < t0). `on_step` sees every accepted step's
/// dense segment (for output sampling); it may return `false` to stop early. Errors (never panics)
/// on non-finite states, step-size underflow or `max_steps`.
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    opts: &AdaptiveOptions,
    events: &mut [&mut dyn Event<N>],
    on_step: &mut dyn FnMut(&DenseSegment<N>) -> bool,
) -> Result<Outcome<N>> {
    validate(t0, &y0, t_end, opts)?;
    match opts.method {
        Method::BogackiShampine32 => {
            drive::<N, S, Bs3<N>>(sys, t0, y0, t_end, opts, events, on_step)
        }
        Method::DormandPrince54 => drive::<N, S, Dp5<N>>(sys, t0, y0, t_end, opts, events, on_step),
        Method::DormandPrince853 => {
            drive::<N, S, Dp853<N>>(sys, t0, y0, t_end, opts, events, on_step)
        }
    }
}

fn validate<const N: usize>(
    t0: f64,
    y0: &SVector<f64, N>,
    t_end: f64,
    opts: &AdaptiveOptions,
) -> Result<()> {
    if !t0.is_finite() {
        return Err(invalid("t0", format!("must be finite, got {t0}")));
    }
    if !t_end.is_finite() {
        return Err(invalid("t_end", format!("must be finite, got {t_end}")));
    }
    if !y0.iter().all(|x| x.is_finite()) {
        return Err(invalid("y0", "every component must be finite"));
    }
    for (name, v) in [("rtol", opts.rtol), ("atol", opts.atol)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(name, format!("must be finite and >= 0, got {v}")));
        }
    }
    if opts.rtol == 0.0 && opts.atol == 0.0 {
        return Err(invalid("rtol", "rtol and atol must not both be 0"));
    }
    if opts.h_max.is_nan() || opts.h_max <= 0.0 {
        return Err(invalid("h_max", format!("must be > 0, got {}", opts.h_max)));
    }
    if let Some(h) = opts.h_init {
        if !(h.is_finite() && h != 0.0) {
            return Err(invalid(
                "h_init",
                format!("must be finite and non-zero, got {h}"),
            ));
        }
    }
    if opts.max_steps == 0 {
        return Err(invalid("max_steps", "must be >= 1"));
    }
    if let Some(b) = opts.breakpoints.iter().find(|b| !b.is_finite()) {
        return Err(invalid("breakpoints", format!("must be finite, got {b}")));
    }
    Ok(())
}

/// Breakpoints strictly inside (t0, t_end) in integration order, then t_end.
fn stop_times(t0: f64, t_end: f64, breakpoints: &[f64]) -> Vec<f64> {
    let forward = t_end > t0;
    let sep = 16.0 * f64::EPSILON * t0.abs().max(t_end.abs());
    let key = |t: f64| if forward { t } else { -t };
    let mut v: Vec<f64> = breakpoints
        .iter()
        .copied()
        .filter(|&b| key(b) > key(t0) + sep && key(b) < key(t_end) - sep)
        .collect();
    v.sort_by(|a, b| key(*a).total_cmp(&key(*b)));
    v.dedup_by(|b, a| (*b - *a).abs() <= sep);
    v.push(t_end);
    v
}

/// The float next to t in direction `dir` (> 0: up).
fn next_float(t: f64, dir: f64) -> f64 {
    if dir > 0.0 {
        t.next_up()
    } else {
        t.next_down()
    }
}

fn integration_error(what: &str, t: f64) -> DeorbitError {
    DeorbitError::Integration(format!("{what} at t = {t}"))
}

/// Hairer's starting step (unsigned), at most `h_cap`.
fn initial_step<const N: usize, S: OdeSystem<N>>(
    rhs: &mut Counted<S>,
    (t0, y0, f0): (f64, &SVector<f64, N>, &SVector<f64, N>),
    dir: f64,
    h_cap: f64,
    tol: Tol,
    order: i32,
) -> f64 {
    let sk = |i: usize| tol.scale(y0[i], y0[i]);
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..N {
        dnf += (f0[i] / sk(i)).powi(2);
        dny += (y0[i] / sk(i)).powi(2);
    }
    let h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        0.01 * (dny / dnf).sqrt()
    };
    let h = h.min(h_cap);
    let y1 = y0 + f0 * (h * dir);
    let f1 = rhs.f(t0 + h * dir, &y1);
    let mut d2 = 0.0;
    for i in 0..N {
        d2 += ((f1[i] - f0[i]) / sk(i)).powi(2);
    }
    let der2 = d2.sqrt() / h;
    if !der2.is_finite() {
        return h;
    }
    let der12 = der2.max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order as f64)
    };
    (100.0 * h).min(h1).min(h_cap)
}

fn drive<const N: usize, S: OdeSystem<N>, M: Scheme<N>>(
    sys: &mut S,
    t0: f64,
    y0: SVector<f64, N>,
    t_end: f64,
    opts: &AdaptiveOptions,
    events: &mut [&mut dyn Event<N>],
    on_step: &mut dyn FnMut(&DenseSegment<N>) -> bool,
) -> Result<Outcome<N>> {
    let mut out = Outcome {
        t: t0,
        y: y0,
        events: Vec::new(),
        terminated_by: None,
        n_steps: 0,
        n_rejected: 0,
        n_evals: 0,
        h_next: 0.0,
    };
    if t_end == t0 {
        return Ok(out);
    }
    let dir = if t_end > t0 { 1.0 } else { -1.0 };
    let stops = stop_times(t0, t_end, &opts.breakpoints);
    let mut tracker = EventTracker::new(events, t0, &y0)?;
    let dense = opts.dense_output;
    let tol = Tol {
        rtol: opts.rtol,
        atol: opts.atol,
    };
    let mut rhs = Counted { sys, n: 0 };

    let f0 = rhs.f(t0, &y0);
    if !f0.iter().all(|x| x.is_finite()) {
        return Err(integration_error("non-finite derivative", t0));
    }
    let h_cap = opts.h_max.min((t_end - t0).abs());
    let mut h = dir
        * match opts.h_init {
            Some(h) => h.abs().min(h_cap),
            None => initial_step(&mut rhs, (t0, &y0, &f0), dir, h_cap, tol, M::ORDER),
        };
    let mut scheme = M::new(f0);
    let (mut t, mut y) = (t0, y0);
    let mut seg = DenseSegment::empty(t0, y0);
    let mut stop_idx = 0;
    let mut err_old: f64 = 1e-4;
    let mut last_rejected = false;
    let mut non_finite_run = 0;
    let mut clean_steps = 0;

    loop {
        let target = stops[stop_idx];
        let is_breakpoint = stop_idx + 1 < stops.len();
        let remaining = (target - t).abs();
        let h_abs = h.abs().min(opts.h_max);
        // Stretch by up to 1 % to land on the target instead of leaving a sliver, but not past
        // h_max (beyond rounding: a run of h_max steps must not end in a sliver either).
        let landing = remaining <= (1.01 * h_abs).min(opts.h_max * (1.0 + 1e-9));
        let h_step = if landing { target - t } else { dir * h_abs };
        if !landing && h_abs <= 10.0 * f64::EPSILON * t.abs() {
            let what = if non_finite_run > 0 {
                "non-finite derivative or state (step size underflow)".to_string()
            } else {
                format!("step size underflow (h = {h_abs:e})")
            };
            return Err(integration_error(&what, t));
        }
        if out.n_steps + out.n_rejected >= opts.max_steps {
            return Err(integration_error(
                &format!("max_steps = {} reached", opts.max_steps),
                t,
            ));
        }
        let t_one = if landing && is_breakpoint {
            next_float(target, -dir)
        } else {
            t + h_step
        };
        let at = StepAt {
            t,
            y: &y,
            h: h_step,
            t_one,
        };
        let t_new = if landing { target } else { t + h_step };

        let trial = scheme.trial(&mut rhs, at, tol);
        let accepted = match &trial {
            Some(tr) if tr.err <= 1.0 => {
                scheme.accept(&mut rhs, at, &tr.y_new, t_new, dense, &mut seg)
            }
            _ => false,
        };
        let tr = match trial {
            Some(tr) if accepted => tr,
            Some(tr) if tr.err > 1.0 => {
                // Error test failed: shrink, at most by FAC_MIN.
                out.n_rejected += 1;
                last_rejected = true;
                h = h_step / (1.0 / M::FAC_MIN).min(tr.err.powf(M::EXPONENT) / SAFETY);
                continue;
            }
            _ => {
                // A stage, the state or the dense output is not finite: retry much shorter.
                non_finite_run += 1;
                clean_steps = 0;
                if non_finite_run > MAX_NON_FINITE_RETRIES {
                    return Err(integration_error("non-finite derivative or state", t));
                }
                out.n_rejected += 1;
                last_rejected = true;
                h = 0.1 * h_step;
                continue;
            }
        };
        clean_steps += 1;
        if clean_steps >= CLEAN_STEPS_TO_FORGET {
            non_finite_run = 0;
        }
        out.n_steps += 1;
        let fac_err = tr.err.powf(M::EXPONENT);
        let fac =
            (fac_err / err_old.powf(M::BETA) / SAFETY).clamp(1.0 / M::FAC_MAX, 1.0 / M::FAC_MIN);
        let mut h_new = h_step / fac;
        if last_rejected {
            h_new = dir * h_new.abs().min(h_step.abs());
        }
        err_old = tr.err.max(1e-4);
        last_rejected = false;
        // A landing step may be much shorter than the controller wanted: its proposal is the
        // larger of the two (the error test still guards the next step).
        out.h_next = if landing {
            h_new.abs().max(h_abs)
        } else {
            h_new.abs()
        };

        if !events.is_empty() {
            if !dense
                && tracker.crosses(events, t, t_new, &tr.y_new)
                && !scheme.upgrade_dense(&mut rhs, at, &tr.y_new, t_new, &mut seg)
            {
                return Err(integration_error("non-finite dense output", t));
            }
            if let Some(hit) = tracker.check_step(events, &seg, &tr.y_new, &mut out.events)? {
                seg.t1 = hit.t;
                on_step(&seg);
                out.t = hit.t;
                out.y = hit.y;
                out.terminated_by = Some(hit.index);
                out.n_evals = rhs.n;
                return Ok(out);
            }
        }
        let go_on = on_step(&seg);
        t = t_new;
        y = tr.y_new;
        if landing {
            stop_idx += 1;
            if stop_idx == stops.len() {
                break;
            }
            // Restart on the far side of the breakpoint.
            let f = rhs.f(next_float(t, dir), &y);
            if !f.iter().all(|x| x.is_finite()) {
                return Err(integration_error(
                    "non-finite derivative after breakpoint",
                    t,
                ));
            }
            scheme.set_f0(f);
        }
        if !go_on {
            break;
        }
        h = h_new;
    }
    out.t = t;
    out.y = y;
    out.n_evals = rhs.n;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn stop_times_sorted_filtered_deduplicated() {
        let bps = [3.0, 0.5, -1.0, 2.0, 3.0, 10.0, 0.0];
        assert_eq!(stop_times(0.0, 5.0, &bps), vec![0.5, 2.0, 3.0, 5.0]);
        assert_eq!(stop_times(5.0, 0.0, &bps), vec![3.0, 2.0, 0.5, 0.0]);
        assert_eq!(stop_times(0.0, 1.0, &[]), vec![1.0]);
    }

    #[test]
    fn next_float_moves_one_ulp() {
        assert!(next_float(1.0, 1.0) > 1.0 && next_float(1.0, -1.0) < 1.0);
        assert_eq!(next_float(1.0, 1.0) - 1.0, f64::EPSILON);
    }

    struct Decay;
    impl OdeSystem<1> for Decay {
        fn derivative(&mut self, _t: f64, y: &Vector1<f64>) -> Vector1<f64> {
            -y
        }
    }

    /// y crossing a level (falling), terminal.
    struct Level(f64);
    impl Event<1> for Level {
        fn value(&mut self, _t: f64, y: &Vector1<f64>) -> f64 {
            y[0] - self.0
        }
        fn direction(&self) -> super::super::events::Direction {
            super::super::events::Direction::Falling
        }
        fn terminal(&self) -> bool {
            true
        }
    }

    #[test]
    fn events_are_located_on_the_full_dense_output_built_only_where_needed() {
        let run = |dense_output: bool| {
            let mut ev = Level(0.01);
            let mut events: Vec<&mut dyn Event<1>> = vec![&mut ev];
            let opts = AdaptiveOptions {
                rtol: 1e-12,
                atol: 1e-14,
                dense_output,
                ..Default::default()
            };
            integrate(
                &mut Decay,
                0.0,
                Vector1::new(1.0),
                20.0,
                &opts,
                &mut events,
                &mut |_| true,
            )
            .unwrap()
        };
        let (lazy, full) = (run(false), run(true));
        let exact = (100.0f64).ln();
        assert_eq!(lazy.terminated_by, Some(0));
        assert!((lazy.t - exact).abs() < 1e-10, "{}", lazy.t - exact);
        assert_eq!(lazy.t, full.t);
        assert_eq!(lazy.n_steps, full.n_steps);
        // 3 evaluations per step saved, except on the step holding the event.
        assert_eq!(full.n_evals - lazy.n_evals, 3 * (full.n_steps - 1));
    }

    #[test]
    fn invalid_options_name_the_field() {
        let run = |opts: AdaptiveOptions| {
            integrate(
                &mut Decay,
                0.0,
                Vector1::new(1.0),
                1.0,
                &opts,
                &mut [],
                &mut |_| true,
            )
        };
        let field = |opts: AdaptiveOptions| match run(opts) {
            Err(DeorbitError::InvalidInput { field, .. }) => field,
            other => panic!("expected invalid input, got {other:?}"),
        };
        let d = AdaptiveOptions::default;
        assert_eq!(
            field(AdaptiveOptions {
                rtol: f64::NAN,
                ..d()
            }),
            "rtol"
        );
        assert_eq!(
            field(AdaptiveOptions {
                rtol: 0.0,
                atol: 0.0,
                ..d()
            }),
            "rtol"
        );
        assert_eq!(field(AdaptiveOptions { atol: -1.0, ..d() }), "atol");
        assert_eq!(
            field(AdaptiveOptions {
                h_max: f64::NAN,
                ..d()
            }),
            "h_max"
        );
        assert_eq!(
            field(AdaptiveOptions {
                h_init: Some(0.0),
                ..d()
            }),
            "h_init"
        );
        assert_eq!(
            field(AdaptiveOptions {
                max_steps: 0,
                ..d()
            }),
            "max_steps"
        );
        assert_eq!(
            field(AdaptiveOptions {
                breakpoints: vec![f64::INFINITY],
                ..d()
            }),
            "breakpoints"
        );
        // A pure relative or pure absolute tolerance is fine.
        assert!(run(AdaptiveOptions { atol: 0.0, ..d() }).is_ok());
        assert!(run(AdaptiveOptions { rtol: 0.0, ..d() }).is_ok());
    }

    #[test]
    fn h_max_bounds_every_step() {
        for method in [
            Method::BogackiShampine32,
            Method::DormandPrince54,
            Method::DormandPrince853,
        ] {
            let opts = AdaptiveOptions {
                method,
                h_max: 0.01,
                ..Default::default()
            };
            let mut widest = 0.0f64;
            let out = integrate(
                &mut Decay,
                0.0,
                Vector1::new(1.0),
                1.0,
                &opts,
                &mut [],
                &mut |s| {
                    widest = widest.max(s.t1 - s.t0);
                    true
                },
            )
            .unwrap();
            assert!(widest <= 0.01 * (1.0 + 1e-12) && out.n_steps >= 100);
            // (third order: at rtol 1e-10 its global error over 1 s is ≈ 1e-10, not 1e-12)
            let accuracy = if method == Method::BogackiShampine32 {
                1e-9
            } else {
                1e-12
            };
            let err = (out.y[0] - (-1f64).exp()).abs();
            assert!(err < accuracy, "{method:?}: {err:e}");
            // Not stretched past h_max to land on t_end.
            let out = integrate(
                &mut Decay,
                0.0,
                Vector1::new(1.0),
                1.005,
                &opts,
                &mut [],
                &mut |s| {
                    widest = widest.max(s.t1 - s.t0);
                    true
                },
            )
            .unwrap();
            assert!(widest <= 0.01 * (1.0 + 1e-12) && out.t == 1.005);
            assert!((out.y[0] - (-1.005f64).exp()).abs() < accuracy);
        }
    }

    /// Two-body motion in units where μ = r = 1 (period 2π).
    struct Kepler;
    impl OdeSystem<4> for Kepler {
        fn derivative(&mut self, _t: f64, y: &nalgebra::Vector4<f64>) -> nalgebra::Vector4<f64> {
            let r3 = (y[0] * y[0] + y[1] * y[1]).powf(1.5);
            nalgebra::Vector4::new(y[2], y[3], -y[0] / r3, -y[1] / r3)
        }
    }

    #[test]
    fn warm_restarts_keep_the_accuracy_with_fewer_steps() {
        // Ten circular orbits cut into 90 pieces each (a 60 s control step of a 90 min orbit),
        // each piece a fresh integration: from the starting-step heuristic, or from the previous
        // piece's `h_next`. The exact answer is the circular orbit itself.
        let opts = AdaptiveOptions {
            rtol: 1e-10,
            atol: 1e-10,
            dense_output: false,
            ..Default::default()
        };
        let piece = 2.0 * std::f64::consts::PI / 90.0;
        let run = |warm: bool| {
            let mut y = nalgebra::Vector4::new(1.0, 0.0, 0.0, 1.0);
            let (mut evals, mut steps, mut h_next) = (0, 0, None);
            for k in 0..900 {
                let o = AdaptiveOptions {
                    h_init: if warm { h_next } else { None },
                    ..opts.clone()
                };
                let t0 = k as f64 * piece;
                let out =
                    integrate(&mut Kepler, t0, y, t0 + piece, &o, &mut [], &mut |_| true).unwrap();
                assert!(out.h_next > 0.0);
                h_next = Some(out.h_next);
                (y, evals, steps) = (out.y, evals + out.n_evals, steps + out.n_steps);
            }
            let t = 900.0 * piece;
            let exact = nalgebra::Vector4::new(t.cos(), t.sin(), -t.sin(), t.cos());
            ((y - exact).norm(), evals, steps)
        };
        let (err_cold, evals_cold, steps_cold) = run(false);
        let (err_warm, evals_warm, steps_warm) = run(true);
        // One step per piece when warm (the first piece starts from the heuristic); several
        // when every piece starts cautiously.
        assert!(steps_warm <= 902, "{steps_warm}");
        assert!(steps_cold >= 2 * 900, "{steps_cold}");
        assert!(
            3 * evals_warm < 2 * evals_cold,
            "{evals_warm} vs {evals_cold}"
        );
        // Both within the tolerance's reach over ten orbits.
        assert!(
            err_cold < 1e-10 && err_warm < 1e-10,
            "{err_cold:e} {err_warm:e}"
        );
    }
}

//! Events, breakpoints, backward integration, early stop and error handling of the adaptive
//! integrators, against analytic solutions.

mod integrate_support;

use deorbit_core::integrate::{
    integrate, AdaptiveOptions, DenseSegment, Direction, Event, Method, OdeSystem,
};
use deorbit_core::DeorbitError;
use integrate_support::Oscillator;
use nalgebra::{Vector1, Vector2};
use std::f64::consts::PI;

const G: f64 = 9.80665;
const METHODS: [Method; 3] = [
    Method::BogackiShampine32,
    Method::DormandPrince54,
    Method::DormandPrince853,
];

/// Free fall, y = (height, vertical speed).
struct Fall;

impl OdeSystem<2> for Fall {
    fn derivative(&mut self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -G)
    }
}

/// g = y[component] - level.
struct Level {
    component: usize,
    level: f64,
    direction: Direction,
    terminal: bool,
}

impl Level {
    fn new(component: usize, level: f64, direction: Direction, terminal: bool) -> Self {
        Level {
            component,
            level,
            direction,
            terminal,
        }
    }
}

impl Event<2> for Level {
    fn value(&mut self, _t: f64, y: &Vector2<f64>) -> f64 {
        y[self.component] - self.level
    }
    fn direction(&self) -> Direction {
        self.direction
    }
    fn terminal(&self) -> bool {
        self.terminal
    }
}

fn opts(method: Method) -> AdaptiveOptions {
    AdaptiveOptions {
        method,
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    }
}

#[test]
fn falling_body_hits_the_ground_on_time() {
    for method in METHODS {
        // Thrown up at 20 m/s from 100 m: apex (speed falls through 0), then ground.
        let (h0, v0) = (100.0, 20.0);
        let t_apex = v0 / G;
        let t_ground = (v0 + (v0 * v0 + 2.0 * G * h0).sqrt()) / G;
        let t_50_down = (v0 + (v0 * v0 + 2.0 * G * (h0 - 50.0)).sqrt()) / G;
        let mut ground = Level::new(0, 0.0, Direction::Falling, true);
        let mut apex = Level::new(1, 0.0, Direction::Falling, false);
        let mut rising_150 = Level::new(0, 50.0, Direction::Rising, false);
        let mut either_50 = Level::new(0, 50.0, Direction::Either, false);
        let mut start = Level::new(0, h0, Direction::Either, false); // zero at t0
        let mut events: [&mut dyn Event<2>; 5] = [
            &mut ground,
            &mut apex,
            &mut rising_150,
            &mut either_50,
            &mut start,
        ];
        let y0 = Vector2::new(h0, v0);
        let out = integrate(
            &mut Fall,
            0.0,
            y0,
            100.0,
            &opts(method),
            &mut events,
            &mut |_| true,
        )
        .unwrap();
        assert_eq!(out.terminated_by, Some(0), "{method:?}");
        assert!(
            (out.t - t_ground).abs() < 1e-9,
            "{method:?}: ground at {} vs {t_ground}",
            out.t
        );
        assert!(
            out.y[0].abs() < 1e-8,
            "{method:?}: height at impact {}",
            out.y[0]
        );
        assert!((out.y[1] + G * (t_ground - t_apex)).abs() < 1e-8);
        // Hits in time order: apex, 50 m on the way down, the ground. The start event (g = 0
        // at t0) fires when the body falls back through 100 m.
        let t_100_down = 2.0 * t_apex;
        let got: Vec<(usize, f64)> = out.events.iter().map(|h| (h.index, h.t)).collect();
        let want = [(1, t_apex), (4, t_100_down), (3, t_50_down), (0, t_ground)];
        assert_eq!(got.len(), want.len(), "{method:?}: {got:?}");
        for ((i, t), (wi, wt)) in got.iter().zip(want) {
            assert_eq!(*i, wi, "{method:?}: {got:?}");
            assert!(
                (t - wt).abs() < 1e-9,
                "{method:?}: event {i} at {t}, expected {wt}"
            );
        }
        let apex_hit = &out.events[0];
        assert!(
            apex_hit.y[1].abs() < 1e-8 && (apex_hit.y[0] - (h0 + v0 * v0 / (2.0 * G))).abs() < 1e-8
        );
    }
}

#[test]
fn oscillator_zero_crossings_non_terminal() {
    // x = cos t: rising zeros at 3π/2 + 2πk.
    let mut rising = Level::new(0, 0.0, Direction::Rising, false);
    let mut events: [&mut dyn Event<2>; 1] = [&mut rising];
    let t_end = 10.0 * 2.0 * PI;
    let out = integrate(
        &mut Oscillator,
        0.0,
        Vector2::new(1.0, 0.0),
        t_end,
        &opts(Method::DormandPrince853),
        &mut events,
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(out.terminated_by, None);
    assert_eq!(out.t, t_end);
    assert_eq!(out.events.len(), 10);
    for (k, hit) in out.events.iter().enumerate() {
        let t = 1.5 * PI + 2.0 * PI * k as f64;
        assert!((hit.t - t).abs() < 1e-8, "crossing {k} at {} vs {t}", hit.t);
        assert!((hit.y[1] - 1.0).abs() < 1e-8);
    }
}

#[test]
fn terminal_event_cuts_the_last_segment_and_drops_later_hits() {
    // Falling from 10 m: the terminal event at 5 m and a non-terminal one at 2 m lie in the same
    // (large) step; only the terminal one is reported, and the last segment ends there.
    let mut half = Level::new(0, 5.0, Direction::Falling, true);
    let mut low = Level::new(0, 2.0, Direction::Falling, false);
    let mut events: [&mut dyn Event<2>; 2] = [&mut low, &mut half];
    let mut last_t1 = f64::NAN;
    let mut n_seg = 0;
    let o = AdaptiveOptions {
        h_init: Some(10.0),
        ..opts(Method::DormandPrince853)
    };
    let out = integrate(
        &mut Fall,
        0.0,
        Vector2::new(10.0, 0.0),
        100.0,
        &o,
        &mut events,
        &mut |s| {
            last_t1 = s.t1;
            n_seg += 1;
            true
        },
    )
    .unwrap();
    let t_half = (2.0 * 5.0 / G).sqrt();
    assert_eq!(out.terminated_by, Some(1));
    assert_eq!(out.events.len(), 1, "{:?}", out.events);
    assert_eq!(n_seg, out.n_steps);
    assert_eq!(last_t1, out.t);
    assert!((out.t - t_half).abs() < 1e-10);
}

/// y' = -k(t) y with k = 1 before t_b = 1 and 3 after; `inclusive` picks `t <= 1` or `t < 1`.
struct Jump {
    inclusive: bool,
}

impl OdeSystem<1> for Jump {
    fn derivative(&mut self, t: f64, y: &Vector1<f64>) -> Vector1<f64> {
        let before = if self.inclusive { t <= 1.0 } else { t < 1.0 };
        Vector1::new(if before { -y[0] } else { -3.0 * y[0] })
    }
}

fn jump_exact(t: f64) -> f64 {
    if t <= 1.0 {
        (-t).exp()
    } else {
        (-1.0f64).exp() * (-3.0 * (t - 1.0)).exp()
    }
}

#[test]
fn breakpoint_lands_exactly_and_restarts() {
    for method in METHODS {
        for inclusive in [false, true] {
            for (t0, t_end) in [(0.0, 2.0), (2.0, 0.0)] {
                let o = AdaptiveOptions {
                    method,
                    rtol: 1e-10,
                    atol: 1e-14,
                    breakpoints: vec![1.0, -5.0, 7.0], // outside ones are ignored
                    ..Default::default()
                };
                let mut ends = Vec::new();
                let mut sys = Jump { inclusive };
                let y0 = Vector1::new(jump_exact(t0));
                let out = integrate(&mut sys, t0, y0, t_end, &o, &mut [], &mut |s| {
                    ends.push(s.t1);
                    true
                })
                .unwrap();
                let rel = (out.y[0] / jump_exact(t_end) - 1.0).abs();
                let label = format!("{method:?} inclusive={inclusive} {t0}->{t_end}");
                assert!(ends.contains(&1.0), "{label}: step ends {ends:?}");
                assert_eq!(out.t, t_end);
                assert!(rel < 1e-9, "{label}: relative error {rel}");
                // No step straddles the jump; the few rejections come from the 3x faster decay
                // after it (without the breakpoint there are 20-30).
                assert!(
                    out.n_rejected <= 3,
                    "{label}: {} rejections",
                    out.n_rejected
                );
            }
        }
    }
}

#[test]
fn without_breakpoint_the_jump_costs_rejections() {
    let o = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-14,
        ..Default::default()
    };
    let mut sys = Jump { inclusive: false };
    let with = AdaptiveOptions {
        breakpoints: vec![1.0],
        ..o.clone()
    };
    let a = integrate(
        &mut sys,
        0.0,
        Vector1::new(1.0),
        2.0,
        &o,
        &mut [],
        &mut |_| true,
    )
    .unwrap();
    let b = integrate(
        &mut sys,
        0.0,
        Vector1::new(1.0),
        2.0,
        &with,
        &mut [],
        &mut |_| true,
    )
    .unwrap();
    println!(
        "jump at t = 1 without breakpoint: {} rejected, {} evals; with: {} rejected, {} evals",
        a.n_rejected, a.n_evals, b.n_rejected, b.n_evals
    );
    assert!(a.n_rejected > b.n_rejected);
}

#[test]
fn backward_integration_matches_forward() {
    for method in METHODS {
        // Oscillator from 0 back to -7: x = cos t.
        let o = opts(method);
        let mut segs: Vec<DenseSegment<2>> = Vec::new();
        let out = integrate(
            &mut Oscillator,
            0.0,
            Vector2::new(1.0, 0.0),
            -7.0,
            &o,
            &mut [],
            &mut |s| {
                segs.push(s.clone());
                true
            },
        )
        .unwrap();
        assert_eq!(out.t, -7.0);
        assert!(
            (out.y[0] - 7f64.cos()).abs() < 1e-8,
            "{method:?}: {}",
            out.y[0]
        );
        assert!((out.y[1] - 7f64.sin()).abs() < 1e-8);
        // Segments run backwards, contiguously, and interpolate correctly.
        assert_eq!(segs[0].t0, 0.0);
        for w in segs.windows(2) {
            assert!(w[0].t1 < w[0].t0 && w[0].t1 == w[1].t0);
        }
        for s in &segs {
            let t = 0.5 * (s.t0 + s.t1);
            assert!((s.eval(t)[0] - t.cos()).abs() < 1e-8);
        }
    }
}

#[test]
fn backward_events_use_physical_direction() {
    // Replay a fall backwards from the ground: the body passed 50 m "falling" in physical time.
    let t_g = (2.0 * 100.0 / G).sqrt();
    let mut falling = Level::new(0, 50.0, Direction::Falling, false);
    let mut rising = Level::new(0, 50.0, Direction::Rising, false);
    let mut events: [&mut dyn Event<2>; 2] = [&mut falling, &mut rising];
    let y0 = Vector2::new(0.0, -G * t_g);
    let o = opts(Method::DormandPrince853);
    let out = integrate(&mut Fall, t_g, y0, 0.0, &o, &mut events, &mut |_| true).unwrap();
    assert_eq!(out.events.len(), 1);
    assert_eq!(out.events[0].index, 0);
    assert!((out.events[0].t - (2.0 * 50.0 / G).sqrt()).abs() < 1e-9);
    assert!((out.y[0] - 100.0).abs() < 1e-8 && out.y[1].abs() < 1e-8);
}

#[test]
fn on_step_can_stop_early() {
    let mut n = 0;
    let mut first_t1 = 0.0;
    let out = integrate(
        &mut Oscillator,
        0.0,
        Vector2::new(1.0, 0.0),
        100.0,
        &opts(Method::DormandPrince54),
        &mut [],
        &mut |s| {
            n += 1;
            first_t1 = s.t1;
            n < 3
        },
    )
    .unwrap();
    assert_eq!(n, 3);
    assert_eq!(out.n_steps, 3);
    assert_eq!(out.t, first_t1);
    assert!((out.y[0] - out.t.cos()).abs() < 1e-8);
}

/// Returns NaN when `bad(t, y)`.
struct Poisoned<F: Fn(f64, f64) -> bool>(F);

impl<F: Fn(f64, f64) -> bool> OdeSystem<1> for Poisoned<F> {
    fn derivative(&mut self, t: f64, y: &Vector1<f64>) -> Vector1<f64> {
        Vector1::new(if (self.0)(t, y[0]) {
            f64::NAN
        } else {
            1.0 - y[0]
        })
    }
}

fn run1(sys: &mut impl OdeSystem<1>, t_end: f64, o: &AdaptiveOptions) -> deorbit_core::Result<f64> {
    integrate(sys, 0.0, Vector1::new(2.0), t_end, o, &mut [], &mut |_| {
        true
    })
    .map(|out| out.y[0])
}

fn integration_message(r: deorbit_core::Result<f64>) -> String {
    match r {
        Err(DeorbitError::Integration(m)) => m,
        other => panic!("expected an integration error, got {other:?}"),
    }
}

#[test]
fn errors_instead_of_panics() {
    for method in METHODS {
        let o = opts(method);
        // NaN everywhere: fails at t0.
        let m = integration_message(run1(&mut Poisoned(|_, _| true), 1.0, &o));
        assert!(m.contains("non-finite") && m.contains("t = 0"), "{m}");
        // NaN from t = 0.5 on: fails there, naming the time.
        let m = integration_message(run1(&mut Poisoned(|t, _| t > 0.5), 1.0, &o));
        let t: f64 = m.rsplit("t = ").next().unwrap().parse().unwrap();
        assert!(m.contains("non-finite") && (t - 0.5).abs() < 1e-3, "{m}");
        // max_steps.
        let few = AdaptiveOptions {
            max_steps: 5,
            ..o.clone()
        };
        let m = integration_message(run1(&mut Oscillator1, 1e4, &few));
        assert!(m.contains("max_steps"), "{m}");
        // Blow-up of y' = y^2 (y = 1/(1 - t)) at t = 1.
        let m = integration_message(run1(&mut Square, 2.0, &o));
        assert!(m.contains("underflow") || m.contains("non-finite"), "{m}");
        // Bad options are input errors.
        let bad = AdaptiveOptions {
            rtol: -1.0,
            ..o.clone()
        };
        assert!(matches!(
            run1(&mut Square, 0.5, &bad),
            Err(DeorbitError::InvalidInput { .. })
        ));
        let bad = AdaptiveOptions {
            h_max: 0.0,
            ..o.clone()
        };
        assert!(matches!(
            run1(&mut Square, 0.5, &bad),
            Err(DeorbitError::InvalidInput { .. })
        ));
        let r = integrate(
            &mut Square,
            0.0,
            Vector1::new(f64::NAN),
            1.0,
            &o,
            &mut [],
            &mut |_| true,
        );
        assert!(matches!(r, Err(DeorbitError::InvalidInput { .. })));
    }
}

#[test]
fn recovers_from_non_finite_trial_steps() {
    // y' = 1 - y from 2 decays to 1; the rhs is NaN below 0.5, which only an overshooting trial
    // step (h_init = 50) reaches. The integrator retries shorter and succeeds.
    for method in METHODS {
        // BS3 on an interval of 7: the first trial is held to the interval and the retry after
        // its non-finite stage is a tenth of that; on an interval of 10 it would be h = 1, where
        // BS3's embedded error estimate of this linear equation is exactly zero (e = −z³(1 + z)/48
        // at z = λh = −1: the step is accepted with a true error of 0.035). A blind spot of the
        // Bogacki–Shampine pair on damped linear modes, documented with the method, not of the
        // retry.
        let t_end = if method == Method::BogackiShampine32 {
            7.0
        } else {
            10.0
        };
        let o = AdaptiveOptions {
            h_init: Some(50.0),
            ..opts(method)
        };
        let y = run1(&mut Poisoned(|_, y| y < 0.5), t_end, &o).unwrap();
        assert!((y - (1.0 + (-t_end).exp())).abs() < 1e-9, "{method:?}: {y}");
    }
}

#[test]
fn zero_length_interval_returns_the_initial_state() {
    let out = integrate(
        &mut Square,
        3.0,
        Vector1::new(0.5),
        3.0,
        &opts(Method::DormandPrince853),
        &mut [],
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(
        (out.t, out.y[0], out.n_steps, out.n_evals),
        (3.0, 0.5, 0, 0)
    );
}

struct Square;

impl OdeSystem<1> for Square {
    fn derivative(&mut self, _t: f64, y: &Vector1<f64>) -> Vector1<f64> {
        Vector1::new(y[0] * y[0])
    }
}

/// A scalar that oscillates quickly (many steps).
struct Oscillator1;

impl OdeSystem<1> for Oscillator1 {
    fn derivative(&mut self, t: f64, _y: &Vector1<f64>) -> Vector1<f64> {
        Vector1::new((10.0 * t).cos())
    }
}

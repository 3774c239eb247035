//! Per-call cost of the GCRF -> ITRF rotations. Not a pass/fail test (timings are never asserted);
//! run on demand:
//! `cargo test -p deorbit-core --release --test frames_timing -- --ignored --nocapture`

use deorbit_core::frames::{dcm_itrf_gcrf, EarthOrientation, TerrestrialFrame};
use deorbit_core::time::Epoch;
use std::hint::black_box;
use std::time::Instant;

fn per_call_ns(n: usize, mut f: impl FnMut(usize) -> f64) -> f64 {
    let start = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        acc += f(i);
    }
    black_box(acc);
    start.elapsed().as_secs_f64() * 1e9 / n as f64
}

#[test]
#[ignore]
fn print_rotation_costs() {
    let t0 = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
    // Warm up: parse the EOP table and touch the full model once.
    black_box(dcm_itrf_gcrf(&t0, Some(EarthOrientation::shipped())));
    for use_eop in [false, true, false, true] {
        let mut frame = TerrestrialFrame::new(use_eop);
        // 10 s steps over ~1.2 days: node refreshes (every 3600 s) are included in the average.
        let n = 100_000;
        let cached = per_call_ns(n, |i| {
            frame.dcm_itrf_gcrf(&t0.plus_seconds(i as f64 * 10.0))[(0, 1)]
        });
        let mut frame2 = TerrestrialFrame::new(use_eop);
        let _ = frame2.dcm_itrf_gcrf(&t0);
        // Within one node interval: the steady-state cost.
        let steady = per_call_ns(n, |i| {
            frame2.dcm_itrf_gcrf(&t0.plus_seconds(i as f64 * 0.3))[(0, 1)]
        });
        let mut frame3 = TerrestrialFrame::new(use_eop);
        let omega = per_call_ns(n, |i| {
            frame3.omega_earth_gcrf(&t0.plus_seconds(i as f64 * 0.3)).x
        });
        let eop = if use_eop {
            Some(EarthOrientation::shipped())
        } else {
            None
        };
        let full = per_call_ns(200, |i| {
            dcm_itrf_gcrf(&t0.plus_seconds(i as f64 * 10.0), eop)[(0, 1)]
        });
        eprintln!(
            "use_eop={use_eop}: cached {cached:.0} ns/call (10 s steps, node refreshes included), \
             steady {steady:.0} ns/call, omega_earth_gcrf {omega:.0} ns/call, full model {full:.0} ns/call"
        );
    }
}

//! Per-call cost of the environment models (release build):
//! `cargo run --release -p deorbit-core --example bench_models`. Prints JSON.
//! Inputs vary per call (positions on a LEO ring) so nothing is cached between calls.

use deorbit_core::environment::atmosphere::{Atmosphere, Nrlmsise00, Us76};
use deorbit_core::environment::gravity::{Gravity, GravityModel};
use deorbit_core::environment::magnetic::{Igrf, IgrfGeneration, MagneticField};
use deorbit_core::environment::space_weather::SpaceWeatherAt;
use deorbit_core::frames::TerrestrialFrame;
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use std::hint::black_box;
use std::time::Instant;

fn ring(n: usize) -> Vec<Vector3> {
    (0..n)
        .map(|k| {
            let u = k as f64 * 0.001_7;
            let r = 6.778e6 + 1.0e4 * (k as f64 * 0.37).sin();
            Vector3::new(r * u.cos(), r * u.sin() * 0.62, r * u.sin() * 0.78)
        })
        .collect()
}

/// Best of `reps` timings of `n` calls, in ns per call.
fn time_ns(n: usize, reps: usize, mut f: impl FnMut(usize) -> f64) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t0 = Instant::now();
        let mut acc = 0.0;
        for k in 0..n {
            acc += f(k);
        }
        black_box(acc);
        best = best.min(t0.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    best
}

fn main() {
    let n = 200_000;
    let pts = ring(n);
    let epoch = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
    let igrf = Igrf::new(IgrfGeneration::Igrf14);
    let igrf_ns = time_ns(n, 5, |k| igrf.field_itrf_T(&epoch, &pts[k]).x);
    let msis = Nrlmsise00::new();
    let sw = SpaceWeatherAt {
        f107: 150.0,
        f107a: 150.0,
        ap_daily: 4.0,
        ap_history: None,
    };
    let msis_ns = time_ns(n, 5, |k| {
        let e = epoch.plus_seconds(k as f64);
        msis.density_kg_m3(&e, &pts[k], 400.0e3 + (k % 1000) as f64 * 100.0, &sw)
    });
    let us76 = Us76::new();
    let us76_ns = time_ns(n, 5, |k| {
        us76.density_at_altitude(100.0e3 + (k % 9000) as f64 * 100.0)
            .unwrap_or(0.0)
    });
    let g = Gravity::new(GravityModel::J4);
    let pole = Vector3::new(1e-3, -2e-3, 1.0).normalize();
    let j4_ns = time_ns(n, 5, |k| g.acceleration(&pts[k], &pole).x);
    let mut frame = TerrestrialFrame::new(true);
    let frame_ns = time_ns(n, 5, |k| {
        frame.dcm_itrf_gcrf(&epoch.plus_seconds(k as f64 * 0.5))[(0, 1)]
    });
    println!(
        "{{\"igrf14_degree13_ns\": {igrf_ns:.1}, \"nrlmsise00_ns\": {msis_ns:.1}, \"us76_ns\": {us76_ns:.1}, \
         \"j2_j4_ns\": {j4_ns:.1}, \"itrf_gcrf_cached_ns\": {frame_ns:.1}}}"
    );
}

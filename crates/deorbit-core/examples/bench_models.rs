//! Per-call cost of the environment models, frames and small dense linear algebra (release build):
//! `cargo run --release -p deorbit-core --example bench_models`. Prints one JSON line (the last
//! line of the output, read by benchmarks/run_benchmarks.py). Inputs vary per call (positions on a
//! LEO ring, advancing epochs) so nothing is cached between calls unless the figure says so.

use deorbit_core::environment::atmosphere::nrlmsise00::MsisInput;
use deorbit_core::environment::atmosphere::{Atmosphere, Nrlmsise00, Us76};
use deorbit_core::environment::gravity::{Gravity, GravityModel};
use deorbit_core::environment::magnetic::{Igrf, IgrfGeneration, MagneticField};
use deorbit_core::environment::space_weather::SpaceWeatherAt;
use deorbit_core::frames::{dcm_itrf_gcrf, EarthOrientation, TerrestrialFrame};
use deorbit_core::linalg::{care, expm};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use nalgebra::DMatrix;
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

/// gtd7d per call at fixed altitudes (latitude varies per call), as "altitude_km": ns.
fn msis_by_altitude(msis: &Nrlmsise00) -> String {
    let n = 50_000;
    let mut parts = Vec::new();
    for alt_km in [50.0, 100.0, 200.0, 350.0, 500.0, 800.0] {
        let mut input = MsisInput {
            doy: 172.0,
            sec: 29000.0,
            alt_km,
            g_lat_deg: 60.0,
            g_lon_deg: -70.0,
            lst_h: 16.0,
            f107a: 150.0,
            f107: 150.0,
            ap: 4.0,
            ap_array: None,
        };
        let ns = time_ns(n, 5, |k| {
            input.g_lat_deg = -60.0 + (k % 120) as f64;
            msis.gtd7d(black_box(&input)).map(|o| o.d[5]).unwrap_or(0.0)
        });
        parts.push(format!("\"{alt_km:.0}\": {ns:.1}"));
    }
    format!("{{{}}}", parts.join(", "))
}

/// GCRF→ITRF costs with and without EOP: cached rotation over 10 s steps (hourly node refreshes
/// included), steady state within one node interval (0.3 s steps), the Earth-rotation vector, and
/// the full IAU model without caching.
fn frame_costs(epoch: &Epoch) -> String {
    black_box(dcm_itrf_gcrf(epoch, Some(EarthOrientation::shipped())));
    let n = 100_000;
    let mut parts = Vec::new();
    for use_eop in [false, true] {
        let mut frame = TerrestrialFrame::new(use_eop);
        let cached = time_ns(n, 3, |k| {
            frame.dcm_itrf_gcrf(&epoch.plus_seconds(k as f64 * 10.0))[(0, 1)]
        });
        let mut frame = TerrestrialFrame::new(use_eop);
        let _ = frame.dcm_itrf_gcrf(epoch);
        let steady = time_ns(n, 3, |k| {
            frame.dcm_itrf_gcrf(&epoch.plus_seconds(k as f64 * 0.3))[(0, 1)]
        });
        let mut frame = TerrestrialFrame::new(use_eop);
        let omega = time_ns(n, 3, |k| {
            frame
                .omega_earth_gcrf(&epoch.plus_seconds(k as f64 * 0.3))
                .x
        });
        let eop = use_eop.then(EarthOrientation::shipped);
        let full = time_ns(200, 3, |k| {
            dcm_itrf_gcrf(&epoch.plus_seconds(k as f64 * 10.0), eop)[(0, 1)]
        });
        let key = if use_eop { "eop" } else { "no_eop" };
        parts.push(format!(
            "\"{key}\": {{\"cached_10s_steps_ns\": {cached:.1}, \"steady_ns\": {steady:.1}, \
             \"omega_earth_gcrf_ns\": {omega:.1}, \"full_model_ns\": {full:.1}}}"
        ));
    }
    format!("{{{}}}", parts.join(", "))
}

/// A 4×4 in-plane relative-motion system (non-dimensional Schweighart–Sedwick form, one input) and
/// a 6×6 one with two inputs: expm per call (ns) and CARE per call (µs).
fn linalg_costs() -> String {
    let c = 1.0015_f64;
    let a4 = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            1.0, //
            5.0 * c * c - 2.0,
            0.0,
            0.0,
            2.0 * c, //
            0.0,
            0.0,
            -2.0 * c,
            0.0,
        ],
    );
    let b4 = DMatrix::from_column_slice(4, 1, &[0.0, 0.0, 0.0, -0.05]);
    let q4 = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[0.0, 1e6, 0.0, 0.0]));
    let r4 = DMatrix::from_element(1, 1, 1e8);
    // Pseudo-random entries in [−1, 1) (an LCG; a sin(αi + βj) pattern would be rank 2).
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    let a6 = DMatrix::from_fn(6, 6, |_, _| 1.5 * rnd());
    let b6 = DMatrix::from_fn(6, 2, |_, _| rnd());
    let q6 = DMatrix::<f64>::identity(6, 6);
    let r6 = DMatrix::<f64>::identity(2, 2);
    let expm4 = time_ns(20_000, 5, |k| {
        expm(&(&a4 * (1.0 + k as f64 * 1e-6))).unwrap()[(0, 1)]
    });
    let expm6 = time_ns(20_000, 5, |k| {
        expm(&(&a6 * (1.0 + k as f64 * 1e-6))).unwrap()[(0, 1)]
    });
    let care4 = time_ns(1000, 5, |k| {
        care(&a4, &(&b4 * (1.0 + k as f64 * 1e-6)), &q4, &r4)
            .unwrap()
            .k[(0, 1)]
    });
    let care6 = time_ns(1000, 5, |k| {
        care(&a6, &(&b6 * (1.0 + k as f64 * 1e-6)), &q6, &r6)
            .unwrap()
            .k[(0, 1)]
    });
    format!(
        "{{\"expm_4x4_ns\": {expm4:.0}, \"expm_6x6_ns\": {expm6:.0}, \"care_4x4_us\": {:.1}, \
         \"care_6x6_us\": {:.1}}}",
        care4 * 1e-3,
        care6 * 1e-3
    )
}

fn main() {
    let n = 200_000;
    let pts = ring(n);
    let epoch = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
    let igrf = Igrf::new(IgrfGeneration::Igrf14);
    let igrf_ns = time_ns(n, 5, |k| igrf.field_itrf_T(&epoch, &pts[k]).x);
    let snapshot = igrf.snapshot(&epoch).unwrap();
    let igrf_snapshot_ns = time_ns(n, 5, |k| snapshot.field_itrf_T(&pts[k]).x);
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
    let msis_alt = msis_by_altitude(&msis);
    let frames = frame_costs(&epoch);
    let linalg = linalg_costs();
    println!(
        "{{\"igrf14_degree13_ns\": {igrf_ns:.1}, \"nrlmsise00_ns\": {msis_ns:.1}, \"us76_ns\": {us76_ns:.1}, \
         \"j2_j4_ns\": {j4_ns:.1}, \"itrf_gcrf_cached_ns\": {frame_ns:.1}, \
         \"igrf14_snapshot_ns\": {igrf_snapshot_ns:.1}, \"nrlmsise00_gtd7d_by_altitude_km_ns\": {msis_alt}, \
         \"itrf_gcrf\": {frames}, \"linalg\": {linalg}}}"
    );
}

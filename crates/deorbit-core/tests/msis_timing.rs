//! Per-call cost of NRLMSISE-00 (printed, never asserted). Run in release:
//! `cargo test -p deorbit-core --release --test msis_timing -- --ignored --nocapture`

use std::hint::black_box;
use std::time::Instant;

use deorbit_core::environment::atmosphere::nrlmsise00::{MsisInput, Nrlmsise00};
use deorbit_core::environment::atmosphere::Atmosphere;
use deorbit_core::environment::space_weather::SpaceWeatherAt;
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;

/// CPU time of this thread (Linux schedstat), so that a busy machine does not inflate the
/// figures; wall time elsewhere.
fn clock_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|t| {
            t.split_whitespace()
                .next()
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map(|ns| ns * 1e-9)
        .unwrap_or_else(|| {
            static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
            START.get_or_init(Instant::now).elapsed().as_secs_f64()
        })
}

#[test]
#[ignore]
fn per_call_time() {
    let model = Nrlmsise00::new();
    let n = 200_000;
    for alt in [50.0, 100.0, 200.0, 350.0, 500.0, 800.0] {
        let mut input = MsisInput {
            doy: 172.0,
            sec: 29000.0,
            alt_km: alt,
            g_lat_deg: 60.0,
            g_lon_deg: -70.0,
            lst_h: 16.0,
            f107a: 150.0,
            f107: 150.0,
            ap: 4.0,
            ap_array: None,
        };
        let t0 = clock_s();
        let mut acc = 0.0;
        for i in 0..n {
            input.g_lat_deg = -60.0 + (i % 120) as f64;
            acc += model.gtd7d(black_box(&input)).unwrap().d[5];
        }
        let dt = (clock_s() - t0) / n as f64;
        println!("gtd7d at {alt:6.1} km: {:.3} us/call ({acc:e})", dt * 1e6);
    }
    let epoch = Epoch::from_iso("2020-03-01T12:00:00Z").unwrap();
    let sw = SpaceWeatherAt::default();
    let r = Vector3::new(6_778_137.0, 10_000.0, 50_000.0);
    let t0 = clock_s();
    let mut acc = 0.0;
    for i in 0..n {
        let e = epoch.plus_seconds(i as f64);
        acc += model.density_kg_m3(black_box(&e), black_box(&r), 400_000.0, &sw);
    }
    let dt = (clock_s() - t0) / n as f64;
    println!(
        "density_kg_m3 at 400 km (incl. geodetic + epoch split): {:.3} us/call ({acc:e})",
        dt * 1e6
    );
}

//! A small sample of P2 closed-loop runs (paper's truth; random targets, node, argument of
//! latitude, lifetime 14–19 d, density-error phases and GPS noise per seed), one JSON line each:
//! `cargo run --release -p deorbit-core --example p2_sample -- N [first_seed] [frozen]`.
use deorbit_core::constants::DAY_S;
use deorbit_core::sim::p2::config::{DensityErrorKind, Knowledge, P2Config};
use deorbit_core::sim::p2::run::run_p2;
use deorbit_core::spacecraft::Rng;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: u64 = args.first().map(|s| s.parse().unwrap()).unwrap_or(5);
    let first: u64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let frozen = args.get(2).map(|s| s == "frozen").unwrap_or(false);
    for seed in first..first + n {
        let mut cfg = P2Config::default();
        let mut rng = Rng::derive(seed, 77);
        let i = cfg.orbit.inclination_rad;
        cfg.orbit.raan_rad = rng.uniform_range(0.0, std::f64::consts::TAU);
        cfg.orbit.arg_latitude_rad = rng.uniform_range(0.0, std::f64::consts::TAU);
        cfg.orbit.lifetime_s = rng.uniform_range(14.0, 19.0) * DAY_S;
        let reach = i - 1f64.to_radians();
        cfg.target.lat_rad = rng.uniform_range(-reach, reach);
        cfg.target.lon_rad = rng.uniform_range(-std::f64::consts::PI, std::f64::consts::PI);
        cfg.simulation.seed = seed;
        if frozen {
            cfg.guidance.knowledge = Knowledge::FrozenIndices;
            cfg.truth.density_error.kind = DensityErrorKind::None;
            cfg.orbit.epoch = deorbit_core::time::Epoch::from_iso("2023-03-01T00:00:00Z")
                .unwrap()
                .plus_seconds(rng.uniform_range(0.0, 300.0) * DAY_S);
        }
        let t0 = Instant::now();
        match run_p2(&cfg, &mut |_| true) {
            Ok(out) => {
                let s = &out.summary;
                println!(
                    "{{\"seed\": {seed}, \"guidance_error_km\": {:.3}, \"internal_km\": {:.3}, \"converged\": {}, \"tracking_120_km\": {:.3}, \"max_pos_err_km\": {:.3}, \"miss_target_km\": {:.3}, \"motor_on\": {:.4}, \"refreshes\": {}, \"props\": {}, \"guidance_s\": {:.2}, \"wall_s\": {:.2}, \"start_alt_km\": {:.1}}}",
                    s.guidance_error_m / 1e3,
                    s.guidance_internal_error_m / 1e3,
                    s.guidance_converged,
                    s.tracking_error_m_at_deorbit_altitude.unwrap_or(f64::NAN) / 1e3,
                    s.max_position_error_m / 1e3,
                    s.reentry_miss_target_m.unwrap_or(f64::NAN) / 1e3,
                    s.motor_on_fraction,
                    s.refreshes,
                    s.guidance_propagations,
                    s.guidance_compute_s,
                    t0.elapsed().as_secs_f64(),
                    s.start_altitude_m / 1e3
                );
            }
            Err(e) => println!("{{\"seed\": {seed}, \"error\": \"{e}\"}}"),
        }
    }
}

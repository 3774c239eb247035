//! One P2 closed-loop run with the defaults (paper's truth): `cargo run --release -p deorbit-core
//! --example p2_run -- [seed] [lat_deg] [lon_deg] [knowledge]`.
use deorbit_core::sim::p2::config::{Knowledge, P2Config};
use deorbit_core::sim::p2::run::run_p2;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut cfg = P2Config::default();
    if let Some(s) = args.first() {
        cfg.simulation.seed = s.parse().unwrap();
    }
    if let Some(s) = args.get(1) {
        cfg.target.lat_rad = s.parse::<f64>().unwrap().to_radians();
    }
    if let Some(s) = args.get(2) {
        cfg.target.lon_rad = s.parse::<f64>().unwrap().to_radians();
    }
    if args.get(3).map(|s| s == "frozen").unwrap_or(false) {
        cfg.guidance.knowledge = Knowledge::FrozenIndices;
    }
    let t0 = Instant::now();
    let out = run_p2(&cfg, &mut |_| true).unwrap();
    let s = &out.summary;
    println!("{}", serde_json::to_string_pretty(s).unwrap());
    for it in &out.guidance.iterations {
        println!(
            "{:3} {:8} t0 {:6.2} d err {:10.3} km",
            it.iteration,
            it.kind,
            it.epoch_offset_s / 86400.0,
            it.error_m / 1e3
        );
    }
    println!("wall {:.2} s", t0.elapsed().as_secs_f64());
}

//! One P2 closed-loop run with the defaults (paper's truth): `cargo run --release -p deorbit-core
//! --example p2_run -- [seed] [lat_deg] [lon_deg] [knowledge]`.
use deorbit_core::sim::p2::config::{position_atol_m, Knowledge, P2Config};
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
    if std::env::var("NO_REFRESH").is_ok() {
        cfg.refresh.enabled = false;
    }
    if let Ok(h) = std::env::var("ALT_KM") {
        cfg.orbit.altitude_m = Some(h.parse::<f64>().unwrap() * 1e3);
    }
    if let Ok(r) = std::env::var("GRTOL") {
        cfg.guidance.rtol = r.parse().unwrap();
        cfg.guidance.atol_m = position_atol_m(cfg.guidance.rtol);
    }
    let env = |k: &str| std::env::var(k).ok().map(|v| v.parse::<f64>().unwrap());
    if let Some(v) = env("RAAN_DEG") {
        cfg.orbit.raan_rad = v.to_radians();
    }
    if let Some(v) = env("U_DEG") {
        cfg.orbit.arg_latitude_rad = v.to_radians();
    }
    if let Some(v) = env("LIFE_D") {
        cfg.orbit.lifetime_s = v * 86400.0;
    }
    if let Some(v) = env("EPOCH_OFFSET_D") {
        cfg.orbit.epoch = deorbit_core::time::Epoch::from_iso("2015-01-01T00:00:00Z")
            .unwrap()
            .plus_seconds(v * 86400.0);
    }
    if std::env::var("GUIDANCE_ONLY").is_ok() {
        cfg.simulation.closed_loop = false;
    }
    let t0 = Instant::now();
    let mut last = -1.0;
    let out = run_p2(&cfg, &mut |f| {
        if f - last >= 0.02 {
            eprintln!("{:6.3} {:.1} s", f, t0.elapsed().as_secs_f64());
            last = f;
        }
        true
    })
    .unwrap();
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
    if let Some(se) = &out.series {
        let n = se.t_s.len();
        for k in (0..n).step_by((n / 40).max(1)) {
            let d = se.dr_m[k];
            println!(
                "t {:7.2} h dr [{:9.1} {:9.1} {:7.1}] est [{:9.1} {:9.1}] eps {:6.3}/{:6.3} cb g {:.4} c {:.4} a {:.4}",
                se.t_s[k] / 3600.0, d[0], d[1], d[2], se.est[k][0], se.est[k][1],
                se.density_error[k], se.density_error_est[k],
                se.cb_guidance_m2_kg[k], se.cb_command_m2_kg[k], se.cb_actual_m2_kg[k]
            );
        }
    }
    println!("wall {:.2} s", t0.elapsed().as_secs_f64());
}

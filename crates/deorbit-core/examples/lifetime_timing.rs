//! Times averaged decays of one case on a set of CSSI tables (the profile of a lifetime campaign):
//! `cargo run --release -p deorbit-core --example lifetime_timing -- CASE.json [N]`, where CASE.json
//! holds `{"epoch": ISO, "r": [..], "v": [..], "paths": [CSSI files], "cb": C_b (optional)}`.
//! Prints the CPU time per decay, the steps and density evaluations, and the lifetimes. Decay k uses
//! the table k mod (number of tables) and the C_b `cb` × (0.9 + 0.2 (k mod 7)/6) (decay 0: 0.9 cb).
//! Environment: NODES (ring nodes), RTOL, MAXSTEP (days), MAXDAYS (horizon), STEPS=k (print decay
//! k's records), METHOD=numerical (the numerical propagator instead of the averaged one).
use deorbit_core::constants::DAY_S;
use deorbit_core::lifetime::{predict_decay, DecayConfig, DecayMethod};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&args[1]).expect("case file")).expect("json");
    let n: usize = args.get(2).map(|s| s.parse().expect("N")).unwrap_or(50);
    let v3 = |k: &str| {
        let a = case[k].as_array().expect("vector");
        Vector3::new(
            a[0].as_f64().unwrap(),
            a[1].as_f64().unwrap(),
            a[2].as_f64().unwrap(),
        )
    };
    let epoch = Epoch::from_iso(case["epoch"].as_str().unwrap()).unwrap();
    let texts: Vec<String> = case["paths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| std::fs::read_to_string(p.as_str().unwrap()).unwrap())
        .collect();
    let cb = case["cb"].as_f64().unwrap_or(0.06784);
    let nodes = std::env::var("NODES").ok().map(|s| s.parse().unwrap());
    let rtol: Option<f64> = std::env::var("RTOL").ok().map(|s| s.parse().unwrap());
    let mut lifetimes = Vec::new();
    let (mut steps, mut evals, mut nsteps) = (0, 0, 0);
    let t0 = Instant::now();
    for k in 0..n {
        let mut cfg = DecayConfig::new(
            epoch,
            v3("r"),
            v3("v"),
            cb * (0.9 + 0.2 * (k % 7) as f64 / 6.0),
        );
        cfg.method = match std::env::var("METHOD").as_deref() {
            Ok("numerical") => DecayMethod::Numerical,
            _ => DecayMethod::Averaged,
        };
        cfg.space_weather_text = Some(texts[k % texts.len()].clone());
        cfg.averaged_nodes = nodes;
        if let Some(r) = rtol {
            cfg.averaged_rtol = r;
        }
        if let Ok(m) = std::env::var("MAXDAYS") {
            cfg.max_duration_s = m.parse::<f64>().unwrap() * DAY_S;
        }
        if let Ok(m) = std::env::var("MAXSTEP") {
            cfg.averaged_max_step_s = m.parse::<f64>().unwrap() * DAY_S;
        }
        let out = predict_decay(&cfg, &mut |_| true).unwrap();
        if let Ok(j) = std::env::var("STEPS") {
            if j.parse::<usize>().ok() == Some(k) {
                eprintln!("handover {:?} d", out.handover_time_s.map(|t| t / DAY_S));
                for k in 0..out.t_s.len() {
                    eprintln!(
                        "{:.4} {:.5} {:.5} {:.5}",
                        out.t_s[k] / DAY_S,
                        out.mean_altitude_km[k],
                        out.perigee_km[k],
                        out.apogee_km[k]
                    );
                }
            }
        }
        lifetimes.push(out.reentry_time_s.map(|t| t / DAY_S));
        steps += out.averaged_steps;
        evals += out.averaged_density_evals;
        nsteps += out.numerical_steps;
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{{\"ms_per_decay\": {:.3}, \"averaged_steps\": {:.1}, \"density_evals\": {:.0}, \"numerical_steps\": {:.1}, \"lifetimes_days\": {:?}}}",
        1e3 * dt / n as f64,
        steps as f64 / n as f64,
        evals as f64 / n as f64,
        nsteps as f64 / n as f64,
        lifetimes
    );
}

//! Times the P1 electrospray run (nominal scenario) for a given number of days:
//! `cargo run --release -p deorbit-core --example p1_timing -- 2`.

use deorbit_core::constants::{DAY_S, MU_EARTH_M3_S2, R_EARTH_EQ_M};
use deorbit_core::frames::KeplerElements;
use deorbit_core::sim::p1::{simulate_p1, P1Config};
use deorbit_core::sim::InitialState;
use deorbit_core::time::Epoch;
use std::time::Instant;

fn main() {
    let days: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2.0);
    let reps: usize = std::env::args()
        .nth(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    let el = KeplerElements {
        a_m: R_EARTH_EQ_M + 900.0e3,
        e: 1e-3,
        i_rad: 65f64.to_radians(),
        raan_rad: 45f64.to_radians(),
        argp_rad: 90f64.to_radians(),
        ta_rad: 45f64.to_radians(),
    };
    let (r, v) = el.to_state(MU_EARTH_M3_S2).expect("elements");
    let mut cfg = P1Config::new(InitialState::new(
        Epoch::from_iso("2018-01-01T00:00:00Z").expect("epoch"),
        r,
        v,
    ));
    cfg.simulation.duration_s = days * DAY_S;
    let mut best = f64::INFINITY;
    let mut perigee = 0.0;
    for _ in 0..reps {
        let t0 = Instant::now();
        let res = simulate_p1(&cfg, &mut |_| true).expect("run");
        best = best.min(t0.elapsed().as_secs_f64());
        perigee = res.summary.final_perigee_altitude_m;
    }
    println!("{{\"days\": {days}, \"best_s\": {best:.4}, \"final_perigee_m\": {perigee:.6}}}");
}

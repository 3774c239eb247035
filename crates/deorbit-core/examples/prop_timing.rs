//! Times the 14-day J2 + NRLMSISE-00 propagation of the benchmarks (rtol 2e-11):
//! `cargo run --release -p deorbit-core --example prop_timing`.
use deorbit_core::constants::{DAY_S, MU_EARTH_M3_S2};
use deorbit_core::dynamics::BallisticSchedule;
use deorbit_core::frames::KeplerElements;
use deorbit_core::sim::{propagate, PropagationConfig};
use deorbit_core::time::Epoch;
use std::time::Instant;

fn main() {
    let el = KeplerElements {
        a_m: 6778.137e3,
        e: 0.0,
        i_rad: 51.6f64.to_radians(),
        raan_rad: 0.0,
        argp_rad: 0.0,
        ta_rad: 0.0,
    };
    let (r, v) = el.to_state(MU_EARTH_M3_S2).unwrap();
    let e = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
    let mut cfg = PropagationConfig::new(e, r, v, 14.0 * DAY_S);
    cfg.atmosphere = deorbit_core::environment::atmosphere::AtmosphereModel::Nrlmsise00;
    cfg.ballistic = BallisticSchedule::from_cd_area_mass(2.2, 0.05, 2.6).unwrap();
    cfg.output_step_s = 14.0 * DAY_S;
    cfg.rtol = 2e-11;
    cfg.atol_m = 2e-5;
    let t0 = Instant::now();
    let res = propagate(&cfg).unwrap();
    println!(
        "{{\"s\": {:.4}, \"steps\": {}, \"x\": {:.6}}}",
        t0.elapsed().as_secs_f64(),
        res.n_steps,
        res.final_state[0]
    );
}

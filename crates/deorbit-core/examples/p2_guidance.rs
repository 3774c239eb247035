//! Times one guidance generation (J2 + NRLMSISE-00, constant indices, rtol 1e-10) from a
//! circular 51.6° orbit: `cargo run --release -p deorbit-core --example p2_guidance -- [alt_km]
//! [lat_deg] [lon_deg]`.
use deorbit_core::constants::{MU_EARTH_M3_S2, R_EARTH_EQ_M};
use deorbit_core::environment::atmosphere::AtmosphereModel;
use deorbit_core::frames::KeplerElements;
use deorbit_core::sim::p2::{GuidanceGenerator, GuidanceSettings, Target};
use deorbit_core::sim::{Propagator, PropagatorSettings, SpaceWeatherConfig};
use deorbit_core::spacecraft::drag_device::DragDeviceConfig;
use deorbit_core::time::Epoch;
use std::time::Instant;

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let alt_km = args.first().copied().unwrap_or(405.0);
    let lat = args.get(1).copied().unwrap_or(30.0);
    let lon = args.get(2).copied().unwrap_or(45.0);
    let el = KeplerElements {
        a_m: R_EARTH_EQ_M + alt_km * 1e3,
        e: 0.0,
        i_rad: 51.6f64.to_radians(),
        raan_rad: 0.3,
        argp_rad: 0.0,
        ta_rad: 0.2,
    };
    let (r, v) = el.to_state(MU_EARTH_M3_S2).unwrap();
    let epoch = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
    let mut ps = PropagatorSettings::default();
    ps.environment.atmosphere = AtmosphereModel::Nrlmsise00;
    ps.environment.space_weather = SpaceWeatherConfig::Constant {
        f107: 150.0,
        f107a: 150.0,
        ap: 4.0,
        continuous_time: true,
    };
    let mut prop = Propagator::new(&ps, &epoch, &epoch.plus_seconds(60.0 * 86400.0)).unwrap();
    let dev = DragDeviceConfig::default();
    let mut settings = GuidanceSettings::default();
    if let Some(step) = args.get(3) {
        settings.record_step_s = *step;
    }
    let t0 = Instant::now();
    let mut progress = |_f: f64| true;
    let mut g = GuidanceGenerator::new(
        &mut prop,
        &settings,
        epoch,
        &r,
        &v,
        Target {
            lat_rad: lat.to_radians(),
            lon_rad: lon.to_radians(),
        },
        (dev.cb_min(), dev.cb_max()),
        &mut progress,
    )
    .unwrap();
    let res = g.generate(&r, &v).unwrap();
    let dt = t0.elapsed().as_secs_f64();
    drop(g);
    let sched = deorbit_core::sim::p2::guidance::profile_schedule(&res.profile).unwrap();
    for seg in &res.profile {
        println!(
            "seg {:12.3} {:12.3} {:.6}",
            seg.start_s, seg.end_s, seg.cb_m2_kg
        );
    }
    for step in [None, Some(60.0)] {
        let rr = prop
            .run(&deorbit_core::sim::PropagationRequest {
                epoch,
                r0_gcrf_m: r,
                v0_gcrf_m_s: v,
                drag_work0_J_kg: 0.0,
                duration_s: res.reentry_s + 86400.0,
                ballistic: sched.clone(),
                stop_altitude_m: Some(120e3),
                stop_drag_work_J_kg: None,
                output_step_s: step,
            })
            .unwrap();
        println!(
            "replay reentry {:.4} vs generator {:.4}",
            rr.reentry_time_s.unwrap(),
            res.reentry_s
        );
    }
    for it in &res.iterations {
        println!(
            "{:3} {:8} t0 {:7.2} d  err {:10.3} km  cb {:.5} {:.5}  deorbit {:7.3} d  pred {:?}",
            it.iteration,
            it.kind,
            it.epoch_offset_s / 86400.0,
            it.error_m / 1e3,
            it.cb1_m2_kg,
            it.cb2_m2_kg,
            it.deorbit_s / 86400.0,
            it.predicted_error_m
                .map(|e| (e / 1e3 * 1000.0).round() / 1000.0)
        );
    }
    println!(
        "{{\"s\": {dt:.3}, \"propagations\": {}, \"error_km\": {:.3}, \"converged\": {}, \"segments\": {}}}",
        res.propagations,
        res.error_m / 1e3,
        res.converged,
        res.profile.len()
    );
}

//! P2 guidance generation and tracking on the real propagator (US76 for speed: the algorithm
//! does not depend on the atmosphere model): convergence, the start altitude from the lifetime,
//! drag-work enforcement, the energy-level stop, and the LQR along a descent.

use deorbit_core::constants::{DAY_S, MU_EARTH_M3_S2, OMEGA_EARTH_RAD_S, R_EARTH_EQ_M};
use deorbit_core::dynamics::BallisticSchedule;
use deorbit_core::environment::atmosphere::AtmosphereModel;
use deorbit_core::environment::atmosphere::{Atmosphere, Us76};
use deorbit_core::gnc::schweighart_sedwick::{GuidancePoint, SsModel};
use deorbit_core::gnc::tracking::lqr_gain;
use deorbit_core::sim::p2::config::{DensityErrorKind, P2Config};
use deorbit_core::sim::p2::run::{
    circular_state, run_guidance, start_altitude_m, start_altitude_m_with,
};
use deorbit_core::sim::propagate::StopReason;
use deorbit_core::sim::{PropagationRequest, Propagator, PropagatorSettings};
use deorbit_core::Vector3;

/// A quick case: US76, a 5-day lifetime, half-day steps.
fn quick_config() -> P2Config {
    let mut cfg = P2Config::default();
    cfg.truth.environment.atmosphere = AtmosphereModel::Us76;
    cfg.truth.density_error.kind = DensityErrorKind::None;
    cfg.orbit.lifetime_s = 5.0 * DAY_S;
    cfg.orbit.raan_rad = 0.4;
    cfg.orbit.arg_latitude_rad = 1.1;
    cfg.target.lat_rad = (-20f64).to_radians();
    cfg.target.lon_rad = 120f64.to_radians();
    cfg.guidance.settings.step_s = 0.5 * DAY_S;
    cfg.guidance.settings.min_lifetime_s = 1.0 * DAY_S;
    cfg.guidance.settings.max_horizon_s = 20.0 * DAY_S;
    cfg.simulation.closed_loop = false;
    cfg
}

/// A propagator with the case's (truth = guidance) model over 20 days.
fn propagator(cfg: &P2Config) -> Propagator {
    let settings = PropagatorSettings {
        environment: cfg.truth.environment.clone(),
        ..Default::default()
    };
    let e = cfg.orbit.epoch;
    Propagator::new(&settings, &e, &e.plus_seconds(20.0 * DAY_S)).unwrap()
}

#[test]
fn guidance_converges_and_its_profile_is_flyable() {
    let cfg = quick_config();
    let out = run_guidance(&cfg, &mut |_| true).unwrap();
    let g = &out.guidance;
    assert!(g.converged, "{:?}", g.iterations);
    assert!(g.error_m < cfg.guidance.settings.stop_error_m);
    assert!(g.propagations <= 20, "{} propagations", g.propagations);
    // The profile covers [0, re-entry] without gaps, inside the device's range.
    assert_eq!(g.profile[0].start_s, 0.0);
    for w in g.profile.windows(2) {
        assert!((w[1].start_s - w[0].end_s).abs() < 1e-6);
    }
    assert!((g.profile.last().unwrap().end_s - g.reentry_s).abs() < 1e-6);
    // Every planned C_b lies in the planning range: the device's range less the tracking margin
    // and the density margin δ (by default 0.3: C_b ≤ 0.7 C_b,max, so a 30 % density deficit
    // can still be made up at the top).
    let s_ = &cfg.guidance.settings;
    assert_eq!(s_.tracking_density_margin, 0.3);
    let range = cfg.device.cb_max() - cfg.device.cb_min();
    let hi = (cfg.device.cb_max() - s_.tracking_margin * range)
        .min(cfg.device.cb_max() * (1.0 - s_.tracking_density_margin));
    let lo = (cfg.device.cb_min() + s_.tracking_margin * range)
        .max(cfg.device.cb_min() * (1.0 + s_.tracking_density_margin));
    for s in &g.profile {
        assert!(
            s.cb_m2_kg >= lo - 1e-12 && s.cb_m2_kg <= hi + 1e-12,
            "{s:?} outside [{lo}, {hi}]"
        );
    }
    // The errors shrink: the last is the smallest.
    let last = g.iterations.last().unwrap().error_m;
    assert!(g.iterations.iter().all(|it| it.error_m >= last));
    // Replaying the profile as a time schedule reproduces the generator's re-entry (the same
    // trajectory, switched at times instead of energies) to integration noise.
    let h0 = out.summary.start_altitude_m;
    let (r, v) = circular_state(&cfg, h0).unwrap();
    let e = cfg.orbit.epoch;
    let mut prop = propagator(&cfg);
    let sched = deorbit_core::sim::p2::guidance::profile_schedule(&g.profile).unwrap();
    let res = prop
        .run(&PropagationRequest {
            epoch: e,
            r0_gcrf_m: r,
            v0_gcrf_m_s: v,
            drag_work0_J_kg: 0.0,
            duration_s: g.reentry_s + DAY_S,
            ballistic: sched,
            stop_altitude_m: Some(120e3),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })
        .unwrap();
    let dt = res.reentry_time_s.unwrap() - g.reentry_s;
    assert!(dt.abs() < 0.5, "replay re-enters {dt} s apart");
}

#[test]
fn start_altitude_gives_the_requested_lifetime() {
    let cfg = quick_config();
    let out = run_guidance(&cfg, &mut |_| true).unwrap();
    let h0 = out.summary.start_altitude_m;
    assert!(h0 > 150e3 && h0 < 400e3, "{h0}");
    let (r, v) = circular_state(&cfg, h0).unwrap();
    let e = cfg.orbit.epoch;
    let mid = 0.5 * (cfg.device.cb_min() + cfg.device.cb_max());
    let lifetime = |prop: &mut Propagator| {
        prop.run(&PropagationRequest {
            epoch: e,
            r0_gcrf_m: r,
            v0_gcrf_m_s: v,
            drag_work0_J_kg: 0.0,
            duration_s: 20.0 * DAY_S,
            ballistic: BallisticSchedule::Constant(mid),
            stop_altitude_m: Some(120e3),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })
        .unwrap()
        .reentry_time_s
        .unwrap()
    };
    let life = lifetime(&mut propagator(&cfg));
    assert!((life / cfg.orbit.lifetime_s - 1.0).abs() < 2e-3, "{life}");
    // The altitude search propagates at a looser tolerance: the lifetime it sees is the same
    // to well under its own 0.1 % convergence (≈ 7 min here).
    let loose = PropagatorSettings {
        environment: cfg.truth.environment.clone(),
        rtol: deorbit_core::sim::p2::run::START_ALTITUDE_RTOL,
        atol_m: deorbit_core::sim::p2::config::position_atol_m(
            deorbit_core::sim::p2::run::START_ALTITUDE_RTOL,
        ),
        ..Default::default()
    };
    let dt =
        lifetime(&mut Propagator::new(&loose, &e, &e.plus_seconds(20.0 * DAY_S)).unwrap()) - life;
    assert!(
        dt.abs() < 30.0,
        "lifetime {dt} s apart at the looser tolerance"
    );
}

#[test]
fn drag_work_enforcement_meets_its_target() {
    let mut cfg = quick_config();
    cfg.guidance.settings.drag_work_enforcement = true;
    cfg.guidance.settings.inner_iterations = 0;
    cfg.guidance.settings.stop_error_m = 1.0; // force committed steps
    cfg.guidance.settings.max_solves = 4;
    let out = run_guidance(&cfg, &mut |_| true).unwrap();
    let steps: Vec<_> = out
        .guidance
        .iterations
        .iter()
        .filter_map(|it| it.work_residual.zip(it.kappa))
        .collect();
    assert!(!steps.is_empty(), "{:?}", out.guidance.iterations);
    for (res, kappa) in steps {
        assert!(res.abs() <= 1e-7, "residual {res}");
        assert!((0.5..2.0).contains(&kappa), "kappa {kappa}");
    }
}

#[test]
fn propagation_stops_at_a_drag_work_level() {
    let cfg = quick_config();
    let e = cfg.orbit.epoch;
    let mut prop = propagator(&cfg);
    let (r, v) = circular_state(&cfg, 250e3).unwrap();
    let level = -2.0e5;
    let res = prop
        .run(&PropagationRequest {
            epoch: e,
            r0_gcrf_m: r,
            v0_gcrf_m_s: v,
            drag_work0_J_kg: 0.0,
            duration_s: 20.0 * DAY_S,
            ballistic: BallisticSchedule::Constant(0.1),
            stop_altitude_m: Some(120e3),
            stop_drag_work_J_kg: Some(level),
            output_step_s: None,
        })
        .unwrap();
    assert_eq!(res.stop, StopReason::DragWork);
    assert!((res.final_state[6] / level - 1.0).abs() < 1e-9);
    assert!(res.reentry_time_s.is_none());
    // A level at or above the start is refused, naming the field.
    let bad = prop.run(&PropagationRequest {
        epoch: e,
        r0_gcrf_m: r,
        v0_gcrf_m_s: v,
        drag_work0_J_kg: 0.0,
        duration_s: DAY_S,
        ballistic: BallisticSchedule::Constant(0.1),
        stop_altitude_m: None,
        stop_drag_work_J_kg: Some(1.0),
        output_step_s: None,
    });
    assert!(bad.unwrap_err().to_string().contains("stop_drag_work_J_kg"));
}

#[test]
fn lqr_closed_loop_is_stable_along_a_descent() {
    let us76 = Us76::new();
    for h_km in [400.0, 350.0, 300.0, 250.0, 200.0, 160.0, 130.0, 120.0] {
        let a = R_EARTH_EQ_M + h_km * 1e3;
        let v = (MU_EARTH_M3_S2 / a).sqrt();
        let r = Vector3::new(a, 0.0, 0.0);
        let vv = Vector3::new(0.0, v * 0.62, v * 0.78);
        let rho = us76.density_kg_m3(
            &deorbit_core::time::Epoch::from_iso("2018-01-01T00:00:00Z").unwrap(),
            &r,
            h_km * 1e3,
            &Default::default(),
        );
        let v_inf = (vv - Vector3::new(0.0, 0.0, OMEGA_EARTH_RAD_S).cross(&r)).norm();
        let model = SsModel::new(&GuidancePoint::from_state(&r, &vv, rho, v_inf).unwrap()).unwrap();
        let g = lqr_gain(&model, &[0.0, 1.0, 0.0, 0.0], 1e8).unwrap();
        let eig = g.closed_loop.complex_eigenvalues();
        for l in eig.iter() {
            assert!(l.re < 0.0, "{h_km} km: closed-loop eigenvalue {l}");
        }
    }
}

/// The guidance alone from the default model (NRLMSISE-00 on the shipped indices) for one
/// campaign case: (node, argument of latitude, lifetime d, days after 2015-01-01, target lat, lon).
fn campaign_case(case: [f64; 6]) -> deorbit_core::sim::p2::guidance::GuidanceResult {
    let [raan, u, life_d, offset_d, lat, lon] = case;
    let mut cfg = P2Config::default();
    cfg.simulation.closed_loop = false;
    cfg.orbit.raan_rad = raan.to_radians();
    cfg.orbit.arg_latitude_rad = u.to_radians();
    cfg.orbit.lifetime_s = life_d * DAY_S;
    cfg.orbit.epoch = deorbit_core::time::Epoch::from_iso("2015-01-01T00:00:00Z")
        .unwrap()
        .plus_seconds(offset_d * DAY_S);
    cfg.target.lat_rad = lat.to_radians();
    cfg.target.lon_rad = lon.to_radians();
    run_guidance(&cfg, &mut |_| true).unwrap().guidance
}

#[test]
fn targets_where_no_candidate_was_feasible_are_reached() {
    let cases = [
        // 1.8 deg inside the reach: with the swap pinned at its energy the reachable longitudes
        // form a thin wedge; after the first step nothing was feasible and the profile stalled
        // 17 920 km away. Letting the swap move finds a profile.
        [
            209.2253820346578,
            220.65689556895055,
            17.52258713563696,
            2076.104811512371,
            -49.77942057123727,
            43.40124586142181,
        ],
        // A pseudo-swap profile whose candidates were all infeasible stalled 10 592 km away;
        // other pseudo-swap places give a feasible one.
        [
            83.72588739642792,
            10.334509582961381,
            18.52080393000193,
            285.1154517354583,
            45.17598411027664,
            17.477432539646685,
        ],
        // The candidates paired arrivals with revolution counts near the old count only, so
        // every arrival more than a few hours from the old one was out of reach: nothing was
        // feasible and the profile stalled 4 419 km away. Each arrival now gets its own count.
        [
            129.86022225583247,
            195.21775175003376,
            14.205150690843334,
            2473.3807627468263,
            48.78693399275466,
            99.62632730676876,
        ],
    ];
    for case in cases {
        let g = campaign_case(case);
        assert!(
            g.converged && g.error_m < 25.0e3,
            "{case:?}: {} km after {} propagations",
            g.error_m / 1e3,
            g.propagations
        );
    }
}

#[test]
fn the_stop_is_judged_on_the_profile_replayed_as_a_time_schedule() {
    // A campaign case whose own trajectory stopped 24.64 km from the target while the same profile
    // flown as a time schedule (what the spacecraft is given) came down 26.07 km away.
    let g = campaign_case([
        103.4793336039825,
        190.3506360872404,
        17.124422247545965,
        2131.76442819051,
        -23.006957604828855,
        54.29428786129645,
    ]);
    let stop = 25.0e3;
    assert!(g.converged && g.error_m < stop, "{} km", g.error_m / 1e3);
    // Only a trajectory below the stop error is replayed, and the last replay is the result.
    for it in &g.iterations {
        if let Some(e) = it.schedule_error_m {
            assert!(it.error_m < stop, "{it:?}");
            assert!(e.is_finite());
        }
    }
    let last = g.iterations.last().unwrap();
    assert_eq!(last.schedule_error_m, Some(g.error_m));
    // The replay refused at least one stop here.
    assert!(
        g.iterations
            .iter()
            .any(|it| it.schedule_error_m.is_some_and(|e| e >= stop)),
        "{:?}",
        g.iterations
    );
}

#[test]
fn the_start_altitude_search_asks_before_each_trial_and_stops_when_told() {
    let cfg = quick_config();
    let mut asked = Vec::new();
    let h = start_altitude_m_with(&cfg, &mut |f| {
        asked.push(f);
        true
    })
    .unwrap();
    assert_eq!(h, start_altitude_m(&cfg).unwrap());
    assert!(asked.len() >= 2 && asked[0] == 0.0, "{asked:?}");
    assert!(asked.windows(2).all(|w| w[0] < w[1]) && *asked.last().unwrap() < 1.0);
    let mut calls = 0;
    let err = start_altitude_m_with(&cfg, &mut |_| {
        calls += 1;
        calls < 2
    })
    .unwrap_err();
    assert_eq!(calls, 2, "the search stops at the first refusal");
    assert!(err.to_string().contains("cancelled"), "{err}");
}

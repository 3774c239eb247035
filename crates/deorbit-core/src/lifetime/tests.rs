//! The averaged propagator against the numerical one on short lifetimes (days to weeks, so the
//! reference is cheap), and input checks. Tolerance: 2 % of the lifetime (the goal of 1 % is
//! checked over 300–800 km by scripts/lifetime_methods_table.py, docs/VALIDATION.md).

use super::*;
use crate::constants::MU_EARTH_M3_S2;
use crate::frames::KeplerElements;
use crate::time::Epoch;
use crate::Vector3;

fn state(alt_km: f64, e: f64) -> (Vector3, Vector3) {
    KeplerElements {
        a_m: crate::constants::R_EARTH_EQ_M + alt_km * 1e3,
        e,
        i_rad: 51.6f64.to_radians(),
        raan_rad: 0.4,
        argp_rad: 1.0,
        ta_rad: 0.2,
    }
    .to_state(MU_EARTH_M3_S2)
    .unwrap()
}

fn lifetime_days(alt_km: f64, e: f64, cb: f64, method: DecayMethod) -> DecayOutcome {
    let epoch = Epoch::from_iso("2019-03-01T00:00:00Z").unwrap();
    let (r, v) = state(alt_km, e);
    let mut cfg = DecayConfig::new(epoch, r, v, cb);
    cfg.method = method;
    cfg.max_duration_s = 2.0 * 365.25 * DAY_S;
    predict_decay(&cfg, &mut |_| true).unwrap()
}

#[test]
fn averaged_lifetime_agrees_with_the_numerical_one_on_short_cases() {
    for (alt_km, e, cb) in [(280.0, 0.0, 0.05), (330.0, 0.01, 0.1)] {
        let avg = lifetime_days(alt_km, e, cb, DecayMethod::Averaged);
        let num = lifetime_days(alt_km, e, cb, DecayMethod::Numerical);
        assert_eq!(avg.method, DecayMethod::Averaged);
        assert!(avg.averaged_steps > 3 && avg.handover_time_s.is_some());
        let (la, ln) = (avg.reentry_time_s.unwrap(), num.reentry_time_s.unwrap());
        let rel = la / ln - 1.0;
        eprintln!(
            "{alt_km} km e {e} C_b {cb}: averaged {:.3} d, numerical {:.3} d ({:+.2} %)",
            la / DAY_S,
            ln / DAY_S,
            100.0 * rel
        );
        assert!(ln > 2.0 * DAY_S && ln < 60.0 * DAY_S, "{} d", ln / DAY_S);
        assert!(rel.abs() < 0.02, "{:+.2} %", 100.0 * rel);
        // the mean semi-major axis never rises under drag
        for w in avg.mean_altitude_km.windows(2) {
            assert!(w[1] <= w[0] + 1e-6, "{} -> {}", w[0], w[1]);
        }
        assert!(avg.t_s.windows(2).all(|w| w[1] > w[0]));
    }
}

#[test]
fn a_long_lifetime_is_not_an_error_and_auto_picks_by_lifetime() {
    let epoch = Epoch::from_iso("2019-03-01T00:00:00Z").unwrap();
    let (r, v) = state(700.0, 0.001);
    let mut cfg = DecayConfig::new(epoch, r, v, 0.01);
    cfg.max_duration_s = 30.0 * DAY_S;
    let out = predict_decay(&cfg, &mut |_| true).unwrap();
    assert!(!out.reentered && out.reentry_time_s.is_none());
    assert_eq!(out.method, DecayMethod::Averaged);
    assert!(!out.horizon_limited_by_table);
    assert!((out.t_s.last().unwrap() - 30.0 * DAY_S).abs() < 1.0);
    // a lifetime of days: auto reports the numerical propagator
    let auto = lifetime_days(280.0, 0.0, 0.05, DecayMethod::Auto);
    assert_eq!(auto.method, DecayMethod::Numerical);
    // past the table's end the horizon is cut, and said
    cfg.max_duration_s = 150.0 * 365.25 * DAY_S;
    cfg.ballistic_coefficient_m2_kg = 1e-4;
    cfg.record_step_s = Some(365.25 * DAY_S);
    cfg.method = DecayMethod::Averaged;
    let far = predict_decay(&cfg, &mut |_| true).unwrap();
    assert!(!far.reentered && far.horizon_limited_by_table);
    assert!(far.horizon_s < cfg.max_duration_s);
    assert!(far.t_s.len() > 50 && far.t_s.len() < 120);
}

#[test]
fn bad_inputs_name_their_field_and_cancellation_stops() {
    let epoch = Epoch::from_iso("2019-03-01T00:00:00Z").unwrap();
    let (r, v) = state(500.0, 0.0);
    let base = DecayConfig::new(epoch, r, v, 0.02);
    let err = |f: &dyn Fn(&mut DecayConfig)| {
        let mut c = base.clone();
        f(&mut c);
        predict_decay(&c, &mut |_| true).unwrap_err().to_string()
    };
    assert!(err(&|c| c.ballistic_coefficient_m2_kg = f64::NAN).contains("ballistic_coefficient"));
    assert!(err(&|c| c.ballistic_coefficient_m2_kg = 0.0).contains("ballistic_coefficient"));
    assert!(err(&|c| c.density_scale = -1.0).contains("density_scale"));
    assert!(err(&|c| c.reentry_altitude_m = 10.0).contains("reentry_altitude_m"));
    assert!(err(&|c| c.max_duration_s = 0.0).contains("max_duration_s"));
    assert!(err(&|c| c.record_step_s = Some(-1.0)).contains("record_step_s"));
    assert!(err(&|c| c.v0_gcrf_m_s *= 2.0).contains("v_gcrf_m_s"));
    assert!(err(&|c| c.r0_gcrf_m = Vector3::new(1.0, 0.0, 0.0)).contains("r_gcrf_m"));
    let low = |c: &mut DecayConfig| {
        c.r0_gcrf_m *= (crate::constants::R_EARTH_EQ_M + 250e3) / c.r0_gcrf_m.norm();
        c.reentry_altitude_m = 280.0e3;
    };
    assert!(err(&low).contains("below the initial"));
    let e = err(&|c| c.epoch = Epoch::from_iso("1940-01-01T00:00:00Z").unwrap());
    assert!(e.contains("epoch"), "{e}");
    let mut c = base.clone();
    c.method = DecayMethod::Numerical;
    let e = predict_decay(&c, &mut |_| false).unwrap_err().to_string();
    assert!(e.contains("cancelled"), "{e}");
}

/// The perigee height of a decay's records at `t`, linear between the records around it (None
/// where `t` is not after the first record and at or before the last).
fn perigee_at(out: &DecayOutcome, t: f64) -> Option<f64> {
    let k = out.t_s.partition_point(|x| *x < t);
    if k == 0 || k >= out.t_s.len() {
        return None;
    }
    let f = (t - out.t_s[k - 1]) / (out.t_s[k] - out.t_s[k - 1]);
    Some(out.perigee_km[k - 1] + f * (out.perigee_km[k] - out.perigee_km[k - 1]))
}

#[test]
fn the_averaged_eccentricity_circles_the_frozen_one_as_the_numerical_does() {
    // 1000 km, e = 0.01, sun-synchronous inclination, next to no drag: over half the
    // apsidal period (≈ 132 days) J3 moves the perigee height by up to ≈ 7 km (the eccentricity vector
    // circles the frozen eccentricity, ≈ 0.001, not the origin); the averaged perigee must follow
    // the numerical one's (J2–J4), revolution by revolution
    let epoch = Epoch::from_iso("2019-03-01T00:00:00Z").unwrap();
    let (r, v) = KeplerElements {
        a_m: crate::constants::R_EARTH_EQ_M + 1000e3,
        e: 0.01,
        i_rad: 97.8f64.to_radians(),
        raan_rad: 0.4,
        argp_rad: 0.0,
        ta_rad: 0.2,
    }
    .to_state(MU_EARTH_M3_S2)
    .unwrap();
    let run = |method| {
        let mut cfg = DecayConfig::new(epoch, r, v, 1e-5);
        cfg.method = method;
        cfg.max_duration_s = 66.0 * DAY_S;
        predict_decay(&cfg, &mut |_| true).unwrap()
    };
    let (avg, num) = (run(DecayMethod::Averaged), run(DecayMethod::Numerical));
    let swing = num
        .perigee_km
        .iter()
        .map(|p| p - num.perigee_km[0])
        .fold(0.0f64, |m, d| if d.abs() > m.abs() { d } else { m });
    assert!(swing.abs() > 5.0, "numerical perigee moved {swing} km");
    // at the averaged steps (days apart), against the numerical records (one per revolution)
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for (t, pa) in avg.t_s.iter().zip(&avg.perigee_km).skip(1) {
        let Some(pn) = perigee_at(&num, *t) else {
            continue;
        };
        worst = worst.max((pa - pn).abs());
        compared += 1;
    }
    assert!(compared >= 1);
    eprintln!(
        "numerical perigee swing {swing:+.2} km; averaged within {worst:.3} km at {compared} steps"
    );
    assert!(worst < 0.1, "averaged perigee off by {worst} km");
}

#[test]
fn the_averaged_moon_and_sun_move_a_gto_perigee_as_the_numerical_do() {
    // a geostationary transfer orbit (250 × 35 786 km, 28.5°), next to no drag: in 30 days the
    // Moon and the Sun move its perigee height by kilometres; the averaged perigee (their secular
    // rates) must follow the numerical one (their pull), and without them it must not
    let epoch = Epoch::from_iso("2021-06-01T00:00:00Z").unwrap();
    let (rp, ra) = (
        crate::constants::R_EARTH_EQ_M + 250e3,
        crate::constants::R_EARTH_EQ_M + 35_786e3,
    );
    let (r, v) = KeplerElements {
        a_m: 0.5 * (rp + ra),
        e: (ra - rp) / (ra + rp),
        i_rad: 28.5f64.to_radians(),
        raan_rad: 1.0,
        argp_rad: 2.5,
        ta_rad: 0.0,
    }
    .to_state(MU_EARTH_M3_S2)
    .unwrap();
    let run = |method, third| {
        let mut cfg = DecayConfig::new(epoch, r, v, 1e-5);
        cfg.method = method;
        cfg.max_duration_s = 30.0 * DAY_S;
        cfg.third_bodies = third;
        predict_decay(&cfg, &mut |_| true).unwrap()
    };
    let num = run(DecayMethod::Numerical, None); // on by default above 2000 km
    let avg = run(DecayMethod::Averaged, None);
    let avg_off = run(DecayMethod::Averaged, Some(false));
    let at = |out: &DecayOutcome, t: f64| perigee_at(out, t).expect("within the records");
    let t_end = *num.t_s.last().unwrap();
    let (p0, p1) = (num.perigee_km[0], at(&num, t_end));
    let drift = p1 - p0;
    let (on, off) = (at(&avg, t_end) - p1, at(&avg_off, t_end) - p1);
    eprintln!(
        "numerical perigee {p0:.2} → {p1:.2} km ({drift:+.2}); averaged off by {on:+.3} km, \
         without the third bodies by {off:+.3} km"
    );
    assert!(
        drift.abs() > 3.0,
        "the third bodies moved the perigee by {drift} km only"
    );
    assert!(
        on.abs() < 0.1 * drift.abs(),
        "averaged off by {on} km of {drift}"
    );
    assert!(
        off.abs() > 0.5 * drift.abs(),
        "without them off by only {off} km of {drift}"
    );
}

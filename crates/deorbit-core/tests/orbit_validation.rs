//! Orbit-propagation validation: two-body conservation, J2 secular rates against the analytic
//! formulas, drag energy balance (E − E0 = W_d) and monotone energy decay under drag.

use deorbit_core::constants::{J2, MU_EARTH_M3_S2, R_EARTH_EQ_M};
use deorbit_core::dynamics::BallisticSchedule;
use deorbit_core::environment::atmosphere::AtmosphereModel;
use deorbit_core::environment::gravity::{Gravity, GravityModel};
use deorbit_core::frames::{KeplerElements, TerrestrialFrame};
use deorbit_core::sim::SpaceWeatherConfig as SpaceWeatherSpec;
use deorbit_core::sim::{propagate, PropagationConfig};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;

fn initial(a_m: f64, e: f64, i_deg: f64) -> (Vector3, Vector3) {
    let el = KeplerElements {
        a_m,
        e,
        i_rad: i_deg.to_radians(),
        raan_rad: 0.3,
        argp_rad: 0.5,
        ta_rad: 0.1,
    };
    el.to_state(MU_EARTH_M3_S2).unwrap()
}

fn epoch() -> Epoch {
    Epoch::from_iso("2018-01-01T00:00:00Z").unwrap()
}

#[test]
fn two_body_conserves_energy_and_angular_momentum() {
    let (r0, v0) = initial(7.0e6, 0.05, 51.6);
    let mut cfg = PropagationConfig::new(epoch(), r0, v0, 10.0 * 86_400.0);
    cfg.gravity = GravityModel::PointMass;
    cfg.rtol = 1e-12;
    cfg.atol_m = 1e-6;
    cfg.output_step_s = 600.0;
    let res = propagate(&cfg).unwrap();
    let t = &res.trajectory;
    let e0 = 0.5 * v0.norm_squared() - MU_EARTH_M3_S2 / r0.norm();
    let h0 = r0.cross(&v0);
    // DOP853 at rtol 1e-12: the global error grows about linearly over the 10 days (≈ 148 orbits);
    // observed 2.1e-11 in energy and 8.5e-12 in angular momentum at the end.
    for k in 0..t.t_s.len() {
        let r = Vector3::from(t.r_gcrf_m[k]);
        let v = Vector3::from(t.v_gcrf_m_s[k]);
        let e = 0.5 * v.norm_squared() - MU_EARTH_M3_S2 / r.norm();
        assert!(
            ((e - e0) / e0).abs() < 3e-11,
            "energy drift {} at {}",
            (e - e0) / e0,
            t.t_s[k]
        );
        assert!((r.cross(&v) - h0).norm() / h0.norm() < 3e-11);
    }
    // and the final position agrees with the Kepler solution (observed 0.1 m after 10 days; the
    // along-track error of rtol 1e-12 over 8.6e5 s)
    let el0 = KeplerElements::from_state(&r0, &v0, MU_EARTH_M3_S2).unwrap();
    let n = (MU_EARTH_M3_S2 / el0.a_m.powi(3)).sqrt();
    let m_end = el0.mean_anomaly_rad() + n * cfg.duration_s;
    let (r_kep, _) = el0
        .with_mean_anomaly(m_end)
        .to_state(MU_EARTH_M3_S2)
        .unwrap();
    let rf = Vector3::new(res.final_state[0], res.final_state[1], res.final_state[2]);
    assert!(
        (rf - r_kep).norm() < 1.0,
        "position error {} m",
        (rf - r_kep).norm()
    );
}

fn unwrap(series: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(series.len());
    let mut offset = 0.0;
    for (k, &x) in series.iter().enumerate() {
        if k > 0 {
            let d = x + offset - out[k - 1];
            if d > std::f64::consts::PI {
                offset -= std::f64::consts::TAU;
            } else if d < -std::f64::consts::PI {
                offset += std::f64::consts::TAU;
            }
        }
        out.push(x + offset);
    }
    out
}

fn slope(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let num: f64 = t.iter().zip(y).map(|(a, b)| (a - mt) * (b - my)).sum();
    let den: f64 = t.iter().map(|a| (a - mt).powi(2)).sum();
    num / den
}

#[test]
fn j2_secular_node_and_perigee_rates_match_the_analytic_formulas() {
    let (a, e, i_deg) = (7.0e6, 0.01, 51.6);
    let (r0, v0) = initial(a, e, i_deg);
    let mut cfg = PropagationConfig::new(epoch(), r0, v0, 10.0 * 86_400.0);
    cfg.gravity = GravityModel::J2;
    cfg.output_step_s = 120.0;
    cfg.use_eop = false;
    let res = propagate(&cfg).unwrap();
    let t = &res.trajectory;
    // elements about the true pole (J2 acts about it; it is ~4e-3 rad from GCRF z in 2018)
    let mut frame = TerrestrialFrame::new(false);
    let dcm = frame.dcm_itrf_gcrf(&cfg.epoch.plus_seconds(5.0 * 86_400.0));
    let pole = Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)]);
    let rot = nalgebra::Rotation3::rotation_between(&pole, &Vector3::z()).unwrap();
    let (mut raan, mut argp) = (Vec::new(), Vec::new());
    for k in 0..t.t_s.len() {
        let r = rot * Vector3::from(t.r_gcrf_m[k]);
        let v = rot * Vector3::from(t.v_gcrf_m_s[k]);
        let el = KeplerElements::from_state(&r, &v, MU_EARTH_M3_S2).unwrap();
        raan.push(el.raan_rad);
        argp.push(el.argp_rad);
    }
    let raan = unwrap(&raan);
    let argp = unwrap(&argp);
    let n = (MU_EARTH_M3_S2 / a.powi(3)).sqrt();
    let p = a * (1.0 - e * e);
    let ci = i_deg.to_radians().cos();
    let k = n * J2 * (R_EARTH_EQ_M / p).powi(2);
    let raan_dot = -1.5 * k * ci;
    let argp_dot = 0.75 * k * (5.0 * ci * ci - 1.0);
    let raan_fit = slope(&t.t_s, &raan);
    let argp_fit = slope(&t.t_s, &argp);
    // The first-order secular formulas neglect J2² terms (relative size ~J2 ≈ 1e-3) and the fit
    // of osculating elements over 10 days carries short-period residue: observed 2.7e-3 (RAAN)
    // and 6e-3 (argument of perigee, the smaller and noisier rate at e = 0.01).
    assert!(
        ((raan_fit - raan_dot) / raan_dot).abs() < 5e-3,
        "RAAN rate {raan_fit} vs {raan_dot}"
    );
    assert!(
        ((argp_fit - argp_dot) / argp_dot).abs() < 2e-2,
        "argp rate {argp_fit} vs {argp_dot}"
    );
}

fn drag_case(gravity: GravityModel) -> (PropagationConfig, deorbit_core::sim::PropagationResult) {
    let (r0, v0) = initial(deorbit_core::constants::R_EARTH_EQ_M + 300.0e3, 0.001, 51.6);
    let mut cfg = PropagationConfig::new(epoch(), r0, v0, 3.0 * 86_400.0);
    cfg.gravity = gravity;
    cfg.atmosphere = AtmosphereModel::Nrlmsise00;
    cfg.space_weather = SpaceWeatherSpec::Constant {
        f107: 150.0,
        f107a: 150.0,
        ap: 4.0,
        continuous_time: false,
    };
    cfg.ballistic = BallisticSchedule::from_cd_area_mass(2.2, 0.05, 2.6).unwrap();
    cfg.output_step_s = 60.0;
    let res = propagate(&cfg).unwrap();
    (cfg, res)
}

#[test]
fn energy_change_equals_drag_work_for_point_mass_gravity() {
    let (_cfg, res) = drag_case(GravityModel::PointMass);
    let t = &res.trajectory;
    let energy = |k: usize| {
        let r = Vector3::from(t.r_gcrf_m[k]);
        let v = Vector3::from(t.v_gcrf_m_s[k]);
        0.5 * v.norm_squared() - MU_EARTH_M3_S2 / r.norm()
    };
    let e0 = energy(0);
    let last = t.t_s.len() - 1;
    let de = energy(last) - e0;
    let w = t.drag_work_J_kg[last];
    // C_b ρ v³ t ≈ 0.021 m²/kg · 3e-11 kg/m³ · 4.6e11 m³/s³ · 2.6e5 s ≈ 8e4 J/kg (observed
    // 5.5e4): 1e4 only asserts that drag acted.
    assert!(
        w < -1.0e4,
        "drag work {w} J/kg too small for 3 days at 300 km"
    );
    // W_d is integrated alongside the state at the propagation's default tolerance: observed
    // 9e-8 relative.
    assert!(((de - w) / w).abs() < 1e-6, "ΔE = {de}, W_d = {w}");
}

#[test]
fn energy_never_increases_under_drag() {
    let (cfg, res) = drag_case(GravityModel::J2);
    let t = &res.trajectory;
    let g = Gravity::new(GravityModel::J2);
    let mut frame = TerrestrialFrame::new(cfg.use_eop);
    let mut prev = f64::INFINITY;
    let mut prev_w = 0.0;
    for k in 0..t.t_s.len() {
        let r = Vector3::from(t.r_gcrf_m[k]);
        let v = Vector3::from(t.v_gcrf_m_s[k]);
        // J2 about the true pole (as propagated); the pole itself moves by ~1e-6 rad in 3 days,
        // worth < 0.1 J/kg of potential, far below the ~17 J/kg drag loss per sample.
        let dcm = frame.dcm_itrf_gcrf(&cfg.epoch.plus_seconds(t.t_s[k]));
        let pole = Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)]);
        let e = 0.5 * v.norm_squared() + g.potential(&r, &pole);
        // 5e-2 J/kg allows for the per-sample pole (above); no rise at all is observed.
        assert!(
            e <= prev + 5e-2,
            "energy rose by {} J/kg at t = {}",
            e - prev,
            t.t_s[k]
        );
        assert!(
            t.drag_work_J_kg[k] <= prev_w + 1e-9,
            "drag work must be monotone non-increasing"
        );
        prev = e;
        prev_w = t.drag_work_J_kg[k];
    }
}

//! Thrust rule and thrust direction along a circular orbit in an aligned dipole field:
//! with the body +x tracking the field, the physical thrust (−T x̂_B) decelerates exactly when the
//! rule says ON, and ON is the northward-moving half of the orbit (docs/models.md#p1-thrust-rule).
#![allow(non_snake_case)] // unit suffixes: _T, _N_m, _A_m2

use deorbit_core::constants::{MU_EARTH_M3_S2, R_EARTH_EQ_M};
use deorbit_core::gnc::attitude::{dcm_body_gcrf, quat_x_axis_at_angle};
use deorbit_core::gnc::{b_lvlh_p1, thrust_on};
use deorbit_core::spacecraft::{thrust_force_gcrf_N, ThrustModel, Thruster, ThrusterState};
use deorbit_core::Vector3;

/// Centred dipole with moment along −z (Earth-like): B ∝ 3 (m̂·r̂) r̂ − m̂.
fn dipole_field_T(r: &Vector3) -> Vector3 {
    let m_hat = -Vector3::z();
    let rn = r.norm();
    let r_hat = r / rn;
    (r_hat * (3.0 * m_hat.dot(&r_hat)) - m_hat) * (3.0e-5 * (R_EARTH_EQ_M / rn).powi(3))
}

fn circular_orbit(inc_deg: f64, raan_deg: f64, u_rad: f64) -> (Vector3, Vector3) {
    let a = R_EARTH_EQ_M + 900e3;
    let v = (MU_EARTH_M3_S2 / a).sqrt();
    let (i, o) = (inc_deg.to_radians(), raan_deg.to_radians());
    let p = Vector3::new(o.cos(), o.sin(), 0.0); // node line
    let q = Vector3::new(-o.sin() * i.cos(), o.cos() * i.cos(), i.sin());
    (
        a * (p * u_rad.cos() + q * u_rad.sin()),
        v * (-p * u_rad.sin() + q * u_rad.cos()),
    )
}

#[test]
fn physical_thrust_decelerates_exactly_when_on() {
    let es = Thruster::from_tag("electrospray").unwrap();
    let n = 720;
    let (mut n_on, mut along_sum) = (0, 0.0);
    for k in 0..n {
        let u = std::f64::consts::TAU * (k as f64 + 0.5) / n as f64;
        let (r, v) = circular_orbit(65.0, 45.0, u);
        let b = dipole_field_T(&r);
        let on = thrust_on(&b, &r, &v).unwrap();
        assert_eq!(on, v.z > 0.0, "u = {u}");
        // aligned attitude: body +x along b̂
        let a = dcm_body_gcrf(&quat_x_axis_at_angle(&b, 0.0).unwrap());
        let f = thrust_force_gcrf_N(ThrustModel::Physical, es.thrust_N, &a, &v);
        assert!((f + b.normalize() * es.thrust_N).norm() < 1e-15);
        let along = -f.dot(&v.normalize()) / es.thrust_N; // deceleration fraction
        assert_eq!(on, along > 0.0);
        let bl = b_lvlh_p1(&b, &r, &v).unwrap();
        assert!((along - bl.x / b.norm()).abs() < 1e-12);
        if on {
            n_on += 1;
            along_sum += along;
            let fa = thrust_force_gcrf_N(ThrustModel::AntiVelocity, es.thrust_N, &a, &v);
            assert!((fa.dot(&v) + es.thrust_N * v.norm()).abs() < 1e-12);
        }
    }
    let on_frac = n_on as f64 / n as f64;
    let mean_along = along_sum / n as f64;
    eprintln!("aligned dipole, i = 65°: ON fraction {on_frac:.3}, orbit-mean along-track fraction {mean_along:.3}");
    // ON is exactly the half-orbit with v_z > 0: 360 of the 720 midpoint samples.
    assert!((on_frac - 0.5).abs() < 0.01);
    // Orbit average of max(0, b_x/|b|) for an aligned dipole: the integral over the ON half gives
    // asinh(√3 sin i)/(π√3) = 0.22657 at i = 65° (our derivation, with b_x/|b| = cos u sin i /
    // √(1 + 3 sin²u sin²i)). The midpoint rule on 720 nodes is O(h²) ≈ 1e-4 accurate at the kinks
    // where the integrand is clipped to zero.
    let i = 65f64.to_radians();
    let closed = (3f64.sqrt() * i.sin()).asinh() / (std::f64::consts::PI * 3f64.sqrt());
    assert!(
        (mean_along - closed).abs() < 1e-3,
        "{mean_along} vs {closed}"
    );
}

#[test]
fn lifetime_limit_only_when_enabled() {
    let es = Thruster::from_tag("electrospray").unwrap();
    let mut enforced = ThrusterState::new();
    let mut free = ThrusterState::new();
    // 30 days at 50 % ON in 5 s cycles = 360 h: inside the 650 h rating either way
    let cycles = 30 * 86_400 / 5;
    for _ in 0..cycles {
        enforced.record_firing(&es, 2.5, true);
        free.record_firing(&es, 2.5, false);
    }
    assert!(!enforced.exhausted && (enforced.on_time_s - 360.0 * 3600.0).abs() < 1e-3);
    for _ in 0..cycles {
        enforced.record_firing(&es, 2.5, true);
        free.record_firing(&es, 2.5, false);
    }
    assert!(enforced.exhausted && (enforced.on_time_s - 650.0 * 3600.0).abs() < 1e-6);
    assert!(!free.exhausted && (free.on_time_s - 720.0 * 3600.0).abs() < 1e-3);
}

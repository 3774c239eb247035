//! The periodic input of the Floquet analysis: field magnitude along a circular Keplerian orbit
//! with the Earth's rotation frozen at the epoch (docs/models.md#p1-periodic-field-input).
//!
//! The orbit point at argument of latitude u = 2π t/T is r = a (cos Ω cos u − sin Ω cos i sin u,
//! sin Ω cos u + cos Ω cos i sin u, sin i sin u) in the inertial frame; it is turned into the
//! Earth-fixed frame by the fixed rotation R_z(θ) with θ the Earth rotation angle at the epoch
//! (UT1 ≈ UTC; precession–nutation and polar motion ignored — a constant rotation that does not
//! affect periodicity). The field model is evaluated at the frozen epoch.

use crate::analysis::floquet_signal::{PeriodicSignal, MAX_SAMPLES, MIN_SAMPLES};
use crate::constants::MU_EARTH_M3_S2;
use crate::environment::MagneticField;
use crate::error::{check_positive, check_range, invalid, Result};
use crate::time::{Epoch, TimeScale};
use crate::Vector3;
use std::f64::consts::{PI, TAU};

/// Period of a circular Keplerian orbit of radius `a_m`, s.
pub fn circular_period_s(a_m: f64) -> Result<f64> {
    check_positive("a_m", a_m)?;
    Ok(TAU * (a_m.powi(3) / MU_EARTH_M3_S2).sqrt())
}

/// Earth rotation angle (IERS 2003) at `epoch`, taking UT1 = UTC, rad in [0, 2π).
pub fn earth_rotation_angle_rad(epoch: &Epoch) -> f64 {
    let (jd1, jd2) = epoch.jd(TimeScale::Utc);
    let du = (jd1 - 2_451_545.0) + jd2;
    // Fractional days first keeps the precision of the two-part date.
    let frac = jd1.rem_euclid(1.0) + jd2.rem_euclid(1.0);
    let turns = frac + 0.779_057_273_264_0 + 0.002_737_811_911_354_48 * du;
    TAU * turns.rem_euclid(1.0)
}

/// ‖B‖ (tesla) at `n_samples` equally spaced times over one period of a circular orbit
/// (radius `a_m`, inclination `inc_rad`, RAAN `raan_rad`, u = 0 at t = 0), Earth rotation frozen
/// at `epoch`.
pub fn field_magnitude_along_frozen_orbit(
    field: &dyn MagneticField,
    epoch: &Epoch,
    a_m: f64,
    inc_rad: f64,
    raan_rad: f64,
    n_samples: usize,
) -> Result<Vec<f64>> {
    check_positive("a_m", a_m)?;
    check_range("inc_rad", inc_rad, 0.0, PI)?;
    if !raan_rad.is_finite() {
        return Err(invalid(
            "raan_rad",
            format!("must be finite, got {raan_rad}"),
        ));
    }
    if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&n_samples) {
        return Err(invalid(
            "n_samples",
            format!("must be between {MIN_SAMPLES} and {MAX_SAMPLES}, got {n_samples}"),
        ));
    }
    let theta = earth_rotation_angle_rad(epoch);
    let (st, ct) = theta.sin_cos();
    let (so, co) = raan_rad.sin_cos();
    let (si, ci) = inc_rad.sin_cos();
    let mut out = Vec::with_capacity(n_samples);
    for j in 0..n_samples {
        let u = TAU * j as f64 / n_samples as f64;
        let (su, cu) = u.sin_cos();
        let r_inertial =
            Vector3::new(co * cu - so * ci * su, so * cu + co * ci * su, si * su) * a_m;
        let r_itrf_m = Vector3::new(
            ct * r_inertial.x + st * r_inertial.y,
            -st * r_inertial.x + ct * r_inertial.y,
            r_inertial.z,
        );
        let b = field.field_itrf_T(epoch, &r_itrf_m).norm();
        if !b.is_finite() {
            return Err(invalid(
                "field",
                format!("model '{}' returned a non-finite field", field.name()),
            ));
        }
        out.push(b);
    }
    Ok(out)
}

/// The periodic signal b_x(t) = ‖B‖ along the frozen orbit, period from [`circular_period_s`].
pub fn frozen_orbit_signal(
    field: &dyn MagneticField,
    epoch: &Epoch,
    a_m: f64,
    inc_rad: f64,
    raan_rad: f64,
    n_samples: usize,
) -> Result<PeriodicSignal> {
    let samples =
        field_magnitude_along_frozen_orbit(field, epoch, a_m, inc_rad, raan_rad, n_samples)?;
    PeriodicSignal::from_samples(circular_period_s(a_m)?, &samples)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::DAY_S;

    #[test]
    fn era_at_j2000_and_rate() {
        // At JD(UT1) 2451545.0 the ERA is 2π·0.7790572732640 rad.
        let e = Epoch::from_calendar(TimeScale::Utc, 2000, 1, 1, 12, 0, 0.0).unwrap();
        assert!((earth_rotation_angle_rad(&e) - TAU * 0.779_057_273_264).abs() < 1e-9);
        // One sidereal-ish day later the angle advances by 2π·0.00273781191135448.
        let e2 = e.plus_seconds(DAY_S);
        let d = (earth_rotation_angle_rad(&e2) - earth_rotation_angle_rad(&e)).rem_euclid(TAU);
        assert!((d - TAU * 0.002_737_811_911_354_48).abs() < 1e-9);
    }

    #[test]
    fn period_checks() {
        assert!(circular_period_s(-1.0).is_err());
        let t = circular_period_s(7_000e3).unwrap();
        assert!((t - 5828.516).abs() < 0.01, "{t}");
    }
}

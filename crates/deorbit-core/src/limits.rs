//! The allowed range of every numeric configuration value, defined once (SI units, core names).
//! The core checks its configurations against this table, and the bindings export it so that the
//! Python scenario models take their bounds from here (converted to the file's units).

use crate::constants::{DAY_S, HOUR_S};
use crate::error::{invalid, out_of_bound, quantity_of, Bound, Result};
use crate::spacecraft::drag_device::D3_BOOM_LENGTH_M;

/// Closed, half-open or open interval of a numeric field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub key: &'static str,
    pub lo: f64,
    pub hi: f64,
    /// `lo` itself is not allowed (a strictly positive quantity).
    pub lo_open: bool,
    /// `hi` itself is not allowed.
    pub hi_open: bool,
    /// SI unit, for messages and for the exported table.
    pub unit: &'static str,
}

const fn closed(key: &'static str, lo: f64, hi: f64, unit: &'static str) -> Limit {
    Limit {
        key,
        lo,
        hi,
        lo_open: false,
        hi_open: false,
        unit,
    }
}

const fn positive(key: &'static str, hi: f64, unit: &'static str) -> Limit {
    Limit {
        key,
        lo: 0.0,
        hi,
        lo_open: true,
        hi_open: false,
        unit,
    }
}

/// An interval open at both ends (neither bound itself is allowed).
const fn open(key: &'static str, lo: f64, hi: f64, unit: &'static str) -> Limit {
    Limit {
        key,
        lo,
        hi,
        lo_open: true,
        hi_open: true,
        unit,
    }
}

/// Every limit. Upper bounds are sanity bounds for a CubeSat toolkit (they catch unit mistakes
/// such as a mass in grams); where a physical law sets the bound it is said.
pub const LIMITS: &[Limit] = &[
    // spacecraft
    positive("spacecraft.mass_kg", 1000.0, "kg"),
    closed("spacecraft.cd", 0.0, 10.0, ""),
    positive("spacecraft.dims_m", 100.0, "m"),
    positive("spacecraft.constant_area_m2", 100.0, "m2"),
    closed("spacecraft.area_m2", 0.0, 1000.0, "m2"),
    closed("spacecraft.com_offset_body_m", -10.0, 10.0, "m"),
    closed("spacecraft.inertia_kg_m2", -1.0e4, 1.0e4, "kg m2"),
    // attitude (an angle between two directions is in [0, π])
    closed(
        "attitude.initial_error_rad",
        0.0,
        std::f64::consts::PI,
        "rad",
    ),
    closed("attitude.rate_rad_s", -10.0, 10.0, "rad/s"),
    // control
    closed("control.k1", 0.0, 1.0e6, ""),
    closed("control.k2", 0.0, 1.0e8, ""),
    closed("control.bdot_gain", 0.0, 1.0e12, "A m2 s/T"),
    // the D3 dart's B-dot on its small torquers (the mission and the D3 attitude run)
    closed("d3.control.bdot_gain", 0.0, 1.0e9, "A m2 s/T"),
    closed("control.detumble_until_rad_s", 0.0, 10.0, "rad/s"),
    positive("control.torquer_on_s", 600.0, "s"),
    positive("control.measure_s", 600.0, "s"),
    positive("control.dipole_max_A_m2", 1000.0, "A m2"),
    // thruster
    positive("thruster.thrust_N", 100.0, "N"),
    positive("thruster.isp_s", 1.0e5, "s"),
    positive("thruster.lifetime_s", 1.0e6 * HOUR_S, "s"),
    // sensors
    closed("sensors.magnetometer_noise_T", 0.0, 1.0e-4, "T"),
    closed("sensors.magnetometer_bias_T", -1.0e-4, 1.0e-4, "T"),
    closed("sensors.gyro_noise_rad_s", 0.0, 1.0, "rad/s"),
    closed("sensors.gyro_bias_rad_s", -1.0, 1.0, "rad/s"),
    closed("sensors.gps_position_noise_m", 0.0, 1.0e5, "m"),
    closed("sensors.gps_velocity_noise_m_s", 0.0, 1.0e3, "m/s"),
    // environment (NRLMSISE-00 indices: solar flux units, Ap on its 0–400 scale)
    closed("environment.f107", 0.0, 1000.0, "sfu"),
    closed("environment.f107a", 0.0, 1000.0, "sfu"),
    closed("environment.ap", 0.0, 400.0, ""),
    // simulation
    positive("simulation.duration_s", 3650.0 * DAY_S, "s"),
    closed("simulation.stop_altitude_m", 0.0, 2.0e6, "m"),
    closed("simulation.substeps", 1.0, 1000.0, ""),
    positive("simulation.sample_interval_s", DAY_S, "s"),
    // drag device (D3): the booms are 3.7 m strips, so no boom can be longer
    closed("drag_device.cd", 0.0, 10.0, ""),
    positive("drag_device.mass_kg", 1000.0, "kg"),
    positive("drag_device.bus_area_m2", 100.0, "m2"),
    positive("drag_device.device_area_m2", 100.0, "m2"),
    closed("drag_device.boom_length_m", 0.0, D3_BOOM_LENGTH_M, "m"),
    positive("drag_device.boom_length_max_m", D3_BOOM_LENGTH_M, "m"),
    // (0.1 mm and 0.1 mm/s: a full stroke is then 37 000 quanta and 10 h; smaller values make the
    // guidance's counts and times overflow, e.g. a 1e-300 m/s boom gave NaN guidance altitudes)
    closed("drag_device.quantum_m", 1.0e-4, 1.0, "m"),
    closed("drag_device.boom_speed_m_s", 1.0e-4, 1.0, "m/s"),
    closed("drag_device.deadband_m", 0.0, 1.0, "m"),
    // drag re-entry guidance (P2)
    positive("guidance.step_s", 30.0 * DAY_S, "s"),
    positive("guidance.stop_error_m", 1.0e7, "m"),
    closed("guidance.min_lifetime_s", 0.0, 365.0 * DAY_S, "s"),
    closed("guidance.terminal_altitude_m", 100.0e3, 1000.0e3, "m"),
    positive("guidance.terminal_cb_m2_kg", 100.0, "m2/kg"),
    closed("guidance.deorbit_altitude_m", 60.0e3, 300.0e3, "m"),
    closed("guidance.tracking_margin", 0.0, 0.45, ""),
    closed("guidance.tracking_density_margin", 0.0, 0.45, ""),
    positive("guidance.max_lifetime_change_s", 365.0 * DAY_S, "s"),
    closed("guidance.drag_work_rtol", 1.0e-14, 1.0e-2, ""),
    closed("guidance.inner_iterations", 0.0, 20.0, ""),
    closed("guidance.max_solves", 1.0, 500.0, ""),
    // (1 s: the guidance records its trajectories every record_step_s; see MAX_RECORDED_SAMPLES)
    closed("guidance.record_step_s", 1.0, HOUR_S, "s"),
    positive("guidance.max_horizon_s", 365.0 * DAY_S, "s"),
    closed("guidance.min_band_s", 0.0, 30.0 * DAY_S, "s"),
    closed("guidance.spread", 0.0, 10.0, ""),
    // P2 runs
    closed("p2.orbit.inclination_rad", 0.0, std::f64::consts::PI, "rad"),
    closed("p2.orbit.altitude_m", 130.0e3, 2000.0e3, "m"),
    positive("p2.orbit.lifetime_s", 365.0 * DAY_S, "s"),
    closed("truth.density_error.amplitudes", 0.0, 0.9, ""),
    positive("truth.density_error.periods_s", 365.0 * DAY_S, "s"),
    closed("p2.simulation.control_step_s", 1.0, 600.0, "s"),
    closed("p2.simulation.final_altitude_m", 60.0e3, 300.0e3, "m"),
    positive("p2.refresh.threshold_m", 1.0e7, "m"),
    positive("p2.refresh.check_interval_s", 30.0 * DAY_S, "s"),
    // the D3 dart (`spacecraft::dart::DartConfig`): bus edges of 1 mm to 10 m, strips 0.1 mm to
    // 1 m wide swept at most ±90° from the x–y face, up to 1000 facets a boom
    closed("dart.bus_dims_m", 1.0e-3, 10.0, "m"),
    positive("dart.bus_mass_kg", 100.0, "kg"),
    closed("dart.boom_mass_kg", 0.0, 10.0, "kg"),
    closed("dart.boom_width_m", 1.0e-4, 1.0, "m"),
    closed(
        "dart.boom_angle_rad",
        -std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_2,
        "rad",
    ),
    closed("dart.boom_root_radius_m", 0.0, 10.0, "m"),
    closed("dart.cd", 0.0, 10.0, ""),
    closed("dart.boom_segments", 1.0, 1000.0, ""),
    // the D3 attitude run (`sim::d3::config`): at most ten days, a body rate within ±180°/s, an
    // offset about body x within ±180°, commands and torquer cut-off within the longest run
    positive("d3.simulation.duration_s", 10.0 * DAY_S, "s"),
    closed("d3.simulation.substeps", 1.0, 10_000.0, ""),
    closed("d3.time_s", 0.0, 10.0 * DAY_S, "s"),
    closed(
        "d3.attitude.rate_rad_s",
        -std::f64::consts::PI,
        std::f64::consts::PI,
        "rad/s",
    ),
    closed(
        "d3.attitude.velocity_offset_rad",
        -std::f64::consts::PI,
        std::f64::consts::PI,
        "rad",
    ),
    // the norm of a given attitude quaternion (it is normalised; a norm far from 1 is a typing
    // mistake), strictly between a half and two
    open("d3.attitude.quaternion_norm", 0.5, 2.0, ""),
    closed("d3.booms.speed_m_s", 1.0e-6, 1.0, "m/s"),
    positive("d3.control.max_dipole_A_m2", 100.0, "A m2"),
    closed("d3.control.period_s", 1.0e-3, 600.0, "s"),
    // (60 RPM)
    positive(
        "d3.control.detumble_rate_rad_s",
        std::f64::consts::TAU,
        "rad/s",
    ),
    closed("d3.control.full_dipole_power_W", 0.0, 100.0, "W"),
    // the D3 boom deployer (`spacecraft::deployer::DeployerConfig`): a CubeSat bus voltage up to
    // 50 V, a load torque up to 1 N m at the motor, a gear ratio 1 to 1e5, the encoder wheel's
    // rolling-radius error up to 10 %, a current-sense noise up to 1 A (its length values are the
    // drag device's, `drag_device.boom_length_m` / `boom_length_max_m`)
    positive("deployer.supply_voltage_V", 50.0, "V"),
    closed("deployer.load_torque_N_m", 0.0, 1.0, "N m"),
    closed("deployer.gear_ratio", 1.0, 1.0e5, ""),
    closed("deployer.rolling_radius_tolerance", 0.0, 0.1, ""),
    closed("deployer.current_noise_A", 0.0, 1.0, "A"),
    // the D3 dart's public facet-model and attitude helpers: a density up to 10 kg/m3 (sea level
    // is 1.2), an air-relative speed within ±20 km/s (no orbit is faster than escape at the
    // surface, 11.2 km/s), a velocity-aligned attitude's offset within ±100 rad
    closed("d3.aero.density_kg_m3", 0.0, 10.0, "kg/m3"),
    closed("d3.aero.v_rel_m_s", -2.0e4, 2.0e4, "m/s"),
    closed("d3.velocity_aligned.offset_rad", -100.0, 100.0, "rad"),
    // the D3 stability analysis: its altitudes and crossover band, (0, 1000] km (the band the
    // analysis sweeps; the paper's figure is 700 km)
    positive("d3.stability.altitude_m", 1000.0e3, "m"),
    // counts derived from a user's numbers, bounded before anything is allocated: the samples a
    // guidance prediction records (guidance.max_horizon_s / guidance.record_step_s, about 60 bytes
    // each), the points of an analysis sweep (D3 stability altitudes, P1 Floquet spin rates), the
    // steps of a d3_faults run (simulation.duration_s / control.step_s, one Python record a step)
    closed("count.guidance_recorded_samples", 1.0, 2.0e6, ""),
    closed("count.sweep_points", 1.0, 100_001.0, ""),
    // (a Floquet point integrates the monodromy matrix over an orbit: 25 ms at 0 deg/s, more when faster)
    closed("count.floquet_points", 1.0, 2001.0, ""),
    closed("count.deployer_steps", 1.0, 2.0e6, ""),
    // element conversions given from outside the core (`frames::elements`): a semi-major axis from
    // 1 km (any orbit is larger) to 1e12 m, angles within a thousand turns (beyond, they have lost
    // digits)
    closed("elements.a_m", 1.0e3, 1.0e12, "m"),
    closed(
        "elements.angle_rad",
        -2000.0 * std::f64::consts::PI,
        2000.0 * std::f64::consts::PI,
        "rad",
    ),
    // orbit propagation
    positive("propagation.duration_s", 36_525.0 * DAY_S, "s"),
    closed("propagation.rtol", 1.0e-14, 1.0e-3, ""),
    positive("propagation.atol_m", 1.0e3, "m"),
    positive("propagation.output_step_s", 36_525.0 * DAY_S, "s"),
    // lifetime prediction (issue 20; C_b here is C_d A / m)
    positive("lifetime.ballistic_coefficient_m2_kg", 100.0, "m2/kg"),
    positive("lifetime.density_scale", 20.0, ""),
    closed("lifetime.reentry_altitude_m", 60.0e3, 300.0e3, "m"),
    positive("lifetime.max_duration_s", 200.0 * 365.25 * DAY_S, "s"),
    positive("lifetime.record_step_s", 3660.0 * DAY_S, "s"),
    closed("lifetime.handover_margin_m", 0.0, 500.0e3, "m"),
    closed("lifetime.averaged_rtol", 1.0e-12, 1.0e-3, ""),
    closed("lifetime.averaged_max_step_s", HOUR_S, 365.0 * DAY_S, "s"),
];

/// The number of latitude degrees a geodetic latitude may span (±90).
pub const MAX_LATITUDE_DEG: f64 = 90.0;

/// The limit of `key`. Panics on an unknown key: keys are compile-time constants of the core,
/// and a test walks every use.
pub fn limit(key: &str) -> &'static Limit {
    LIMITS
        .iter()
        .find(|l| l.key == key)
        .unwrap_or_else(|| panic!("no limit named {key}"))
}

impl Limit {
    pub fn contains(&self, value: f64) -> bool {
        value.is_finite()
            && (value < self.hi || (!self.hi_open && value == self.hi))
            && (value > self.lo || (!self.lo_open && value == self.lo))
    }

    /// Checks `value` (naming the field `key` in the error).
    pub fn check_named(&self, field: &str, value: f64) -> Result<f64> {
        if self.contains(value) {
            return Ok(value);
        }
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let lo = if self.lo_open { ">" } else { ">=" };
        let hi = if self.hi_open { "<" } else { "<=" };
        let what = if value.is_finite() {
            format!("got {}", compact(value))
        } else {
            "it must be finite".to_string()
        };
        let bound = Bound {
            value,
            lo: self.lo,
            hi: self.hi,
            lo_open: self.lo_open,
            hi_open: self.hi_open,
            unit: self.unit,
            quantity: quantity_of(self.unit),
            limit: self.key,
        };
        Err(out_of_bound(
            field,
            format!(
                "must be {lo} {} and {hi} {}{unit}; {what}",
                self.lo, self.hi
            ),
            bound,
        ))
    }
}

/// `x` as a message shows it: plain digits in [1e-4, 1e16), else in exponent form (`1e300`, not
/// three hundred digits).
pub fn compact(x: f64) -> String {
    if x == 0.0 || (1.0e-4..1.0e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Checks `value`, held at `field` of a configuration, against the limit of `key` (a limit
/// shared by several fields: the error names the field, not the limit).
pub fn check_at(field: &str, key: &str, value: f64) -> Result<f64> {
    limit(key).check_named(field, value)
}

/// Checks `value` against the limit of `key`.
pub fn check(key: &str, value: f64) -> Result<f64> {
    limit(key).check_named(key, value)
}

/// Checks `value` against the limit of `key`, naming the field `field` in the error.
pub fn check_named_as(key: &str, field: &str, value: f64) -> Result<f64> {
    limit(key).check_named(field, value)
}

/// Checks a geodetic latitude and longitude in degrees (`lat_field`, `lon_field` name them).
pub fn check_lat_lon_deg(
    lat_field: &str,
    lat_deg: f64,
    lon_field: &str,
    lon_deg: f64,
) -> Result<()> {
    if !(lat_deg.is_finite() && lat_deg.abs() <= MAX_LATITUDE_DEG) {
        return Err(invalid(
            lat_field,
            format!("must be >= -90 and <= 90 deg; got {}", compact(lat_deg)),
        ));
    }
    if !(lon_deg.is_finite() && lon_deg.abs() <= 360.0) {
        return Err(invalid(
            lon_field,
            format!("must be >= -360 and <= 360 deg; got {}", compact(lon_deg)),
        ));
    }
    Ok(())
}

/// The largest position (m from the Earth's centre) and speed (m/s) a state given to a public
/// function may have: beyond the Moon, and ten times the escape speed at the surface.
pub const MAX_STATE_RADIUS_M: f64 = 1.0e9;
pub const MAX_STATE_SPEED_M_S: f64 = 1.0e5;
/// The smallest speed (m/s) of such a state (slower, its direction is lost to rounding).
pub const MIN_STATE_SPEED_M_S: f64 = 1.0e-6;

/// Checks that every component of `v` is finite and within ±`max_abs` (`unit` for the message).
pub fn check_vector(field: &str, v: &[f64], max_abs: f64, unit: &str) -> Result<()> {
    for (i, x) in v.iter().enumerate() {
        if !(x.is_finite() && x.abs() <= max_abs) {
            return Err(invalid(
                format!("{field}[{i}]"),
                format!(
                    "must be finite and within ±{} {unit}; got {}",
                    compact(max_abs),
                    compact(*x)
                ),
            ));
        }
    }
    Ok(())
}

/// Checks a Cartesian state: finite, bounded, a position away from the centre and a velocity
/// with a component across it (else the trajectory is a radial line without an orbital plane).
pub fn check_state(r_field: &str, r: &[f64; 3], v_field: &str, v: &[f64; 3]) -> Result<()> {
    check_vector(r_field, r, MAX_STATE_RADIUS_M, "m")?;
    check_vector(v_field, v, MAX_STATE_SPEED_M_S, "m/s")?;
    let (rv, vv) = (crate::Vector3::from(*r), crate::Vector3::from(*v));
    if rv.norm() < 1.0 {
        return Err(invalid(
            r_field,
            "must be away from the Earth's centre (|r| >= 1 m)",
        ));
    }
    if vv.norm() < MIN_STATE_SPEED_M_S || rv.cross(&vv).norm() <= 1.0e-9 * rv.norm() * vv.norm() {
        return Err(invalid(
            v_field,
            format!(
                "is zero (below {MIN_STATE_SPEED_M_S} m/s) or along the position: a radial line has \
                 no orbital plane"
            ),
        ));
    }
    Ok(())
}

/// Checks every component of a vector against the limit of `key`.
pub fn check_each(key: &str, values: &[f64]) -> Result<()> {
    let l = limit(key);
    for v in values {
        l.check_named(key, *v)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_intervals_non_empty() {
        for (i, a) in LIMITS.iter().enumerate() {
            assert!(a.lo < a.hi, "{}", a.key);
            for b in &LIMITS[i + 1..] {
                assert_ne!(a.key, b.key);
            }
        }
    }

    #[test]
    fn open_and_closed_ends_and_nan() {
        assert!(check("spacecraft.mass_kg", 0.0).is_err());
        assert!(check("spacecraft.mass_kg", 1000.0).is_ok());
        assert!(check("spacecraft.cd", 0.0).is_ok());
        let e = check("spacecraft.cd", f64::NAN).unwrap_err().to_string();
        assert!(e.contains("spacecraft.cd") && e.contains("finite"), "{e}");
        let e = check("spacecraft.mass_kg", 2000.0).unwrap_err().to_string();
        assert!(e.contains("<= 1000 kg") && e.contains("got 2000"), "{e}");
        let e = check("spacecraft.mass_kg", 1e300).unwrap_err().to_string();
        assert!(e.ends_with("got 1e300"), "{e}");
        assert_eq!(compact(-2.5e-7), "-2.5e-7");
        assert_eq!(compact(0.5), "0.5");
    }

    #[test]
    fn an_interval_open_at_both_ends_refuses_both_bounds() {
        let key = "d3.attitude.quaternion_norm";
        let l = limit(key);
        assert!(l.lo_open && l.hi_open);
        assert!(check(key, 0.5).is_err() && check(key, 2.0).is_err());
        assert!(check(key, 0.5 + 1e-12).is_ok() && check(key, 2.0 - 1e-12).is_ok());
        let e = check_named_as(key, "attitude.quaternion", 2.0).unwrap_err();
        assert!(
            e.to_string().contains("must be > 0.5 and < 2; got 2"),
            "{e}"
        );
        match e {
            crate::error::DeorbitError::InvalidInput {
                field,
                bound: Some(b),
                ..
            } => {
                assert_eq!(field, "attitude.quaternion");
                assert_eq!((b.lo, b.hi, b.lo_open, b.hi_open), (0.5, 2.0, true, true));
                assert_eq!(b.limit, key);
            }
            other => panic!("not a bound: {other:?}"),
        }
    }
}

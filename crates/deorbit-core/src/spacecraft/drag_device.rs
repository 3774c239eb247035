//! The D3 drag device of Omar & Bevilacqua 2019 (§2, §4): four retractable booms whose common
//! length L sets the ballistic coefficient (docs/models.md#the-d3-drag-device).
//!
//! * Area and ballistic coefficient (eq 1): A(L) = A_bus + A_D3·L/L_max and
//!   C_b(L) = C_d·A(L)/(2m). The map is affine and strictly increasing in L, so it has an exact
//!   inverse on [C_b(0), C_b(L_max)]; the bounds are computed from the configuration, never stored.
//! * Repeatability: a boom reaches lengths on a grid of one quantum (2 cm), the full length being
//!   the end stop; a commanded C_b is realised as the nearest reachable length.
//! * The deployer ([`DragDevice`]) moves the booms at a fixed speed towards the quantised target;
//!   it starts its motors only when the requested change exceeds the deadband, and books the
//!   motor on-time ("actuator active" = any motor running; the four booms move together).

use crate::error::{invalid, Result};
use crate::limits::check;
use serde::{Deserialize, Serialize};

/// Full boom length of the D3 deployers, m (each strip is 3.7 m long).
pub const D3_BOOM_LENGTH_M: f64 = 3.7;

/// Relative slack allowed when a C_b at a bound of the map is inverted (round-off of the forward
/// map, not a physical tolerance).
const BOUND_SLACK: f64 = 1e-12;

/// The drag device and the spacecraft quantities its C_b map needs (SI).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DragDeviceConfig {
    /// Drag coefficient C_d.
    pub cd: f64,
    /// Spacecraft mass, kg.
    pub mass_kg: f64,
    /// Cross-wind area with the booms retracted (the bus ram face), m².
    pub bus_area_m2: f64,
    /// Area the booms add at full length, m².
    pub device_area_m2: f64,
    /// Boom length at full deployment, m (at most the 3.7 m strips).
    pub boom_length_max_m: f64,
    /// Deployment repeatability: reachable lengths are multiples of this, m.
    pub quantum_m: f64,
    /// Boom deployment/retraction speed, m/s.
    pub boom_speed_m_s: f64,
    /// The motors start only when a requested length change exceeds this, m.
    pub deadband_m: f64,
}

impl Default for DragDeviceConfig {
    /// The D3 CubeSat: C_d 2.2, 2.612 kg (the component budget's total), a 1U ram face of
    /// 0.01 m², 0.5 m² added at full 3.7 m booms, 2 cm repeatability, 1 cm/s, deadband one quantum.
    fn default() -> Self {
        DragDeviceConfig {
            cd: 2.2,
            mass_kg: 2.612,
            bus_area_m2: 0.01,
            device_area_m2: 0.5,
            boom_length_max_m: D3_BOOM_LENGTH_M,
            quantum_m: 0.02,
            boom_speed_m_s: 0.01,
            deadband_m: 0.02,
        }
    }
}

impl DragDeviceConfig {
    /// Checks every value against `limits.rs` (the error names the field).
    pub fn validate(&self) -> Result<()> {
        check("drag_device.cd", self.cd)?;
        check("drag_device.mass_kg", self.mass_kg)?;
        check("drag_device.bus_area_m2", self.bus_area_m2)?;
        check("drag_device.device_area_m2", self.device_area_m2)?;
        check("drag_device.boom_length_max_m", self.boom_length_max_m)?;
        check("drag_device.quantum_m", self.quantum_m)?;
        check("drag_device.boom_speed_m_s", self.boom_speed_m_s)?;
        check("drag_device.deadband_m", self.deadband_m)?;
        if self.quantum_m > self.boom_length_max_m {
            return Err(invalid(
                "drag_device.quantum_m",
                format!(
                    "must not exceed drag_device.boom_length_max_m = {} m; got {} m",
                    self.boom_length_max_m, self.quantum_m
                ),
            ));
        }
        Ok(())
    }

    /// Cross-wind area at boom length `length_m` (clamped to [0, L_max]), m².
    pub fn area_m2(&self, length_m: f64) -> f64 {
        let l = length_m.clamp(0.0, self.boom_length_max_m);
        self.bus_area_m2 + self.device_area_m2 * l / self.boom_length_max_m
    }

    /// Ballistic coefficient C_b = C_d A / (2m) (eq 1) at boom length `length_m` (clamped), m²/kg.
    pub fn cb_from_length(&self, length_m: f64) -> f64 {
        self.cd * self.area_m2(length_m) / (2.0 * self.mass_kg)
    }

    /// Smallest ballistic coefficient (booms retracted), m²/kg.
    pub fn cb_min(&self) -> f64 {
        self.cb_from_length(0.0)
    }

    /// Largest ballistic coefficient (booms fully deployed), m²/kg.
    pub fn cb_max(&self) -> f64 {
        self.cb_from_length(self.boom_length_max_m)
    }

    /// Boom length giving `cb` exactly (the inverse map). Errors (field
    /// `drag_device.ballistic_coefficient_m2_kg`) outside [cb_min, cb_max].
    pub fn length_from_cb(&self, cb: f64) -> Result<f64> {
        let (lo, hi) = (self.cb_min(), self.cb_max());
        let slack = BOUND_SLACK * hi;
        if !(cb.is_finite() && cb >= lo - slack && cb <= hi + slack) {
            return Err(invalid(
                "drag_device.ballistic_coefficient_m2_kg",
                format!("must be in [{lo}, {hi}] m2/kg (the device's range); got {cb}"),
            ));
        }
        let area = 2.0 * self.mass_kg * cb / self.cd;
        let l = (area - self.bus_area_m2) / self.device_area_m2 * self.boom_length_max_m;
        Ok(l.clamp(0.0, self.boom_length_max_m))
    }

    /// The reachable boom length nearest to `length_m` (clamped to [0, L_max]): a multiple of the
    /// quantum, or the full length (the end stop).
    pub fn quantise_length(&self, length_m: f64) -> f64 {
        let lmax = self.boom_length_max_m;
        let l = if length_m.is_nan() {
            0.0
        } else {
            length_m.clamp(0.0, lmax)
        };
        let grid = ((l / self.quantum_m).round() * self.quantum_m).min(lmax);
        if (lmax - l).abs() < (grid - l).abs() {
            lmax
        } else {
            grid
        }
    }

    /// The reachable (boom length m, C_b m²/kg) nearest to a commanded `cb`; a command outside the
    /// device's range saturates at the nearer end.
    pub fn quantise_cb(&self, cb: f64) -> (f64, f64) {
        let c = if cb.is_nan() {
            self.cb_min()
        } else {
            cb.clamp(self.cb_min(), self.cb_max())
        };
        let l = self.length_from_cb(c).unwrap_or(0.0);
        let lq = self.quantise_length(l);
        (lq, self.cb_from_length(lq))
    }
}

/// What one [`DragDevice::step`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeviceStep {
    /// Seconds the motors ran during the step.
    pub motor_on_s: f64,
    /// Time average of C_b over the step (exact: C_b is affine in L, L piecewise linear in time).
    pub mean_cb_m2_kg: f64,
}

/// The deployer: boom length, its target and the motor bookkeeping.
#[derive(Clone, Debug, PartialEq)]
pub struct DragDevice {
    config: DragDeviceConfig,
    length_m: f64,
    target_m: f64,
    motor_on_time_s: f64,
}

impl DragDevice {
    /// A device at rest at the reachable length nearest `initial_length_m` (checked against
    /// `drag_device.boom_length_m` and the configured full length).
    pub fn new(config: DragDeviceConfig, initial_length_m: f64) -> Result<Self> {
        config.validate()?;
        check("drag_device.boom_length_m", initial_length_m)?;
        if initial_length_m > config.boom_length_max_m {
            return Err(invalid(
                "drag_device.boom_length_m",
                format!(
                    "must not exceed drag_device.boom_length_max_m = {} m; got {initial_length_m} m",
                    config.boom_length_max_m
                ),
            ));
        }
        let l = config.quantise_length(initial_length_m);
        Ok(DragDevice {
            config,
            length_m: l,
            target_m: l,
            motor_on_time_s: 0.0,
        })
    }

    pub fn config(&self) -> &DragDeviceConfig {
        &self.config
    }

    /// Current boom length, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Length the booms are moving to (equal to the length at rest), m.
    pub fn target_m(&self) -> f64 {
        self.target_m
    }

    /// Whether the motors are running.
    pub fn moving(&self) -> bool {
        self.target_m != self.length_m
    }

    /// Accumulated motor on-time, s.
    pub fn motor_on_time_s(&self) -> f64 {
        self.motor_on_time_s
    }

    /// Current ballistic coefficient, m²/kg.
    pub fn cb(&self) -> f64 {
        self.config.cb_from_length(self.length_m)
    }

    /// Commands a ballistic coefficient (saturated to the device's range): the target becomes the
    /// nearest reachable length. At rest, the motors start only if the requested (unquantised)
    /// length differs from the current one by more than the deadband; while moving, the target is
    /// always updated (the motors are already running). Returns whether the booms are now moving.
    pub fn command_cb(&mut self, cb: f64) -> bool {
        let c = if cb.is_nan() {
            self.cb()
        } else {
            cb.clamp(self.config.cb_min(), self.config.cb_max())
        };
        let requested = self.config.length_from_cb(c).unwrap_or(self.length_m);
        self.command_length(requested)
    }

    /// Commands a boom length (clamped to [0, L_max]); as [`DragDevice::command_cb`].
    pub fn command_length(&mut self, length_m: f64) -> bool {
        if length_m.is_nan() {
            return self.moving();
        }
        let requested = length_m.clamp(0.0, self.config.boom_length_max_m);
        if self.moving() || (requested - self.length_m).abs() > self.config.deadband_m {
            self.target_m = self.config.quantise_length(requested);
        }
        self.moving()
    }

    /// Advances the device by `dt_s` (≤ 0 or non-finite: nothing happens): the booms move towards
    /// the target at the boom speed and stop on it.
    pub fn step(&mut self, dt_s: f64) -> DeviceStep {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return DeviceStep {
                motor_on_s: 0.0,
                mean_cb_m2_kg: self.cb(),
            };
        }
        let l0 = self.length_m;
        let gap = self.target_m - l0;
        let speed = self.config.boom_speed_m_s;
        let (l1, run_s) = if gap.abs() <= speed * dt_s {
            (self.target_m, gap.abs() / speed)
        } else {
            (l0 + gap.signum() * speed * dt_s, dt_s)
        };
        // ∫L dt over the step: the ramp, then rest at l1.
        let mean_length = (0.5 * (l0 + l1) * run_s + l1 * (dt_s - run_s)) / dt_s;
        self.length_m = l1;
        self.motor_on_time_s += run_s;
        DeviceStep {
            motor_on_s: run_s,
            mean_cb_m2_kg: self.config.cb_from_length(mean_length),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn device(l: f64) -> DragDevice {
        DragDevice::new(DragDeviceConfig::default(), l).unwrap()
    }

    #[test]
    fn default_range_is_the_d3_range() {
        let c = DragDeviceConfig::default();
        c.validate().unwrap();
        // C_d A/(2m) with 0.01 and 0.51 m² over 2 × 2.612 kg.
        assert!((c.cb_min() - 2.2 * 0.01 / 5.224).abs() < 1e-15);
        assert!((c.cb_max() - 2.2 * 0.51 / 5.224).abs() < 1e-15);
        assert!((c.cb_min() - 0.0042).abs() < 5e-5 && (c.cb_max() - 0.215).abs() < 5e-4);
        assert_eq!(c.length_from_cb(c.cb_min()).unwrap(), 0.0);
        assert!((c.length_from_cb(c.cb_max()).unwrap() - D3_BOOM_LENGTH_M).abs() < 1e-12);
        assert!(c.length_from_cb(c.cb_max() * 1.001).is_err());
        let e = c.length_from_cb(0.0).unwrap_err().to_string();
        assert!(e.contains("drag_device.ballistic_coefficient_m2_kg"), "{e}");
    }

    #[test]
    fn bad_config_names_the_field() {
        type Edit = fn(&mut DragDeviceConfig);
        let cases: [(&str, Edit); 5] = [
            ("drag_device.boom_length_max_m", |c| {
                c.boom_length_max_m = 3.8
            }),
            ("drag_device.boom_speed_m_s", |c| c.boom_speed_m_s = -0.01),
            ("drag_device.mass_kg", |c| c.mass_kg = 0.0),
            ("drag_device.quantum_m", |c| c.quantum_m = f64::NAN),
            ("drag_device.deadband_m", |c| c.deadband_m = -1.0),
        ];
        for (field, edit) in cases {
            let mut c = DragDeviceConfig::default();
            edit(&mut c);
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
        let e = DragDevice::new(DragDeviceConfig::default(), 3.71)
            .unwrap_err()
            .to_string();
        assert!(e.contains("drag_device.boom_length_m"), "{e}");
        let short = DragDeviceConfig {
            boom_length_max_m: 2.0,
            ..Default::default()
        };
        let e = DragDevice::new(short, 2.5).unwrap_err().to_string();
        assert!(e.contains("boom_length_max_m = 2"), "{e}");
    }

    #[test]
    fn serde_fills_defaults_and_refuses_unknown_fields() {
        let c: DragDeviceConfig = serde_json::from_str(r#"{"mass_kg": 3.0}"#).unwrap();
        assert_eq!(c.mass_kg, 3.0);
        assert_eq!(c.quantum_m, DragDeviceConfig::default().quantum_m);
        assert!(serde_json::from_str::<DragDeviceConfig>(r#"{"boom": 1}"#).is_err());
    }

    #[test]
    fn quantisation_is_to_the_2_cm_grid_and_the_end_stop() {
        let c = DragDeviceConfig::default();
        assert!((c.quantise_length(1.009) - 1.0).abs() < 1e-12);
        assert!((c.quantise_length(1.011) - 1.02).abs() < 1e-12);
        assert_eq!(c.quantise_length(-1.0), 0.0);
        assert_eq!(c.quantise_length(9.0), D3_BOOM_LENGTH_M);
        // A full length off the grid is still reachable (the end stop).
        let odd = DragDeviceConfig {
            boom_length_max_m: 3.69,
            ..Default::default()
        };
        assert_eq!(odd.quantise_length(3.689), 3.69);
        assert!((odd.quantise_length(3.684) - 3.68).abs() < 1e-12);
        let (l, cb) = c.quantise_cb(c.cb_from_length(1.009));
        assert!((l - 1.0).abs() < 1e-12, "{l}");
        assert_eq!(cb, c.cb_from_length(l));
        assert_eq!(c.quantise_cb(1.0), (D3_BOOM_LENGTH_M, c.cb_max()));
    }

    #[test]
    fn a_change_below_the_deadband_runs_no_motor() {
        let mut d = device(1.0);
        assert!(!d.command_length(1.019));
        assert_eq!(d.step(10.0).motor_on_s, 0.0);
        assert_eq!((d.length_m(), d.motor_on_time_s()), (1.0, 0.0));
        // Just past one quantum: moves to the nearest reachable length.
        assert!(d.command_length(1.021));
        let s = d.step(10.0);
        assert!((d.length_m() - 1.02).abs() < 1e-12);
        assert!((s.motor_on_s - 2.0).abs() < 1e-9, "{s:?}");
    }

    #[test]
    fn boom_moves_at_the_boom_speed_and_mean_cb_is_exact() {
        let mut d = device(0.0);
        d.command_length(1.0);
        let s = d.step(50.0);
        assert!((d.length_m() - 0.5).abs() < 1e-12 && d.moving());
        let c = d.config().clone();
        assert!((s.mean_cb_m2_kg - c.cb_from_length(0.25)).abs() < 1e-15);
        // 50 s more reaches 1 m; then rest for 100 s: mean length (0.75·50 + 1·100)/150.
        let s = d.step(150.0);
        assert!(!d.moving() && (d.length_m() - 1.0).abs() < 1e-12);
        assert!((s.motor_on_s - 50.0).abs() < 1e-9);
        let mean = (0.75 * 50.0 + 100.0) / 150.0;
        assert!((s.mean_cb_m2_kg - c.cb_from_length(mean)).abs() < 1e-14);
        assert!((d.motor_on_time_s() - 100.0).abs() < 1e-9);
        assert!((d.cb() - c.cb_from_length(1.0)).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn round_trip_and_monotone(l in 0.0..D3_BOOM_LENGTH_M, dl in 1e-6..1.0f64) {
            let c = DragDeviceConfig::default();
            let cb = c.cb_from_length(l);
            prop_assert!((c.length_from_cb(cb).unwrap() - l).abs() < 1e-12);
            prop_assert!(c.cb_from_length((l + dl).min(D3_BOOM_LENGTH_M)) > cb
                || l + dl > D3_BOOM_LENGTH_M);
            prop_assert!(c.area_m2(l + dl) >= c.area_m2(l));
        }

        #[test]
        fn quantised_lengths_are_nearest_on_the_grid(l in 0.0..D3_BOOM_LENGTH_M) {
            let c = DragDeviceConfig::default();
            let q = c.quantise_length(l);
            let k = q / c.quantum_m;
            prop_assert!((k - k.round()).abs() < 1e-9);
            prop_assert!((q - l).abs() <= 0.5 * c.quantum_m + 1e-12);
        }

        #[test]
        fn motor_time_is_length_change_over_speed(l0 in 0.0..D3_BOOM_LENGTH_M,
                                                  l1 in 0.0..D3_BOOM_LENGTH_M) {
            let mut d = device(l0);
            let start = d.length_m();
            let moved = d.command_length(l1);
            d.step(1.0e4);
            prop_assert!(!d.moving());
            let dl = (d.length_m() - start).abs();
            prop_assert!((d.motor_on_time_s() - dl / d.config().boom_speed_m_s).abs() < 1e-6);
            prop_assert_eq!(moved, (l1 - start).abs() > d.config().deadband_m);
            if !moved {
                prop_assert_eq!(d.motor_on_time_s(), 0.0);
            }
        }
    }
}

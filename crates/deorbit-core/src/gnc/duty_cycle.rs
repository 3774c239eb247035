//! The P1 magnetorquer / magnetometer duty cycle (P1 §III.A; docs/models.md#p1-duty-cycle,
//! docs/models.md#control-law-and-sampling).
//!
//! Time is measured from the start of the control timeline t0 (pass `t - t0`). Cycle k spans
//! [kP, (k+1)P) with P = torquer_on_s + measure_s (5 s by default):
//!
//! * [kP, kP + torquer_on_s): `Actuating` — the torquers apply the command computed from
//!   sample k, held constant (zero-order hold);
//! * [kP + torquer_on_s, (k+1)P): `Measuring` — dipole zero, magnetometer integrating.
//!
//! Sample k is taken at t = kP, the END of the preceding measurement window. Sample 0 (t = 0)
//! assumes a measurement window just before the timeline starts, so the first actuating phase
//! already has a command. Intervals are half-open: a boundary instant belongs to the phase that
//! starts there.

use crate::error::{check_positive, Result};
use crate::Vector3;

/// Phase of the duty cycle at an instant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DutyPhase {
    Actuating,
    Measuring,
}

/// Duty-cycle timing.
#[derive(Clone, Debug, PartialEq)]
pub struct DutyCycle {
    torquer_on_s: f64,
    measure_s: f64,
}

impl Default for DutyCycle {
    /// P1: torquers on 4 s, measuring 1 s.
    fn default() -> Self {
        Self {
            torquer_on_s: 4.0,
            measure_s: 1.0,
        }
    }
}

impl DutyCycle {
    /// The phases of one cycle, in order (as the sampled loop's phase index counts them).
    pub const PHASES: [DutyPhase; 2] = [DutyPhase::Actuating, DutyPhase::Measuring];

    /// Both durations finite and > 0.
    pub fn new(torquer_on_s: f64, measure_s: f64) -> Result<Self> {
        check_positive("duty_cycle.torquer_on_s", torquer_on_s)?;
        check_positive("duty_cycle.measure_s", measure_s)?;
        Ok(Self {
            torquer_on_s,
            measure_s,
        })
    }

    pub fn torquer_on_s(&self) -> f64 {
        self.torquer_on_s
    }

    pub fn measure_s(&self) -> f64 {
        self.measure_s
    }

    /// Period P (s).
    pub fn period_s(&self) -> f64 {
        self.torquer_on_s + self.measure_s
    }

    /// Index k of the cycle containing `t_s` (floor(t/P), robust to round-off at boundaries).
    pub fn cycle_index(&self, t_s: f64) -> i64 {
        let p = self.period_s();
        let mut k = (t_s / p).floor() as i64;
        if self.sample_time_s(k + 1) <= t_s {
            k += 1;
        } else if self.sample_time_s(k) > t_s {
            k -= 1;
        }
        k
    }

    /// Time of sample k (s): kP.
    pub fn sample_time_s(&self, k: i64) -> f64 {
        k as f64 * self.period_s()
    }

    /// Start of the actuating phase of cycle k, its end (= start of measuring) and the cycle end.
    pub fn cycle_bounds_s(&self, k: i64) -> (f64, f64, f64) {
        let t0 = self.sample_time_s(k);
        (t0, t0 + self.torquer_on_s, self.sample_time_s(k + 1))
    }

    /// Phase at `t_s`.
    pub fn phase_at(&self, t_s: f64) -> DutyPhase {
        let (_, t_meas, _) = self.cycle_bounds_s(self.cycle_index(t_s));
        if t_s < t_meas {
            DutyPhase::Actuating
        } else {
            DutyPhase::Measuring
        }
    }

    /// Time of the sample whose command is held at `t_s` (the latest sample at or before t).
    pub fn last_sample_time_s(&self, t_s: f64) -> f64 {
        self.sample_time_s(self.cycle_index(t_s))
    }

    /// First sample instant strictly after `t_s`.
    pub fn next_sample_time_s(&self, t_s: f64) -> f64 {
        self.sample_time_s(self.cycle_index(t_s) + 1)
    }

    /// First phase boundary (start of measuring or next sample) strictly after `t_s`; an
    /// integrator should stop there.
    pub fn next_boundary_s(&self, t_s: f64) -> f64 {
        let (_, t_meas, t_end) = self.cycle_bounds_s(self.cycle_index(t_s));
        if t_s < t_meas {
            t_meas
        } else {
            t_end
        }
    }

    /// Dipole applied at `t_s` given the command held from the last sample: the command while
    /// actuating, zero while measuring.
    pub fn applied_dipole(&self, t_s: f64, held_command_A_m2: &Vector3) -> Vector3 {
        match self.phase_at(t_s) {
            DutyPhase::Actuating => *held_command_A_m2,
            DutyPhase::Measuring => Vector3::zeros(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p1_timeline() {
        let d = DutyCycle::default();
        assert_eq!(d.period_s(), 5.0);
        let cases = [
            (0.0, DutyPhase::Actuating, 0),
            (3.999, DutyPhase::Actuating, 0),
            (4.0, DutyPhase::Measuring, 0),
            (4.999, DutyPhase::Measuring, 0),
            (5.0, DutyPhase::Actuating, 1),
            (9.5, DutyPhase::Measuring, 1),
            (-0.5, DutyPhase::Measuring, -1),
        ];
        for (t, phase, k) in cases {
            assert_eq!(d.phase_at(t), phase, "t = {t}");
            assert_eq!(d.cycle_index(t), k, "t = {t}");
        }
        assert_eq!(d.last_sample_time_s(7.2), 5.0);
        assert_eq!(d.next_sample_time_s(5.0), 10.0);
        assert_eq!(d.next_boundary_s(5.0), 9.0);
        assert_eq!(d.next_boundary_s(9.0), 10.0);
        assert_eq!(d.cycle_bounds_s(3), (15.0, 19.0, 20.0));
        let m = Vector3::new(0.1, 0.0, -0.2);
        assert_eq!(d.applied_dipole(1.0, &m), m);
        assert_eq!(d.applied_dipole(4.5, &m), Vector3::zeros());
    }

    #[test]
    fn boundaries_are_robust_to_round_off() {
        let d = DutyCycle::new(0.7, 0.1).unwrap();
        for k in 0..10_000i64 {
            let t = d.sample_time_s(k);
            assert_eq!(d.cycle_index(t), k);
            assert_eq!(d.phase_at(t), DutyPhase::Actuating);
            let (_, t_meas, _) = d.cycle_bounds_s(k);
            assert_eq!(d.phase_at(t_meas), DutyPhase::Measuring);
        }
    }

    #[test]
    fn validation() {
        assert!(DutyCycle::new(0.0, 1.0).is_err());
        assert!(DutyCycle::new(4.0, -1.0).is_err());
        assert!(DutyCycle::new(4.0, f64::NAN).is_err());
    }
}

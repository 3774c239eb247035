//! The mission's D3 dart attitude plant stepped from outside (docs/mission.md): the mission simulation
//! holds the flight software's torquer dipole and the booms' measured lengths over an interval
//! and advances the dart's orbit and attitude through it (the same plant and RK4 step as the
//! `d3_attitude` run), then reads the ideal gyro and magnetometer.

use crate::error::{invalid, Result};
use crate::gnc::attitude::dcm_body_gcrf;
use crate::sim::d3::config::D3AttitudeConfig;
use crate::sim::d3::run::{body_rate, initial_plant, vec3, D3Input, D3Plant, D3State};
use crate::sim::sampled::{Plant, StepEnd};
use crate::spacecraft::dart::N_BOOMS;
use crate::Vector3;
use nalgebra::Vector4;

/// What the sensors read after an advance (ideal gyro and magnetometer, body axes).
#[allow(non_snake_case)]
#[derive(Clone, Debug)]
pub struct AttitudeSample {
    pub t_s: f64,
    pub rate_body_rad_s: Vector3,
    pub field_body_T: Vector3,
    pub boom_lengths_m: [f64; N_BOOMS],
}

/// The dart (orbit + attitude, 13 states) with a held dipole and boom targets per interval.
pub struct AttitudeStepper {
    plant: D3Plant,
    y: D3State,
    t_s: f64,
    step_s: f64,
}

impl AttitudeStepper {
    /// From a `d3_attitude` configuration (its orbit, initial attitude and rate, dart and
    /// environment); the integration step is `control.period_s / simulation.substeps`.
    /// `span_s` bounds the environment's time span.
    pub fn new(cfg: &D3AttitudeConfig, span_s: f64) -> Result<AttitudeStepper> {
        cfg.validate()?;
        let step_s = cfg.control.period_s / cfg.simulation.substeps as f64;
        let (plant, y) = initial_plant(cfg, span_s)?;
        Ok(AttitudeStepper {
            plant,
            y,
            t_s: 0.0,
            step_s,
        })
    }

    /// Advances by `dt_s` (whole integration steps, the last one shortened) with the dipole
    /// and the boom lengths held; the plant's booms move toward `boom_lengths_m` at their speed.
    #[allow(non_snake_case)]
    pub fn advance(
        &mut self,
        dt_s: f64,
        dipole_A_m2: Vector3,
        boom_lengths_m: [f64; N_BOOMS],
    ) -> Result<AttitudeSample> {
        if !(dt_s.is_finite() && dt_s >= 0.0) || dipole_A_m2.iter().any(|x| !x.is_finite()) {
            return Err(invalid(
                "attitude.advance",
                format!("needs a finite dt_s >= 0 and dipole, got {dt_s} s, {dipole_A_m2:?}"),
            ));
        }
        self.plant.model.check_lengths(&boom_lengths_m)?;
        let u = D3Input {
            dipole_A_m2,
            targets_m: boom_lengths_m,
        };
        let end = self.t_s + dt_s;
        while self.t_s < end - 1e-9 {
            let h = self.step_s.min(end - self.t_s);
            let (StepEnd::Continue(y) | StepEnd::Stop { y, .. }) =
                self.plant.step(self.t_s, &self.y, h, &u)?;
            self.y = y;
            self.t_s += h;
        }
        Ok(self.sample())
    }

    #[allow(non_snake_case)]
    pub fn sample(&self) -> AttitudeSample {
        let q = Vector4::new(self.y[6], self.y[7], self.y[8], self.y[9]);
        AttitudeSample {
            t_s: self.t_s,
            rate_body_rad_s: body_rate(&self.plant.dart, &self.y),
            field_body_T: dcm_body_gcrf(&q) * self.plant.b_now,
            boom_lengths_m: self.plant.dart.lengths_m,
        }
    }

    /// Orbit state (GCRF) of the dart.
    pub fn orbit(&self) -> (Vector3, Vector3) {
        (vec3(&self.y, 0), vec3(&self.y, 3))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::KeplerElements;
    use crate::sim::config::InitialState;

    fn config(rate_rad_s: [f64; 3]) -> D3AttitudeConfig {
        let (r, v) = KeplerElements {
            a_m: 6_778_137.0,
            e: 0.0,
            i_rad: 51.6_f64.to_radians(),
            raan_rad: 0.0,
            argp_rad: 0.0,
            ta_rad: 0.0,
        }
        .to_state(crate::constants::MU_EARTH_M3_S2)
        .unwrap();
        let epoch = crate::time::Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
        let mut cfg = D3AttitudeConfig::new(InitialState::new(epoch, r, v));
        cfg.attitude.rate_rad_s = rate_rad_s;
        cfg
    }

    #[test]
    fn free_tumble_keeps_the_rate_and_a_damping_dipole_slows_it() {
        let w = 5.0_f64.to_radians();
        let mut free = AttitudeStepper::new(&config([w, w, w]), 3600.0).unwrap();
        let s0 = free.sample().rate_body_rad_s.norm();
        let s1 = free.advance(60.0, Vector3::zeros(), [0.0; 4]).unwrap();
        assert!((s1.t_s - 60.0).abs() < 1e-9);
        // torque-free apart from small environmental torques: |ω| changes little in a minute
        assert!((s1.rate_body_rad_s.norm() - s0).abs() < 0.05 * s0);
        assert!(s1.field_body_T.norm() > 1.0e-5 && s1.field_body_T.norm() < 7.0e-5);
        // the core's B-dot, held over each control period, removes rate
        let cfg = config([w, w, w]);
        let mut damped = AttitudeStepper::new(&cfg, 3600.0).unwrap();
        let torquers = crate::spacecraft::Magnetorquers::new(cfg.control.max_dipole_A_m2).unwrap();
        let mut bdot =
            crate::gnc::bdot::BDot::new(cfg.control.bdot_gain, cfg.control.period_s, torquers)
                .unwrap();
        let mut s = damped.sample();
        for _ in 0..1800 {
            let m = bdot.command(&s.field_body_T);
            s = damped.advance(cfg.control.period_s, m, [0.0; 4]).unwrap();
        }
        assert!(
            s.rate_body_rad_s.norm() < 0.8 * s0,
            "{} vs {s0}",
            s.rate_body_rad_s.norm()
        );
    }
}

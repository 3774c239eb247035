//! The P2 truth spacecraft (docs/models.md#p2-closed-loop): the density error of the truth
//! model, drag with that error, and the truth plant flown on the sampled-data loop (gravity and
//! the perturbed drag with the commanded C_b, the de-orbit and final-altitude crossings).

use crate::constants::R_EARTH_EQ_M;
use crate::dynamics::forces::{
    BallisticSource, DragForce, ForceInput, ForceModel, GravityForce, Wrench,
};
use crate::dynamics::orbit::{OrbitDynamics, OrbitState, ORBIT_STATE_DIM};
use crate::error::Result;
use crate::frames::TerrestrialFrame;
use crate::integrate::{integrate, AdaptiveOptions, Event};
use crate::sim::environment::Environment;
use crate::sim::p2::config::{DensityErrorKind, P2Config};
use crate::sim::propagate::AltitudeCrossing;
use crate::sim::sampled::{Plant, StepEnd};
use crate::spacecraft::Rng;
use crate::time::Epoch;
use crate::Vector3;
use std::f64::consts::TAU;
use std::sync::Arc;

/// ρ_true/ρ_model − 1 = Σ A_k sin(2π t/P_k + φ_k) (t from the run's start).
#[derive(Clone, Debug, PartialEq)]
pub struct SinusoidalDensityError {
    pub amplitudes: Vec<f64>,
    pub periods_s: Vec<f64>,
    pub phases_rad: Vec<f64>,
}

impl SinusoidalDensityError {
    pub fn none() -> Self {
        SinusoidalDensityError {
            amplitudes: vec![],
            periods_s: vec![],
            phases_rad: vec![],
        }
    }

    pub fn error(&self, t_s: f64) -> f64 {
        self.amplitudes
            .iter()
            .zip(&self.periods_s)
            .zip(&self.phases_rad)
            .map(|((a, p), ph)| a * (TAU * t_s / p + ph).sin())
            .sum()
    }
}

/// Drag with the truth's density error: drag is linear in ρ, so the wrench scales.
#[derive(Clone, Debug)]
pub struct PerturbedDrag {
    pub drag: DragForce,
    pub error: SinusoidalDensityError,
}

impl ForceModel for PerturbedDrag {
    fn name(&self) -> &'static str {
        "drag"
    }

    fn evaluate(&self, x: &ForceInput) -> Wrench {
        let mut w = self.drag.evaluate(x);
        let f = 1.0 + self.error.error(x.t_s);
        w.accel_gcrf_m_s2 *= f;
        w.drag_power_W_kg *= f;
        w.density_kg_m3 *= f;
        w
    }
}

/// The initial truth density error of a run.
pub(crate) fn density_error(cfg: &P2Config) -> SinusoidalDensityError {
    let d = &cfg.truth.density_error;
    if d.kind == DensityErrorKind::None {
        return SinusoidalDensityError::none();
    }
    let phases = d.phases_rad.clone().unwrap_or_else(|| {
        let mut rng = Rng::derive(cfg.simulation.seed, 0xD3);
        d.periods_s
            .iter()
            .map(|_| rng.uniform_range(0.0, TAU))
            .collect()
    });
    SinusoidalDensityError {
        amplitudes: d.amplitudes.clone(),
        periods_s: d.periods_s.clone(),
        phases_rad: phases,
    }
}

/// The truth spacecraft: orbit dynamics with the commanded C_b and the density error.
pub(crate) struct TruthPlant {
    pub(crate) dynamics: OrbitDynamics<(GravityForce, PerturbedDrag)>,
    pub(crate) frame: TerrestrialFrame,
    pub(crate) rtol: f64,
    pub(crate) atol: f64,
    pub(crate) eval_alt_m: f64,
    pub(crate) final_alt_m: f64,
    /// (t, state) where the de-orbit altitude was crossed.
    pub(crate) crossing: Option<(f64, OrbitState)>,
    /// The integrator's step proposal at the end of the previous control interval: each
    /// interval restarts the integration (the commanded C_b may change there) but not from the
    /// starting-step heuristic, which would cost several short steps every interval.
    pub(crate) h_next: Option<f64>,
}

impl TruthPlant {
    /// The truth plant of a configuration from `epoch0` in `env`, with the density error `error`
    /// on the drag the boom commands.
    pub(crate) fn new(
        cfg: &P2Config,
        env: &Arc<Environment>,
        epoch0: Epoch,
        error: SinusoidalDensityError,
    ) -> TruthPlant {
        let forces = (
            GravityForce::default(),
            PerturbedDrag {
                drag: DragForce::new(BallisticSource::Commanded),
                error,
            },
        );
        TruthPlant {
            dynamics: OrbitDynamics::new(epoch0, env.clone(), forces),
            frame: env.frame(),
            rtol: cfg.simulation.rtol,
            atol: cfg.simulation.atol_m,
            eval_alt_m: cfg.guidance.settings.deorbit_altitude_m,
            final_alt_m: cfg.simulation.final_altitude_m,
            crossing: None,
            h_next: None,
        }
    }
}

impl Plant for TruthPlant {
    type State = OrbitState;
    type Input = f64;

    fn step(&mut self, t: f64, y: &OrbitState, h: f64, cb: &f64) -> Result<StepEnd<OrbitState>> {
        self.dynamics.actuation.cb_m2_kg = *cb;
        let epoch0 = self.dynamics.epoch0;
        let low = Vector3::new(y[0], y[1], y[2]).norm() < R_EARTH_EQ_M + self.eval_alt_m + 60.0e3;
        let opts = AdaptiveOptions {
            rtol: self.rtol,
            atol: self.atol,
            dense_output: false,
            h_init: self.h_next,
            ..Default::default()
        };
        let mut ev_eval = AltitudeCrossing {
            alt_m: self.eval_alt_m,
            epoch0,
            frame: &mut self.frame.clone(),
            terminal: false,
        };
        let mut frame2 = self.frame.clone();
        let mut ev_final = AltitudeCrossing {
            alt_m: self.final_alt_m,
            epoch0,
            frame: &mut frame2,
            terminal: true,
        };
        let mut events: Vec<&mut dyn Event<ORBIT_STATE_DIM>> = if low {
            vec![&mut ev_eval, &mut ev_final]
        } else {
            vec![]
        };
        let out = integrate(
            &mut self.dynamics,
            t,
            *y,
            t + h,
            &opts,
            &mut events,
            &mut |_| true,
        )?;
        self.h_next = (out.h_next > 0.0).then_some(out.h_next);
        for hit in &out.events {
            if hit.index == 0 && self.crossing.is_none() {
                self.crossing = Some((hit.t, hit.y));
            }
        }
        Ok(match out.terminated_by {
            Some(_) => StepEnd::Stop {
                t_s: out.t,
                y: out.y,
            },
            None => StepEnd::Continue(out.y),
        })
    }
}

//! The P2 closed loop (docs/models.md#p2-closed-loop): guidance generation, then the truth
//! spacecraft flown on the sampled-data loop with GPS → EKF → LQR → D3 deployer, guidance
//! refresh, down to the final altitude. The parts: [`start`](super::start) (the guidance's
//! environment, start altitude and generation), [`truth`](super::truth) (the plant),
//! [`flight`](super::flight) (the controller), [`recorder`](super::recorder) (the series) and
//! [`metrics`](super::metrics) (the summary); this module wires them.

use crate::constants::DAY_S;
use crate::dynamics::orbit::OrbitState;
use crate::error::Result;
use crate::sim::environment::Environment;
use crate::sim::p2::config::P2Config;
use crate::sim::p2::flight::{FlightSoftware, AFTER_REENTRY_S};
use crate::sim::p2::guidance::{CbSegment, GuidanceResult};
use crate::sim::p2::metrics::{closed_loop_metrics, spliced_profile, target_point};
use crate::sim::p2::recorder::{NoRecorder, P2Recorder, Recording};
use crate::sim::p2::track::{replay, GuidanceTrack};
use crate::sim::p2::truth::{density_error, TruthPlant};
use crate::sim::sampled::{run_sampled_loop, Phase, Timeline};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

pub use crate::sim::p2::metrics::P2Summary;
pub use crate::sim::p2::recorder::P2Series;
pub use crate::sim::p2::start::{
    circular_state, frozen_indices, guidance_environment, start_altitude_m, start_altitude_m_with,
    START_ALTITUDE_RTOL,
};
pub use crate::sim::p2::truth::{PerturbedDrag, SinusoidalDensityError};

/// Everything a P2 run produces.
#[derive(Clone, Debug, Serialize)]
pub struct P2Output {
    pub guidance: GuidanceResult,
    /// Every guidance flown: (start offset s, result).
    pub guidances: Vec<(f64, GuidanceResult)>,
    /// The C_b profile actually planned over the run (refreshes spliced in), from the run start.
    pub cb_profile: Vec<CbSegment>,
    pub series: Option<P2Series>,
    pub summary: P2Summary,
}

/// Runs a P2 scenario: guidance, then (if configured) the closed loop. `progress(fraction)`
/// returning false cancels.
pub fn run_p2(cfg: &P2Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<P2Output> {
    cfg.validate()?;
    let epoch = cfg.orbit.epoch;
    let mut prop = crate::sim::p2::start::guidance_propagator(cfg, &epoch)?;
    let h0 = start_altitude_m(cfg)?;
    let (r0, v0) = circular_state(cfg, h0)?;
    let started = Instant::now();
    let closed = cfg.simulation.closed_loop;
    let g_share = if closed { 0.25 } else { 1.0 };
    let guidance = crate::sim::p2::start::generate(cfg, &mut prop, &epoch, &r0, &v0, &mut |f| {
        progress(f * g_share)
    })?;
    let guidance_compute_s = started.elapsed().as_secs_f64();
    let mut summary = P2Summary::of_guidance(cfg, h0, &guidance, guidance_compute_s);
    if !closed {
        return Ok(P2Output {
            cb_profile: guidance.profile.clone(),
            guidances: vec![(0.0, guidance.clone())],
            guidance,
            series: None,
            summary,
        });
    }
    let h = cfg.simulation.control_step_s;
    let track = replay(
        &mut prop,
        &epoch,
        0.0,
        &r0,
        &v0,
        guidance.clone(),
        h,
        cfg.simulation.final_altitude_m,
    )?;
    summary.set_replayed_reentry(&track, &target_point(cfg));
    // The truth.
    let truth_env = Arc::new(Environment::build(
        &cfg.truth.environment,
        &epoch,
        &epoch.plus_seconds(cfg.guidance.settings.max_horizon_s + DAY_S),
    )?);
    let err = density_error(cfg);
    let mut plant = TruthPlant::new(cfg, &truth_env, epoch, err.clone());
    let fsw = FlightSoftware::new(cfg, track, 1.0 - g_share)?;
    let mut rec = P2Recorder::new(truth_env.frame(), epoch, err);
    // The loop ends AFTER_REENTRY_S after the re-entry of the guidance in force (the flight
    // software's `end_s`). This bounds the work whatever the refreshes do: a refresh made before
    // the first guidance's re-entry re-enters within the guidance horizon of that.
    let duration = guidance.reentry_s + cfg.guidance.settings.max_horizon_s + AFTER_REENTRY_S;
    let timeline = Timeline {
        phases: vec![Phase {
            duration_s: h,
            steps: 1,
        }],
        duration_s: duration,
        progress_every_cycles: 60,
    };
    let y0 = OrbitState::from_column_slice(&[r0.x, r0.y, r0.z, v0.x, v0.y, v0.z, 0.0]);
    let mut ctl = Recording { fsw, rec: &mut rec };
    let scale = ctl.fsw.progress_scale;
    let expected = guidance.reentry_s;
    let outcome = run_sampled_loop(
        &mut plant,
        &mut ctl,
        &mut NoRecorder,
        &timeline,
        y0,
        &mut |f| progress(g_share + scale * (f * duration / expected).min(1.0)),
    )?;
    let fsw = ctl.fsw;
    if outcome.stopped_at_s.is_some() {
        // The last row of the series: the spacecraft at its final-altitude crossing (the loop's
        // end time is the crossing's, inside the last control step) beside the guidance then.
        rec.record(outcome.t_s, &outcome.y, &outcome.command, &fsw);
    }
    closed_loop_metrics(
        &mut summary,
        cfg,
        &mut prop,
        truth_env.frame(),
        &fsw,
        &plant,
        &outcome,
        &rec.series,
    );
    let all: Vec<&GuidanceTrack> = fsw.tracks_done.iter().chain([&fsw.track]).collect();
    let cb_profile = spliced_profile(&all);
    let guidances = all.iter().map(|t| (t.t0_s, t.result.clone())).collect();
    Ok(P2Output {
        guidance,
        guidances,
        cb_profile,
        series: Some(rec.series),
        summary,
    })
}

/// The guidance alone (`deorbit guidance`).
pub fn run_guidance(cfg: &P2Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<P2Output> {
    let mut c = cfg.clone();
    c.simulation.closed_loop = false;
    run_p2(&c, progress)
}

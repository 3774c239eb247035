//! The figures of a P2 run: the summary, the closed loop's metrics (the spacecraft's crossings
//! of the de-orbit and final altitudes against the target and the guidance in force, the
//! tracking errors) and the planned C_b profile with the refreshes spliced in.

use crate::dynamics::orbit::OrbitState;
use crate::frames::TerrestrialFrame;
use crate::gnc::guidance::targeting::{
    geodetic_ground_point, great_circle_distance_m, GroundPoint,
};
use crate::sim::p2::config::P2Config;
use crate::sim::p2::flight::{Command, FlightSoftware};
use crate::sim::p2::guidance::{CbSegment, GuidanceResult};
use crate::sim::p2::recorder::P2Series;
use crate::sim::p2::track::GuidanceTrack;
use crate::sim::p2::truth::TruthPlant;
use crate::sim::propagate::Propagator;
use crate::sim::sampled::LoopOutcome;
use crate::time::Epoch;
use crate::Vector3;
use serde::Serialize;

/// Summary of a P2 run (SI; None where it did not happen).
#[derive(Clone, Debug, Default, Serialize)]
pub struct P2Summary {
    pub start_altitude_m: f64,
    pub deorbited: bool,
    pub target_lat_rad: f64,
    pub target_lon_rad: f64,
    /// The first guidance's de-orbit point (of its replay, the tracked reference; the
    /// generator's own prediction without closed loop) and its distance from the target.
    pub guidance_error_m: f64,
    /// The generator's own prediction's distance from the target.
    pub guidance_internal_error_m: f64,
    pub guidance_converged: bool,
    pub guidance_reentry_s: f64,
    pub guidance_reentry_lat_rad: f64,
    pub guidance_reentry_lon_rad: f64,
    /// The guidance in force at the end (after refreshes).
    pub final_guidance_error_m: f64,
    pub final_guidance_reentry_s: f64,
    pub final_guidance_reentry_lat_rad: f64,
    pub final_guidance_reentry_lon_rad: f64,
    pub guidance_propagations: usize,
    pub guidance_compute_s: f64,
    pub refresh_compute_s: f64,
    pub refreshes: usize,
    pub refresh_checks: usize,
    /// The spacecraft at the de-orbit altitude.
    pub reentry_s: Option<f64>,
    pub reentry_lat_rad: Option<f64>,
    pub reentry_lon_rad: Option<f64>,
    pub reentry_miss_target_m: Option<f64>,
    pub reentry_miss_guidance_m: Option<f64>,
    pub tracking_error_m_at_deorbit_altitude: Option<f64>,
    /// Distance between the points where the spacecraft and the tracked guidance cross the
    /// final altitude (each at its own crossing time).
    pub tracking_error_m_at_final_altitude: Option<f64>,
    /// Distance to the guidance at the instant the spacecraft crosses the final altitude.
    pub position_error_m_at_final_altitude_same_time: Option<f64>,
    /// Ground distance from the spacecraft's crossing of the final altitude to the target (the
    /// mission's success criterion is scored there).
    pub final_altitude_miss_target_m: Option<f64>,
    /// The largest distance from the guidance over the whole run, the uncontrolled fall below
    /// the de-orbit altitude included.
    pub max_position_error_m: f64,
    /// The largest distance from the guidance while the loop tracks it: samples up to the
    /// spacecraft's de-orbit-altitude crossing (the whole run when it has none).
    pub max_position_error_m_tracked: f64,
    /// The deployer's on-time over the flight time (`motor_on` in the series marks the samples
    /// whose following step had any boom motion, a different count).
    pub motor_on_fraction: f64,
    pub motor_on_s: f64,
    pub end_s: f64,
    pub cycles: u64,
    /// The spacecraft outlived the guidance trajectory (then held the terminal C_b).
    pub past_guidance: bool,
}

impl P2Summary {
    /// The summary of a run's first guidance (generated from the start altitude `h0` in
    /// `guidance_compute_s`), before any closed loop.
    pub(crate) fn of_guidance(
        cfg: &P2Config,
        h0: f64,
        guidance: &GuidanceResult,
        guidance_compute_s: f64,
    ) -> P2Summary {
        P2Summary {
            start_altitude_m: h0,
            target_lat_rad: cfg.target.lat_rad,
            target_lon_rad: cfg.target.lon_rad,
            guidance_error_m: guidance.error_m,
            guidance_internal_error_m: guidance.own_error_m,
            guidance_converged: guidance.converged,
            guidance_reentry_s: guidance.reentry_s,
            guidance_reentry_lat_rad: guidance.reentry_lat_rad,
            guidance_reentry_lon_rad: guidance.reentry_lon_rad,
            final_guidance_error_m: guidance.error_m,
            final_guidance_reentry_s: guidance.reentry_s,
            final_guidance_reentry_lat_rad: guidance.reentry_lat_rad,
            final_guidance_reentry_lon_rad: guidance.reentry_lon_rad,
            guidance_propagations: guidance.propagations,
            guidance_compute_s,
            max_position_error_m: f64::NAN,
            max_position_error_m_tracked: f64::NAN,
            ..Default::default()
        }
    }

    /// The first guidance's re-entry where its replay (the tracked reference) crosses the
    /// de-orbit altitude, if it does.
    pub(crate) fn set_replayed_reentry(&mut self, track: &GuidanceTrack, target: &GroundPoint) {
        if let Some((t, lat, lon)) = track.reentry {
            self.guidance_reentry_s = t;
            self.guidance_reentry_lat_rad = lat;
            self.guidance_reentry_lon_rad = lon;
            self.guidance_error_m = great_circle_distance_m(
                &GroundPoint {
                    lat_rad: lat,
                    lon_rad: lon,
                },
                target,
            );
        }
    }
}

/// The spacecraft's crossing of an altitude (at `t_s` from the run's epoch) against the target
/// and the guidance track in force: the P2 summary's crossing figures and the mission's.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CrossingMetrics {
    pub t_s: f64,
    pub lat_rad: f64,
    pub lon_rad: f64,
    /// Ground distance to the target.
    pub miss_target_m: Option<f64>,
    /// Ground distance to the guidance's own de-orbit point (its replay's crossing).
    pub miss_guidance_m: Option<f64>,
    /// Distance to the guidance's position at the same instant (inside the track).
    pub tracking_error_m: Option<f64>,
}

/// [`CrossingMetrics`] of the spacecraft at `r` (GCRF) `t_s` after `epoch`.
pub(crate) fn crossing_metrics(
    frame: &mut TerrestrialFrame,
    epoch: &Epoch,
    t_s: f64,
    r: &Vector3,
    target: Option<&GroundPoint>,
    track: Option<&GuidanceTrack>,
) -> CrossingMetrics {
    let p = geodetic_ground_point(frame, &epoch.plus_seconds(t_s), r);
    CrossingMetrics {
        t_s,
        lat_rad: p.lat_rad,
        lon_rad: p.lon_rad,
        miss_target_m: target.map(|g| great_circle_distance_m(&p, g)),
        miss_guidance_m: track.map(|tr| {
            let (_, lat_rad, lon_rad) = tr.reentry();
            great_circle_distance_m(&p, &GroundPoint { lat_rad, lon_rad })
        }),
        tracking_error_m: track
            .and_then(|tr| tr.state_at(t_s))
            .map(|(rg, _)| (r - rg).norm()),
    }
}

/// The largest distance from the guidance over the samples a run tracks (GCRF positions at
/// the same instant, inside the guidance's track): the mission's largest tracking error over its
/// TRACKING samples, scored by the rendezvous objective.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MaxTrackingError {
    /// 0 before any sample inside a track.
    pub max_m: f64,
    /// The samples that fell inside the track.
    pub samples: u64,
}

impl MaxTrackingError {
    /// Adds the spacecraft at `r` (GCRF) `t_s` after the run's epoch against `track`; returns the
    /// distance when `t_s` is inside the track.
    pub(crate) fn add(&mut self, t_s: f64, r: &Vector3, track: &GuidanceTrack) -> Option<f64> {
        let (rg, _) = track.state_at(t_s)?;
        let d = (r - rg).norm();
        self.max_m = self.max_m.max(d);
        self.samples += 1;
        Some(d)
    }
}

/// The target of a configuration as a ground point.
pub(crate) fn target_point(cfg: &P2Config) -> GroundPoint {
    GroundPoint {
        lat_rad: cfg.target.lat_rad,
        lon_rad: cfg.target.lon_rad,
    }
}

/// The closed loop's figures into `summary`: the loop's end, the flight software's counts, the
/// guidance in force at the end, the spacecraft's crossings of the de-orbit and final altitudes
/// (miss to the target and to the guidance, tracking errors) and the largest distances from the
/// guidance in the recorded `series`. `prop` is the guidance's propagator (the final track's
/// crossing of the final altitude), `frame` the truth's.
#[allow(clippy::too_many_arguments)]
pub(crate) fn closed_loop_metrics(
    summary: &mut P2Summary,
    cfg: &P2Config,
    prop: &mut Propagator,
    mut frame: TerrestrialFrame,
    fsw: &FlightSoftware,
    plant: &TruthPlant,
    outcome: &LoopOutcome<OrbitState, Command>,
    series: &P2Series,
) {
    let epoch = cfg.orbit.epoch;
    let target = target_point(cfg);
    summary.past_guidance = fsw.past_guidance;
    let final_track = &fsw.track;
    summary.end_s = outcome.t_s;
    summary.cycles = outcome.cycles;
    summary.deorbited = outcome.stopped_at_s.is_some();
    summary.motor_on_s = fsw.motor_on_s;
    summary.motor_on_fraction = fsw.motor_on_s / outcome.t_s.max(1.0);
    summary.refreshes = fsw.refreshes;
    summary.refresh_checks = fsw.checks;
    summary.refresh_compute_s = fsw.guidance_compute_s;
    let (fg_t, fg_lat, fg_lon) = final_track.reentry();
    summary.final_guidance_reentry_s = fg_t;
    summary.final_guidance_reentry_lat_rad = fg_lat;
    summary.final_guidance_reentry_lon_rad = fg_lon;
    summary.final_guidance_error_m = great_circle_distance_m(
        &GroundPoint {
            lat_rad: fg_lat,
            lon_rad: fg_lon,
        },
        &target,
    );
    if let Some((tc, yc)) = plant.crossing {
        let r = Vector3::new(yc[0], yc[1], yc[2]);
        let c = crossing_metrics(&mut frame, &epoch, tc, &r, Some(&target), Some(final_track));
        summary.reentry_s = Some(tc);
        summary.reentry_lat_rad = Some(c.lat_rad);
        summary.reentry_lon_rad = Some(c.lon_rad);
        summary.reentry_miss_target_m = c.miss_target_m;
        summary.reentry_miss_guidance_m = c.miss_guidance_m;
        summary.tracking_error_m_at_deorbit_altitude = c.tracking_error_m;
    }
    if summary.deorbited {
        // Both at the spacecraft's crossing time (`outcome.t_s` is the crossing, inside the last
        // control step), and where each crosses the final altitude (each at its own time).
        let y = outcome.y;
        let r = Vector3::new(y[0], y[1], y[2]);
        let c = crossing_metrics(
            &mut frame,
            &epoch,
            outcome.t_s,
            &r,
            Some(&target),
            Some(final_track),
        );
        summary.position_error_m_at_final_altitude_same_time = c.tracking_error_m;
        summary.tracking_error_m_at_final_altitude = final_track
            .crossing(prop, &epoch, cfg.simulation.final_altitude_m)
            .map(|(_, rg)| (r - rg).norm());
        summary.final_altitude_miss_target_m = c.miss_target_m;
    }
    let s = series;
    let tracked_until_s = summary.reentry_s.unwrap_or(f64::INFINITY);
    let max_norm = |until_s: f64| {
        s.t_s
            .iter()
            .zip(&s.dr_m)
            .filter(|(t, _)| **t <= until_s)
            .map(|(_, d)| Vector3::from(*d).norm())
            .filter(|x| x.is_finite())
            .fold(0.0, f64::max)
    };
    summary.max_position_error_m = max_norm(f64::INFINITY);
    summary.max_position_error_m_tracked = max_norm(tracked_until_s);
}

/// The planned profile with the refreshes spliced in: each track's segments (from the run
/// start) up to the start of the track that replaced it.
pub(crate) fn spliced_profile(tracks: &[&GuidanceTrack]) -> Vec<CbSegment> {
    let mut cb_profile: Vec<CbSegment> = Vec::new();
    for (j, tr) in tracks.iter().enumerate() {
        let until = tracks.get(j + 1).map(|n| n.t0_s).unwrap_or(f64::INFINITY);
        for seg in &tr.result.profile {
            let (a, b) = (tr.t0_s + seg.start_s, (tr.t0_s + seg.end_s).min(until));
            if b > a {
                cb_profile.push(CbSegment {
                    start_s: a,
                    end_s: b,
                    cb_m2_kg: seg.cb_m2_kg,
                });
            }
        }
    }
    cb_profile
}

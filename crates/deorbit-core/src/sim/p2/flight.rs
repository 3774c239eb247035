//! The P2 flight software on the sampled-data loop: GPS, EKF + LQR along the guidance track,
//! the D3 deployer, and the guidance refresh when the boom saturates.

use crate::constants::DAY_S;
use crate::dynamics::orbit::OrbitState;
use crate::error::Result;
use crate::gnc::guidance::targeting::{
    geodetic_ground_point, great_circle_distance_m, GroundPoint,
};
use crate::gnc::relative::GuidanceFrame;
use crate::sim::p2::config::P2Config;
use crate::sim::p2::guidance::{profile_schedule, CbSegment};
use crate::sim::p2::start::{generate, guidance_propagator};
use crate::sim::p2::track::{replay, GuidanceTrack};
use crate::sim::p2::tracker::Tracker;
use crate::sim::p2::truth::TruthPlant;
use crate::sim::propagate::PropagationRequest;
use crate::sim::sampled::Controller;
use crate::spacecraft::drag_device::DragDevice;
use crate::spacecraft::Rng;
use crate::Vector3;
use nalgebra::Vector4;
use std::time::Instant;

/// One control decision.
#[derive(Clone, Debug, Default)]
pub(crate) struct Command {
    pub(crate) cb_guid: f64,
    pub(crate) cb_cmd: f64,
    /// Time mean of the actual C_b over the coming step (the plant's input).
    pub(crate) cb_mean: f64,
    pub(crate) boom_length_m: f64,
    pub(crate) motor_on: bool,
    pub(crate) est: Vector4<f64>,
    pub(crate) density_est: f64,
    pub(crate) saturated: bool,
}

/// How long the closed loop goes on past the re-entry of the guidance in force (a spacecraft
/// that is late still reaches its final altitude; one that never comes down ends here).
pub(crate) const AFTER_REENTRY_S: f64 = 10.0 * DAY_S;

/// The flight software: GPS, EKF, LQR, the deployer, and the guidance refresh.
pub(crate) struct FlightSoftware<'a> {
    pub(crate) cfg: &'a P2Config,
    pub(crate) track: GuidanceTrack,
    pub(crate) tracks_done: Vec<GuidanceTrack>,
    /// The EKF + LQR along the current track.
    pub(crate) tracker: Tracker,
    pub(crate) device: DragDevice,
    pub(crate) rng: Rng,
    /// The mean C_b the device gave over the last control step (the EKF's known input).
    pub(crate) applied_cb: f64,
    pub(crate) next_check_s: f64,
    pub(crate) saturated_since: Option<f64>,
    pub(crate) refreshes: usize,
    pub(crate) checks: usize,
    pub(crate) guidance_compute_s: f64,
    pub(crate) motor_on_s: f64,
    /// The run went past the guidance's end (the terminal C_b was held).
    pub(crate) past_guidance: bool,
    pub(crate) progress_scale: f64,
}

impl<'a> FlightSoftware<'a> {
    /// The flight software at the run's start, tracking `track` (the first guidance's replay)
    /// with the boom at the length of its first C_b; `progress_scale` is the loop's share of the
    /// run's progress.
    pub(crate) fn new(
        cfg: &'a P2Config,
        track: GuidanceTrack,
        progress_scale: f64,
    ) -> Result<FlightSoftware<'a>> {
        let cb0 = track.cb[0];
        let device = DragDevice::new(
            cfg.device.clone(),
            cfg.device
                .length_from_cb(cb0.clamp(cfg.device.cb_min(), cfg.device.cb_max()))?,
        )?;
        Ok(FlightSoftware {
            cfg,
            track,
            tracks_done: Vec::new(),
            tracker: Tracker::new(cfg, None)?,
            device,
            rng: Rng::derive(cfg.simulation.seed, 0x6B5),
            applied_cb: cb0,
            next_check_s: 0.0,
            saturated_since: None,
            refreshes: 0,
            checks: 0,
            guidance_compute_s: 0.0,
            motor_on_s: 0.0,
            past_guidance: false,
            progress_scale,
        })
    }

    fn measurement(&mut self, y: &OrbitState) -> (Vector3, Vector3) {
        let c = &self.cfg.navigation;
        let r = Vector3::new(y[0], y[1], y[2])
            + Vector3::from_fn(|_, _| self.rng.normal(0.0, c.gps_sigma_pos_m));
        let v = Vector3::new(y[3], y[4], y[5])
            + Vector3::from_fn(|_, _| self.rng.normal(0.0, c.gps_sigma_vel_m_s));
        (r, v)
    }

    /// Whether the navigation state, flown open loop on the rest of the profile, misses the
    /// guidance's de-orbit point by more than the threshold; if so a new guidance replaces it.
    fn maybe_refresh(&mut self, t: f64, r_nav: &Vector3, v_nav: &Vector3) -> Result<()> {
        let cfg = self.cfg;
        let g = &self.track.result;
        let remaining = self.track.reentry().0 - t;
        if remaining < cfg.refresh.min_lifetime_s {
            self.next_check_s = f64::INFINITY;
            return Ok(());
        }
        self.checks += 1;
        let epoch = cfg.orbit.epoch.plus_seconds(t);
        let started = Instant::now();
        let mut prop = guidance_propagator(cfg, &epoch)?;
        let shifted: Vec<CbSegment> = g
            .profile
            .iter()
            .filter(|s| s.end_s > t - self.track.t0_s)
            .map(|s| CbSegment {
                start_s: (s.start_s - (t - self.track.t0_s)).max(0.0),
                end_s: s.end_s - (t - self.track.t0_s),
                cb_m2_kg: s.cb_m2_kg,
            })
            .collect();
        let res = prop.run(&PropagationRequest {
            epoch,
            r0_gcrf_m: *r_nav,
            v0_gcrf_m_s: *v_nav,
            drag_work0_J_kg: 0.0,
            duration_s: remaining + 10.0 * DAY_S,
            ballistic: profile_schedule(&shifted)?,
            stop_altitude_m: Some(cfg.guidance.settings.deorbit_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })?;
        let miss = match res.reentry_time_s {
            Some(td) => {
                let f = res.final_state;
                let mut frame = prop.environment().frame();
                let r = Vector3::new(f[0], f[1], f[2]);
                great_circle_distance_m(
                    &geodetic_ground_point(&mut frame, &epoch.plus_seconds(td), &r),
                    &GroundPoint {
                        lat_rad: g.reentry_lat_rad,
                        lon_rad: g.reentry_lon_rad,
                    },
                )
            }
            None => f64::INFINITY,
        };
        self.next_check_s = t + cfg.refresh.check_interval_s;
        if miss <= cfg.refresh.threshold_m {
            self.guidance_compute_s += started.elapsed().as_secs_f64();
            return Ok(());
        }
        let result = generate(cfg, &mut prop, &epoch, r_nav, v_nav, &mut |_| true)?;
        let track = replay(
            &mut prop,
            &cfg.orbit.epoch,
            t,
            r_nav,
            v_nav,
            result,
            cfg.simulation.control_step_s,
            cfg.simulation.final_altitude_m,
        )?;
        self.guidance_compute_s += started.elapsed().as_secs_f64();
        let old = std::mem::replace(&mut self.track, track);
        self.tracks_done.push(old);
        self.refreshes += 1;
        self.saturated_since = None;
        // The estimate is now relative to the new guidance, which starts at the navigation state;
        // the covariance and the density-error estimate carry over.
        self.tracker = Tracker::new(cfg, Some(&self.tracker))?;
        Ok(())
    }
}

impl Controller<TruthPlant> for FlightSoftware<'_> {
    type Command = Command;

    fn sample(&mut self, t: f64, y: &OrbitState, _plant: &TruthPlant) -> Result<Command> {
        let h = self.cfg.simulation.control_step_s;
        let (r_m, v_m) = self.measurement(y);
        let Some(k) = self.track.index(t) else {
            // Past the guidance's end: hold the terminal C_b.
            self.past_guidance = true;
            let cb = self.track.result.terminal_cb_m2_kg;
            self.device.command_cb(cb);
            let st = self.device.step(h);
            self.motor_on_s += st.motor_on_s;
            return Ok(Command {
                cb_guid: cb,
                cb_cmd: cb,
                cb_mean: st.mean_cb_m2_kg,
                boom_length_m: self.device.length_m(),
                motor_on: st.motor_on_s > 0.0,
                ..Default::default()
            });
        };
        let tc = self
            .tracker
            .command_on(&self.track, t, &r_m, &v_m, self.applied_cb)?;
        let (cb_guid, cb_cmd, saturated) =
            (tc.cb_guidance_m2_kg, tc.cb_command_m2_kg, tc.saturated);
        let x = Vector4::from(tc.estimate);
        let eps = tc.density_error_est;
        self.device.command_cb(cb_cmd);
        let st = self.device.step(h);
        self.motor_on_s += st.motor_on_s;
        self.applied_cb = st.mean_cb_m2_kg;
        self.saturated_since = if saturated {
            self.saturated_since.or(Some(t))
        } else {
            None
        };
        let lost = self
            .saturated_since
            .is_some_and(|s0| t - s0 >= self.cfg.refresh.saturation_s);
        if self.cfg.refresh.enabled && lost && t >= self.next_check_s {
            let frame = GuidanceFrame::new(&self.track.r[k], &self.track.v[k])?;
            let rel = frame.relative(&r_m, &v_m);
            let (r_nav, v_nav) = frame.absolute(
                &crate::gnc::relative::RelativeState::from_in_plane(&x, rel.dr_m.z, rel.dv_m_s.z),
            );
            self.maybe_refresh(t, &r_nav, &v_nav)?;
        }
        Ok(Command {
            cb_guid,
            cb_cmd,
            cb_mean: st.mean_cb_m2_kg,
            boom_length_m: self.device.length_m(),
            motor_on: st.motor_on_s > 0.0,
            est: x,
            density_est: eps,
            saturated,
        })
    }

    fn input(&self, command: &Command, _phase: usize) -> f64 {
        command.cb_mean
    }

    /// `AFTER_REENTRY_S` after the re-entry of the guidance tracked now: a refresh that moves
    /// the re-entry later moves the end with it.
    fn end_s(&self) -> Option<f64> {
        Some(self.track.reentry().0 + AFTER_REENTRY_S)
    }
}

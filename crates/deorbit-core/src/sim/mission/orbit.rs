//! The mission's P2 pieces stepped from outside (docs/mission.md): the truth orbit advanced by chunks with
//! a commanded C_b, the GPS, the onboard mean semi-major axis, guidance generation with its
//! replayed track, and the EKF + LQR tracker along a track. The mission simulation drives them
//! with the flight software in the loop: the tracker's C_b becomes boom lengths, the booms are
//! driven by the deployer models, and the C_b the booms really give is what the truth flies.
//!
//! Everything here is built from the closed-loop run's own parts (`truth.rs`: the truth plant,
//! `start.rs`: guidance generation, `track.rs`: the replay, the Schweighart–Sedwick model at a track sample) and the GNC
//! blocks (`gnc::ekf`, `gnc::tracking`); only the order in which they are called is the caller's.

use crate::constants::MU_EARTH_M3_S2;
use crate::dynamics::ballistic::BallisticSchedule;
use crate::dynamics::forces::geodetic_altitude_at_m;
use crate::dynamics::orbit::OrbitState;
use crate::error::{invalid, Result};
use crate::frames::{KeplerElements, TerrestrialFrame};
use crate::gnc::guidance::targeting::{
    geodetic_ground_point, great_circle_distance_m, GroundPoint,
};
use crate::sim::environment::Environment;
use crate::sim::mission::ReentryMetrics;
use crate::sim::p2::config::P2Config;
use crate::sim::p2::guidance::{GuidanceResult, Target};
use crate::sim::p2::metrics::{crossing_metrics, MaxTrackingError};
use crate::sim::p2::start::{circular_state, generate, guidance_environment, guidance_propagator};
use crate::sim::p2::track::{replay, GuidanceTrack};
use crate::sim::p2::truth::{density_error, SinusoidalDensityError, TruthPlant};
use crate::sim::propagate::{PropagationRequest, Propagator, PropagatorSettings};
use crate::sim::sampled::{Plant, StepEnd};
use crate::spacecraft::drag_device::DragDeviceConfig;
use crate::spacecraft::Rng;
use crate::time::Epoch;
use crate::Vector3;
use std::f64::consts::TAU;
use std::sync::Arc;
use std::time::Instant;

/// Sample spacing of the one-orbit propagation that averages the semi-major axis, s.
const MEAN_SMA_SAMPLE_S: f64 = 60.0;

/// Ballistic coefficient of four booms of different lengths: each boom carries a quarter of the
/// device's area at full length (the single-length map of `DragDeviceConfig` at the mean length).
pub fn cb_from_boom_lengths(device: &DragDeviceConfig, lengths_m: &[f64]) -> f64 {
    if lengths_m.is_empty() {
        return device.cb_min();
    }
    let lmax = device.boom_length_max_m;
    let mean = lengths_m.iter().map(|l| l.clamp(0.0, lmax)).sum::<f64>() / lengths_m.len() as f64;
    device.cb_from_length(mean)
}

/// Where the truth is after an advance.
#[derive(Clone, Debug)]
pub struct OrbitSample {
    pub t_s: f64,
    pub r_gcrf_m: Vector3,
    pub v_gcrf_m_s: Vector3,
    pub altitude_m: f64,
    pub lat_rad: f64,
    pub lon_rad: f64,
    /// Osculating Kepler semi-major axis, m.
    pub sma_m: f64,
    /// ρ_true/ρ_model − 1 at t.
    pub density_error: f64,
    /// The final altitude was reached (the truth stops there).
    pub stopped: bool,
}

/// The truth orbit of a mission: the closed-loop run's plant (gravity, drag with the density
/// error, the de-orbit and final-altitude events) advanced by caller-chosen chunks.
pub struct OrbitStepper {
    cfg: P2Config,
    plant: TruthPlant,
    frame: TerrestrialFrame,
    epoch0: Epoch,
    error: SinusoidalDensityError,
    t_s: f64,
    y: OrbitState,
    stopped: bool,
    rng: Rng,
    onboard: Propagator,
    tracking: MaxTrackingError,
}

impl OrbitStepper {
    /// A circular orbit at `altitude_m` (the configuration's inclination, RAAN, argument of
    /// latitude) at the configuration's epoch, the truth environment built for `span_s`.
    pub fn new(cfg: &P2Config, altitude_m: f64, span_s: f64) -> Result<OrbitStepper> {
        cfg.validate()?;
        if !(span_s.is_finite() && span_s > 0.0) {
            return Err(invalid(
                "mission.span_s",
                format!("must be > 0, got {span_s}"),
            ));
        }
        crate::limits::check_named_as("p2.orbit.altitude_m", "mission.altitude_m", altitude_m)?;
        let epoch0 = cfg.orbit.epoch;
        let end = epoch0.plus_seconds(span_s);
        let env = Arc::new(Environment::build(&cfg.truth.environment, &epoch0, &end)?);
        let error = density_error(cfg);
        let plant = TruthPlant::new(cfg, &env, epoch0, error.clone());
        let (r0, v0) = circular_state(cfg, altitude_m)?;
        let settings = PropagatorSettings {
            environment: guidance_environment(cfg, &epoch0)?,
            method: Default::default(),
            rtol: cfg.guidance.rtol,
            atol_m: cfg.guidance.atol_m,
        };
        let onboard = Propagator::new(&settings, &epoch0, &end)?;
        Ok(OrbitStepper {
            cfg: cfg.clone(),
            frame: env.frame(),
            plant,
            epoch0,
            error,
            t_s: 0.0,
            y: OrbitState::from_column_slice(&[r0.x, r0.y, r0.z, v0.x, v0.y, v0.z, 0.0]),
            stopped: false,
            rng: Rng::derive(cfg.simulation.seed, 0x6B5),
            onboard,
            tracking: MaxTrackingError::default(),
        })
    }

    pub fn config(&self) -> &P2Config {
        &self.cfg
    }

    /// Advances the truth by `dt_s` with `cb_m2_kg` held (nothing once stopped).
    pub fn advance(&mut self, dt_s: f64, cb_m2_kg: f64) -> Result<OrbitSample> {
        if !(dt_s.is_finite() && dt_s >= 0.0 && cb_m2_kg.is_finite() && cb_m2_kg >= 0.0) {
            return Err(invalid(
                "mission.advance",
                format!("needs dt_s >= 0 and C_b >= 0, got {dt_s} s, {cb_m2_kg} m2/kg"),
            ));
        }
        if !self.stopped && dt_s > 0.0 {
            match self.plant.step(self.t_s, &self.y, dt_s, &cb_m2_kg)? {
                StepEnd::Continue(y) => {
                    self.y = y;
                    self.t_s += dt_s;
                }
                StepEnd::Stop { t_s, y } => {
                    self.y = y;
                    self.t_s = t_s;
                    self.stopped = true;
                }
            }
        }
        Ok(self.sample())
    }

    pub fn sample(&mut self) -> OrbitSample {
        let (r, v) = self.state();
        let e = self.epoch0.plus_seconds(self.t_s);
        let g = geodetic_ground_point(&mut self.frame, &e, &r);
        let sma = KeplerElements::from_state(&r, &v, MU_EARTH_M3_S2)
            .map(|k| k.a_m)
            .unwrap_or(f64::NAN);
        OrbitSample {
            t_s: self.t_s,
            r_gcrf_m: r,
            v_gcrf_m_s: v,
            altitude_m: geodetic_altitude_at_m(&mut self.frame, &e, &r),
            lat_rad: g.lat_rad,
            lon_rad: g.lon_rad,
            sma_m: sma,
            density_error: self.error.error(self.t_s),
            stopped: self.stopped,
        }
    }

    pub fn state(&self) -> (Vector3, Vector3) {
        let y = &self.y;
        (
            Vector3::new(y[0], y[1], y[2]),
            Vector3::new(y[3], y[4], y[5]),
        )
    }

    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// A GPS solution now: the truth with the configured white noise.
    pub fn gps(&mut self) -> (Vector3, Vector3) {
        let c = self.cfg.navigation.clone();
        let (r, v) = self.state();
        let r = r + Vector3::from_fn(|_, _| self.rng.normal(0.0, c.gps_sigma_pos_m));
        let v = v + Vector3::from_fn(|_, _| self.rng.normal(0.0, c.gps_sigma_vel_m_s));
        (r, v)
    }

    /// Where and when the truth crossed the de-orbit altitude: (t, lat, lon, GCRF position).
    pub fn crossing(&mut self) -> Option<(f64, f64, f64, Vector3)> {
        let (t, y) = self.plant.crossing?;
        let r = Vector3::new(y[0], y[1], y[2]);
        let g = geodetic_ground_point(&mut self.frame, &self.epoch0.plus_seconds(t), &r);
        Some((t, g.lat_rad, g.lon_rad, r))
    }

    /// Samples the tracking error now: the truth's distance from `guidance`'s position at this
    /// instant (None outside its track), kept in [`OrbitStepper::max_tracking_error`].
    pub fn track_sample(&mut self, guidance: &Guidance) -> Option<f64> {
        let (r, _) = self.state();
        self.tracking.add(self.t_s, &r, &guidance.track)
    }

    /// The largest tracking error over the samples taken with [`OrbitStepper::track_sample`].
    pub fn max_tracking_error(&self) -> MaxTrackingError {
        self.tracking
    }

    /// The truth's crossings against `target` and `guidance` (the guidance in force), scored
    /// by the P2 closed loop's [`crossing_metrics`].
    pub fn reentry_metrics(
        &mut self,
        guidance: Option<&Guidance>,
        target: Option<&Target>,
    ) -> ReentryMetrics {
        let target = target.map(|t| GroundPoint {
            lat_rad: t.lat_rad,
            lon_rad: t.lon_rad,
        });
        let track = guidance.map(|g| &g.track);
        let deorbit_altitude = self.plant.crossing.map(|(t, y)| {
            let r = Vector3::new(y[0], y[1], y[2]);
            crossing_metrics(&mut self.frame, &self.epoch0, t, &r, target.as_ref(), track)
        });
        let final_altitude = self.stopped.then(|| {
            let (r, _) = self.state();
            crossing_metrics(
                &mut self.frame,
                &self.epoch0,
                self.t_s,
                &r,
                target.as_ref(),
                track,
            )
        });
        ReentryMetrics {
            deorbit_altitude,
            final_altitude,
        }
    }

    /// The onboard mean semi-major axis of a navigation fix at `t_s`: the osculating Kepler
    /// value averaged over whole orbits of the guidance model flown from the fix with `cb_m2_kg`
    /// (removes the short-period J2 terms, ±10 km at these altitudes), taken back to the fix.
    pub fn mean_sma_m(&mut self, t_s: f64, r: &Vector3, v: &Vector3, cb_m2_kg: f64) -> Result<f64> {
        let a0 = KeplerElements::from_state(r, v, MU_EARTH_M3_S2)?.a_m;
        let period = TAU * (a0.max(1.0).powi(3) / MU_EARTH_M3_S2).sqrt();
        let res = self.onboard.run(&PropagationRequest {
            epoch: self.epoch0.plus_seconds(t_s),
            r0_gcrf_m: *r,
            v0_gcrf_m_s: *v,
            drag_work0_J_kg: 0.0,
            duration_s: 2.0 * period,
            ballistic: BallisticSchedule::Constant(cb_m2_kg),
            stop_altitude_m: Some(self.cfg.simulation.final_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: Some(MEAN_SMA_SAMPLE_S),
        })?;
        let tr = &res.trajectory;
        let samples: Vec<(f64, f64)> = (0..tr.t_s.len())
            .filter_map(|k| {
                let rk = Vector3::from(tr.r_gcrf_m[k]);
                let vk = Vector3::from(tr.v_gcrf_m_s[k]);
                KeplerElements::from_state(&rk, &vk, MU_EARTH_M3_S2)
                    .ok()
                    .map(|e| (tr.t_s[k], e.a_m))
            })
            .collect();
        // Re-entering within two orbits: the osculating value (the decay then dwarfs the J2 terms).
        Ok(mean_at_start(&samples, period).unwrap_or(a0))
    }
}

/// The value at t = 0 from samples of (t, a) over two periods: the mean over each whole period
/// removes the periodic terms and is the value at its middle; the two means give the decay, and the
/// first mean is carried back half a period with it (low down the decay is tens of km an orbit, and
/// a plain mean lies half an orbit's decay below the fix). None unless both periods are complete.
fn mean_at_start(samples: &[(f64, f64)], period_s: f64) -> Option<f64> {
    let mean = |lo: f64, hi: f64| -> Option<(f64, f64)> {
        let v: Vec<&(f64, f64)> = samples
            .iter()
            .filter(|(t, _)| *t >= lo && *t < hi)
            .collect();
        let last = samples.last()?.0;
        let n = v.len() as f64;
        (last >= hi - MEAN_SMA_SAMPLE_S && !v.is_empty()).then(|| {
            (
                v.iter().map(|(t, _)| t).sum::<f64>() / n,
                v.iter().map(|(_, a)| a).sum::<f64>() / n,
            )
        })
    };
    let (t1, a1) = mean(0.0, period_s)?;
    let (t2, a2) = mean(period_s, 2.0 * period_s)?;
    (t2 > t1).then(|| a1 - (a2 - a1) / (t2 - t1) * t1)
}

/// One generated guidance with its replayed track.
pub struct Guidance {
    pub(crate) track: GuidanceTrack,
    pub target: Target,
    pub compute_s: f64,
}

impl Guidance {
    /// Generates the guidance from a navigation fix at `t_s` (mission time; the configuration's
    /// epoch is the mission's start) to `target`, and replays it on the control-step grid.
    pub fn generate(
        cfg: &P2Config,
        t_s: f64,
        r: &Vector3,
        v: &Vector3,
        target: Target,
    ) -> Result<Guidance> {
        Self::generate_with(cfg, t_s, r, v, target, &mut |_| true)
    }

    /// [`Guidance::generate`], asking `progress(fraction)` during the generation whether to go on (a
    /// `false` ends it with an error: the bindings' Ctrl-C, so that a mission stops without waiting for it).
    pub fn generate_with(
        cfg: &P2Config,
        t_s: f64,
        r: &Vector3,
        v: &Vector3,
        target: Target,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Guidance> {
        let started = Instant::now();
        let mut c = cfg.clone();
        c.target = target;
        let epoch = cfg.orbit.epoch.plus_seconds(t_s);
        let mut prop = guidance_propagator(&c, &epoch)?;
        let result = generate(&c, &mut prop, &epoch, r, v, progress)?;
        let track = replay(
            &mut prop,
            &cfg.orbit.epoch,
            t_s,
            r,
            v,
            result,
            cfg.simulation.control_step_s,
            cfg.simulation.final_altitude_m,
        )?;
        Ok(Guidance {
            track,
            target,
            compute_s: started.elapsed().as_secs_f64(),
        })
    }

    pub fn result(&self) -> &GuidanceResult {
        &self.track.result
    }

    /// Start of the guidance (mission time), s.
    pub fn start_s(&self) -> f64 {
        self.track.t0_s
    }

    /// Where the replayed track crosses the de-orbit altitude: (t, lat, lon), else the
    /// generator's own prediction.
    pub fn reentry(&self) -> (f64, f64, f64) {
        self.track.reentry()
    }

    /// Distance from the track's re-entry point to the target, m.
    pub fn error_m(&self) -> f64 {
        let (_, lat, lon) = self.reentry();
        great_circle_distance_m(
            &GroundPoint {
                lat_rad: lat,
                lon_rad: lon,
            },
            &GroundPoint {
                lat_rad: self.target.lat_rad,
                lon_rad: self.target.lon_rad,
            },
        )
    }

    /// The guidance position at mission time `t_s` (inside the track).
    pub fn position_at(&self, t_s: f64) -> Option<Vector3> {
        self.track.state_at(t_s).map(|(r, _)| r)
    }

    /// The planned C_b at `t_s` (the terminal C_b past the track's end).
    pub fn cb_at(&self, t_s: f64) -> f64 {
        match self.track.index(t_s) {
            Some(k) => self.track.cb[k],
            None => self.track.result.terminal_cb_m2_kg,
        }
    }
}

use crate::sim::p2::tracker::{TrackCommand, Tracker};

impl Tracker {
    /// One control step at `t_s` with a GPS fix along `guidance`; `cb_actual_m2_kg` is the mean
    /// C_b the booms gave since the previous call (the EKF's known input over that interval).
    pub fn command(
        &mut self,
        guidance: &Guidance,
        t_s: f64,
        r_meas: &Vector3,
        v_meas: &Vector3,
        cb_actual_m2_kg: f64,
    ) -> Result<TrackCommand> {
        self.command_on(&guidance.track, t_s, r_meas, v_meas, cb_actual_m2_kg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cb_of_equal_booms_is_the_single_length_map() {
        let d = DragDeviceConfig::default();
        for l in [0.0, 1.0, 3.7] {
            let cb = cb_from_boom_lengths(&d, &[l; 4]);
            assert!((cb - d.cb_from_length(l)).abs() < 1e-15);
        }
        // one boom stuck at zero: three quarters of the device's area
        let cb = cb_from_boom_lengths(&d, &[0.0, 3.7, 3.7, 3.7]);
        let want = d.cd * (d.bus_area_m2 + 0.75 * d.device_area_m2) / (2.0 * d.mass_kg);
        assert!((cb - want).abs() < 1e-12);
        assert_eq!(cb_from_boom_lengths(&d, &[]), d.cb_min());
    }

    #[test]
    fn truth_decays_faster_with_more_drag_and_mean_sma_is_smooth() {
        let mut cfg = P2Config::default();
        cfg.orbit.altitude_m = Some(300.0e3);
        let day = crate::constants::DAY_S;
        let mut lo = OrbitStepper::new(&cfg, 300.0e3, 3.0 * day).unwrap();
        let mut hi = OrbitStepper::new(&cfg, 300.0e3, 3.0 * day).unwrap();
        let cb_lo = cfg.device.cb_min();
        let cb_hi = cfg.device.cb_max();
        let a = lo.advance(day, cb_lo).unwrap();
        let b = hi.advance(day, cb_hi).unwrap();
        assert!((a.t_s - day).abs() < 1e-9 && !a.stopped);
        let (ra, va) = lo.state();
        let (rb, vb) = hi.state();
        let ma = lo.mean_sma_m(a.t_s, &ra, &va, cb_lo).unwrap();
        let mb = hi.mean_sma_m(b.t_s, &rb, &vb, cb_hi).unwrap();
        assert!(mb < ma - 1.0e3, "max drag {mb} vs min drag {ma}");
        // the mean is within the osculating excursion of a near-circular orbit
        assert!((ma - a.sma_m).abs() < 20.0e3);
    }

    #[test]
    fn the_mean_of_a_decaying_oscillation_is_taken_back_to_the_start() {
        let period = 5400.0;
        let samples: Vec<(f64, f64)> = (0..180)
            .map(|k| {
                let t = k as f64 * 60.0;
                (t, 6.5e6 - 2.0 * t + 8.0e3 * (TAU * 2.0 * t / period).sin())
            })
            .collect();
        let a0 = mean_at_start(&samples, period).unwrap();
        // a plain one-period mean would be 5.4 km low
        assert!((a0 - 6.5e6).abs() < 1.0, "{a0}");
        // the second period incomplete: no mean (the caller takes the osculating value)
        assert_eq!(mean_at_start(&samples[..150], period), None);
    }
}

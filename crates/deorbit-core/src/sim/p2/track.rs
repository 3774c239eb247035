//! The guidance as the closed loop flies it: the generated profile replayed with the guidance model
//! and sampled every control step ([`GuidanceTrack`], [`replay`]), and the Schweighart–Sedwick model
//! at a track sample ([`ss_model`]). Shared by the closed loop (`run.rs`), the tracker (`tracker.rs`)
//! and the mission's stepper, so that neither imports the other.

use crate::constants::{DAY_S, OMEGA_EARTH_RAD_S};
use crate::dynamics::ballistic::BallisticSchedule;
use crate::dynamics::forces::{BallisticSource, DragForce};
use crate::dynamics::orbit::OrbitDynamics;
use crate::error::{invalid, Result};
use crate::gnc::schweighart_sedwick::{GuidancePoint, SsModel};
use crate::sim::p2::guidance::{profile_schedule, GuidanceResult};
use crate::sim::propagate::{PropagationRequest, Propagator};
use crate::time::Epoch;
use crate::Vector3;

/// The guidance trajectory sampled every control step (from its own start) to the final altitude.
#[derive(Clone, Debug)]
pub(crate) struct GuidanceTrack {
    /// Offset of the guidance's epoch from the run start.
    pub(crate) t0_s: f64,
    pub(crate) step_s: f64,
    pub(crate) r: Vec<Vector3>,
    pub(crate) v: Vec<Vector3>,
    pub(crate) rho: Vec<f64>,
    pub(crate) cb: Vec<f64>,
    pub(crate) result: GuidanceResult,
    /// Where the replayed guidance crosses the de-orbit altitude: (t from the run start,
    /// geodetic lat, lon). The generator judged its stop on this same replay (the profile as a
    /// time schedule from the same state, the crossing located on the integrator's interpolant);
    /// its own last trajectory differs from it by integration noise amplified by the drag.
    pub(crate) reentry: Option<(f64, f64, f64)>,
}

impl GuidanceTrack {
    /// Where the replayed track crosses the de-orbit altitude: (t from the run start, lat, lon),
    /// else the generator's own prediction.
    pub(crate) fn reentry(&self) -> (f64, f64, f64) {
        let g = &self.result;
        self.reentry.unwrap_or((
            self.t0_s + g.reentry_s,
            g.reentry_lat_rad,
            g.reentry_lon_rad,
        ))
    }

    pub(crate) fn index(&self, t_s: f64) -> Option<usize> {
        let k = ((t_s - self.t0_s) / self.step_s).round();
        (k >= 0.0 && (k as usize) < self.r.len()).then_some(k as usize)
    }

    /// Where (t from the run start, GCRF position) the track first descends through a geodetic
    /// altitude: found on the samples, refined by bisection on the Hermite interpolant.
    pub(crate) fn crossing(
        &self,
        prop: &mut Propagator,
        epoch: &Epoch,
        alt_m: f64,
    ) -> Option<(f64, Vector3)> {
        let at = |k: usize| self.t0_s + k as f64 * self.step_s;
        let k = (1..self.r.len())
            .find(|&k| prop.altitude_m(&epoch.plus_seconds(at(k)), &self.r[k]) <= alt_m)?;
        let (mut lo, mut hi) = (at(k - 1), at(k));
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            let (r, _) = self.state_at(mid)?;
            if prop.altitude_m(&epoch.plus_seconds(mid), &r) > alt_m {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some((hi, self.state_at(hi)?.0))
    }

    /// Position and velocity at any t inside the track (cubic Hermite between samples).
    pub(crate) fn state_at(&self, t_s: f64) -> Option<(Vector3, Vector3)> {
        let u = (t_s - self.t0_s) / self.step_s;
        if u.is_nan() || u < 0.0 || u > (self.r.len() - 1) as f64 {
            return None;
        }
        let k = (u.floor() as usize).min(self.r.len().saturating_sub(2));
        let s = u - k as f64;
        let h = self.step_s;
        let (p0, p1, v0, v1) = (self.r[k], self.r[k + 1], self.v[k], self.v[k + 1]);
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        let r = p0 * h00 + v0 * (h10 * h) + p1 * h01 + v1 * (h11 * h);
        let dh00 = (6.0 * s2 - 6.0 * s) / h;
        let dh10 = 3.0 * s2 - 4.0 * s + 1.0;
        let dh01 = (-6.0 * s2 + 6.0 * s) / h;
        let dh11 = 3.0 * s2 - 2.0 * s;
        let v = p0 * dh00 + v0 * dh10 + p1 * dh01 + v1 * dh11;
        Some((r, v))
    }
}

/// Replays a generated profile from (epoch + t0, r0, v0) with the guidance model, sampled every
/// control step, to the final altitude (C_bterm held past the guidance's de-orbit).
#[allow(clippy::too_many_arguments)]
pub(crate) fn replay(
    prop: &mut Propagator,
    epoch: &Epoch,
    t0_s: f64,
    r0: &Vector3,
    v0: &Vector3,
    result: GuidanceResult,
    step_s: f64,
    final_alt_m: f64,
) -> Result<GuidanceTrack> {
    let schedule = profile_schedule(&result.profile)?;
    let e0 = epoch.plus_seconds(t0_s);
    let res = prop.run(&PropagationRequest {
        epoch: e0,
        r0_gcrf_m: *r0,
        v0_gcrf_m_s: *v0,
        drag_work0_J_kg: 0.0,
        duration_s: result.reentry_s + 5.0 * DAY_S,
        ballistic: schedule.clone(),
        // Below the final altitude, so that the whole samples of the track (one a control step)
        // cover the spacecraft's end and the guidance's own crossing of the final altitude
        // (the fall from 90 to 60 km takes about a minute).
        stop_altitude_m: Some((final_alt_m - 30.0e3).max(1.0e3)),
        stop_drag_work_J_kg: None,
        output_step_s: Some(step_s),
    })?;
    let tr = &res.trajectory;
    let mut probe = OrbitDynamics::new(
        e0,
        prop.environment().clone(),
        DragForce::new(BallisticSource::Schedule(BallisticSchedule::Constant(1.0))),
    );
    let mut track = GuidanceTrack {
        t0_s,
        step_s,
        r: Vec::with_capacity(tr.t_s.len()),
        v: Vec::with_capacity(tr.t_s.len()),
        rho: Vec::with_capacity(tr.t_s.len()),
        cb: Vec::with_capacity(tr.t_s.len()),
        result,
        reentry: None,
    };
    // Only whole steps: the last, partial sample (the stop) is dropped.
    for k in 0..tr.t_s.len() {
        if (tr.t_s[k] - k as f64 * step_s).abs() > 1e-6 {
            break;
        }
        let r = Vector3::from(tr.r_gcrf_m[k]);
        let v = Vector3::from(tr.v_gcrf_m_s[k]);
        let w = probe.evaluate(tr.t_s[k], &r, &v);
        track.r.push(r);
        track.v.push(v);
        track.rho.push(w.density_kg_m3);
        track.cb.push(schedule.at(tr.t_s[k]));
    }
    if track.r.len() < 2 {
        return Err(invalid(
            "guidance",
            "the guidance trajectory is too short to track",
        ));
    }
    // The same replay's crossing as the generator found it (on the integrator's 7th-order
    // interpolant; the cubic Hermite of the 60 s samples is a few tens of metres off along the
    // ground at a flight-path angle of ≈ 1°).
    let g = &track.result;
    track.reentry = Some((t0_s + g.reentry_s, g.reentry_lat_rad, g.reentry_lon_rad));
    Ok(track)
}

pub(crate) fn ss_model(track: &GuidanceTrack, k: usize) -> Result<SsModel> {
    let (r, v) = (track.r[k], track.v[k]);
    let v_inf = (v - Vector3::new(0.0, 0.0, OMEGA_EARTH_RAD_S).cross(&r)).norm();
    SsModel::new(&GuidancePoint::from_state(&r, &v, track.rho[k], v_inf)?)
}

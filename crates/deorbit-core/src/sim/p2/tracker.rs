//! The P2 tracking law on one guidance track (P2 eqs 15–19, docs/models.md#p2-tracking and
//! #p2-navigation): the EKF on the GPS-derived relative state (with the density-error state when
//! configured), the LQR with its gain recomputed along the track, the density estimate divided out
//! of the command and the command clipped to the device's range. The closed-loop run and the
//! mission's stepper both fly it.

use crate::error::{invalid, Result};
use crate::gnc::ekf::{Ekf, Transition};
use crate::gnc::relative::GuidanceFrame;
use crate::gnc::schweighart_sedwick::SsModel;
use crate::gnc::tracking::LqrTracker;
use crate::sim::p2::config::P2Config;
use crate::sim::p2::track::{ss_model, GuidanceTrack};
use crate::Vector3;
use nalgebra::Vector4;

/// One tracker decision.
#[derive(Clone, Debug, Default)]
pub struct TrackCommand {
    pub cb_guidance_m2_kg: f64,
    pub cb_command_m2_kg: f64,
    pub saturated: bool,
    pub density_error_est: f64,
    /// In-plane estimate relative to the guidance (dr_x, dr_y, dv_x, dv_y), m and m/s.
    pub estimate: [f64; 4],
    /// Past the end of the track (the terminal C_b is held).
    pub past_guidance: bool,
}

/// The EKF (with the density-error state) and the LQR along one guidance track: the P2
/// closed loop's navigation and control, with the C_b the booms really gave as the EKF's
/// known input.
pub struct Tracker {
    cfg: P2Config,
    ekf: Ekf,
    lqr: LqrTracker,
    last: Option<(f64, SsModel, f64)>,
}

impl Tracker {
    /// A fresh tracker; `carry` (the previous tracker, at a guidance refresh) hands over its
    /// covariance and density-error estimate as the closed-loop run does.
    pub fn new(cfg: &P2Config, carry: Option<&Tracker>) -> Result<Tracker> {
        let ekf = match carry {
            None => Ekf::new(cfg.navigation.ekf_settings(), &Vector4::zeros(), None)?,
            Some(old) => {
                let mut fresh = Ekf::new(
                    cfg.navigation.ekf_settings(),
                    &Vector4::zeros(),
                    Some(old.ekf.covariance().clone()),
                )?;
                if let Some(e) = old.ekf.density_error() {
                    fresh.set_density_error(e);
                }
                fresh
            }
        };
        Ok(Tracker {
            cfg: cfg.clone(),
            ekf,
            lqr: LqrTracker::new(cfg.tracking_settings())?,
            last: None,
        })
    }

    /// One control step at `t_s` with a GPS fix; `cb_actual_m2_kg` is the mean C_b the booms
    /// gave since the previous call (the EKF's known input over that interval).
    pub(crate) fn command_on(
        &mut self,
        track: &GuidanceTrack,
        t_s: f64,
        r_meas: &Vector3,
        v_meas: &Vector3,
        cb_actual_m2_kg: f64,
    ) -> Result<TrackCommand> {
        let Some(k) = track.index(t_s) else {
            let cb = track.result.terminal_cb_m2_kg;
            return Ok(TrackCommand {
                cb_guidance_m2_kg: cb,
                cb_command_m2_kg: cb,
                past_guidance: true,
                ..Default::default()
            });
        };
        let frame = GuidanceFrame::new(&track.r[k], &track.v[k])?;
        let z = frame.relative(r_meas, v_meas).in_plane();
        let model = ss_model(track, k)?;
        if let Some((t_prev, m_prev, cbg_prev)) = &self.last {
            let dt = t_s - t_prev;
            if dt > 0.0 {
                self.ekf.predict(
                    m_prev,
                    &Transition::KnownInput,
                    *cbg_prev,
                    cb_actual_m2_kg,
                    dt,
                    None,
                )?;
            }
        }
        self.ekf.update(&z)?;
        let x = self.ekf.in_plane();
        let eps = self.ekf.density_error().unwrap_or(0.0);
        if self.lqr.needs_update(t_s) {
            self.lqr.update_gain(t_s, &model)?;
        }
        let cb_guid = track.cb[k];
        let (raw, _) = self.lqr.command(cb_guid, &x)?;
        let (lo, hi) = (self.cfg.device.cb_min(), self.cfg.device.cb_max());
        let gain = self
            .lqr
            .gain()
            .ok_or_else(|| invalid("tracking", "no LQR gain"))?;
        let unclipped = (cb_guid - (gain.k * x)[0]) / (1.0 + eps).max(0.1);
        let cb_cmd = if self.ekf.density_error().is_some() {
            unclipped.clamp(lo, hi)
        } else {
            raw
        };
        self.last = Some((t_s, model, cb_guid));
        Ok(TrackCommand {
            cb_guidance_m2_kg: cb_guid,
            cb_command_m2_kg: cb_cmd,
            saturated: cb_cmd <= lo || cb_cmd >= hi,
            density_error_est: eps,
            estimate: [x[0], x[1], x[2], x[3]],
            past_guidance: false,
        })
    }
}

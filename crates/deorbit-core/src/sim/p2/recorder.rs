//! The recorded P2 closed-loop series: one row per control step, the truth beside the
//! guidance track in force and the flight software's command.

use crate::dynamics::orbit::OrbitState;
use crate::error::Result;
use crate::frames::geodetic::geodetic_from_itrf;
use crate::frames::TerrestrialFrame;
use crate::gnc::relative::GuidanceFrame;
use crate::sim::p2::flight::{Command, FlightSoftware};
use crate::sim::p2::truth::{SinusoidalDensityError, TruthPlant};
use crate::sim::sampled::{Controller, Recorder};
use crate::time::Epoch;
use crate::Vector3;
use serde::Serialize;

/// The recorded closed-loop series (one row per control step).
#[allow(non_snake_case)]
#[derive(Clone, Debug, Default, Serialize)]
pub struct P2Series {
    pub t_s: Vec<f64>,
    pub r_gcrf_m: Vec<[f64; 3]>,
    pub v_gcrf_m_s: Vec<[f64; 3]>,
    pub altitude_m: Vec<f64>,
    pub lat_deg: Vec<f64>,
    pub lon_deg: Vec<f64>,
    pub guidance_lat_deg: Vec<f64>,
    pub guidance_lon_deg: Vec<f64>,
    pub guidance_altitude_m: Vec<f64>,
    /// True position and velocity relative to the guidance (LVLH_P2).
    pub dr_m: Vec<[f64; 3]>,
    pub dv_m_s: Vec<[f64; 3]>,
    pub est: Vec<[f64; 4]>,
    pub density_error: Vec<f64>,
    pub density_error_est: Vec<f64>,
    pub cb_guidance_m2_kg: Vec<f64>,
    pub cb_command_m2_kg: Vec<f64>,
    pub cb_actual_m2_kg: Vec<f64>,
    pub boom_length_m: Vec<f64>,
    pub motor_on: Vec<bool>,
    pub saturated: Vec<bool>,
}

/// Records the series of a run from `epoch` in the truth's `frame` (geodetic columns) with the
/// truth's density error `error`.
pub(crate) struct P2Recorder {
    pub(crate) series: P2Series,
    frame: TerrestrialFrame,
    epoch: Epoch,
    error: SinusoidalDensityError,
}

impl P2Recorder {
    pub(crate) fn new(
        frame: TerrestrialFrame,
        epoch: Epoch,
        error: SinusoidalDensityError,
    ) -> P2Recorder {
        P2Recorder {
            series: P2Series::default(),
            frame,
            epoch,
            error,
        }
    }

    fn geodetic(&mut self, t: f64, r: &Vector3) -> (f64, f64, f64) {
        let g = geodetic_from_itrf(&(self.frame.dcm_itrf_gcrf(&self.epoch.plus_seconds(t)) * r));
        (g.lat_rad.to_degrees(), g.lon_rad.to_degrees(), g.alt_m)
    }
}

impl P2Recorder {
    pub(crate) fn record(&mut self, t: f64, y: &OrbitState, c: &Command, fsw: &FlightSoftware) {
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let (lat, lon, alt) = self.geodetic(t, &r);
        let s = &mut self.series;
        s.t_s.push(t);
        s.r_gcrf_m.push(r.into());
        s.v_gcrf_m_s.push(v.into());
        s.altitude_m.push(alt);
        s.lat_deg.push(lat);
        s.lon_deg.push(lon);
        let guid = fsw.track.state_at(t);
        let (glat, glon, galt, dr, dv) = match guid {
            Some((rg, vg)) => {
                let rel = GuidanceFrame::new(&rg, &vg)
                    .map(|f| f.relative(&r, &v))
                    .ok();
                let (a, b, c) = self.geodetic(t, &rg);
                match rel {
                    Some(rel) => (a, b, c, rel.dr_m.into(), rel.dv_m_s.into()),
                    None => (a, b, c, [f64::NAN; 3], [f64::NAN; 3]),
                }
            }
            None => (f64::NAN, f64::NAN, f64::NAN, [f64::NAN; 3], [f64::NAN; 3]),
        };
        let s = &mut self.series;
        s.guidance_lat_deg.push(glat);
        s.guidance_lon_deg.push(glon);
        s.guidance_altitude_m.push(galt);
        s.dr_m.push(dr);
        s.dv_m_s.push(dv);
        s.est.push([c.est[0], c.est[1], c.est[2], c.est[3]]);
        s.density_error.push(self.error.error(t));
        s.density_error_est.push(c.density_est);
        s.cb_guidance_m2_kg.push(c.cb_guid);
        s.cb_command_m2_kg.push(c.cb_cmd);
        s.cb_actual_m2_kg.push(c.cb_mean);
        s.boom_length_m.push(c.boom_length_m);
        s.motor_on.push(c.motor_on);
        s.saturated.push(c.saturated);
    }
}

/// Wraps the flight software so the recorder sees each sample's own command.
pub(crate) struct Recording<'a, 'b> {
    pub(crate) fsw: FlightSoftware<'a>,
    pub(crate) rec: &'b mut P2Recorder,
}

impl Controller<TruthPlant> for Recording<'_, '_> {
    type Command = Command;
    fn sample(&mut self, t: f64, y: &OrbitState, plant: &TruthPlant) -> Result<Command> {
        let c = self.fsw.sample(t, y, plant)?;
        self.rec.record(t, y, &c, &self.fsw);
        Ok(c)
    }
    fn input(&self, command: &Command, phase: usize) -> f64 {
        self.fsw.input(command, phase)
    }
    fn end_s(&self) -> Option<f64> {
        self.fsw.end_s()
    }
}

pub(crate) struct NoRecorder;
impl<'a, 'b> Recorder<TruthPlant, Recording<'a, 'b>> for NoRecorder {
    fn at_sample(&mut self, _t: f64, _y: &OrbitState, _c: &Command, _plant: &TruthPlant) {}
}

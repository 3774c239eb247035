//! `predict_decay`: one call, either propagator, records of the mean altitudes.

use crate::constants::{DAY_S, MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::dynamics::ballistic::BallisticSchedule;
use crate::dynamics::forces::pole_gcrf;
use crate::environment::atmosphere::{AtmosphereModel, Nrlmsise00};
use crate::environment::gravity::GravityModel;
use crate::environment::space_weather::{
    CssiTable, Interpolation, SpaceWeather, TableSpaceWeather,
};
use crate::error::{invalid, DeorbitError, Result};
use crate::frames::TerrestrialFrame;
use crate::integrate::{integrate, AdaptiveOptions, Event};
use crate::lifetime::averaged::{self, AveragedDynamics, HandoverEvent};
use crate::lifetime::mean::{altitudes_km, average_revolution, dcm_gcrf_f, MeanElements};
use crate::lifetime::{
    DecayMethod, AUTO_AVERAGED_MAX_E, AUTO_NUMERICAL_BELOW_S, AUTO_NUMERICAL_ECCENTRIC_REVOLUTIONS,
    AVERAGED_METHOD, AVERAGED_RTOL, DEFAULT_HANDOVER_MARGIN_M, HANDOVER_DECAY_PER_REVOLUTION_M,
    HANDOVER_PERIGEE_MARGIN_M, SAMPLES_PER_REVOLUTION,
};
use crate::limits::limit;
use crate::sim::environment::{check_space_weather_coverage, Environment, EnvironmentConfig};
use crate::sim::propagate::{PropagationRequest, Propagator, PropagatorSettings, StopReason};
use crate::sim::SpaceWeatherConfig;
use crate::time::Epoch;
use crate::{Matrix3, Vector3};
use std::sync::{Arc, Mutex};

/// One lifetime prediction.
#[derive(Clone, Debug)]
pub struct DecayConfig {
    pub epoch: Epoch,
    pub r0_gcrf_m: Vector3,
    pub v0_gcrf_m_s: Vector3,
    /// C_d A / m (m²/kg), the lifetime literature's ballistic coefficient (twice the drag
    /// model's C_b = C_d A / (2m)).
    pub ballistic_coefficient_m2_kg: f64,
    /// Multiplies the NRLMSISE-00 density.
    pub density_scale: f64,
    /// A CSSI-format table as text; None: the shipped one.
    pub space_weather_text: Option<String>,
    pub method: DecayMethod,
    pub reentry_altitude_m: f64,
    pub max_duration_s: f64,
    /// Spacing of the returned records; None: one per averaged step / numerical revolution.
    pub record_step_s: Option<f64>,
    /// Hand-over to the numerical propagator when the mean apogee is this far above the
    /// re-entry altitude.
    pub handover_margin_m: f64,
    /// Tolerance of the averaged integration ([`AVERAGED_METHOD`] on the scaled state of
    /// [`averaged::STATE_SCALE`]; relative in a; default [`AVERAGED_RTOL`]).
    pub averaged_rtol: f64,
    /// Longest averaged step (s); the steps are also held to a quarter of the ring's shortest
    /// long period ([`averaged::long_period_s`]).
    pub averaged_max_step_s: f64,
    /// Quadrature nodes per revolution; None: [`averaged::node_count`] of the orbit.
    pub averaged_nodes: Option<usize>,
    /// The Moon's and the Sun's gravity in both propagators; None: where the start's osculating
    /// apogee is above [`THIRD_BODIES_ABOVE_APOGEE_M`] (beyond LEO).
    pub third_bodies: Option<bool>,
}

/// Apogee altitude (m) above which a prediction includes the Moon's and the Sun's gravity by
/// default: the top of the LEO protected region. Below it their pull moves the perigee by well under
/// a kilometre a year (docs/models.md, "Lunisolar perturbations"), against J3's ±7 km and the
/// drag's uncertainty, and the predictions of LEO objects are made without them.
pub const THIRD_BODIES_ABOVE_APOGEE_M: f64 = 2_000.0e3;

impl DecayConfig {
    pub fn new(epoch: Epoch, r0_gcrf_m: Vector3, v0_gcrf_m_s: Vector3, cb: f64) -> DecayConfig {
        DecayConfig {
            epoch,
            r0_gcrf_m,
            v0_gcrf_m_s,
            ballistic_coefficient_m2_kg: cb,
            density_scale: 1.0,
            space_weather_text: None,
            method: DecayMethod::Auto,
            reentry_altitude_m: 120.0e3,
            max_duration_s: 100.0 * 365.25 * DAY_S,
            record_step_s: None,
            handover_margin_m: DEFAULT_HANDOVER_MARGIN_M,
            averaged_rtol: AVERAGED_RTOL,
            averaged_max_step_s: 90.0 * DAY_S,
            averaged_nodes: None,
            third_bodies: None,
        }
    }

    fn validate(&self) -> Result<()> {
        let named = |key: &str, field: &str, v: f64| limit(key).check_named(field, v).map(|_| ());
        named(
            "lifetime.ballistic_coefficient_m2_kg",
            "ballistic_coefficient_m2_kg",
            self.ballistic_coefficient_m2_kg,
        )?;
        named(
            "lifetime.density_scale",
            "density_scale",
            self.density_scale,
        )?;
        named(
            "lifetime.reentry_altitude_m",
            "reentry_altitude_m",
            self.reentry_altitude_m,
        )?;
        named(
            "lifetime.max_duration_s",
            "max_duration_s",
            self.max_duration_s,
        )?;
        if let Some(s) = self.record_step_s {
            named("lifetime.record_step_s", "record_step_s", s)?;
            crate::sim::config::check_sample_count("record_step_s", self.max_duration_s, s)?;
        }
        named(
            "lifetime.handover_margin_m",
            "handover_margin_m",
            self.handover_margin_m,
        )?;
        named(
            "lifetime.averaged_rtol",
            "averaged_rtol",
            self.averaged_rtol,
        )?;
        named(
            "lifetime.averaged_max_step_s",
            "averaged_max_step_s",
            self.averaged_max_step_s,
        )?;
        let r = self.r0_gcrf_m.norm();
        if !self.r0_gcrf_m.iter().all(|x| x.is_finite()) || r < 6.0e6 {
            return Err(invalid(
                "r_gcrf_m",
                format!("position must be finite and outside the Earth (|r| = {r:.0} m)"),
            ));
        }
        if !self.v0_gcrf_m_s.iter().all(|x| x.is_finite()) {
            return Err(invalid("v_gcrf_m_s", "velocity must be finite"));
        }
        let energy = 0.5 * self.v0_gcrf_m_s.norm_squared() - MU_EARTH_M3_S2 / r;
        if energy >= 0.0 {
            return Err(invalid(
                "v_gcrf_m_s",
                "the orbit is not bound (speed at or above escape speed)",
            ));
        }
        Ok(())
    }
}

/// What a prediction gives.
#[derive(Clone, Debug, Default)]
pub struct DecayOutcome {
    /// False: still above the re-entry altitude at the end of the horizon.
    pub reentered: bool,
    /// Seconds from the epoch to the re-entry altitude.
    pub reentry_time_s: Option<f64>,
    pub method: DecayMethod,
    /// The span predicted: `max_duration_s`, or less where the space-weather table ends first.
    pub horizon_s: f64,
    /// True where the table's end (not `max_duration_s`) ended the horizon.
    pub horizon_limited_by_table: bool,
    /// Seconds from the epoch at which the averaged propagator handed over, if it did.
    pub handover_time_s: Option<f64>,
    pub t_s: Vec<f64>,
    /// Mean semi-major axis, perigee and apogee radius minus the equatorial radius (km).
    pub mean_altitude_km: Vec<f64>,
    pub perigee_km: Vec<f64>,
    pub apogee_km: Vec<f64>,
    /// Averaged steps and density evaluations of the averaged phase.
    pub averaged_steps: usize,
    pub averaged_density_evals: usize,
    /// Numerical integration steps (all numerical phases).
    pub numerical_steps: usize,
    /// The Moon's and the Sun's gravity was included ([`DecayConfig::third_bodies`]).
    pub third_bodies: bool,
}

impl DecayOutcome {
    fn push(&mut self, t: f64, el: &MeanElements) {
        let (m, p, a) = altitudes_km(el);
        if let Some(last) = self.t_s.last() {
            if t <= *last {
                return;
            }
        }
        self.t_s.push(t);
        self.mean_altitude_km.push(m);
        self.perigee_km.push(p);
        self.apogee_km.push(a);
    }
}

/// Parsed user tables, by content (a campaign reuses a few tables many times: the forecast
/// ensemble's members). Keyed by a hash and the length of the text, confirmed by comparing it.
fn table_of(text: &Option<String>) -> Result<Arc<CssiTable>> {
    use std::hash::{Hash, Hasher};
    let Some(text) = text else {
        return Ok(CssiTable::shipped_arc());
    };
    type Entry = (u64, Arc<str>, Arc<CssiTable>);
    static CACHE: Mutex<Vec<Entry>> = Mutex::new(Vec::new());
    const CAPACITY: usize = 64;
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    text.hash(&mut hasher);
    let key = hasher.finish();
    if let Ok(mut cache) = CACHE.lock() {
        if let Some(j) = cache
            .iter()
            .position(|(h, k, _)| *h == key && **k == **text)
        {
            // most recently used last
            let entry = cache.remove(j);
            let table = entry.2.clone();
            cache.push(entry);
            return Ok(table);
        }
    }
    let table = Arc::new(CssiTable::parse(text)?);
    if let Ok(mut cache) = CACHE.lock() {
        if cache.len() >= CAPACITY {
            cache.remove(0);
        }
        cache.push((key, Arc::from(text.as_str()), table.clone()));
    }
    Ok(table)
}

/// Whether a prediction from the GCRF state (r, v) includes the Moon's and the Sun's gravity by
/// default: the osculating apogee is above [`THIRD_BODIES_ABOVE_APOGEE_M`] (the fit of the C_b uses
/// the same rule, so that it fits the model that predicts).
pub fn third_bodies_by_default(r: &Vector3, v: &Vector3) -> bool {
    osculating(r, v)
        .is_none_or(|el| el.apogee_radius_m() > R_EARTH_EQ_M + THIRD_BODIES_ABOVE_APOGEE_M)
}

/// The osculating elements of (r, v) (None: not a bound orbit).
fn osculating(r: &Vector3, v: &Vector3) -> Option<MeanElements> {
    MeanElements::from_state(r, v).ok().map(|(el, _)| el)
}

/// Revolutions per piece of a numerical run: each piece samples at 1/32 of its starting period,
/// so that the blocks of 32 samples stay whole revolutions (to 0.1 % in the last day of decay)
/// and the averages of the J2 short-period terms vanish.
const REVOLUTIONS_PER_PIECE: f64 = 8.0;

/// Tolerance of what follows the averaged phase (a numerical prediction runs at the propagator's
/// 1e-10): the hand-over's two correction revolutions, which only measure the one-revolution mean of
/// a trial state to correct its a, e_x, e_y by the difference (DOP853 at 1e-8 gives that mean within
/// millimetres, a hundredth of the corrections' own residual), and the last revolutions down to the
/// re-entry altitude. Against 1e-10 for that descent, the 50 runs of the Delfi-n3Xt benchmark case
/// re-enter within 0.15 s of the same instants (in 50 instead of 99 steps); the corrections at 1e-8
/// instead of 1e-10 moved the re-entry times by under a minute.
const AFTER_HANDOVER_RTOL: f64 = 1e-8;
const AFTER_HANDOVER_ATOL_M: f64 = 1e-2;

/// What every phase of one prediction shares.
struct Context {
    epoch: Epoch,
    numerical: Propagator,
    /// The same model at [`AFTER_HANDOVER_RTOL`], for what follows the averaged phase.
    after_handover: Propagator,
    table: Arc<CssiTable>,
    dcm_gcrf_f: Matrix3,
    cb_drag_m2_kg: f64,
    reentry_altitude_m: f64,
    horizon_s: f64,
    /// The Moon's and the Sun's gravity is on (both propagators).
    third_bodies: bool,
}

/// A numerical segment's result.
struct Segment {
    reentry_time_s: Option<f64>,
    end_t_s: f64,
    end_state: (Vector3, Vector3),
    steps: usize,
}

impl Context {
    fn new(cfg: &DecayConfig) -> Result<(Context, bool)> {
        let table = table_of(&cfg.space_weather_text)?;
        let step_sw: Arc<dyn SpaceWeather> = Arc::new(TableSpaceWeather::new(
            table.clone(),
            Interpolation::Step,
            false,
        ));
        let (_, hi) = table.coverage_mjd();
        let end_mjd = cfg.epoch.mjd_utc() + cfg.max_duration_s / DAY_S;
        let limited = end_mjd > hi - 1.0;
        let horizon_s = if limited {
            ((hi - 1.0 - cfg.epoch.mjd_utc()) * DAY_S).max(0.0)
        } else {
            cfg.max_duration_s
        };
        let horizon_end = cfg.epoch.plus_seconds(horizon_s);
        check_space_weather_coverage(step_sw.as_ref(), &cfg.epoch, &horizon_end)?;
        if horizon_s < DAY_S {
            return Err(invalid(
                "epoch",
                "the space-weather table ends less than a day after the epoch",
            ));
        }
        let settings = PropagatorSettings {
            environment: EnvironmentConfig {
                space_weather: SpaceWeatherConfig::Table {
                    text: None,
                    interpolation: Interpolation::Step,
                    ap_history: false,
                },
                // J3 sets the centre of the eccentricity vector's apsidal circle (the frozen
                // eccentricity, ≈ 0.001): the perigee of an orbit of e ≈ 0.01 swings by ±7 km
                gravity: GravityModel::J4,
                ..EnvironmentConfig::default()
            },
            ..PropagatorSettings::default()
        };
        let mut env = Environment::build(&settings.environment, &cfg.epoch, &cfg.epoch)?;
        env.space_weather = step_sw;
        env.density_scale = cfg.density_scale;
        let env = Arc::new(env);
        let third_bodies = cfg
            .third_bodies
            .unwrap_or_else(|| third_bodies_by_default(&cfg.r0_gcrf_m, &cfg.v0_gcrf_m_s));
        let numerical =
            Propagator::with_environment(&settings, env.clone())?.with_third_bodies(third_bodies);
        let after_handover = Propagator::with_environment(
            &PropagatorSettings {
                rtol: AFTER_HANDOVER_RTOL,
                atol_m: AFTER_HANDOVER_ATOL_M,
                ..settings.clone()
            },
            env,
        )?
        .with_third_bodies(third_bodies);
        let mut frame = TerrestrialFrame::new(true);
        let pole = pole_gcrf(&frame.dcm_itrf_gcrf(&cfg.epoch));
        Ok((
            Context {
                epoch: cfg.epoch,
                numerical,
                after_handover,
                table,
                dcm_gcrf_f: dcm_gcrf_f(&pole),
                cb_drag_m2_kg: 0.5 * cfg.ballistic_coefficient_m2_kg,
                reentry_altitude_m: cfg.reentry_altitude_m,
                horizon_s,
                third_bodies,
            },
            limited,
        ))
    }

    /// The numerical propagator, or with `coarse` the one at [`AFTER_HANDOVER_RTOL`].
    fn propagator(&mut self, coarse: bool) -> &mut Propagator {
        if coarse {
            &mut self.after_handover
        } else {
            &mut self.numerical
        }
    }

    fn period_s(r: &Vector3, v: &Vector3) -> f64 {
        Self::period_of_a(1.0 / (2.0 / r.norm() - v.norm_squared() / MU_EARTH_M3_S2))
    }

    fn period_of_a(a_m: f64) -> f64 {
        std::f64::consts::TAU * (a_m.max(R_EARTH_EQ_M * 0.5).powi(3) / MU_EARTH_M3_S2).sqrt()
    }

    /// Numerical propagation from (t0, r, v) for at most `duration_s`, stopping at the re-entry
    /// altitude, in pieces of [`REVOLUTIONS_PER_PIECE`]; every whole revolution is averaged
    /// into one record of `out`. `coarse`: at [`AFTER_HANDOVER_RTOL`] (after a hand-over).
    #[allow(clippy::too_many_arguments)]
    fn numerical(
        &mut self,
        t0: f64,
        r: Vector3,
        v: Vector3,
        duration_s: f64,
        coarse: bool,
        out: &mut DecayOutcome,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Segment> {
        let mut seg = Segment {
            reentry_time_s: None,
            end_t_s: t0,
            end_state: (r, v),
            steps: 0,
        };
        let t_end = t0 + duration_s;
        while seg.reentry_time_s.is_none() && seg.end_t_s < t_end - 1e-6 {
            let (r, v) = seg.end_state;
            let revolutions = REVOLUTIONS_PER_PIECE * Self::period_s(&r, &v);
            let piece = (t_end - seg.end_t_s).min(revolutions);
            let next = self.numerical_piece(seg.end_t_s, r, v, piece, coarse, out, progress)?;
            seg = Segment {
                steps: seg.steps + next.steps,
                ..next
            };
        }
        Ok(seg)
    }

    #[allow(clippy::too_many_arguments)]
    fn numerical_piece(
        &mut self,
        t0: f64,
        r: Vector3,
        v: Vector3,
        duration_s: f64,
        coarse: bool,
        out: &mut DecayOutcome,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Segment> {
        let period = Self::period_s(&r, &v);
        let step = period / SAMPLES_PER_REVOLUTION as f64;
        let req = PropagationRequest {
            epoch: self.epoch.plus_seconds(t0),
            r0_gcrf_m: r,
            v0_gcrf_m_s: v,
            drag_work0_J_kg: 0.0,
            duration_s,
            ballistic: BallisticSchedule::Constant(self.cb_drag_m2_kg),
            stop_altitude_m: Some(self.reentry_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: Some(step),
        };
        let horizon = self.horizon_s;
        let mut n = 0u64;
        let res = self.propagator(coarse).run_with(&req, &mut |seg| {
            n += 1;
            !n.is_multiple_of(200) || progress((t0 + seg.t1) / horizon)
        })?;
        if res.stop == StopReason::Callback {
            return Err(DeorbitError::Integration("cancelled".into()));
        }
        let tr = &res.trajectory;
        let to_f = self.dcm_gcrf_f.transpose();
        let mut k = 0;
        while k + SAMPLES_PER_REVOLUTION < tr.t_s.len() {
            let states: Vec<(Vector3, Vector3)> = (k..k + SAMPLES_PER_REVOLUTION)
                .map(|j| {
                    (
                        to_f * Vector3::from(tr.r_gcrf_m[j]),
                        to_f * Vector3::from(tr.v_gcrf_m_s[j]),
                    )
                })
                .collect();
            let (mean, t_mean, _) =
                average_revolution(&tr.t_s[k..k + SAMPLES_PER_REVOLUTION], &states)?;
            out.push(t0 + t_mean, &mean);
            k += SAMPLES_PER_REVOLUTION;
        }
        let f = res.final_state;
        let end_state = (
            Vector3::new(f[0], f[1], f[2]),
            Vector3::new(f[3], f[4], f[5]),
        );
        if res.reentry_time_s.is_some() {
            // the last record: the osculating orbit at re-entry
            let (el, _) = MeanElements::from_state(&(to_f * end_state.0), &(to_f * end_state.1))?;
            out.push(t0 + res.final_t_s, &el);
        }
        Ok(Segment {
            reentry_time_s: res.reentry_time_s.map(|t| t0 + t),
            end_t_s: t0 + res.final_t_s,
            end_state,
            steps: res.n_steps,
        })
    }

    /// Mean elements of one numerical revolution from (t0, r, v): the elements, their time, the
    /// radial offset, or None where the orbit re-entered within it.
    fn mean_of_revolution(
        &mut self,
        t0: f64,
        r: Vector3,
        v: Vector3,
        coarse: bool,
    ) -> Result<Option<(MeanElements, f64, crate::lifetime::mean::RadialOffset)>> {
        let period = Self::period_s(&r, &v);
        let req = PropagationRequest {
            epoch: self.epoch.plus_seconds(t0),
            r0_gcrf_m: r,
            v0_gcrf_m_s: v,
            drag_work0_J_kg: 0.0,
            duration_s: period,
            ballistic: BallisticSchedule::Constant(self.cb_drag_m2_kg),
            stop_altitude_m: Some(self.reentry_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: Some(period / SAMPLES_PER_REVOLUTION as f64),
        };
        let res = self.propagator(coarse).run(&req)?;
        if res.reentry_time_s.is_some() {
            return Ok(None);
        }
        let tr = &res.trajectory;
        let to_f = self.dcm_gcrf_f.transpose();
        let m = SAMPLES_PER_REVOLUTION.min(tr.t_s.len() - 1);
        let states: Vec<(Vector3, Vector3)> = (0..m)
            .map(|j| {
                (
                    to_f * Vector3::from(tr.r_gcrf_m[j]),
                    to_f * Vector3::from(tr.v_gcrf_m_s[j]),
                )
            })
            .collect();
        let (mean, t_mean, offset) = average_revolution(&tr.t_s[..m], &states)?;
        Ok(Some((mean, t0 + t_mean, offset)))
    }
}

/// Predicts the decay. `progress(fraction of the horizon)` may return false to cancel (an
/// `Integration("cancelled")` error).
pub fn predict_decay(
    cfg: &DecayConfig,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<DecayOutcome> {
    cfg.validate()?;
    let (mut ctx, limited) = Context::new(cfg)?;
    let alt0 = ctx.numerical.altitude_m(&cfg.epoch, &cfg.r0_gcrf_m);
    crate::sim::config::check_start_altitude(alt0, cfg.reentry_altitude_m)?;
    let mut out = match cfg.method {
        DecayMethod::Numerical => run_numerical(&mut ctx, cfg, progress)?,
        DecayMethod::Averaged => run_averaged(&mut ctx, cfg, progress)?,
        DecayMethod::Auto => {
            let avg = run_averaged(&mut ctx, cfg, progress)?;
            let eccentric = osculating(&cfg.r0_gcrf_m, &cfg.v0_gcrf_m_s)
                .is_some_and(|el| el.e() > AUTO_AVERAGED_MAX_E);
            let period = Context::period_s(&cfg.r0_gcrf_m, &cfg.v0_gcrf_m_s);
            match avg.reentry_time_s {
                Some(t)
                    if t < AUTO_NUMERICAL_BELOW_S
                        || (eccentric && t < AUTO_NUMERICAL_ECCENTRIC_REVOLUTIONS * period) =>
                {
                    run_numerical(&mut ctx, cfg, progress)?
                }
                _ => avg,
            }
        }
    };
    out.horizon_s = ctx.horizon_s;
    out.horizon_limited_by_table = limited && !out.reentered;
    out.third_bodies = ctx.third_bodies;
    if let Some(step) = cfg.record_step_s {
        resample(&mut out, step);
    }
    let finite = out
        .mean_altitude_km
        .iter()
        .chain(&out.perigee_km)
        .chain(&out.apogee_km)
        .all(|x| x.is_finite());
    if !finite || out.reentry_time_s.is_some_and(|t| !t.is_finite()) {
        return Err(DeorbitError::Integration("non-finite decay record".into()));
    }
    Ok(out)
}

fn run_numerical(
    ctx: &mut Context,
    cfg: &DecayConfig,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<DecayOutcome> {
    let mut out = DecayOutcome {
        method: DecayMethod::Numerical,
        ..Default::default()
    };
    let seg = ctx.numerical(
        0.0,
        cfg.r0_gcrf_m,
        cfg.v0_gcrf_m_s,
        ctx.horizon_s,
        false,
        &mut out,
        progress,
    )?;
    let to_f = ctx.dcm_gcrf_f.transpose();
    if out.t_s.is_empty() {
        let (el, _) = MeanElements::from_state(&(to_f * cfg.r0_gcrf_m), &(to_f * cfg.v0_gcrf_m_s))?;
        out.t_s.push(0.0);
        let (m, p, a) = altitudes_km(&el);
        out.mean_altitude_km.push(m);
        out.perigee_km.push(p);
        out.apogee_km.push(a);
    }
    out.numerical_steps = seg.steps;
    out.reentry_time_s = seg.reentry_time_s;
    out.reentered = seg.reentry_time_s.is_some();
    Ok(out)
}

fn run_averaged(
    ctx: &mut Context,
    cfg: &DecayConfig,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<DecayOutcome> {
    let Some((mean0, t_mean0, offset)) =
        ctx.mean_of_revolution(0.0, cfg.r0_gcrf_m, cfg.v0_gcrf_m_s, false)?
    else {
        // re-enters within the first revolution
        return run_numerical(ctx, cfg, progress);
    };
    let apogee_level = R_EARTH_EQ_M + cfg.reentry_altitude_m + cfg.handover_margin_m;
    let perigee_level = R_EARTH_EQ_M + cfg.reentry_altitude_m + HANDOVER_PERIGEE_MARGIN_M;
    if mean0.apogee_radius_m() <= apogee_level || mean0.perigee_radius_m() <= perigee_level {
        return run_numerical(ctx, cfg, progress);
    }
    let mut out = DecayOutcome {
        method: DecayMethod::Averaged,
        ..Default::default()
    };
    out.push(0.0, &mean0);
    let atmosphere = Arc::new(Nrlmsise00::new().with_continuous_doy(true));
    debug_assert_eq!(AtmosphereModel::default(), AtmosphereModel::Nrlmsise00);
    let mut dynamics = AveragedDynamics {
        epoch0: ctx.epoch,
        atmosphere,
        space_weather: Arc::new(TableSpaceWeather::new(
            ctx.table.clone(),
            Interpolation::Cubic,
            false,
        )),
        frame: averaged::SlowFrame::new(),
        dcm_gcrf_f: ctx.dcm_gcrf_f,
        cb_m2_kg: ctx.cb_drag_m2_kg * cfg.density_scale,
        radial_offset: offset,
        n_density_evals: 0,
        nodes: cfg.averaged_nodes,
        ring: Vec::new(),
        third_bodies: ctx
            .third_bodies
            .then(|| crate::environment::sun::dcm_mod_gcrf(&ctx.epoch).transpose()),
    };
    let opts = AdaptiveOptions {
        method: AVERAGED_METHOD,
        rtol: cfg.averaged_rtol,
        atol: cfg.averaged_rtol,
        h_init: Some(DAY_S.min(ctx.horizon_s - t_mean0)),
        h_max: cfg
            .averaged_max_step_s
            .min(averaged::long_period_s(&mean0) / averaged::STEPS_PER_LONG_PERIOD),
        max_steps: 1_000_000,
        breakpoints: Vec::new(),
        dense_output: false,
    };
    let mut apogee_event = HandoverEvent {
        radius_m: apogee_level,
        perigee: false,
    };
    let mut perigee_event = HandoverEvent {
        radius_m: perigee_level,
        perigee: true,
    };
    let mut events: Vec<&mut dyn Event<{ averaged::AVERAGED_DIM }>> =
        vec![&mut apogee_event, &mut perigee_event];
    let horizon = ctx.horizon_s;
    let mut records: Vec<(f64, MeanElements)> = Vec::new();
    let mut cancelled = false;
    let mut fast_decay = false;
    let mut n = 0u64;
    let outcome = integrate(
        &mut dynamics,
        t_mean0,
        averaged::to_state(&mean0),
        horizon,
        &opts,
        &mut events,
        &mut |seg| {
            let (y0, y1) = (seg.eval(seg.t0), seg.eval(seg.t1));
            let el1 = averaged::from_state(&y1);
            records.push((seg.t1, el1));
            let decay_per_rev = (averaged::from_state(&y0).a_m - el1.a_m)
                / (seg.t1 - seg.t0).max(1.0)
                * Context::period_of_a(el1.a_m);
            if decay_per_rev > HANDOVER_DECAY_PER_REVOLUTION_M {
                fast_decay = true;
                return false;
            }
            n += 1;
            if n.is_multiple_of(20) && !progress(seg.t1 / horizon) {
                cancelled = true;
                return false;
            }
            true
        },
    )?;
    if cancelled {
        return Err(DeorbitError::Integration("cancelled".into()));
    }
    // a terminal event ends the run inside the last accepted step: drop what lies beyond it
    for (t, el) in records.iter().filter(|(t, _)| *t < outcome.t) {
        out.push(*t, el);
    }
    out.averaged_steps = outcome.n_steps;
    out.averaged_density_evals = dynamics.n_density_evals;
    let el_h = averaged::from_state(&outcome.y);
    out.push(outcome.t, &el_h);
    if outcome.terminated_by.is_none() && !fast_decay {
        // the horizon ended first: still in orbit
        return Ok(out);
    }
    // hand over: an osculating state whose one-revolution mean matches the averaged elements
    let t_h = outcome.t;
    out.handover_time_s = Some(t_h);
    let rates = dynamics.rates(t_h, &el_h);
    let mut guess = el_h;
    let dcm = ctx.dcm_gcrf_f;
    // start at the ascending node: the osculating-minus-mean offsets (J2 short-period terms)
    // depend on the argument of latitude, which must stay put while e_x, e_y are corrected
    let to_gcrf = |el: &MeanElements| {
        let (r, v) = el.state_at(el.eccentric_anomaly_at_latitude_argument(0.0));
        (dcm * r, dcm * v)
    };
    for _ in 0..2 {
        let (r, v) = to_gcrf(&guess);
        let Some((m, tm, _)) = ctx.mean_of_revolution(t_h, r, v, true)? else {
            break;
        };
        let dt = tm - t_h;
        guess.a_m += el_h.a_m + rates[0] * dt - m.a_m;
        guess.ex += el_h.ex + rates[1] * dt - m.ex;
        guess.ey += el_h.ey + rates[2] * dt - m.ey;
    }
    let (r, v) = to_gcrf(&guess);
    let seg = ctx.numerical(t_h, r, v, horizon - t_h, true, &mut out, progress)?;
    out.numerical_steps += seg.steps;
    out.reentry_time_s = seg.reentry_time_s;
    out.reentered = seg.reentry_time_s.is_some();
    Ok(out)
}

/// Records at multiples of `step` (linear interpolation), and the last record.
fn resample(out: &mut DecayOutcome, step: f64) {
    let t = std::mem::take(&mut out.t_s);
    let cols = [
        std::mem::take(&mut out.mean_altitude_km),
        std::mem::take(&mut out.perigee_km),
        std::mem::take(&mut out.apogee_km),
    ];
    let Some(&t_end) = t.last() else { return };
    let mut new_t = Vec::new();
    let mut k = 0.0;
    while k * step < t_end {
        new_t.push(k * step);
        k += 1.0;
    }
    new_t.push(t_end);
    let interp = |col: &Vec<f64>, x: f64| -> f64 {
        let j = t.partition_point(|ti| *ti <= x);
        if j == 0 {
            return col[0];
        }
        if j >= t.len() {
            return col[t.len() - 1];
        }
        let (t0, t1) = (t[j - 1], t[j]);
        let f = if t1 > t0 { (x - t0) / (t1 - t0) } else { 0.0 };
        col[j - 1] + f * (col[j] - col[j - 1])
    };
    let mut new_cols: Vec<Vec<f64>> = cols
        .iter()
        .map(|c| new_t.iter().map(|x| interp(c, *x)).collect())
        .collect();
    out.apogee_km = new_cols.pop().unwrap_or_default();
    out.perigee_km = new_cols.pop().unwrap_or_default();
    out.mean_altitude_km = new_cols.pop().unwrap_or_default();
    out.t_s = new_t;
}

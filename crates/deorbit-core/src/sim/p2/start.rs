//! What the P2 guidance starts from: the environment it knows (the space weather an operator
//! could uplink), its propagator, the circular start state, the start altitude searched from
//! the configured lifetime, and one guidance generation.

use crate::constants::{DAY_S, MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::dynamics::ballistic::BallisticSchedule;
use crate::environment::space_weather::Interpolation;
use crate::error::{invalid, DeorbitError, Result};
use crate::frames::KeplerElements;
use crate::sim::environment::{EnvironmentConfig, SpaceWeatherConfig};
use crate::sim::p2::config::{position_atol_m, Knowledge, P2Config};
use crate::sim::p2::guidance::{GuidanceGenerator, GuidanceResult, GuidanceSettings};
use crate::sim::propagate::{PropagationRequest, Propagator, PropagatorSettings};
use crate::time::Epoch;
use crate::Vector3;

/// The space weather an operator could uplink at `epoch`: the previous day's F10.7, the mean of
/// the 81 previous days' values (a trailing mean: the centred one needs the future) and the last
/// complete day's Ap, held constant (continuous time).
pub fn frozen_indices(truth: &SpaceWeatherConfig, epoch: &Epoch) -> Result<SpaceWeatherConfig> {
    let table = match truth {
        SpaceWeatherConfig::Table { text, .. } => SpaceWeatherConfig::Table {
            text: text.clone(),
            interpolation: Interpolation::Step,
            ap_history: false,
        },
        SpaceWeatherConfig::Constant {
            f107, f107a, ap, ..
        } => {
            return Ok(SpaceWeatherConfig::Constant {
                f107: *f107,
                f107a: *f107a,
                ap: *ap,
                continuous_time: true,
            })
        }
    };
    let sw = table.build()?;
    let now = sw.at(epoch);
    let mean81 = (0..81)
        .map(|k| sw.at(&epoch.plus_seconds(-(k as f64) * DAY_S)).f107)
        .sum::<f64>()
        / 81.0;
    let ap = sw.at(&epoch.plus_seconds(-DAY_S)).ap_daily;
    Ok(SpaceWeatherConfig::Constant {
        f107: now.f107,
        f107a: mean81,
        ap,
        continuous_time: true,
    })
}

/// The environment of the guidance at `epoch` (what it knows then).
pub fn guidance_environment(cfg: &P2Config, epoch: &Epoch) -> Result<EnvironmentConfig> {
    let mut env = cfg.truth.environment.clone();
    env.magnetic_field = None;
    env.onboard_field = None;
    env.space_weather = match cfg.guidance.knowledge {
        Knowledge::Same => match &env.space_weather {
            SpaceWeatherConfig::Constant {
                f107, f107a, ap, ..
            } => SpaceWeatherConfig::Constant {
                f107: *f107,
                f107a: *f107a,
                ap: *ap,
                continuous_time: true,
            },
            other => other.clone(),
        },
        Knowledge::FrozenIndices => frozen_indices(&env.space_weather, epoch)?,
    };
    Ok(env)
}

pub(crate) fn guidance_propagator(cfg: &P2Config, epoch: &Epoch) -> Result<Propagator> {
    let settings = PropagatorSettings {
        environment: guidance_environment(cfg, epoch)?,
        method: Default::default(),
        rtol: cfg.guidance.rtol,
        atol_m: cfg.guidance.atol_m,
    };
    let end = epoch.plus_seconds(cfg.guidance.settings.max_horizon_s + DAY_S);
    Propagator::new(&settings, epoch, &end)
}

/// Circular orbit state (GCRF elements) at an altitude above the equatorial radius.
pub fn circular_state(cfg: &P2Config, altitude_m: f64) -> Result<(Vector3, Vector3)> {
    KeplerElements {
        a_m: R_EARTH_EQ_M + altitude_m,
        e: 0.0,
        i_rad: cfg.orbit.inclination_rad,
        raan_rad: cfg.orbit.raan_rad,
        argp_rad: 0.0,
        ta_rad: cfg.orbit.arg_latitude_rad,
    }
    .to_state(MU_EARTH_M3_S2)
}

/// Relative tolerance of the lifetime propagations that choose the start altitude. The
/// altitude is wanted to 0.1 % of lifetime (≈ 20 min of a 16-day life); the integration error
/// of a lifetime at this tolerance is some seconds (a test compares it with the guidance's
/// 1e-10), and the propagations take about half as many steps.
pub const START_ALTITUDE_RTOL: f64 = 1e-8;

/// Trial propagations of the start-altitude search at most: the two first guesses and 20 secant steps.
const START_ALTITUDE_MAX_TRIALS: u32 = 22;

/// The start altitude whose lifetime to the de-orbit altitude at the middle of the C_b range
/// is `cfg.orbit.lifetime_s` under the guidance's model (secant on ln lifetime, to 0.1 %).
pub fn start_altitude_m(cfg: &P2Config) -> Result<f64> {
    start_altitude_m_with(cfg, &mut |_| true)
}

/// [`start_altitude_m`], asking `progress(fraction)` before each trial propagation whether to go on: a
/// `false` ends the search with an error (the bindings' Ctrl-C, so that a mission's start can be interrupted).
pub fn start_altitude_m_with(cfg: &P2Config, progress: &mut dyn FnMut(f64) -> bool) -> Result<f64> {
    if let Some(h) = cfg.orbit.altitude_m {
        return Ok(h);
    }
    let epoch = cfg.orbit.epoch;
    let mut loose = cfg.clone();
    loose.guidance.rtol = cfg.guidance.rtol.max(START_ALTITUDE_RTOL);
    loose.guidance.atol_m = cfg
        .guidance
        .atol_m
        .max(position_atol_m(START_ALTITUDE_RTOL));
    let mut prop = guidance_propagator(&loose, &epoch)?;
    let prop = &mut prop;
    let cb = 0.5 * (cfg.device.cb_min() + cfg.device.cb_max());
    let target = cfg.orbit.lifetime_s;
    let horizon = (4.0 * target).min(cfg.guidance.settings.max_horizon_s);
    let mut trials = 0_u32;
    let mut life = |h: f64| -> Result<f64> {
        if !progress(f64::from(trials) / f64::from(START_ALTITUDE_MAX_TRIALS)) {
            return Err(DeorbitError::Integration("cancelled".into()));
        }
        trials += 1;
        let (r, v) = circular_state(cfg, h)?;
        let res = prop.run(&PropagationRequest {
            epoch: cfg.orbit.epoch,
            r0_gcrf_m: r,
            v0_gcrf_m_s: v,
            drag_work0_J_kg: 0.0,
            duration_s: horizon,
            ballistic: BallisticSchedule::Constant(cb),
            stop_altitude_m: Some(cfg.guidance.settings.deorbit_altitude_m),
            stop_drag_work_J_kg: None,
            output_step_s: None,
        })?;
        Ok(res.reentry_time_s.unwrap_or(horizon * 1.5))
    };
    // Short lifetimes first (cheap propagations); the secant walks up.
    let (mut h0, mut h1) = (300.0e3, 330.0e3);
    let (mut l0, mut l1) = (life(h0)?.ln(), life(h1)?.ln());
    let goal = target.ln();
    for _ in 0..START_ALTITUDE_MAX_TRIALS - 2 {
        if (l1 - goal).abs() < 1e-3 {
            return Ok(h1);
        }
        let slope = (l1 - l0) / (h1 - h0);
        let h2 = if slope.is_finite() && slope > 0.0 {
            (h1 + (goal - l1) / slope).clamp(150.0e3, 1000.0e3)
        } else {
            // Both lifetimes past the horizon (a lifetime of a day or less: both start points
            // are too high) or both too short: walk towards the goal instead.
            let walk = if l1 > goal { -30.0e3 } else { 30.0e3 };
            (h1 + walk).clamp(150.0e3, 1000.0e3)
        };
        if h2 == h1 {
            break;
        }
        (h0, l0) = (h1, l1);
        h1 = h2;
        l1 = life(h1)?.ln();
    }
    if (l1 - goal).abs() < 1e-2 {
        return Ok(h1);
    }
    Err(invalid(
        "p2.orbit.lifetime_s",
        format!(
            "no start altitude gives a lifetime of {:.2} days at mid C_b",
            target / DAY_S
        ),
    ))
}

pub(crate) fn generate(
    cfg: &P2Config,
    prop: &mut Propagator,
    epoch: &Epoch,
    r: &Vector3,
    v: &Vector3,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<GuidanceResult> {
    let settings: &GuidanceSettings = &cfg.guidance.settings;
    let mut g = GuidanceGenerator::new(
        prop,
        settings,
        *epoch,
        r,
        v,
        cfg.target,
        (cfg.device.cb_min(), cfg.device.cb_max()),
        progress,
    )?;
    g.generate(r, v)
}

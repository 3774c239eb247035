//! Targeting relations of the drag re-entry guidance (Omar & Bevilacqua 2019, eqs 9–10, in the
//! implementable form of docs/models.md#drag-re-entry-targeting): the target argument of latitude
//! (both passes, ± whole revolutions), the longitude-driven time candidates, the joint linear
//! solve for (C_b1, C_b2, t_s) that meets the along-track and longitude conditions at once, the
//! ground point of a predicted final state, and the choice among candidate solutions.

use super::phase::{Amounts, Controls, TwoBands};
use crate::constants::R_EARTH_MEAN_M;
use crate::error::{invalid, Result};
use crate::frames::itrf_from_geodetic;
use std::f64::consts::{PI, TAU};

crate::tagged_enum! {
    /// The rate at which the ground track's longitude drifts with a later arrival, used to turn a
    /// longitude miss into a time change (eq 10).
    pub enum LongitudeRate: "guidance.longitude_rate" {
        /// ω_E − Ω̇_avg: the node's drift included (better; not in the paper).
        #[default]
        EarthMinusNodal = "earth_minus_nodal",
        /// ω_E, as printed in eq 10.
        Earth = "earth",
    }
}

impl LongitudeRate {
    /// The rate (rad/s) for the Earth rotation rate `omega_earth` and the mean nodal rate.
    pub fn rate_rad_s(&self, omega_earth_rad_s: f64, raan_rate_rad_s: f64) -> f64 {
        match self {
            LongitudeRate::Earth => omega_earth_rad_s,
            LongitudeRate::EarthMinusNodal => omega_earth_rad_s - raan_rate_rad_s,
        }
    }
}

/// `x` wrapped into (−π, π].
pub fn wrap_pi(x: f64) -> f64 {
    let w = (x + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// Right ascension of the point at argument of latitude `u` on an orbit of inclination `i`,
/// measured from the ascending node: α = atan2(cos i sin u, cos u).
pub fn right_ascension_from_node(u_rad: f64, inclination_rad: f64) -> f64 {
    (inclination_rad.cos() * u_rad.sin()).atan2(u_rad.cos())
}

/// Which pass of the orbit crosses the target latitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    Ascending,
    Descending,
}

/// Arguments of latitude in [−π/2, 3π/2) at which an orbit of inclination `i` is at geocentric
/// latitude `lat` (eq 9 read as the final argument of latitude): ascending asin(sin lat / sin i),
/// descending π − that. Errors (field `guidance.target_latitude_rad`) if |lat| exceeds what the
/// orbit reaches.
pub fn target_arguments_of_latitude(
    lat_gc_rad: f64,
    inclination_rad: f64,
) -> Result<[(Pass, f64); 2]> {
    let s = lat_gc_rad.sin() / inclination_rad.sin();
    if !(s.is_finite() && s.abs() <= 1.0) {
        return Err(invalid(
            "guidance.target_latitude_rad",
            format!(
                "|latitude| {lat_gc_rad} rad is beyond what an orbit of inclination {inclination_rad} rad reaches"
            ),
        ));
    }
    let a = s.asin();
    Ok([(Pass::Ascending, a), (Pass::Descending, PI - a)])
}

/// A candidate total argument-of-latitude change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseCandidate {
    pub pass: Pass,
    /// Whole revolutions added to the pass's argument of latitude.
    pub revolutions: i64,
    /// Final (unwrapped) argument of latitude, rad.
    pub u_final_rad: f64,
    /// Total change from the start to de-orbit, rad.
    pub du_total_rad: f64,
}

/// The target argument of latitude on both passes, each with the `spread` whole revolutions on
/// either side of the one closest to the old trajectory's total `du_old_rad` (from `u0_rad`);
/// sorted by |Δu_t − Δu_t0| (smallest control change first).
pub fn phase_candidates(
    lat_gc_rad: f64,
    inclination_rad: f64,
    u0_rad: f64,
    du_old_rad: f64,
    spread: u32,
) -> Result<Vec<PhaseCandidate>> {
    let mut out = Vec::new();
    for (pass, u) in target_arguments_of_latitude(lat_gc_rad, inclination_rad)? {
        let n0 = ((u0_rad + du_old_rad - u) / TAU).round() as i64;
        for n in n0 - spread as i64..=n0 + spread as i64 {
            let u_final = u + TAU * n as f64;
            out.push(PhaseCandidate {
                pass,
                revolutions: n,
                u_final_rad: u_final,
                du_total_rad: u_final - u0_rad,
            });
        }
    }
    out.sort_by(|a, b| {
        (a.du_total_rad - du_old_rad)
            .abs()
            .total_cmp(&(b.du_total_rad - du_old_rad).abs())
    });
    Ok(out)
}

/// Where the old trajectory ends and how it got there, for [`joint_candidates`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OldArrival {
    /// Argument of latitude, node (rad) and Earth rotation angle (rad) at the solve's epoch.
    pub u0_rad: f64,
    pub raan0_rad: f64,
    pub theta0_rad: f64,
    /// Earth rotation rate, rad/s.
    pub omega_earth_rad_s: f64,
    /// Final inclination, rad.
    pub inclination_rad: f64,
    /// Totals from the epoch to de-orbit on the old trajectory.
    pub total: Amounts,
}

/// The joint solve's targets: on each pass, every arrival within `window_s` of the old de-orbit
/// time at which the target longitude (whole turns added) is under that pass, and for each of
/// them the whole revolutions nearest to what the old trajectory's mean rate gives at that
/// arrival, ± `spread`. Ordered by pass, arrival, revolution.
///
/// The arrival and the revolution count must move together: an arrival a day later is ≈ 16
/// revolutions more at the natural rate, and the profile's shape only shifts the count by a few
/// revolutions over a two-week horizon. Searching revolutions around the old count alone reaches
/// only arrivals within a few hours of the old one.
pub fn joint_candidates(
    old: &OldArrival,
    lat_gc_rad: f64,
    lon_target_rad: f64,
    window_s: f64,
    spread: u32,
) -> Result<Vec<JointTarget>> {
    let t = &old.total;
    if !(t.dt_s > 0.0 && t.du_rad > 0.0 && window_s >= 0.0) {
        return Err(invalid(
            "guidance.targets",
            format!(
                "the old trajectory must move forward (Δt = {} s, Δu = {} rad) and the window be ≥ 0 (got {window_s} s)",
                t.dt_s, t.du_rad
            ),
        ));
    }
    let w = old.omega_earth_rad_s;
    // The ground track's westward drift per second of later arrival.
    let drift = w - t.draan_rad / t.dt_s;
    let mean_rate = t.du_rad / t.dt_s;
    let mut out = Vec::new();
    for (_, u_pass) in target_arguments_of_latitude(lat_gc_rad, old.inclination_rad)? {
        let alpha = right_ascension_from_node(u_pass, old.inclination_rad);
        // Longitude of this pass's point on the old final orbit at the old arrival.
        let lon_old = old.raan0_rad + t.draan_rad + alpha - old.theta0_rad - w * t.dt_s;
        let turns = |delay_s: f64| (lon_old - lon_target_rad - drift * delay_s) / TAU;
        let (m_lo, m_hi) = (
            turns(window_s).ceil() as i64,
            turns(-window_s).floor() as i64,
        );
        for m in m_lo..=m_hi {
            let lon = lon_target_rad + TAU * m as f64;
            let delay = (lon_old - lon) / drift;
            let u_natural = old.u0_rad + t.du_rad + mean_rate * delay;
            let n0 = ((u_natural - u_pass) / TAU).round() as i64;
            for n in n0 - spread as i64..=n0 + spread as i64 {
                out.push(JointTarget {
                    u0_rad: old.u0_rad,
                    raan0_rad: old.raan0_rad,
                    theta0_rad: old.theta0_rad,
                    omega_earth_rad_s: w,
                    inclination_rad: old.inclination_rad,
                    u_final_rad: u_pass + TAU * n as f64,
                    lon_target_rad: lon,
                });
            }
        }
    }
    Ok(out)
}

/// Eq 10 with the longitude miss wrapped to (−π, π] and whole turns k ∈ [−spread, spread]:
/// Δt_t = Δt_t0 + (wrap(λ_imp − λ_des) + 2πk)/rate, as (k, Δt_t) sorted by |k|, then k.
pub fn time_candidates(
    dt_old_s: f64,
    lon_impact_rad: f64,
    lon_target_rad: f64,
    rate_rad_s: f64,
    spread: u32,
) -> Vec<(i64, f64)> {
    let miss = wrap_pi(lon_impact_rad - lon_target_rad);
    let s = spread as i64;
    let mut ks: Vec<i64> = (-s..=s).collect();
    ks.sort_by_key(|k| (k.abs(), *k));
    ks.into_iter()
        .map(|k| (k, dt_old_s + (miss + TAU * k as f64) / rate_rad_s))
        .collect()
}

/// Geocentric latitude of a point at geodetic latitude `lat_rad` and height `alt_m` above the
/// WGS-84 ellipsoid (≈ 0.19° less at 45°, ≈ 21 km along the ground).
pub fn geocentric_latitude(lat_rad: f64, alt_m: f64) -> Result<f64> {
    let r = itrf_from_geodetic(lat_rad, 0.0, alt_m)?;
    Ok(r.z.atan2(r.x.hypot(r.y)))
}

/// Geocentric latitude and longitude (rad) of a point on a sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPoint {
    pub lat_rad: f64,
    pub lon_rad: f64,
}

/// The ground point under a state given by its orbit angles (argument of latitude `u`, node `Ω`,
/// inclination `i`) when the Earth has turned by `theta_rad` (the Earth rotation angle or
/// sidereal time): lat = asin(sin i sin u), λ = wrap(Ω + α(u, i) − θ).
pub fn ground_point(
    u_rad: f64,
    raan_rad: f64,
    inclination_rad: f64,
    theta_rad: f64,
) -> GroundPoint {
    let lat = (inclination_rad.sin() * u_rad.sin())
        .clamp(-1.0, 1.0)
        .asin();
    let lon = wrap_pi(raan_rad + right_ascension_from_node(u_rad, inclination_rad) - theta_rad);
    GroundPoint {
        lat_rad: lat,
        lon_rad: lon,
    }
}

/// The geodetic latitude and the longitude under a GCRF position at an epoch.
pub fn geodetic_ground_point(
    frame: &mut crate::frames::TerrestrialFrame,
    epoch: &crate::time::Epoch,
    r_gcrf_m: &crate::Vector3,
) -> GroundPoint {
    let g = crate::frames::geodetic::geodetic_from_itrf(&(frame.dcm_itrf_gcrf(epoch) * r_gcrf_m));
    GroundPoint {
        lat_rad: g.lat_rad,
        lon_rad: g.lon_rad,
    }
}

/// Great-circle distance on the mean-radius sphere (haversine), m.
pub fn great_circle_distance_m(a: &GroundPoint, b: &GroundPoint) -> f64 {
    let h = ((b.lat_rad - a.lat_rad) / 2.0).sin().powi(2)
        + a.lat_rad.cos() * b.lat_rad.cos() * ((b.lon_rad - a.lon_rad) / 2.0).sin().powi(2);
    2.0 * R_EARTH_MEAN_M * h.sqrt().min(1.0).asin()
}

/// Where the joint solve starts from and what it aims at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTarget {
    /// Argument of latitude and node at the start, rad.
    pub u0_rad: f64,
    pub raan0_rad: f64,
    /// Earth rotation angle at the start, rad.
    pub theta0_rad: f64,
    /// Earth rotation rate, rad/s.
    pub omega_earth_rad_s: f64,
    /// Final inclination (of the old trajectory), rad.
    pub inclination_rad: f64,
    /// Target final argument of latitude, whole revolutions included, rad.
    pub u_final_rad: f64,
    /// Target longitude, whole turns included, rad.
    pub lon_target_rad: f64,
}

/// Time scalings X = C_b10/C_b1, Y = C_b20/C_b2 and the controls they give.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSolution {
    pub x: f64,
    pub y: f64,
    pub controls: Controls,
}

/// The exact inverse of the phase scaling with the new swap at the old swap's energy: solves
///
/// X Δu10 + Y Δu20 = u_f − u0 − Δu4
/// X (ΔΩ10 − ω_E Δt10) + Y (ΔΩ20 − ω_E Δt20) = λ_des − [Ω0 + ΔΩ4 + α(u_f, i) − θ0 − ω_E Δt4]
///
/// (the final argument of latitude and the final longitude λ = Ω + α − θ both met), then
/// C_b1 = C_b10/X, C_b2 = C_b20/Y, t_s = X Δt10. Errors (field `guidance.targets`) if the system is
/// singular or X, Y are not positive; bounds are not applied here.
pub fn joint_solve(
    bands: &TwoBands,
    phase4: &Amounts,
    target: &JointTarget,
) -> Result<JointSolution> {
    let w = target.omega_earth_rad_s;
    let (b1, b2) = (&bands.band1, &bands.band2);
    let (a11, a12) = (b1.du_rad, b2.du_rad);
    let (a21, a22) = (b1.draan_rad - w * b1.dt_s, b2.draan_rad - w * b2.dt_s);
    let r1 = target.u_final_rad - target.u0_rad - phase4.du_rad;
    let alpha = right_ascension_from_node(target.u_final_rad, target.inclination_rad);
    let r2 = target.lon_target_rad
        - (target.raan0_rad + phase4.draan_rad + alpha - target.theta0_rad - w * phase4.dt_s);
    let det = a11 * a22 - a12 * a21;
    let scale = (a11 * a22).abs().max((a12 * a21).abs());
    let x = (r1 * a22 - a12 * r2) / det;
    let y = (a11 * r2 - a21 * r1) / det;
    if !(det.abs() > 1e-14 * scale && x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0) {
        return Err(invalid(
            "guidance.targets",
            format!("the along-track and longitude conditions give no positive scalings (X = {x}, Y = {y})"),
        ));
    }
    Ok(JointSolution {
        x,
        y,
        controls: Controls {
            cb1_m2_kg: bands.cb10_m2_kg / x,
            cb2_m2_kg: bands.cb20_m2_kg / y,
            swap_s: x * b1.dt_s,
        },
    })
}

/// The C_b range a guidance may plan in: the device's range less a tracking margin (a fraction of
/// the range at each end) and, optionally, less a density margin δ relative to each end: a planned
/// C_b must still be trackable when the true density is (1 ∓ δ) times the guidance's, i.e.
/// C_b,min (1 + δ) ≤ C_b ≤ C_b,max (1 − δ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CbBounds {
    pub cb_min_m2_kg: f64,
    pub cb_max_m2_kg: f64,
    pub margin_fraction: f64,
    pub density_margin: f64,
}

impl CbBounds {
    /// Errors unless 0 < min < max (finite) and the margin is in [0, 0.5).
    pub fn new(cb_min_m2_kg: f64, cb_max_m2_kg: f64, margin_fraction: f64) -> Result<Self> {
        if !(cb_min_m2_kg > 0.0 && cb_max_m2_kg > cb_min_m2_kg && cb_max_m2_kg.is_finite()) {
            return Err(invalid(
                "guidance.cb_bounds",
                format!("need 0 < min < max; got [{cb_min_m2_kg}, {cb_max_m2_kg}] m2/kg"),
            ));
        }
        if !(0.0..0.5).contains(&margin_fraction) {
            return Err(invalid(
                "guidance.tracking_margin",
                format!("must be in [0, 0.5); got {margin_fraction}"),
            ));
        }
        Ok(CbBounds {
            cb_min_m2_kg,
            cb_max_m2_kg,
            margin_fraction,
            density_margin: 0.0,
        })
    }

    /// The same bounds with a density margin δ (errors unless δ is in [0, 0.5) and something is
    /// left to plan in).
    pub fn with_density_margin(self, delta: f64) -> Result<Self> {
        if !(0.0..0.5).contains(&delta) {
            return Err(invalid(
                "guidance.tracking_density_margin",
                format!("must be in [0, 0.5); got {delta}"),
            ));
        }
        let b = CbBounds {
            density_margin: delta,
            ..self
        };
        let (lo, hi) = b.planning();
        if lo >= hi {
            return Err(invalid(
                "guidance.tracking_density_margin",
                format!(
                    "leaves no C_b to plan in: [{lo:.4}, {hi:.4}] m2/kg from the device's [{}, {}]",
                    self.cb_min_m2_kg, self.cb_max_m2_kg
                ),
            ));
        }
        Ok(b)
    }

    /// The planning interval (range less the margins), m²/kg.
    pub fn planning(&self) -> (f64, f64) {
        let m = self.margin_fraction * (self.cb_max_m2_kg - self.cb_min_m2_kg);
        let d = self.density_margin;
        (
            (self.cb_min_m2_kg + m).max(self.cb_min_m2_kg * (1.0 + d)),
            (self.cb_max_m2_kg - m).min(self.cb_max_m2_kg * (1.0 - d)),
        )
    }

    pub fn feasible(&self, c: &Controls) -> bool {
        let (lo, hi) = self.planning();
        let inside = |v: f64| v.is_finite() && v >= lo && v <= hi;
        inside(c.cb1_m2_kg) && inside(c.cb2_m2_kg) && c.swap_s.is_finite() && c.swap_s >= 0.0
    }

    /// Both C_b's clipped into the planning interval; the swap kept at the same old-trajectory
    /// energy (t_s scaled by C_b1/C_b1,clipped).
    pub fn clip(&self, c: &Controls) -> Controls {
        let (lo, hi) = self.planning();
        let cb1 = c.cb1_m2_kg.clamp(lo, hi);
        Controls {
            cb1_m2_kg: cb1,
            cb2_m2_kg: c.cb2_m2_kg.clamp(lo, hi),
            swap_s: c.swap_s * c.cb1_m2_kg / cb1,
        }
    }
}

/// max(|ln(C_b1/C_b10)|, |ln(C_b2/C_b20)|): the relative change of the profile.
pub fn relative_change(c: &Controls, cb10_m2_kg: f64, cb20_m2_kg: f64) -> f64 {
    (c.cb1_m2_kg / cb10_m2_kg)
        .ln()
        .abs()
        .max((c.cb2_m2_kg / cb20_m2_kg).ln().abs())
}

/// The outcome of [`choose_candidate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Choice {
    /// The feasible candidate `index` with the smallest relative change.
    Feasible { index: usize, relative_change: f64 },
    /// None was feasible: candidate `index` clipped into the bounds, with the smallest predicted
    /// error (m).
    Clipped {
        index: usize,
        controls: Controls,
        predicted_error_m: f64,
    },
}

/// Picks among candidate controls: the feasible one (inside the planning bounds) with the
/// smallest [`relative_change`]; if none is feasible, every candidate with positive finite C_b's
/// is clipped and the one with the smallest `error_of(&clipped)` (m) is taken. Errors (field
/// `guidance.candidates`) when there is nothing to choose from.
pub fn choose_candidate<F>(
    candidates: &[Controls],
    cb10_m2_kg: f64,
    cb20_m2_kg: f64,
    bounds: &CbBounds,
    mut error_of: F,
) -> Result<Choice>
where
    F: FnMut(&Controls) -> Result<f64>,
{
    let best = candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| bounds.feasible(c))
        .map(|(i, c)| (i, relative_change(c, cb10_m2_kg, cb20_m2_kg)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((index, relative_change)) = best {
        return Ok(Choice::Feasible {
            index,
            relative_change,
        });
    }
    let mut pick: Option<Choice> = None;
    for (i, c) in candidates.iter().enumerate() {
        let usable = [c.cb1_m2_kg, c.cb2_m2_kg, c.swap_s]
            .iter()
            .all(|v| v.is_finite())
            && c.cb1_m2_kg > 0.0
            && c.cb2_m2_kg > 0.0;
        if !usable {
            continue;
        }
        let clipped = bounds.clip(c);
        let e = error_of(&clipped)?;
        let better = match pick {
            Some(Choice::Clipped {
                predicted_error_m, ..
            }) => e < predicted_error_m,
            _ => true,
        };
        if better && e.is_finite() {
            pick = Some(Choice::Clipped {
                index: i,
                controls: clipped,
                predicted_error_m: e,
            });
        }
    }
    pick.ok_or_else(|| invalid("guidance.candidates", "no usable candidate to choose from"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::{DAY_S, OMEGA_EARTH_RAD_S};
    use crate::gnc::guidance::phase::{predict, OldTrajectory};
    use crate::gnc::guidance::test_support::synthetic_old;
    use proptest::prelude::*;

    const DEG: f64 = PI / 180.0;

    #[test]
    fn wrap_and_right_ascension() {
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), PI);
        assert!((wrap_pi(3.0 * TAU + 0.5) - 0.5).abs() < 1e-12);
        // On an equatorial orbit α = u; at u = 90° α = 90° whatever the inclination.
        assert!((right_ascension_from_node(0.7, 0.0) - 0.7).abs() < 1e-15);
        assert!((right_ascension_from_node(PI / 2.0, 1.0) - PI / 2.0).abs() < 1e-15);
        assert_eq!(LongitudeRate::default(), LongitudeRate::EarthMinusNodal);
        assert_eq!(
            LongitudeRate::from_tag("earth").unwrap(),
            LongitudeRate::Earth
        );
        assert_eq!(LongitudeRate::Earth.rate_rad_s(7e-5, -1e-6), 7e-5);
        assert!((LongitudeRate::EarthMinusNodal.rate_rad_s(7e-5, -1e-6) - 7.1e-5).abs() < 1e-18);
    }

    #[test]
    fn latitude_beyond_the_inclination_is_refused() {
        let e = target_arguments_of_latitude(60.0 * DEG, 51.6 * DEG).unwrap_err();
        assert!(
            e.to_string().contains("guidance.target_latitude_rad"),
            "{e}"
        );
    }

    #[test]
    fn geocentric_latitude_of_a_geodetic_target() {
        let psi = geocentric_latitude(45.0 * DEG, 0.0).unwrap();
        let along_m = (45.0 * DEG - psi) * R_EARTH_MEAN_M;
        assert!((20.0e3..22.0e3).contains(&along_m), "{along_m}");
        assert_eq!(geocentric_latitude(0.0, 120.0e3).unwrap(), 0.0);
        assert!((geocentric_latitude(PI / 2.0, 0.0).unwrap() - PI / 2.0).abs() < 1e-12);
        // Higher up the difference shrinks.
        assert!(geocentric_latitude(45.0 * DEG, 120.0e3).unwrap() > psi);
    }

    #[test]
    fn great_circle_known_distances() {
        let p = |lat: f64, lon: f64| GroundPoint {
            lat_rad: lat * DEG,
            lon_rad: lon * DEG,
        };
        let quarter = PI / 2.0 * R_EARTH_MEAN_M;
        assert!((great_circle_distance_m(&p(0.0, 0.0), &p(90.0, 0.0)) - quarter).abs() < 1e-6);
        assert!((great_circle_distance_m(&p(0.0, 170.0), &p(0.0, -100.0)) - quarter).abs() < 1e-6);
        assert!(
            (great_circle_distance_m(&p(10.0, 0.0), &p(-10.0, 180.0)) - PI * R_EARTH_MEAN_M).abs()
                < 1.0
        );
        assert_eq!(great_circle_distance_m(&p(33.0, 12.0), &p(33.0, 12.0)), 0.0);
    }

    #[test]
    fn time_candidates_move_the_ground_point_onto_the_target_longitude() {
        let rate = OMEGA_EARTH_RAD_S;
        let (lon_imp, lon_des) = (2.9, -3.0);
        let c = time_candidates(1.0e6, lon_imp, lon_des, rate, 2);
        let ks: Vec<i64> = c.iter().map(|(k, _)| *k).collect();
        assert_eq!(ks, vec![0, -1, 1, -2, 2]);
        for (_, dt) in c {
            // Arriving dt − dt_old later turns the ground point west by rate·(dt − dt_old).
            let lon = lon_imp - rate * (dt - 1.0e6);
            assert!(wrap_pi(lon - lon_des).abs() < 1e-9, "{lon}");
        }
    }

    /// The target a profile scaled by (x, y) from `bands` reaches on `old` (phase scaling):
    /// the truth the joint solve should recover. Returns the target, the truth and its
    /// unwrapped final (u, Ω) and total time.
    fn target_of(
        old: &OldTrajectory,
        bands: &TwoBands,
        x: f64,
        y: f64,
        theta0: f64,
    ) -> (JointTarget, Controls, f64, f64, f64) {
        let w = OMEGA_EARTH_RAD_S;
        let truth = Controls {
            cb1_m2_kg: bands.cb10_m2_kg / x,
            cb2_m2_kg: bands.cb20_m2_kg / y,
            swap_s: x * bands.band1.dt_s,
        };
        let p = predict(old, &truth).unwrap();
        let start = old.at(0.0);
        let i = 51.6 * DEG;
        let u_f = start.u_rad + p.total.du_rad;
        let raan_f = start.raan_rad + p.total.draan_rad;
        let target = JointTarget {
            u0_rad: start.u_rad,
            raan0_rad: start.raan_rad,
            theta0_rad: theta0,
            omega_earth_rad_s: w,
            inclination_rad: i,
            u_final_rad: u_f,
            lon_target_rad: raan_f + right_ascension_from_node(u_f, i) - theta0 - w * p.total.dt_s,
        };
        (target, truth, u_f, raan_f, p.total.dt_s)
    }

    proptest! {
        #[test]
        fn great_circle_is_symmetric_and_bounded(a in -1.5..1.5f64, b in -3.1..3.1f64,
                                                 c in -1.5..1.5f64, d in -3.1..3.1f64) {
            let p = GroundPoint { lat_rad: a, lon_rad: b };
            let q = GroundPoint { lat_rad: c, lon_rad: d };
            let pq = great_circle_distance_m(&p, &q);
            prop_assert!((pq - great_circle_distance_m(&q, &p)).abs() < 1e-6);
            prop_assert!((0.0..=PI * R_EARTH_MEAN_M + 1e-6).contains(&pq));
            let shifted = GroundPoint { lat_rad: c, lon_rad: d + TAU };
            prop_assert!((pq - great_circle_distance_m(&p, &shifted)).abs() < 1e-6);
        }

        #[test]
        fn phase_candidates_reach_the_latitude(lat in -50.0..50.0f64, u0 in -3.0..3.0f64,
                                               du_old in 500.0..9000.0f64) {
            let i = 51.6 * DEG;
            let cands = phase_candidates(lat * DEG, i, u0, du_old, 2).unwrap();
            prop_assert_eq!(cands.len(), 10);
            for w in cands.windows(2) {
                prop_assert!((w[0].du_total_rad - du_old).abs() <= (w[1].du_total_rad - du_old).abs());
            }
            // The closest is within half a revolution of the old total.
            prop_assert!((cands[0].du_total_rad - du_old).abs() <= PI + 1e-9);
            for c in &cands {
                prop_assert!((ground_point(c.u_final_rad, 0.0, i, 0.0).lat_rad - lat * DEG).abs() < 1e-9);
                prop_assert!((c.u_final_rad - u0 - c.du_total_rad).abs() < 1e-9);
            }
        }

        #[test]
        fn joint_candidates_pair_each_arrival_with_its_natural_revolutions(
            lat in -50.0..50.0f64, lon in -3.1..3.1f64, u0 in -3.0..3.0f64, theta0 in 0.0..TAU,
            days in 3.0..18.0f64, window_d in 0.0..4.0f64,
        ) {
            let i = 51.6 * DEG;
            let (n, raan_rate) = (1.15e-3, -1.0e-6);
            let dt = days * DAY_S;
            let old = OldArrival {
                u0_rad: u0,
                raan0_rad: 1.0,
                theta0_rad: theta0,
                omega_earth_rad_s: OMEGA_EARTH_RAD_S,
                inclination_rad: i,
                total: Amounts { dt_s: dt, du_rad: n * dt, draan_rad: raan_rate * dt },
            };
            let window = window_d * DAY_S;
            let spread = 2;
            let cands = joint_candidates(&old, lat * DEG, lon, window, spread).unwrap();
            // One arrival per sidereal-ish day and pass inside the window, 2·spread + 1 counts each.
            let drift = OMEGA_EARTH_RAD_S - raan_rate;
            let per_pass = 2.0 * window * drift / TAU;
            let arrivals = cands.len() as f64 / (2 * spread + 1) as f64;
            prop_assert!((arrivals - 2.0 * per_pass).abs() <= 2.0 + 1e-9, "{} arrivals, {} per pass", arrivals, per_pass);
            for c in &cands {
                // On the target latitude, on the target longitude (whole turns apart).
                let g = ground_point(c.u_final_rad, 0.0, i, 0.0);
                prop_assert!((g.lat_rad - lat * DEG).abs() < 1e-9);
                let turns = (c.lon_target_rad - lon) / TAU;
                prop_assert!((turns - turns.round()).abs() < 1e-9);
                // At the old rates this pair arrives within the window, and the middle count
                // is within half a revolution (plus the spread) of the natural one.
                let alpha = right_ascension_from_node(c.u_final_rad, i);
                let lon_old = 1.0 + raan_rate * dt + alpha - theta0 - OMEGA_EARTH_RAD_S * dt;
                let delay = (lon_old - c.lon_target_rad) / drift;
                prop_assert!(delay.abs() <= window + 1e-6);
                let natural = u0 + n * (dt + delay);
                prop_assert!((c.u_final_rad - natural).abs() <= TAU * (spread as f64 + 0.5) + 1e-9);
            }
        }

        #[test]
        fn joint_solve_meets_both_conditions(x in 0.7..1.4f64, y in 0.7..1.4f64,
                                             f in 0.2..0.8f64, theta0 in 0.0..TAU) {
            let old = synthetic_old(0.1, 0.06, f);
            let bands = old.two_bands();
            let w = OMEGA_EARTH_RAD_S;
            // Where that profile ends (phase scaling), as the target; the start is the track's.
            let (target, _, u_f, raan_f, dt_total) = target_of(&old, &bands, x, y, theta0);
            let (start, i, lon_unwrapped) = (old.at(0.0), target.inclination_rad, target.lon_target_rad);
            let s = joint_solve(&bands, &old.phase4(), &target).unwrap();
            // Both equations hold.
            let (b1, b2, p4) = (bands.band1, bands.band2, old.phase4());
            let e1 = s.x * b1.du_rad + s.y * b2.du_rad - (u_f - start.u_rad - p4.du_rad);
            prop_assert!(e1.abs() < 1e-12 * u_f.abs(), "{}", e1);
            let lhs = s.x * (b1.draan_rad - w * b1.dt_s) + s.y * (b2.draan_rad - w * b2.dt_s);
            let rhs = lon_unwrapped
                - (start.raan_rad + p4.draan_rad + right_ascension_from_node(u_f, i) - theta0 - w * p4.dt_s);
            prop_assert!((lhs - rhs).abs() < 1e-12 * lhs.abs(), "{} vs {}", lhs, rhs);
            prop_assert!((s.x - x).abs() < 1e-8 && (s.y - y).abs() < 1e-8, "{} {}", s.x, s.y);
            // Fed back through the phase scaling, the solution lands on the target point.
            let q = predict(&old, &s.controls).unwrap();
            let g = ground_point(start.u_rad + q.total.du_rad, start.raan_rad + q.total.draan_rad, i,
                                 theta0 + w * q.total.dt_s);
            let want = ground_point(u_f, raan_f, i, theta0 + w * dt_total);
            prop_assert!(great_circle_distance_m(&g, &want) < 1e-3);
        }

        #[test]
        fn a_split_away_from_the_old_swap_is_solved_exactly(x in 0.7..1.4f64, y in 0.7..1.4f64,
                                                            f in 0.2..0.8f64, g in 0.05..0.95f64,
                                                            theta0 in 0.0..TAU) {
            // The bands split at another energy than the old swap's: the joint solve on them is
            // still the exact inverse of the phase scaling (fed back through `predict`, which
            // knows nothing of the split, the profile lands on the target).
            let old = synthetic_old(0.1, 0.06, f);
            let t_split = g * old.terminal_s();
            let bands = old.two_bands_split_at(t_split);
            let w = OMEGA_EARTH_RAD_S;
            let (target, truth, u_f, raan_f, dt_total) = target_of(&old, &bands, x, y, theta0);
            let p = predict(&old, &truth).unwrap();
            prop_assert!((p.swap_old_time_s - t_split).abs() < 1e-6 * old.terminal_s(),
                         "{} vs {}", p.swap_old_time_s, t_split);
            let (start, i) = (old.at(0.0), target.inclination_rad);
            let s = joint_solve(&bands, &old.phase4(), &target).unwrap();
            prop_assert!((s.x - x).abs() < 1e-8 && (s.y - y).abs() < 1e-8, "{} {}", s.x, s.y);
            let q = predict(&old, &s.controls).unwrap();
            let got = ground_point(start.u_rad + q.total.du_rad, start.raan_rad + q.total.draan_rad, i,
                                   theta0 + w * q.total.dt_s);
            let want = ground_point(u_f, raan_f, i, theta0 + w * dt_total);
            prop_assert!(great_circle_distance_m(&got, &want) < 1e-3);
            // At the old swap the split bands are the old ones.
            prop_assert_eq!(old.two_bands_split_at(old.swap_s()), old.two_bands());
        }

        #[test]
        fn the_choice_is_the_smallest_relative_change_among_feasible(
            cbs in proptest::collection::vec((0.001..0.3f64, 0.001..0.3f64), 1..12),
            margin in 0.0..0.1f64,
        ) {
            let bounds = CbBounds::new(0.0042, 0.215, margin).unwrap();
            let (c10, c20) = (0.1, 0.08);
            let cands: Vec<Controls> = cbs
                .iter()
                .map(|&(a, b)| Controls { cb1_m2_kg: a, cb2_m2_kg: b, swap_s: 1.0e5 })
                .collect();
            // Predicted error: distance of the clipped profile from a fixed one (any function will do).
            let err = |c: &Controls| Ok((c.cb1_m2_kg - 0.05).abs() + (c.cb2_m2_kg - 0.2).abs());
            match choose_candidate(&cands, c10, c20, &bounds, err).unwrap() {
                Choice::Feasible { index, relative_change: r } => {
                    prop_assert!(bounds.feasible(&cands[index]));
                    for c in cands.iter().filter(|c| bounds.feasible(c)) {
                        prop_assert!(r <= relative_change(c, c10, c20));
                    }
                }
                Choice::Clipped { index: _, controls, predicted_error_m } => {
                    prop_assert!(cands.iter().all(|c| !bounds.feasible(c)));
                    prop_assert!(bounds.feasible(&controls));
                    for c in &cands {
                        prop_assert!(predicted_error_m <= err(&bounds.clip(c)).unwrap());
                    }
                }
            }
        }
    }

    #[test]
    fn density_margin_is_relative_to_each_end() {
        let b = CbBounds::new(0.0042, 0.2148, 0.075).unwrap();
        assert_eq!(b.with_density_margin(0.0).unwrap().planning(), b.planning());
        let (lo, hi) = b.with_density_margin(0.3).unwrap().planning();
        // At the top the relative margin binds (0.2148 · 0.7 < 0.2148 − 0.075 · range), at the
        // bottom the fraction of the range does (0.0042 · 1.3 < 0.0042 + 0.075 · range).
        assert!((hi - 0.2148 * 0.7).abs() < 1e-15, "{hi}");
        assert_eq!(lo, b.planning().0);
        assert!(b.with_density_margin(0.5).is_err());
        assert!(b.with_density_margin(-0.1).is_err());
        assert!(CbBounds::new(0.1, 0.12, 0.0)
            .unwrap()
            .with_density_margin(0.2)
            .is_err());
    }

    #[test]
    fn bounds_refuse_bad_ranges_and_keep_the_margin() {
        assert!(CbBounds::new(0.2, 0.1, 0.0).is_err());
        assert!(CbBounds::new(0.01, 0.2, 0.5).is_err());
        let b = CbBounds::new(0.0, 0.2, 0.05);
        assert!(b.is_err());
        let b = CbBounds::new(0.01, 0.21, 0.05).unwrap();
        let (lo, hi) = b.planning();
        assert!((lo - 0.02).abs() < 1e-15 && (hi - 0.2).abs() < 1e-15);
        let c = b.clip(&Controls {
            cb1_m2_kg: 0.4,
            cb2_m2_kg: 0.001,
            swap_s: 1.0e5,
        });
        assert_eq!((c.cb1_m2_kg, c.cb2_m2_kg), (hi, lo));
        assert!((c.swap_s - 2.0e5).abs() < 1e-6);
        assert!(choose_candidate(&[], 0.1, 0.1, &b, |_| Ok(0.0)).is_err());
    }
}

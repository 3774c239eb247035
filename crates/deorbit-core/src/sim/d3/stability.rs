//! Altitude below which the D3 dart is aerodynamically stable (Omar & Bevilacqua 2019 §2 quote
//! ≈ 700 km; docs/models.md#aerodynamic-stability-altitude).
//!
//! Criterion (ours): the peak aerodynamic restoring torque over angles of attack α ∈ (0°, 90°]
//! must exceed the peak gravity-gradient torque the same dart can feel,
//!
//!   T_aero(h) = q(h) · max_α τ̂(α),   q = ½ ρ(h) v_c(h)²,  v_c = √(μ/r),
//!   T_gg(h)   = (3μ / 2r³) (J_max − J_min),
//!
//! with τ̂(α) the facet model's restoring torque at unit dynamic pressure for a tilt in the x–z
//! plane, and ρ(h) the density averaged over a grid of latitudes and longitudes (local times) at
//! the epoch. The crossover is where T_aero = T_gg; both fall with altitude, T_aero far faster.

use crate::constants::{MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::environment::atmosphere::{Atmosphere, AtmosphereModel};
use crate::environment::space_weather::SpaceWeatherAt;
use crate::error::{invalid, DeorbitError, Result};
use crate::frames::geodetic::itrf_from_geodetic;
use crate::limits::{check_at, limit};
use crate::sim::environment::build_atmosphere;
use crate::spacecraft::dart::{Dart, DartConfig, DartState, N_BOOMS};
use crate::spacecraft::drag_device::D3_BOOM_LENGTH_M;
use crate::time::Epoch;
use crate::Vector3;
use serde::{Deserialize, Serialize};

/// Angle-of-attack grid of the peak search (deg step).
const ALPHA_STEP_DEG: f64 = 0.5;

/// Restoring aerodynamic torque at unit dynamic pressure (m³: N·m per Pa) for a flow `alpha_rad`
/// off +z toward +x: the component about +y, the direction of ẑ × v̂ (positive = restoring).
pub fn restoring_torque_per_q_m3(dart: &DartState, alpha_rad: f64) -> f64 {
    let u = Vector3::new(alpha_rad.sin(), 0.0, alpha_rad.cos());
    // ρ v² = 2 gives q = 1 Pa
    let (_, t) = dart.aero_force_torque_body(&u, 2.0);
    t.y
}

/// (α of the peak, peak restoring torque per unit dynamic pressure) over α ∈ (0°, 90°].
pub fn peak_restoring_torque_per_q_m3(dart: &DartState) -> (f64, f64) {
    let n = (90.0 / ALPHA_STEP_DEG) as usize;
    (1..=n)
        .map(|k| {
            let a = f64::to_radians(k as f64 * ALPHA_STEP_DEG);
            (a, restoring_torque_per_q_m3(dart, a))
        })
        .fold((0.0, f64::NEG_INFINITY), |best, x| {
            if x.1 > best.1 {
                x
            } else {
                best
            }
        })
}

/// Peak gravity-gradient torque at orbit radius `r_m` (N·m): (3μ/2r³)(J_max − J_min).
pub fn peak_gravity_gradient_torque_N_m(dart: &DartState, r_m: f64) -> f64 {
    let p = dart.mass.principal_moments_kg_m2();
    1.5 * MU_EARTH_M3_S2 / r_m.powi(3) * (p[2] - p[0])
}

/// Density averaged over latitudes −60°…60° (step 30°) and longitudes every 30° at the epoch.
pub fn mean_density_kg_m3(
    atmosphere: &dyn Atmosphere,
    epoch: &Epoch,
    sw: &SpaceWeatherAt,
    alt_m: f64,
) -> Result<f64> {
    let mut sum = 0.0;
    let mut n = 0usize;
    for lat in [-60.0_f64, -30.0, 0.0, 30.0, 60.0] {
        for k in 0..12 {
            let lon = f64::to_radians(30.0 * k as f64);
            let r = itrf_from_geodetic(lat.to_radians(), lon, alt_m)?;
            sum += atmosphere.density_kg_m3(epoch, &r, alt_m, sw);
            n += 1;
        }
    }
    Ok(sum / n as f64)
}

/// Both torques at one altitude.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityPoint {
    pub altitude_m: f64,
    pub density_kg_m3: f64,
    pub aero_peak_N_m: f64,
    pub gravity_gradient_peak_N_m: f64,
}

/// The two torques at `alt_m` for a density.
pub fn stability_point(dart: &DartState, alt_m: f64, density_kg_m3: f64) -> StabilityPoint {
    let r = R_EARTH_EQ_M + alt_m;
    let q = 0.5 * density_kg_m3 * MU_EARTH_M3_S2 / r;
    StabilityPoint {
        altitude_m: alt_m,
        density_kg_m3,
        aero_peak_N_m: q * peak_restoring_torque_per_q_m3(dart).1,
        gravity_gradient_peak_N_m: peak_gravity_gradient_torque_N_m(dart, r),
    }
}

/// The altitude in [lo, hi] (m) where the peak aerodynamic and gravity-gradient torques are
/// equal, by bisection on the log ratio (to 100 m); None when one dominates over the whole band.
pub fn crossover_altitude_m(
    dart: &DartState,
    density_at: &mut dyn FnMut(f64) -> Result<f64>,
    lo_m: f64,
    hi_m: f64,
) -> Result<Option<f64>> {
    if !(lo_m.is_finite() && hi_m.is_finite() && lo_m > 0.0 && hi_m > lo_m) {
        return Err(invalid(
            "altitude_band_m",
            format!("needs 0 < lo < hi, got [{lo_m}, {hi_m}]"),
        ));
    }
    let mut margin = |h: f64| -> Result<f64> {
        let p = stability_point(dart, h, density_at(h)?);
        Ok(p.aero_peak_N_m - p.gravity_gradient_peak_N_m)
    };
    let (mut a, mut b) = (lo_m, hi_m);
    let (fa, fb) = (margin(a)?, margin(b)?);
    if fa.signum() == fb.signum() {
        return Ok(None);
    }
    while b - a > 100.0 {
        let m = 0.5 * (a + b);
        if margin(m)?.signum() == fa.signum() {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(Some(0.5 * (a + b)))
}

/// The stability sweep of an analysis (SI; the defaults and ranges are the core's): the peak
/// torques at `altitudes_m` and their crossover in `crossover_band_m`, for the dart at
/// `lengths_m` in `atmosphere` (NRLMSISE-00 with the constant indices at `epoch`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StabilitySweep {
    /// Default: 300 to 1000 km every 25 km.
    pub altitudes_m: Vec<f64>,
    /// `us76` (default), `exponential` or `nrlmsise00` (not `none`).
    pub atmosphere: AtmosphereModel,
    /// Where NRLMSISE-00 is evaluated (its local times and season).
    #[serde(with = "crate::sim::config::epoch_iso")]
    pub epoch: Epoch,
    pub f107: f64,
    pub f107a: f64,
    pub ap: f64,
    /// Boom lengths (m: +x, +y, −x, −y); default: fully deployed.
    pub lengths_m: [f64; N_BOOMS],
    /// Where the crossover is searched (m): [lo, hi], lo < hi.
    pub crossover_band_m: [f64; 2],
    pub dart: DartConfig,
}

impl Default for StabilitySweep {
    fn default() -> Self {
        StabilitySweep {
            altitudes_m: (0..=28).map(|k| (300 + 25 * k) as f64 * 1000.0).collect(),
            atmosphere: AtmosphereModel::Us76,
            epoch: Epoch::from_iso("2018-06-01T00:00:00Z").expect("a valid epoch"),
            f107: 150.0,
            f107a: 150.0,
            ap: 4.0,
            lengths_m: [D3_BOOM_LENGTH_M; N_BOOMS],
            crossover_band_m: [200.0e3, 1000.0e3],
            dart: DartConfig::default(),
        }
    }
}

/// What a [`StabilitySweep`] finds (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct StabilitySweepResult {
    /// None when one torque dominates over the whole band.
    pub crossover_altitude_m: Option<f64>,
    pub peak_alpha_rad: f64,
    pub peak_restoring_torque_per_q_m3: f64,
    pub points: Vec<StabilityPoint>,
}

impl StabilitySweep {
    /// Checks every field against limits.rs (`count.sweep_points`, `d3.stability.altitude_m`,
    /// `environment.*`), each error naming the field; the dart and its lengths by the dart model.
    pub fn validate(&self) -> Result<DartState> {
        if self.atmosphere == AtmosphereModel::None {
            return Err(invalid("atmosphere", "'none' has no density"));
        }
        for (name, v) in [("f107", self.f107), ("f107a", self.f107a), ("ap", self.ap)] {
            check_at(name, &format!("environment.{name}"), v)?;
        }
        let dart = Dart::new(self.dart.clone())?
            .state(&self.lengths_m)
            .map_err(|e| match e {
                DeorbitError::InvalidInput {
                    field,
                    message,
                    bound,
                } => DeorbitError::InvalidInput {
                    field: field.replace("dart.boom_lengths_m", "lengths_m"),
                    message,
                    bound,
                },
                other => other,
            })?;
        let most = limit("count.sweep_points").hi;
        let n = self.altitudes_m.len();
        if n == 0 || n as f64 > most {
            return Err(invalid(
                "altitudes_m",
                format!("must hold 1 to {most} altitudes, got {n}"),
            ));
        }
        for (i, h) in self.crossover_band_m.iter().enumerate() {
            check_at(
                &format!("crossover_band_m[{i}]"),
                "d3.stability.altitude_m",
                *h,
            )?;
        }
        let [lo, hi] = self.crossover_band_m;
        if lo >= hi {
            return Err(invalid(
                "crossover_band_m[0]",
                format!("must be below crossover_band_m[1] ({hi} m); got {lo}"),
            ));
        }
        for (i, h) in self.altitudes_m.iter().enumerate() {
            check_at(&format!("altitudes_m[{i}]"), "d3.stability.altitude_m", *h)?;
        }
        Ok(dart)
    }

    /// Validates and sweeps.
    pub fn run(&self) -> Result<StabilitySweepResult> {
        let dart = self.validate()?;
        let atm = build_atmosphere(self.atmosphere, false)
            .ok_or_else(|| invalid("atmosphere", "'none' has no density"))?;
        let sw = SpaceWeatherAt {
            f107: self.f107,
            f107a: self.f107a,
            ap_daily: self.ap,
            ap_history: None,
        };
        let mut rho = |h_m: f64| mean_density_kg_m3(atm.as_ref(), &self.epoch, &sw, h_m);
        let points = self
            .altitudes_m
            .iter()
            .map(|h| Ok(stability_point(&dart, *h, rho(*h)?)))
            .collect::<Result<Vec<_>>>()?;
        let [lo, hi] = self.crossover_band_m;
        let crossover = crossover_altitude_m(&dart, &mut rho, lo, hi)?;
        let (alpha, per_q) = peak_restoring_torque_per_q_m3(&dart);
        Ok(StabilitySweepResult {
            crossover_altitude_m: crossover,
            peak_alpha_rad: alpha,
            peak_restoring_torque_per_q_m3: per_q,
            points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::atmosphere::{Nrlmsise00, Us76};
    use crate::spacecraft::dart::Dart;
    use crate::spacecraft::drag_device::D3_BOOM_LENGTH_M;

    fn full() -> DartState {
        Dart::new(Default::default())
            .unwrap()
            .state(&[D3_BOOM_LENGTH_M; 4])
            .unwrap()
    }

    #[test]
    fn the_restoring_torque_vanishes_at_zero_and_peaks_at_a_large_angle() {
        let d = full();
        assert!(restoring_torque_per_q_m3(&d, 0.0).abs() < 1e-12);
        let (a, peak) = peak_restoring_torque_per_q_m3(&d);
        assert!(peak > 0.0);
        assert!(
            a.to_degrees() > 20.0 && a.to_degrees() <= 90.0,
            "{}",
            a.to_degrees()
        );
        // small angles: linear in α with a positive slope (a stiffness)
        let k = restoring_torque_per_q_m3(&d, 0.01) / 0.01;
        assert!(k > 0.0);
    }

    #[test]
    fn the_crossover_with_us76_and_nrlmsise_lies_between_550_and_750_km() {
        let d = full();
        let us76 = Us76::new();
        let mut rho = |h: f64| us76.density_at_altitude(h);
        let h_us = crossover_altitude_m(&d, &mut rho, 300e3, 1000e3)
            .unwrap()
            .unwrap();
        assert!(h_us > 550e3 && h_us < 750e3, "{h_us}");
        // below it the aerodynamic torque dominates
        let p = stability_point(&d, 400e3, us76.density_at_altitude(400e3).unwrap());
        assert!(
            p.aero_peak_N_m > 10.0 * p.gravity_gradient_peak_N_m,
            "{p:?}"
        );
        let msis = Nrlmsise00::new();
        let e = Epoch::from_iso("2018-06-01T00:00:00Z").unwrap();
        let crossover = |f107: f64| {
            let sw = SpaceWeatherAt {
                f107,
                f107a: f107,
                ap_daily: 4.0,
                ap_history: None,
            };
            let mut rho = |h: f64| mean_density_kg_m3(&msis, &e, &sw, h);
            crossover_altitude_m(&d, &mut rho, 300e3, 1000e3)
                .unwrap()
                .unwrap()
        };
        let (low, high) = (crossover(70.0), crossover(250.0));
        assert!(low > 450e3 && low < high && high < 850e3, "{low} {high}");
    }

    fn refused(sweep: &StabilitySweep) -> (String, Option<&'static str>) {
        match sweep.run().unwrap_err() {
            crate::DeorbitError::InvalidInput { field, bound, .. } => {
                (field, bound.map(|b| b.limit))
            }
            other => panic!("{other}"),
        }
    }

    #[test]
    fn the_sweep_defaults_and_ranges_are_the_core_s() {
        let d = StabilitySweep::default();
        assert_eq!(d.altitudes_m.first(), Some(&300e3));
        assert_eq!(d.altitudes_m.last(), Some(&1000e3));
        let res = d.run().unwrap();
        let h = res.crossover_altitude_m.unwrap();
        assert!(h > 550e3 && h < 750e3, "{h}");
        let top = limit("d3.stability.altitude_m").hi;
        let mut bad = d.clone();
        bad.altitudes_m[2] = top * 1.01;
        assert_eq!(
            refused(&bad),
            ("altitudes_m[2]".into(), Some("d3.stability.altitude_m"))
        );
        let mut bad = d.clone();
        bad.crossover_band_m = [500e3, 400e3];
        assert_eq!(refused(&bad).0, "crossover_band_m[0]");
        let mut bad = d.clone();
        bad.f107a = f64::NAN;
        assert_eq!(refused(&bad), ("f107a".into(), Some("environment.f107a")));
        let mut bad = d.clone();
        bad.lengths_m[1] = 5.0;
        assert_eq!(refused(&bad).0, "lengths_m[1]");
        let mut bad = d;
        bad.altitudes_m.clear();
        assert_eq!(refused(&bad).0, "altitudes_m");
    }
}

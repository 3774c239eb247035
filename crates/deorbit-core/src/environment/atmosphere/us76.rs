//! U.S. Standard Atmosphere 1976, 0–1000 km, from the model's own equations: hydrostatic
//! molecular-temperature layers below 86 km, the species diffusion/temperature profile above
//! (docs/models.md#us76).
//!
//! Below 86 km the closed-form layer equations are evaluated directly (one `powf`/`exp`). Above,
//! the diffusion equations (see `us76_upper.rs`) are integrated once, on first use, with RK4 at
//! 0.025 km, and tabulated every 0.25 km as ln ρ and ln n with their one-sided derivatives; a
//! call interpolates with a cubic Hermite polynomial (nodes sit on every breakpoint of the model,
//! so no interval straddles a kink). The interpolation reproduces the integrated profile to
//! < 1e-6 relative (unit test).

#[path = "us76_upper.rs"]
mod upper;

use crate::environment::atmosphere::Atmosphere;
use crate::environment::space_weather::SpaceWeatherAt;
use crate::error::{check_range, Result};
use crate::time::Epoch;
use crate::Vector3;
use std::sync::OnceLock;
use upper::{K_BOLTZMANN, M0, R0_KM, R_STAR};

/// Top of the model, m.
pub const US76_TOP_M: f64 = 1_000_000.0;
const NODE_STEP_KM: f64 = 0.25;
const FINE_STEP_KM: f64 = 0.025;
const Z_UPPER_KM: f64 = 86.0;

/// Geopotential layer bases (km'), molecular-temperature lapse rates (K/km').
const H_BASE: [f64; 8] = [0.0, 11.0, 20.0, 32.0, 47.0, 51.0, 71.0, 84.852];
const LAPSE: [f64; 7] = [-6.5, 0.0, 1.0, 2.8, 0.0, -2.8, -2.0];
/// M/M0 from 80 to 86 km every 0.5 km (US76 Table 8).
const M_RATIO: [f64; 13] = [
    1.0, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870, 0.999829, 0.999786, 0.999741,
    0.999694, 0.999641, 0.999579,
];

/// One interval of the upper table: ln ρ and ln n (total number density) at both ends with their
/// derivatives (per km) from inside the interval.
#[derive(Clone, Copy, Debug)]
struct Segment {
    rho: [f64; 4],
    n: [f64; 4],
}

#[derive(Debug)]
struct Tables {
    /// Molecular temperature (K) and pressure (Pa) at the layer bases.
    tm_base: [f64; 8],
    p_base: [f64; 8],
    segments: Vec<Segment>,
}

static TABLES: OnceLock<Tables> = OnceLock::new();

fn tables() -> &'static Tables {
    TABLES.get_or_init(build_tables)
}

fn build_tables() -> Tables {
    let gmr = upper::G0 * M0 / R_STAR * 1e3; // K per km'
    let mut tm_base = [288.15; 8];
    let mut p_base = [101_325.0; 8];
    for b in 0..7 {
        let dh = H_BASE[b + 1] - H_BASE[b];
        tm_base[b + 1] = tm_base[b] + LAPSE[b] * dh;
        p_base[b + 1] = if LAPSE[b] == 0.0 {
            p_base[b] * (-gmr * dh / tm_base[b]).exp()
        } else {
            p_base[b] * (tm_base[b] / tm_base[b + 1]).powf(gmr / LAPSE[b])
        };
    }
    let nodes = upper::solve(NODE_STEP_KM, FINE_STEP_KM);
    let log_pair = |n: &[f64; 6], dn: &[f64; 6]| {
        let rho = upper::mass_density(n);
        let drho = upper::mass_density(dn);
        let nt: f64 = n.iter().sum();
        let dnt: f64 = dn.iter().sum();
        (rho.ln(), drho / rho, nt.ln(), dnt / nt)
    };
    let segments = nodes
        .windows(2)
        .map(|w| {
            let (a, b) = (&w[0], &w[1]);
            // H appears above 150 km: the left end of the interval just below 150 excludes it.
            let mut nb = b.n;
            if b.z_km <= 150.0 + 1e-9 {
                nb[5] = 0.0;
            }
            let (ra, dra, na, dna) = log_pair(&a.n, &a.dn_above);
            let (rb, drb, nbl, dnb) = log_pair(&nb, &b.dn_below);
            Segment {
                rho: [ra, dra, rb, drb],
                n: [na, dna, nbl, dnb],
            }
        })
        .collect();
    Tables {
        tm_base,
        p_base,
        segments,
    }
}

fn hermite(c: &[f64; 4], t: f64, h: f64) -> f64 {
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    h00 * c[0] + h10 * h * c[1] + h01 * c[2] + h11 * h * c[3]
}

/// US76 model (precomputed table on a fine altitude grid with log-cubic interpolation is fine if
/// it reproduces the equations within 0.01 %).
#[derive(Clone, Debug)]
pub struct Us76 {
    tables: &'static Tables,
}

/// Geopotential altitude (km') of geometric altitude z (km).
fn geopotential_km(z_km: f64) -> f64 {
    R0_KM * z_km / (R0_KM + z_km)
}

impl Us76 {
    pub fn new() -> Us76 {
        Us76 { tables: tables() }
    }

    /// Lower atmosphere: (molecular temperature K, pressure Pa) at geometric altitude z < 86 km.
    fn lower(&self, z_km: f64) -> (f64, f64) {
        let t = self.tables;
        let h = geopotential_km(z_km);
        let b = (1..7).rev().find(|&b| h >= H_BASE[b]).unwrap_or(0);
        let tm = t.tm_base[b] + LAPSE[b] * (h - H_BASE[b]);
        let gmr = upper::G0 * M0 / R_STAR * 1e3;
        let p = if LAPSE[b] == 0.0 {
            t.p_base[b] * (-gmr * (h - H_BASE[b]) / t.tm_base[b]).exp()
        } else {
            t.p_base[b] * (t.tm_base[b] / tm).powf(gmr / LAPSE[b])
        };
        (tm, p)
    }

    /// Upper table look-up: (ln ρ, ln n) at z in [86, 1000] km.
    fn upper(&self, z_km: f64) -> (f64, f64) {
        let segs = &self.tables.segments;
        let x = (z_km - Z_UPPER_KM) / NODE_STEP_KM;
        let k = (x.floor().max(0.0) as usize).min(segs.len() - 1);
        let t = x - k as f64;
        (
            hermite(&segs[k].rho, t, NODE_STEP_KM),
            hermite(&segs[k].n, t, NODE_STEP_KM),
        )
    }

    fn check_alt(alt_m: f64) -> Result<f64> {
        check_range("alt_km", alt_m / 1e3, 0.0, US76_TOP_M / 1e3)
    }

    /// Density (kg/m^3) at geometric altitude `alt_m`. Errors outside [0, 1000 km] (names `alt_km`).
    pub fn density_at_altitude(&self, alt_m: f64) -> Result<f64> {
        let z = Self::check_alt(alt_m)?;
        Ok(self.density_unchecked(z))
    }

    fn density_unchecked(&self, z_km: f64) -> f64 {
        if z_km < Z_UPPER_KM {
            let (tm, p) = self.lower(z_km);
            p * M0 / (R_STAR * tm)
        } else {
            self.upper(z_km).0.exp()
        }
    }

    /// Kinetic temperature (K) at geometric altitude `alt_m` in [0, 1000 km] (names `alt_km`).
    pub fn temperature_at_altitude(&self, alt_m: f64) -> Result<f64> {
        let z = Self::check_alt(alt_m)?;
        if z < Z_UPPER_KM {
            let tm = self.lower(z).0;
            let ratio = if z < 80.0 {
                1.0
            } else {
                let x = ((z - 80.0) / 0.5).min(11.999_999);
                let i = x.floor() as usize;
                M_RATIO[i] + (M_RATIO[i + 1] - M_RATIO[i]) * (x - i as f64)
            };
            Ok(tm * ratio)
        } else {
            Ok(upper::temperature(z).0)
        }
    }

    /// Pressure (Pa) at geometric altitude `alt_m` in [0, 1000 km] (names `alt_km`).
    pub fn pressure_at_altitude(&self, alt_m: f64) -> Result<f64> {
        let z = Self::check_alt(alt_m)?;
        if z < Z_UPPER_KM {
            Ok(self.lower(z).1)
        } else {
            Ok(self.upper(z).1.exp() * K_BOLTZMANN * upper::temperature(z).0)
        }
    }

    /// Number densities (1/m^3) of N2, O, O2, Ar, He, H at 86–1000 km, straight from the
    /// integration (slow: integrates the whole profile; for tests and tables).
    pub fn species_profile(step_km: f64) -> Vec<(f64, [f64; 6])> {
        upper::solve(step_km, FINE_STEP_KM)
            .into_iter()
            .map(|n| (n.z_km, n.n))
            .collect()
    }
}

impl Default for Us76 {
    fn default() -> Self {
        Us76::new()
    }
}

impl Atmosphere for Us76 {
    /// Uses the geodetic height `alt_m` as the model's geometric altitude. Below 0 m the sea-level
    /// value is returned (the model has no layer below; a trajectory there has already ended);
    /// above 1000 km, 0; a non-finite height gives 0.
    fn density_kg_m3(&self, _epoch: &Epoch, _r: &Vector3, alt_m: f64, _sw: &SpaceWeatherAt) -> f64 {
        if alt_m.is_nan() || alt_m > US76_TOP_M {
            return 0.0;
        }
        self.density_unchecked(alt_m.max(0.0) / 1e3)
    }
    fn name(&self) -> &'static str {
        "us76"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_sea_level_and_tropopause() {
        let m = Us76::new();
        assert!((m.temperature_at_altitude(0.0).unwrap() - 288.15).abs() < 1e-9);
        assert!((m.pressure_at_altitude(0.0).unwrap() - 101_325.0).abs() < 1e-6);
        assert!((m.density_at_altitude(0.0).unwrap() - 1.225).abs() < 5e-4);
        let h11 = geopotential_km(11.0);
        assert!((m.temperature_at_altitude(11.0e3).unwrap() - (288.15 - 6.5 * h11)).abs() < 1e-9);
        // 11 km' geopotential = 11.019 km geometric: the tropopause at 216.65 K.
        let z_tp = 11.0 * R0_KM / (R0_KM - 11.0) * 1e3;
        assert!((m.temperature_at_altitude(z_tp).unwrap() - 216.65).abs() < 1e-6);
        assert!((m.temperature_at_altitude(20e3).unwrap() - 216.65).abs() < 1e-9);
        // Published table values (US76 Table I): 11 km 22699.9 Pa, 20 km 5529.3 Pa, 50 km 79.779 Pa.
        for (z, p) in [(11e3, 22_699.9), (20e3, 5_529.3), (50e3, 79.779)] {
            let ours = m.pressure_at_altitude(z).unwrap();
            assert!(((ours - p) / p).abs() < 1e-4, "{z}: {ours} vs {p}");
        }
        assert!((m.temperature_at_altitude(86e3).unwrap() - 186.8673).abs() < 1e-3);
    }

    #[test]
    fn hermite_table_reproduces_the_integration() {
        let m = Us76::new();
        // Nodes every 0.125 km: the odd ones are interval midpoints of the 0.25 km table.
        let fine = upper::solve(0.125, FINE_STEP_KM);
        let mut worst = 0.0f64;
        for node in fine.iter().skip(1).step_by(2) {
            let want = upper::mass_density(&node.n);
            let got = m.density_at_altitude(node.z_km * 1e3).unwrap();
            worst = worst.max(((got - want) / want).abs());
        }
        assert!(worst < 1e-6, "worst relative interpolation error {worst}");
    }

    #[test]
    fn continuous_at_86_km_and_monotone() {
        let m = Us76::new();
        let below = m.density_at_altitude(86e3 - 1e-3).unwrap();
        let above = m.density_at_altitude(86e3).unwrap();
        assert!(((below - above) / above).abs() < 2e-4, "{below} vs {above}");
        let mut prev = f64::INFINITY;
        for k in 0..=2000 {
            let r = m.density_at_altitude(k as f64 * 500.0).unwrap();
            assert!(r > 0.0 && r < prev, "not decreasing at {} m", k * 500);
            prev = r;
        }
    }

    #[test]
    fn trait_clamps_and_never_nans() {
        let m = Us76::new();
        let (e, r, sw) = (
            Epoch::from_tai_seconds_j2000(0.0),
            Vector3::zeros(),
            SpaceWeatherAt::default(),
        );
        assert_eq!(m.density_kg_m3(&e, &r, 1_000_001.0, &sw), 0.0);
        assert_eq!(m.density_kg_m3(&e, &r, f64::NAN, &sw), 0.0);
        assert_eq!(
            m.density_kg_m3(&e, &r, -500.0, &sw),
            m.density_at_altitude(0.0).unwrap()
        );
        assert!(m
            .density_at_altitude(-1.0)
            .unwrap_err()
            .to_string()
            .contains("alt_km"));
        assert!(m.density_at_altitude(1.1e6).is_err());
    }
}

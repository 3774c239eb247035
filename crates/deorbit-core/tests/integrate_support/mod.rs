//! Shared test problems with analytic solutions for the integrator validation tests.
#![allow(dead_code)]

use deorbit_core::integrate::OdeSystem;
use nalgebra::{SVector, Vector2, Vector3};

pub type State6 = SVector<f64, 6>;

/// Two-body problem, y = (r, v).
pub struct Kepler {
    pub mu: f64,
}

impl OdeSystem<6> for Kepler {
    fn derivative(&mut self, _t: f64, y: &State6) -> State6 {
        let r = Vector3::new(y[0], y[1], y[2]);
        let a = r * (-self.mu / r.norm().powi(3));
        State6::new(y[3], y[4], y[5], a[0], a[1], a[2])
    }
}

/// An inclined Keplerian orbit starting at periapsis, with its analytic propagation.
pub struct Orbit {
    pub mu: f64,
    pub a: f64,
    pub e: f64,
    /// Perifocal -> inertial rotation (columns P, Q, W).
    pub p: Vector3<f64>,
    pub q: Vector3<f64>,
}

impl Orbit {
    pub fn new(mu: f64, a: f64, e: f64, inc: f64, raan: f64, argp: f64) -> Self {
        let (so, co) = raan.sin_cos();
        let (si, ci) = inc.sin_cos();
        let (sw, cw) = argp.sin_cos();
        let p = Vector3::new(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si);
        let q = Vector3::new(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si);
        Orbit { mu, a, e, p, q }
    }

    pub fn period(&self) -> f64 {
        std::f64::consts::TAU * (self.a.powi(3) / self.mu).sqrt()
    }

    /// State at time t after periapsis passage (Kepler's equation by Newton iteration).
    pub fn state(&self, t: f64) -> State6 {
        let n = (self.mu / self.a.powi(3)).sqrt();
        let m = (n * t).rem_euclid(std::f64::consts::TAU);
        let mut ea = if self.e < 0.8 {
            m
        } else {
            std::f64::consts::PI
        };
        for _ in 0..50 {
            let d = (ea - self.e * ea.sin() - m) / (1.0 - self.e * ea.cos());
            ea -= d;
            if d.abs() < 1e-15 {
                break;
            }
        }
        let (se, ce) = ea.sin_cos();
        let b = self.a * (1.0 - self.e * self.e).sqrt();
        let r_pf = Vector2::new(self.a * (ce - self.e), b * se);
        let edot = n / (1.0 - self.e * ce);
        let v_pf = Vector2::new(-self.a * se * edot, b * ce * edot);
        let r = self.p * r_pf[0] + self.q * r_pf[1];
        let v = self.p * v_pf[0] + self.q * v_pf[1];
        State6::new(r[0], r[1], r[2], v[0], v[1], v[2])
    }

    pub fn energy(&self, y: &State6) -> f64 {
        let r = Vector3::new(y[0], y[1], y[2]).norm();
        let v = Vector3::new(y[3], y[4], y[5]).norm();
        0.5 * v * v - self.mu / r
    }

    pub fn angular_momentum(y: &State6) -> Vector3<f64> {
        Vector3::new(y[0], y[1], y[2]).cross(&Vector3::new(y[3], y[4], y[5]))
    }
}

/// Relative position error |r - r_ref| / |r_ref|.
pub fn rel_pos_err(y: &State6, y_ref: &State6) -> f64 {
    let d = Vector3::new(y[0] - y_ref[0], y[1] - y_ref[1], y[2] - y_ref[2]).norm();
    d / Vector3::new(y_ref[0], y_ref[1], y_ref[2]).norm()
}

/// A LEO-like orbit in SI units (a = 7000 km, e = 0.1, i = 51.6°).
pub fn leo() -> Orbit {
    Orbit::new(3.986004418e14, 7.0e6, 0.1, 51.6f64.to_radians(), 0.3, 1.1)
}

/// Harmonic oscillator x'' = -x, y = (x, x').
pub struct Oscillator;

impl OdeSystem<2> for Oscillator {
    fn derivative(&mut self, _t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -y[0])
    }
}

/// Least-squares slope of log(y) against log(x).
pub fn log_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// "[1.23e-4, ...]" for test printouts.
pub fn sci(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.2e}")).collect();
    format!("[{}]", items.join(", "))
}

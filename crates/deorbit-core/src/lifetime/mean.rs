//! Mean elements for the orbit-averaged propagator, defined numerically: the average of the
//! osculating elements over one revolution of the numerical propagator (J2 + drag), in a fixed
//! frame whose z axis is the Earth's rotation axis at the prediction epoch
//! (docs/models.md#orbit-averaged-propagator).
//!
//! The element set is non-singular in e: `[a, e_x = e cos ω, e_y = e sin ω, i, Ω]`.

use crate::constants::{MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::error::{DeorbitError, Result};
use crate::{Matrix3, Vector3};
use std::f64::consts::TAU;

/// Mean (or osculating) elements `[a_m, e_x, e_y, i_rad, raan_rad]` in the frame F.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanElements {
    pub a_m: f64,
    pub ex: f64,
    pub ey: f64,
    pub i_rad: f64,
    pub raan_rad: f64,
}

impl MeanElements {
    pub fn e(&self) -> f64 {
        self.ex.hypot(self.ey)
    }
    pub fn perigee_radius_m(&self) -> f64 {
        self.a_m * (1.0 - self.e())
    }
    pub fn apogee_radius_m(&self) -> f64 {
        self.a_m * (1.0 + self.e())
    }
    /// Node line n̂, the in-plane normal to it q̂ = ĥ × n̂, and the orbit normal ĥ (frame F).
    pub fn plane(&self) -> (Vector3, Vector3, Vector3) {
        let (si, ci) = self.i_rad.sin_cos();
        let (so, co) = self.raan_rad.sin_cos();
        let n = Vector3::new(co, so, 0.0);
        let q = Vector3::new(-ci * so, ci * co, si);
        let h = Vector3::new(si * so, -si * co, ci);
        (n, q, h)
    }

    /// Position and velocity (frame F) on the ellipse at eccentric anomaly `ecc_anom`.
    pub fn state_at(&self, ecc_anom: f64) -> (Vector3, Vector3) {
        let e = self.e().min(0.99);
        let (n_hat, q_hat, _) = self.plane();
        let (sw, cw) = if e > 0.0 {
            (self.ey / self.e(), self.ex / self.e())
        } else {
            (0.0, 1.0)
        };
        let p_hat = n_hat * cw + q_hat * sw;
        let qq_hat = q_hat * cw - n_hat * sw;
        let (se, ce) = ecc_anom.sin_cos();
        let b = (1.0 - e * e).sqrt();
        let a = self.a_m;
        let mean_motion = (MU_EARTH_M3_S2 / (a * a * a)).sqrt();
        let r = p_hat * (a * (ce - e)) + qq_hat * (a * b * se);
        let k = mean_motion * a / (1.0 - e * ce);
        let v = (p_hat * (-se) + qq_hat * (b * ce)) * k;
        (r, v)
    }

    /// Osculating elements of a state (frame F), and its argument of latitude (rad).
    pub fn from_state(r: &Vector3, v: &Vector3) -> Result<(MeanElements, f64)> {
        let mu = MU_EARTH_M3_S2;
        let rn = r.norm();
        let energy = 0.5 * v.norm_squared() - mu / rn;
        let h = r.cross(v);
        if !(energy < 0.0 && h.norm() > 0.0 && rn > 0.0) {
            return Err(DeorbitError::Integration(
                "the orbit is not bound (energy >= 0)".into(),
            ));
        }
        let h_hat = h / h.norm();
        let a = -mu / (2.0 * energy);
        let e_vec = (r * (v.norm_squared() - mu / rn) - v * r.dot(v)) / mu;
        let node = Vector3::z().cross(&h_hat);
        let n_hat = if node.norm() > 1e-12 {
            node / node.norm()
        } else {
            Vector3::x()
        };
        let q_hat = h_hat.cross(&n_hat);
        let el = MeanElements {
            a_m: a,
            ex: e_vec.dot(&n_hat),
            ey: e_vec.dot(&q_hat),
            i_rad: h_hat.z.clamp(-1.0, 1.0).acos(),
            raan_rad: n_hat.y.atan2(n_hat.x),
        };
        let u = r.dot(&q_hat).atan2(r.dot(&n_hat));
        Ok((el, u))
    }

    /// The ring radius (frame-independent) at argument of latitude `u`.
    pub fn radius_at_latitude_argument(&self, u: f64) -> f64 {
        let e = self.e();
        let p = self.a_m * (1.0 - e * e);
        p / (1.0 + self.ex * u.cos() + self.ey * u.sin())
    }
}

/// The fixed frame F: z along the Earth's rotation axis at the epoch (GCRF components),
/// x along GCRF x projected on the equator. Returns GCRF <- F.
pub fn dcm_gcrf_f(pole_gcrf: &Vector3) -> Matrix3 {
    let z = pole_gcrf.normalize();
    let x0 = Vector3::x() - z * z.x;
    let x = x0.normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

/// The J2 short-period radial offset of the real orbit from the mean ring, fitted over the first
/// revolution: `δr(u) = (c0 + c2 cos 2u + s2 sin 2u) · a_fit / a` (the first-order J2 terms scale
/// as R²/a).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RadialOffset {
    pub c0_m: f64,
    pub c2_m: f64,
    pub s2_m: f64,
    pub a_fit_m: f64,
}

impl RadialOffset {
    pub fn at(&self, u: f64, a_m: f64) -> f64 {
        let (s, c) = (2.0 * u).sin_cos();
        self.at_cos_sin_2u(c, s, a_m)
    }

    /// [`RadialOffset::at`] from cos 2u and sin 2u.
    #[inline]
    pub fn at_cos_sin_2u(&self, c: f64, s: f64, a_m: f64) -> f64 {
        if self.a_fit_m <= 0.0 {
            return 0.0;
        }
        (self.c0_m + self.c2_m * c + self.s2_m * s) * self.a_fit_m / a_m
    }
}

/// Mean elements from samples of one revolution (equally spaced in time, the end point left
/// out): the averages, the mean sample time, and the radial offset of the samples from the ring.
pub fn average_revolution(
    t_s: &[f64],
    states_f: &[(Vector3, Vector3)],
) -> Result<(MeanElements, f64, RadialOffset)> {
    let n = states_f.len();
    if n < 4 || t_s.len() != n {
        return Err(DeorbitError::Integration(
            "too few samples to average a revolution".into(),
        ));
    }
    let mut sum = [0.0; 5];
    let mut us = Vec::with_capacity(n);
    let mut raan0 = None;
    let mut oscs = Vec::with_capacity(n);
    for (r, v) in states_f {
        let (el, u) = MeanElements::from_state(r, v)?;
        let r0 = *raan0.get_or_insert(el.raan_rad);
        // unwrap Ω about the first sample
        let d_raan =
            (el.raan_rad - r0 + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
        sum[0] += el.a_m;
        sum[1] += el.ex;
        sum[2] += el.ey;
        sum[3] += el.i_rad;
        sum[4] += d_raan;
        us.push(u);
        oscs.push(r.norm());
    }
    let k = n as f64;
    let mean = MeanElements {
        a_m: sum[0] / k,
        ex: sum[1] / k,
        ey: sum[2] / k,
        i_rad: sum[3] / k,
        raan_rad: raan0.unwrap_or(0.0) + sum[4] / k,
    };
    let t_mean = t_s.iter().sum::<f64>() / k;
    let (mut c0, mut c2, mut s2) = (0.0, 0.0, 0.0);
    for (u, r) in us.iter().zip(&oscs) {
        let d = r - mean.radius_at_latitude_argument(*u);
        c0 += d;
        c2 += d * (2.0 * u).cos();
        s2 += d * (2.0 * u).sin();
    }
    let offset = RadialOffset {
        c0_m: c0 / k,
        c2_m: 2.0 * c2 / k,
        s2_m: 2.0 * s2 / k,
        a_fit_m: mean.a_m,
    };
    Ok((mean, t_mean, offset))
}

/// Altitudes (km above the equatorial radius) of mean elements: mean, perigee, apogee.
pub fn altitudes_km(el: &MeanElements) -> (f64, f64, f64) {
    (
        (el.a_m - R_EARTH_EQ_M) / 1000.0,
        (el.perigee_radius_m() - R_EARTH_EQ_M) / 1000.0,
        (el.apogee_radius_m() - R_EARTH_EQ_M) / 1000.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_and_elements_round_trip() {
        let el = MeanElements {
            a_m: 6.9e6,
            ex: 0.01,
            ey: -0.02,
            i_rad: 1.2,
            raan_rad: 2.5,
        };
        for k in 0..8 {
            let (r, v) = el.state_at(k as f64 * 0.8);
            let (back, u) = MeanElements::from_state(&r, &v).unwrap();
            assert!((back.a_m - el.a_m).abs() < 1e-6);
            assert!((back.ex - el.ex).abs() < 1e-12 && (back.ey - el.ey).abs() < 1e-12);
            assert!((back.i_rad - el.i_rad).abs() < 1e-12);
            assert!((back.raan_rad - el.raan_rad).abs() < 1e-12);
            assert!((el.radius_at_latitude_argument(u) - r.norm()).abs() < 1e-6);
        }
    }
}

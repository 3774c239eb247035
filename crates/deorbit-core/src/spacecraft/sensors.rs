//! Sensor models with constant bias and discrete white noise (σ per sample, not a spectral
//! density), each drawing from its own seeded [`Rng`] stream. Defaults are ideal (zero bias,
//! zero noise), in which case no random numbers are drawn and the sample equals the truth.
//!
//! * Magnetometer: b̃_B = A(q) b_GCRF + bias + N(0, σ²) per axis (T).
//! * Rate gyro: ω̃ = ω + bias + N(0, σ²) per axis (rad/s, body).
//! * GPS: r̃ = r + N(0, σ_r²), ṽ = v + N(0, σ_v²), per-axis σ in GCRF (m, m/s).

use super::rng::Rng;
use crate::error::{invalid, Result};
use crate::{Matrix3, Vector3};

/// Suggested stream ids for [`Rng::derive`] (campaign/run seed, stream id).
pub const STREAM_MAGNETOMETER: u64 = 1;
pub const STREAM_GYRO: u64 = 2;
pub const STREAM_GPS: u64 = 3;

fn check_sigma(field: &str, sigma: &Vector3) -> Result<()> {
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        let s = sigma[i];
        if !(s.is_finite() && s >= 0.0) {
            return Err(invalid(
                format!("{field}[{axis}]"),
                format!("must be finite and >= 0, got {s}"),
            ));
        }
    }
    Ok(())
}

fn check_finite(field: &str, v: &Vector3) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(field, "must be finite"))
    }
}

fn noise(rng: &mut Rng, sigma: &Vector3) -> Vector3 {
    Vector3::from_fn(|i, _| rng.normal(0.0, sigma[i]))
}

/// Three-axis magnetometer.
#[derive(Clone, Debug, PartialEq)]
pub struct Magnetometer {
    pub bias_T: Vector3,
    sigma_T: Vector3,
    rng: Rng,
}

impl Default for Magnetometer {
    fn default() -> Self {
        Self {
            bias_T: Vector3::zeros(),
            sigma_T: Vector3::zeros(),
            rng: Rng::new(0),
        }
    }
}

impl Magnetometer {
    /// Bias (T), per-axis noise σ (T, >= 0) and the noise stream.
    pub fn new(bias_T: Vector3, sigma_T: Vector3, rng: Rng) -> Result<Self> {
        check_finite("magnetometer.bias_T", &bias_T)?;
        check_sigma("magnetometer.sigma_T", &sigma_T)?;
        Ok(Self {
            bias_T,
            sigma_T,
            rng,
        })
    }

    /// Same σ on every axis.
    pub fn isotropic(bias_T: Vector3, sigma_T: f64, rng: Rng) -> Result<Self> {
        Self::new(bias_T, Vector3::repeat(sigma_T), rng)
    }

    pub fn sigma_T(&self) -> &Vector3 {
        &self.sigma_T
    }

    /// Measurement from the true body-frame field (T).
    pub fn measure_body(&mut self, b_body_T: &Vector3) -> Vector3 {
        b_body_T + self.bias_T + noise(&mut self.rng, &self.sigma_T)
    }

    /// Measurement from the inertial field and the attitude matrix A(q) (GCRF → body).
    pub fn sample(&mut self, dcm_body_gcrf: &Matrix3, b_gcrf_T: &Vector3) -> Vector3 {
        self.measure_body(&(dcm_body_gcrf * b_gcrf_T))
    }
}

/// Three-axis rate gyro.
#[derive(Clone, Debug, PartialEq)]
pub struct RateGyro {
    pub bias_rad_s: Vector3,
    sigma_rad_s: Vector3,
    rng: Rng,
}

impl Default for RateGyro {
    fn default() -> Self {
        Self {
            bias_rad_s: Vector3::zeros(),
            sigma_rad_s: Vector3::zeros(),
            rng: Rng::new(0),
        }
    }
}

impl RateGyro {
    /// Bias (rad/s), per-axis noise σ (rad/s, >= 0) and the noise stream.
    pub fn new(bias_rad_s: Vector3, sigma_rad_s: Vector3, rng: Rng) -> Result<Self> {
        check_finite("gyro.bias_rad_s", &bias_rad_s)?;
        check_sigma("gyro.sigma_rad_s", &sigma_rad_s)?;
        Ok(Self {
            bias_rad_s,
            sigma_rad_s,
            rng,
        })
    }

    pub fn isotropic(bias_rad_s: Vector3, sigma_rad_s: f64, rng: Rng) -> Result<Self> {
        Self::new(bias_rad_s, Vector3::repeat(sigma_rad_s), rng)
    }

    pub fn sigma_rad_s(&self) -> &Vector3 {
        &self.sigma_rad_s
    }

    /// Measured body rate (rad/s) from the true body rate.
    pub fn sample(&mut self, omega_body_rad_s: &Vector3) -> Vector3 {
        omega_body_rad_s + self.bias_rad_s + noise(&mut self.rng, &self.sigma_rad_s)
    }
}

/// GPS receiver giving GCRF position and velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct Gps {
    sigma_r_m: Vector3,
    sigma_v_m_s: Vector3,
    rng: Rng,
}

impl Default for Gps {
    fn default() -> Self {
        Self {
            sigma_r_m: Vector3::zeros(),
            sigma_v_m_s: Vector3::zeros(),
            rng: Rng::new(0),
        }
    }
}

impl Gps {
    /// Per-axis σ of position (m) and velocity (m/s), both >= 0.
    pub fn new(sigma_r_m: Vector3, sigma_v_m_s: Vector3, rng: Rng) -> Result<Self> {
        check_sigma("gps.sigma_r_m", &sigma_r_m)?;
        check_sigma("gps.sigma_v_m_s", &sigma_v_m_s)?;
        Ok(Self {
            sigma_r_m,
            sigma_v_m_s,
            rng,
        })
    }

    pub fn sigma_r_m(&self) -> &Vector3 {
        &self.sigma_r_m
    }

    pub fn sigma_v_m_s(&self) -> &Vector3 {
        &self.sigma_v_m_s
    }

    /// Measured (position m, velocity m/s) in GCRF.
    pub fn sample(&mut self, r_gcrf_m: &Vector3, v_gcrf_m_s: &Vector3) -> (Vector3, Vector3) {
        let r = r_gcrf_m + noise(&mut self.rng, &self.sigma_r_m);
        let v = v_gcrf_m_s + noise(&mut self.rng, &self.sigma_v_m_s);
        (r, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_defaults_return_truth() {
        let a = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let b = Vector3::new(1e-5, -2e-5, 3e-5);
        assert_eq!(Magnetometer::default().sample(&a, &b), a * b);
        let w = Vector3::new(0.1, -0.2, 0.3);
        assert_eq!(RateGyro::default().sample(&w), w);
        let r = Vector3::new(7e6, 0.0, 1.0);
        assert_eq!(Gps::default().sample(&r, &w), (r, w));
    }

    #[test]
    fn bias_and_noise_statistics() {
        let bias = Vector3::new(1e-7, -2e-7, 0.0);
        let sigma = Vector3::new(1e-7, 2e-7, 0.0);
        let mut m = Magnetometer::new(bias, sigma, Rng::derive(9, STREAM_MAGNETOMETER)).unwrap();
        let b = Vector3::new(2e-5, 0.0, -1e-5);
        let n = 50_000;
        let mut sum = Vector3::zeros();
        let mut sum2 = Vector3::zeros();
        for _ in 0..n {
            let e = m.measure_body(&b) - b;
            sum += e;
            sum2 += e.component_mul(&e);
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean.component_mul(&mean);
        for i in 0..3 {
            assert!((mean[i] - bias[i]).abs() < 4.0 * sigma[i] / (n as f64).sqrt() + 1e-20);
            assert!((var[i].sqrt() - sigma[i]).abs() < 0.02 * sigma[i] + 1e-20);
        }
        assert_eq!(var[2], 0.0);
    }

    #[test]
    fn seeded_and_reproducible() {
        let mk = |seed| {
            Gps::new(
                Vector3::repeat(5.0),
                Vector3::repeat(0.05),
                Rng::derive(seed, STREAM_GPS),
            )
            .unwrap()
        };
        let (r, v) = (Vector3::new(7e6, 0.0, 0.0), Vector3::new(0.0, 7.5e3, 0.0));
        let (mut a, mut b, mut c) = (mk(1), mk(1), mk(2));
        let sa = a.sample(&r, &v);
        assert_eq!(sa, b.sample(&r, &v));
        assert_ne!(sa, c.sample(&r, &v));
        assert_ne!(sa.0, r);
        let mut g1 =
            RateGyro::isotropic(Vector3::zeros(), 1e-4, Rng::derive(1, STREAM_GYRO)).unwrap();
        let mut g2 = g1.clone();
        let w = Vector3::zeros();
        assert_eq!(g1.sample(&w), g2.sample(&w));
    }

    #[test]
    fn validation() {
        let r = Rng::new(0);
        assert!(Magnetometer::isotropic(Vector3::zeros(), -1e-9, r.clone()).is_err());
        assert!(Magnetometer::new(
            Vector3::new(f64::NAN, 0.0, 0.0),
            Vector3::zeros(),
            r.clone()
        )
        .is_err());
        let e = RateGyro::new(
            Vector3::zeros(),
            Vector3::new(0.0, f64::INFINITY, 0.0),
            r.clone(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("gyro.sigma_rad_s[y]"));
        assert!(Gps::new(Vector3::zeros(), Vector3::new(0.0, 0.0, -0.1), r.clone()).is_err());
        assert!(Gps::new(Vector3::repeat(10.0), Vector3::repeat(0.1), r).is_ok());
    }
}

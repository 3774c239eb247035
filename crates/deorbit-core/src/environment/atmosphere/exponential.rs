//! Piecewise exponential atmosphere (Vallado, Fundamentals of Astrodynamics, Table 8-4; see
//! docs/models.md#exponential-atmosphere).
//!
//! `ρ(h) = ρ0_k exp(−(h − h0_k)/H_k)` in the band `h0_k <= h < h0_{k+1}`; the last band
//! (1000 km) is open-ended as in Vallado's table. The bands are the table's, not a fit: the
//! density is slightly discontinuous at band edges (by up to a few per cent).

use crate::environment::atmosphere::Atmosphere;
use crate::environment::space_weather::SpaceWeatherAt;
use crate::error::{invalid, Result};
use crate::time::Epoch;
use crate::Vector3;

/// Vallado Table 8-4: (base altitude km, nominal density kg/m^3, scale height km).
pub const VALLADO_TABLE_8_4: [(f64, f64, f64); 28] = [
    (0.0, 1.225, 7.249),
    (25.0, 3.899e-2, 6.349),
    (30.0, 1.774e-2, 6.682),
    (40.0, 3.972e-3, 7.554),
    (50.0, 1.057e-3, 8.382),
    (60.0, 3.206e-4, 7.714),
    (70.0, 8.770e-5, 6.549),
    (80.0, 1.905e-5, 5.799),
    (90.0, 3.396e-6, 5.382),
    (100.0, 5.297e-7, 5.877),
    (110.0, 9.661e-8, 7.263),
    (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636),
    (140.0, 3.845e-9, 16.149),
    (150.0, 2.070e-9, 22.523),
    (180.0, 5.464e-10, 29.740),
    (200.0, 2.789e-10, 37.105),
    (250.0, 7.248e-11, 45.546),
    (300.0, 2.418e-11, 53.628),
    (350.0, 9.518e-12, 53.298),
    (400.0, 3.725e-12, 58.515),
    (450.0, 1.585e-12, 60.828),
    (500.0, 6.967e-13, 63.822),
    (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667),
    (800.0, 1.170e-14, 124.64),
    (900.0, 5.245e-15, 181.05),
    (1000.0, 3.019e-15, 268.00),
];

#[derive(Clone, Debug, Default)]
pub struct ExponentialAtmosphere {}

fn band_density(h_km: f64) -> f64 {
    let k = VALLADO_TABLE_8_4
        .iter()
        .rposition(|b| h_km >= b.0)
        .unwrap_or(0);
    let (h0, rho0, scale) = VALLADO_TABLE_8_4[k];
    rho0 * (-(h_km - h0) / scale).exp()
}

impl ExponentialAtmosphere {
    pub fn new() -> ExponentialAtmosphere {
        ExponentialAtmosphere {}
    }
    /// Density at geodetic altitude; errors below 0 m (names `alt_km`).
    pub fn density_at_altitude(&self, alt_m: f64) -> Result<f64> {
        if !alt_m.is_finite() || alt_m < 0.0 {
            return Err(invalid(
                "alt_km",
                format!("must be a finite altitude >= 0 km, got {} km", alt_m / 1e3),
            ));
        }
        Ok(band_density(alt_m / 1e3))
    }
}

impl Atmosphere for ExponentialAtmosphere {
    /// Below 0 m the sea-level value; a non-finite height gives 0.
    fn density_kg_m3(&self, _epoch: &Epoch, _r: &Vector3, alt_m: f64, _sw: &SpaceWeatherAt) -> f64 {
        if !alt_m.is_finite() {
            return 0.0;
        }
        band_density(alt_m.max(0.0) / 1e3)
    }
    fn name(&self) -> &'static str {
        "exponential"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_bases_return_the_table_values() {
        let m = ExponentialAtmosphere::new();
        for &(h0, rho0, _) in &VALLADO_TABLE_8_4 {
            assert_eq!(m.density_at_altitude(h0 * 1e3).unwrap(), rho0, "at {h0} km");
        }
    }

    #[test]
    fn within_a_band_it_decays_with_the_scale_height() {
        let m = ExponentialAtmosphere::new();
        let r = m.density_at_altitude(1268e3).unwrap();
        assert!((r - 3.019e-15 / std::f64::consts::E).abs() < 1e-27);
        // 425 km is inside the 400 km band
        let want = 3.725e-12 * (-25.0f64 / 58.515).exp();
        assert!((m.density_at_altitude(425e3).unwrap() - want).abs() < 1e-26);
        // Open-ended last band.
        let want = 3.019e-15 * (-200.0f64 / 268.0).exp();
        assert!((m.density_at_altitude(1200e3).unwrap() - want).abs() < 1e-28);
    }

    #[test]
    fn bands_nearly_join_up_and_decrease() {
        // Each band, extrapolated to the next base, lands within 5 % of the next table value
        // (the table's own consistency; a typo in a row would break this).
        for w in VALLADO_TABLE_8_4.windows(2) {
            let (h0, rho0, scale) = w[0];
            let (h1, rho1, _) = w[1];
            let end = rho0 * (-(h1 - h0) / scale).exp();
            assert!(
                ((end - rho1) / rho1).abs() < 0.05,
                "band {h0}: {end:e} vs {rho1:e}"
            );
            assert!(rho1 < rho0);
        }
    }

    #[test]
    fn bad_input() {
        let m = ExponentialAtmosphere::new();
        assert!(m
            .density_at_altitude(-1.0)
            .unwrap_err()
            .to_string()
            .contains("alt_km"));
        assert!(m.density_at_altitude(f64::NAN).is_err());
        let (e, r, sw) = (
            Epoch::from_tai_seconds_j2000(0.0),
            Vector3::zeros(),
            SpaceWeatherAt::default(),
        );
        assert_eq!(m.density_kg_m3(&e, &r, -100.0, &sw), 1.225);
        assert_eq!(m.density_kg_m3(&e, &r, f64::NAN, &sw), 0.0);
    }
}

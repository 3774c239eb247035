//! Physical constants (SI). Gravity field values are EGM96 / WGS-84 (unnormalised zonals).

/// Earth gravitational parameter, m^3/s^2 (EGM96 / WGS-84).
pub const MU_EARTH_M3_S2: f64 = 3.986_004_418e14;
/// Earth equatorial radius, m (WGS-84, also the EGM96 reference radius).
pub const R_EARTH_EQ_M: f64 = 6_378_137.0;
/// WGS-84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// Unnormalised zonal harmonics (EGM96): J2, J3, J4.
pub const J2: f64 = 1.082_626_683_553_15e-3;
pub const J3: f64 = -2.532_656_485_332_24e-6;
pub const J4: f64 = -1.619_621_591_367e-6;
/// Nominal Earth rotation rate, rad/s (used for the co-rotating atmosphere).
pub const OMEGA_EARTH_RAD_S: f64 = 7.292_115_146_706_979e-5;
/// Standard gravity, m/s^2 (for Isp).
pub const G0_M_S2: f64 = 9.806_65;
/// Seconds per day.
pub const DAY_S: f64 = 86_400.0;
/// Seconds per hour.
pub const HOUR_S: f64 = 3_600.0;
/// Mean Earth radius used for great-circle distances, m.
pub const R_EARTH_MEAN_M: f64 = 6_371_008.8;

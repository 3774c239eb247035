//! Property tests: frame round trips, orthonormality, geodetic and element round trips.

use deorbit_core::constants::MU_EARTH_M3_S2;
use deorbit_core::frames::{
    dcm_itrf_gcrf, dcm_lvlh_p1_gcrf, dcm_lvlh_p2_gcrf, dcm_ned_itrf, dcm_rsw_gcrf,
    geodetic_from_itrf, itrf_from_geodetic, EarthOrientation, KeplerElements, TerrestrialFrame,
};
use deorbit_core::time::Epoch;
use deorbit_core::{Matrix3, Vector3};
use proptest::prelude::*;
use std::f64::consts::TAU;

fn rotation_error(m: &Matrix3) -> f64 {
    (m * m.transpose() - Matrix3::identity())
        .abs()
        .max()
        .max((m.determinant() - 1.0).abs())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn itrf_gcrf_round_trip(days in -9_000.0f64..12_000.0, x in -5e7f64..5e7, y in -5e7f64..5e7, z in -5e7f64..5e7) {
        let epoch = Epoch::from_iso("2000-01-01T12:00:00Z").unwrap().plus_seconds(days * 86_400.0);
        let m = dcm_itrf_gcrf(&epoch, Some(EarthOrientation::shipped()));
        prop_assert!(rotation_error(&m) < 1e-14);
        let r = Vector3::new(x, y, z);
        let back = m.transpose() * (m * r);
        prop_assert!((back - r).norm() < 1e-8 * (1.0 + r.norm()));
        let mut frame = TerrestrialFrame::new(true);
        let c = frame.dcm_itrf_gcrf(&epoch);
        prop_assert!(rotation_error(&c) < 1e-12);
        prop_assert!(deorbit_core::frames::rotation_angle_between(&c, &m) < 1e-9);
    }

    #[test]
    fn geodetic_round_trip(lat_deg in -90.0f64..=90.0, lon_deg in -180.0f64..180.0, alt_m in -1e4f64..1e8) {
        let (lat, lon) = (lat_deg.to_radians(), lon_deg.to_radians());
        let r = itrf_from_geodetic(lat, lon, alt_m).unwrap();
        let g = geodetic_from_itrf(&r);
        prop_assert!((g.alt_m - alt_m).abs() < 1e-6, "alt {} vs {}", g.alt_m, alt_m);
        let back = itrf_from_geodetic(g.lat_rad, g.lon_rad, g.alt_m).unwrap();
        prop_assert!((back - r).norm() < 1e-6, "{}", (back - r).norm());
        prop_assert!(rotation_error(&dcm_ned_itrf(lat, lon)) < 1e-14);
    }

    #[test]
    fn local_frames_are_rotations(rx in -1e7f64..1e7, ry in -1e7f64..1e7, rz in -1e7f64..1e7,
                                  vx in -8e3f64..8e3, vy in -8e3f64..8e3, vz in -8e3f64..8e3) {
        let r = Vector3::new(rx, ry, rz);
        let v = Vector3::new(vx, vy, vz);
        prop_assume!(r.norm() > 1e5 && r.cross(&v).norm() > 1e-3 * r.norm() * v.norm());
        let p1 = dcm_lvlh_p1_gcrf(&r, &v).unwrap();
        let p2 = dcm_lvlh_p2_gcrf(&r, &v).unwrap();
        let rsw = dcm_rsw_gcrf(&r, &v).unwrap();
        for m in [p1, p2, rsw] {
            prop_assert!(rotation_error(&m) < 1e-13);
        }
        // P1 z is nadir, P2 x is zenith, both see zero out-of-plane velocity.
        prop_assert!(((p1 * r).z + r.norm()).abs() < 1e-6);
        prop_assert!(((p2 * r).x - r.norm()).abs() < 1e-6);
        prop_assert!((p1 * v).y.abs() < 1e-9 && (p2 * v).z.abs() < 1e-9);
        prop_assert!((p1 * r.cross(&v)).y < 0.0);
    }

    #[test]
    fn elements_round_trip(a_m in 6.6e6f64..5e7, e in 0.0f64..0.95, i in 0.0f64..3.1,
                           raan in 0.0f64..TAU, argp in 0.0f64..TAU, ta in 0.0f64..TAU) {
        prop_assume!(e > 1e-6 && i > 1e-6 && i < std::f64::consts::PI - 1e-6);
        let el = KeplerElements { a_m, e, i_rad: i, raan_rad: raan, argp_rad: argp, ta_rad: ta };
        let (r, v) = el.to_state(MU_EARTH_M3_S2).unwrap();
        let back = KeplerElements::from_state(&r, &v, MU_EARTH_M3_S2).unwrap();
        let (r2, v2) = back.to_state(MU_EARTH_M3_S2).unwrap();
        prop_assert!((r2 - r).norm() < 1e-6 * r.norm(), "{}", (r2 - r).norm());
        prop_assert!((v2 - v).norm() < 1e-6 * v.norm());
        prop_assert!((back.a_m - a_m).abs() < 1e-6 * a_m && (back.e - e).abs() < 1e-8);
        // Specific energy and angular momentum are what the elements say.
        let energy = v.norm_squared() / 2.0 - MU_EARTH_M3_S2 / r.norm();
        prop_assert!((energy + MU_EARTH_M3_S2 / (2.0 * a_m)).abs() < 1e-9 * energy.abs());
        let h = (MU_EARTH_M3_S2 * a_m * (1.0 - e * e)).sqrt();
        prop_assert!((r.cross(&v).norm() - h).abs() < 1e-9 * h);
        let m = el.mean_anomaly_rad();
        prop_assert!((el.with_mean_anomaly(m).ta_rad - el.ta_rad).abs() < 1e-9);
    }
}

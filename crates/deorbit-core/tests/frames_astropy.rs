//! GCRF -> ITRF against astropy (pyerfa), both using the shipped finals2000A file.
//! Reference values: tests/validation/frames_astropy_reference.json, made by
//! tests/validation/generate_frames.py (see tests/validation/PROVENANCE_frames.md).

use deorbit_core::frames::{
    dcm_itrf_gcrf, rotation_angle_between, EarthOrientation, TerrestrialFrame,
};
use deorbit_core::time::Epoch;
use deorbit_core::{Matrix3, Vector3};
use serde_json::Value;

const ARCSEC: f64 = std::f64::consts::PI / 648_000.0;

fn reference() -> Value {
    let text = include_str!("../../../tests/validation/frames_astropy_reference.json");
    serde_json::from_str(text).unwrap()
}

fn matrix(v: &Value) -> Matrix3 {
    let r = |i: usize, j: usize| v[i][j].as_f64().unwrap();
    Matrix3::new(
        r(0, 0),
        r(0, 1),
        r(0, 2),
        r(1, 0),
        r(1, 1),
        r(1, 2),
        r(2, 0),
        r(2, 1),
        r(2, 2),
    )
}

fn vector(v: &Value) -> Vector3 {
    Vector3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

#[test]
fn eop_interpolation_matches_astropy() {
    let eop = EarthOrientation::shipped();
    let reference = reference();
    for case in reference["cases"].as_array().unwrap() {
        let epoch = Epoch::from_iso(case["utc"].as_str().unwrap()).unwrap();
        let v = eop.at_mjd_utc(epoch.mjd_utc());
        let dut1 = case["ut1_minus_utc_s"].as_f64().unwrap();
        assert!(
            (v.ut1_minus_utc_s - dut1).abs() < 2e-6,
            "{}: {} vs {dut1}",
            case["utc"],
            v.ut1_minus_utc_s
        );
        let xp = case["xp_arcsec"].as_f64().unwrap() * ARCSEC;
        let yp = case["yp_arcsec"].as_f64().unwrap() * ARCSEC;
        assert!(
            (v.xp_rad - xp).abs() < 1e-11 && (v.yp_rad - yp).abs() < 1e-11,
            "{}",
            case["utc"]
        );
    }
}

#[test]
fn full_and_cached_rotation_match_astropy() {
    let eop = EarthOrientation::shipped();
    let reference = reference();
    let mut worst_angle: f64 = 0.0;
    let mut worst_pos_m: f64 = 0.0;
    for case in reference["cases"].as_array().unwrap() {
        let utc = case["utc"].as_str().unwrap();
        let epoch = Epoch::from_iso(utc).unwrap();
        let theirs = matrix(&case["dcm_itrf_gcrf"]);
        let full = dcm_itrf_gcrf(&epoch, Some(eop));
        let cached = TerrestrialFrame::new(true).dcm_itrf_gcrf(&epoch);
        for ours in [full, cached] {
            let angle = rotation_angle_between(&ours, &theirs);
            worst_angle = worst_angle.max(angle);
            for p in case["positions"].as_array().unwrap() {
                let r_itrf = ours * vector(&p["r_gcrf_m"]);
                worst_pos_m = worst_pos_m.max((r_itrf - vector(&p["r_itrf_m"])).norm());
            }
        }
    }
    eprintln!("vs astropy: worst rotation {worst_angle:e} rad, worst position {worst_pos_m:e} m");
    // 1e-9 rad ≈ 6 mm at 7000 km, 4 cm at GEO; measured ≈ 1e-10 rad (UT1 interpolation detail).
    assert!(worst_angle < 1e-9, "{worst_angle:e} rad");
    assert!(worst_pos_m < 0.05, "{worst_pos_m} m");
}

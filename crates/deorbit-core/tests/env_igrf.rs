//! IGRF validation against ppigrf 2.1.0 and pyIGRF14 1.0.4 (values committed in
//! tests/validation/igrf_reference.json by tests/validation/generate_igrf.py).

use deorbit_core::environment::magnetic::{Igrf, IgrfGeneration, MagneticField};
use deorbit_core::time::{Epoch, TimeScale};
use deorbit_core::Vector3;
use serde_json::Value;

const TOL_NT: f64 = 0.5;

fn reference() -> Value {
    let text = include_str!("../../../tests/validation/igrf_reference.json");
    serde_json::from_str(text).expect("valid reference JSON")
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

fn max_abs_diff(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn igrf_matches_ppigrf_and_pyigrf14() {
    let data = reference();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 90);
    let mut worst = std::collections::BTreeMap::new();
    for c in cases {
        let gen = match c["generation"].as_str().unwrap() {
            "igrf12" => IgrfGeneration::Igrf12,
            "igrf13" => IgrfGeneration::Igrf13,
            _ => IgrfGeneration::Igrf14,
        };
        let model = Igrf::new(gen);
        let t = Epoch::from_iso(c["iso_utc"].as_str().unwrap()).unwrap();
        assert!((t.decimal_year_utc() - c["decimal_year"].as_f64().unwrap()).abs() < 1e-9);
        let (lat, lon, alt) = (
            c["lat_deg"].as_f64().unwrap(),
            c["lon_deg"].as_f64().unwrap(),
            c["alt_km"].as_f64().unwrap(),
        );
        let ned = model.field_ned_nT(&t, lat, lon, alt).unwrap();
        for key in ["ppigrf_ned_nt", "pyigrf14_ned_nt"] {
            if c.get(key).is_none() {
                continue;
            }
            let d = max_abs_diff(&ned, &vec3(&c[key]));
            assert!(
                d <= TOL_NT,
                "{key} {gen:?} at {c}: ours {ned:?}, |d| = {d} nT"
            );
            let e = worst.entry(format!("{gen:?}/{key}")).or_insert(0.0f64);
            *e = e.max(d);
        }
    }
    println!("max |Δ| per component (nT): {worst:?}");
    assert_eq!(
        worst.len(),
        4,
        "every generation/oracle pair must be exercised"
    );
}

#[test]
fn igrf12_and_igrf14_agree_within_known_differences() {
    // IGRF-12's 2015 main field differs from IGRF-14's definitive 2015 model by a few nT to some
    // tens of nT at the surface; IGRF-12's 2015–20 secular-variation forecast then drifts from the
    // definitive models by up to a few tens of nT per year, so by 2019 the gap reaches ~10² nT at
    // high latitude at the surface. Bounds: 60 nT at 2015.5, 100 nT per year of forecast after.
    let m12 = Igrf::new(IgrfGeneration::Igrf12);
    let m14 = Igrf::new(IgrfGeneration::Igrf14);
    let mut largest = 0.0f64;
    for (y, lat, lon, alt) in [
        (2015, 0.0, 0.0, 0.0),
        (2016, 45.0, 10.0, 400.0),
        (2017, -60.0, 120.0, 0.0),
        (2018, 20.0, -70.0, 900.0),
        (2019, 75.0, 200.0, 0.0),
    ] {
        let t = Epoch::from_calendar(TimeScale::Utc, y, 7, 1, 0, 0, 0.0).unwrap();
        let a = m12.field_ned_nT(&t, lat, lon, alt).unwrap();
        let b = m14.field_ned_nT(&t, lat, lon, alt).unwrap();
        let d = max_abs_diff(&a, &b);
        largest = largest.max(d);
        let bound = 60.0 + 100.0 * (y - 2015) as f64;
        println!("IGRF-12 vs 14 at {y}.5 ({lat},{lon},{alt} km): {d:.1} nT");
        assert!(
            d < bound,
            "IGRF-12 vs 14 at {y} ({lat},{lon},{alt}): {d} nT"
        );
    }
    assert!(
        largest > 1.0,
        "the generations are not identical, differences must show ({largest} nT)"
    );
    let t2021 = Epoch::from_calendar(TimeScale::Utc, 2021, 1, 1, 0, 0, 0.0).unwrap();
    assert!(m12.field_ned_nT(&t2021, 0.0, 0.0, 0.0).is_err());
    assert!(m12.check_epoch(&t2021).is_err());
}

#[test]
fn trait_field_is_ned_rotated() {
    // The ITRF trait output, rotated into NED, must equal field_ned_nT (same point, same epoch).
    let m = Igrf::new(IgrfGeneration::Igrf14);
    let t = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
    // On the equator at lon 90°, geodetic = geocentric: r along +y, north = +z, east = −x, down = −y.
    let r = Vector3::new(0.0, 6_378_137.0 + 500e3, 0.0);
    let b = m.field_itrf_T(&t, &r) * 1e9;
    let ned = m.field_ned_nT(&t, 0.0, 90.0, 500.0).unwrap();
    assert!(
        (b.z - ned[0]).abs() < 1e-6 && (-b.x - ned[1]).abs() < 1e-6 && (-b.y - ned[2]).abs() < 1e-6
    );
}

//! Published worked examples: Vallado, Fundamentals of Astrodynamics and Applications (4th ed.,
//! 2013), examples 3-14/3-15 (ITRF <-> GCRF, IAU 2006/2000A CIO-based) and 2-5/2-6 (elements).
//! See tests/validation/PROVENANCE_frames.md.

use deorbit_core::frames::{
    dcm_itrf_gcrf, dcm_itrf_gcrf_with, EarthOrientation, EopValues, KeplerElements,
    TerrestrialFrame,
};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;

const ARCSEC: f64 = std::f64::consts::PI / 648_000.0;
const MU_VALLADO_KM3_S2: f64 = 398600.4418;

fn vallado_epoch() -> Epoch {
    Epoch::from_iso("2004-04-06T07:51:28.386009Z").unwrap()
}

const R_ITRF_KM: [f64; 3] = [-1033.4793830, 7901.2952754, 6380.3565958];
const V_ITRF_KM_S: [f64; 3] = [-3.225636520, -2.872451450, 5.531924446];

fn km(v: [f64; 3]) -> Vector3 {
    Vector3::new(v[0], v[1], v[2]) * 1e3
}

#[test]
fn vallado_example_3_14_itrf_to_gcrf() {
    // Vallado's EOP for the example: dUT1 = -0.4399619 s, xp = -0.140682", yp = 0.333309",
    // LOD = 0.0015563 s (his dX = -0.000205", dY = -0.000136" are not modelled here).
    let eop = EopValues {
        ut1_minus_utc_s: -0.4399619,
        xp_rad: -0.140682 * ARCSEC,
        yp_rad: 0.333309 * ARCSEC,
    };
    let m = dcm_itrf_gcrf_with(&vallado_epoch(), &eop);
    let r_gcrf = m.transpose() * km(R_ITRF_KM);
    // Published IAU-2006/2000 CIO result with dX, dY: 5102.5089579, 6123.0114007, 6378.1369282 km;
    // the same reduction with dX = dY = 0 gives 5102.5089592, 6123.0114033, 6378.1369247 km.
    let with_dxdy = km([5102.5089579, 6123.0114007, 6378.1369282]);
    let without_dxdy = km([5102.5089592, 6123.0114033, 6378.1369247]);
    let err0 = (r_gcrf - without_dxdy).norm();
    let err1 = (r_gcrf - with_dxdy).norm();
    eprintln!("Vallado 3-14 position: {err0:.2e} m (dX=dY=0 value), {err1:.2e} m (published)");
    // Measured ≈ 9 mm from both: SOFA itself (c2t06a, with or without dX, dY) differs from the
    // book's values by 8-9 mm at this 11 000 km radius (≈ 8e-10 rad).
    assert!(err0 < 2e-2, "{err0} m");
    assert!(err1 < 2e-2, "{err1} m");

    // Velocity: v_gcrf = M^T v_itrf + omega x r_gcrf, omega along the CIP (not the ITRF z axis:
    // that would be ≈ 1 mm/s off through polar motion), rate from the example's LOD.
    let omega_nominal = TerrestrialFrame::new(false).omega_earth_gcrf(&vallado_epoch());
    let w = omega_nominal * (1.0 - 0.0015563 / 86_400.0);
    let v_gcrf = m.transpose() * km(V_ITRF_KM_S) + w.cross(&r_gcrf);
    let v_pub = km([-4.743220156, 0.790536497, 5.533755728]);
    let dv = (v_gcrf - v_pub).norm();
    eprintln!("Vallado 3-14 velocity: {dv:.2e} m/s");
    assert!(dv < 1e-5, "{dv} m/s");
}

#[test]
fn vallado_example_with_shipped_eop_is_within_half_a_metre() {
    // The shipped table's Bulletin B values agree with Vallado's at 0h (-0.4399620 s), but we
    // interpolate to 07:51 UTC (-0.4404 s; the book holds the day's value): 0.48 ms of rotation
    // ≈ 0.22 m at this radius, plus ≈ 0.1 m from polar motion. Measured 0.29 m.
    let m = dcm_itrf_gcrf(&vallado_epoch(), Some(EarthOrientation::shipped()));
    let r_gcrf = m.transpose() * km(R_ITRF_KM);
    let err = (r_gcrf - km([5102.5089579, 6123.0114007, 6378.1369282])).norm();
    eprintln!("Vallado 3-14 with shipped EOP: {err:.3} m");
    assert!(err < 0.5, "{err} m");
    // Without EOP the 0.44 s UT1 offset shows up as ≈ 250 m: the test can fail.
    let m0 = dcm_itrf_gcrf(&vallado_epoch(), None);
    let err0 =
        (m0.transpose() * km(R_ITRF_KM) - km([5102.5089579, 6123.0114007, 6378.1369282])).norm();
    assert!(err0 > 100.0 && err0 < 300.0, "{err0} m");
}

#[test]
fn vallado_example_2_5_rv2coe() {
    let r = Vector3::new(6524.834, 6862.875, 6448.296) * 1e3;
    let v = Vector3::new(4.901327, 5.533756, -1.976341) * 1e3;
    let el = KeplerElements::from_state(&r, &v, MU_VALLADO_KM3_S2 * 1e9).unwrap();
    // Published: p = 11 067.790 km, a = 36 127.343 km, e = 0.832 853, i = 87.870 deg,
    // raan = 227.89 deg, argp = 53.38 deg, nu = 92.335 deg.
    let p_km = el.a_m * (1.0 - el.e * el.e) / 1e3;
    // Exact arithmetic on the printed inputs gives p = 11 067.798 km and a = 36 127.338 km; the
    // book's last digits (8 m and 5 m off) come from its canonical-unit working, so 10 m here.
    assert!((p_km - 11_067.790).abs() < 1e-2, "p {p_km}");
    assert!((el.a_m / 1e3 - 36_127.343).abs() < 1e-2, "a {}", el.a_m);
    assert!((el.e - 0.832853).abs() < 1e-6, "e {}", el.e);
    assert!((el.i_rad.to_degrees() - 87.870).abs() < 1e-3);
    assert!((el.raan_rad.to_degrees() - 227.89).abs() < 1e-2);
    assert!((el.argp_rad.to_degrees() - 53.38).abs() < 1e-2);
    assert!((el.ta_rad.to_degrees() - 92.335).abs() < 1e-3);
}

#[test]
fn vallado_example_2_6_coe2rv() {
    let a_km = 11_067.790 / (1.0 - 0.83285f64 * 0.83285);
    let el = KeplerElements {
        a_m: a_km * 1e3,
        e: 0.83285,
        i_rad: 87.87f64.to_radians(),
        raan_rad: 227.89f64.to_radians(),
        argp_rad: 53.38f64.to_radians(),
        ta_rad: 92.335f64.to_radians(),
    };
    let (r, v) = el.to_state(MU_VALLADO_KM3_S2 * 1e9).unwrap();
    // Published: r = 6525.368 I + 6861.532 J + 6449.119 K km, v = 4.902279 I + 5.533140 J - 1.975710 K km/s.
    let dr = (r - Vector3::new(6525.368, 6861.532, 6449.119) * 1e3).norm();
    let dv = (v - Vector3::new(4.902279, 5.533140, -1.975710) * 1e3).norm();
    assert!(dr < 2.0, "{dr} m");
    assert!(dv < 2e-3, "{dv} m/s");
}

#[test]
fn earth_pole_in_gcrf_2018() {
    // The ITRF z axis in GCRF differs from GCRF z by precession since J2000 plus nutation:
    // X ≈ 2004.19" T, Y ≈ -0.0066" - 22.41" T^2 (IAU 2006) with T = 0.18 cy in 2018 and nutation
    // terms of at most ~17" — about 1.75e-3 rad (≈ 11 km at the Earth's surface).
    let e = Epoch::from_iso("2018-01-01T00:00:00Z").unwrap();
    let m = dcm_itrf_gcrf(&e, Some(EarthOrientation::shipped()));
    let pole = m.transpose() * Vector3::z();
    let t = e.centuries_tt_j2000();
    let x_prec = 2004.191898 * t * ARCSEC;
    let angle = pole.cross(&Vector3::z()).norm().asin();
    assert!(
        (angle - x_prec).abs() < 20.0 * ARCSEC,
        "{angle} vs {x_prec}"
    );
    assert!(pole.x > 0.0 && (pole.x - x_prec).abs() < 20.0 * ARCSEC);
    eprintln!("ITRF z vs GCRF z in 2018: {angle:.4e} rad");
}

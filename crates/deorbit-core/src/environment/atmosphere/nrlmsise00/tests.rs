use super::*;
use crate::constants::{HOUR_S, R_EARTH_EQ_M, WGS84_F};

fn base() -> MsisInput {
    MsisInput {
        doy: 172.0,
        sec: 29000.0,
        alt_km: 400.0,
        g_lat_deg: 60.0,
        g_lon_deg: -70.0,
        lst_h: 16.0,
        f107a: 150.0,
        f107: 150.0,
        ap: 4.0,
        ap_array: None,
    }
}

/// ITRF position of a geodetic point (WGS-84).
fn itrf_of(lat_deg: f64, lon_deg: f64, h_m: f64) -> Vector3 {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (sl, cl) = lat_deg.to_radians().sin_cos();
    let n = R_EARTH_EQ_M / (1.0 - e2 * sl * sl).sqrt();
    let (so, co) = lon_deg.to_radians().sin_cos();
    Vector3::new(
        (n + h_m) * cl * co,
        (n + h_m) * cl * so,
        (n * (1.0 - e2) + h_m) * sl,
    )
}

#[test]
fn bad_inputs_name_their_field() {
    let m = Nrlmsise00::new();
    type Spoil = fn(&mut MsisInput);
    let cases: [(&str, Spoil); 6] = [
        ("alt_km", |i| i.alt_km = -1.0),
        ("g_lat_deg", |i| i.g_lat_deg = 91.0),
        ("f107", |i| i.f107 = f64::NAN),
        ("doy", |i| i.doy = 0.5),
        ("ap_array[3]", |i| {
            i.ap_array = Some([4.0, 4.0, 4.0, -1.0, 4.0, 4.0, 4.0])
        }),
        ("sec", |i| i.sec = 90_000.0),
    ];
    for (field, spoil) in cases {
        let mut input = base();
        spoil(&mut input);
        let e = m.gtd7d(&input).unwrap_err();
        assert!(e.to_string().contains(field), "{field}: {e}");
    }
    let mut sw = Switches::default();
    sw.0[5] = 3;
    assert!(Nrlmsise00::with_switches(sw)
        .unwrap_err()
        .to_string()
        .contains("switches[5]"));
    sw.0[5] = -1;
    assert!(Nrlmsise00::with_switches(sw).is_err());
}

#[test]
fn density_falls_with_altitude_and_gtd7d_adds_anomalous_oxygen() {
    let m = Nrlmsise00::new();
    let mut prev = f64::INFINITY;
    for k in 0..=200 {
        let input = MsisInput {
            alt_km: k as f64 * 5.0,
            ..base()
        };
        let a = m.gtd7(&input).unwrap();
        let b = m.gtd7d(&input).unwrap();
        assert!(b.d[5] < prev && b.d[5] > 0.0, "at {} km", input.alt_km);
        prev = b.d[5];
        let hot = b.d[8] * 16.0 * 1.66e-27;
        assert!((b.d[5] - a.d[5] - hot).abs() <= 1e-12 * b.d[5]);
        if input.alt_km < 72.5 {
            assert_eq!(a.d[5], b.d[5]);
            assert_eq!((a.d[1], a.d[6], a.d[7], a.d[8]), (0.0, 0.0, 0.0, 0.0));
        }
        assert!(a.t[1] > 100.0 && a.t[1] < 2000.0);
    }
    // Sea level: about 1.2 kg/m^3.
    let sl = m
        .gtd7d(&MsisInput {
            alt_km: 0.0,
            ..base()
        })
        .unwrap();
    assert!((sl.d[5] - 1.2).abs() < 0.15, "{}", sl.d[5]);
}

#[test]
fn switches_change_the_result() {
    let on = Nrlmsise00::new().gtd7d(&base()).unwrap();
    let mut sw = Switches::default();
    sw.0[7] = 0;
    let off = Nrlmsise00::with_switches(sw)
        .unwrap()
        .gtd7d(&base())
        .unwrap();
    assert!((on.d[5] / off.d[5] - 1.0).abs() > 0.01);
    // Switches 9 and 13 at 0 ignore both Ap inputs (13 alone carries the mixed Ap/UT/longitude
    // term, as in the model).
    sw = Switches::default();
    sw.0[9] = 0;
    sw.0[13] = 0;
    let m = Nrlmsise00::with_switches(sw).unwrap();
    let quiet = m.gtd7d(&base()).unwrap();
    let storm = m
        .gtd7d(&MsisInput {
            ap: 200.0,
            ap_array: Some([200.0; 7]),
            ..base()
        })
        .unwrap();
    assert_eq!(quiet, storm);
}

#[test]
fn storm_raises_density_in_both_ap_modes() {
    let m = Nrlmsise00::new();
    let quiet = m.gtd7d(&base()).unwrap().d[5];
    let daily = m
        .gtd7d(&MsisInput {
            ap: 150.0,
            ..base()
        })
        .unwrap()
        .d[5];
    let hist = m
        .gtd7d(&MsisInput {
            ap_array: Some([150.0; 7]),
            ..base()
        })
        .unwrap()
        .d[5];
    assert!(
        daily > 1.3 * quiet && hist > 1.3 * quiet,
        "{quiet:e} {daily:e} {hist:e}"
    );
}

#[test]
fn fractional_day_of_year_is_continuous() {
    let m = Nrlmsise00::new();
    let a = m.gtd7d(&base()).unwrap().d[5];
    let b = m
        .gtd7d(&MsisInput {
            doy: 172.0 + 1e-7,
            ..base()
        })
        .unwrap()
        .d[5];
    let c = m
        .gtd7d(&MsisInput {
            doy: 172.5,
            ..base()
        })
        .unwrap()
        .d[5];
    assert!((a / b - 1.0).abs() < 1e-8);
    assert!(c != a);
}

#[test]
fn geodetic_helper_inverts_the_forward_map() {
    for (lat, lon, h) in [
        (45.0, 30.0, 400e3),
        (-89.9, -120.0, 150e3),
        (0.0, 179.0, 0.0),
        (90.0, 0.0, 500e3),
    ] {
        let (la, lo) = geodetic_lat_lon_deg(&itrf_of(lat, lon, h));
        assert!((la - lat).abs() < 1e-11, "{lat} -> {la}");
        if lat.abs() < 90.0 {
            assert!((lo - lon).abs() < 1e-9);
        }
    }
}

#[test]
fn atmosphere_trait_uses_epoch_position_and_indices() {
    let m = Nrlmsise00::new();
    let epoch = Epoch::from_iso("2003-06-21T08:03:20Z").unwrap();
    let (lat, lon, h) = (60.0, -70.0, 400e3);
    let r = itrf_of(lat, lon, h);
    let sw = SpaceWeatherAt::default();
    let rho = m.density_kg_m3(&epoch, &r, h, &sw);
    let (_, doy, sec) = epoch.utc_year_doy_seconds();
    let direct = m
        .gtd7d(&MsisInput {
            doy: doy as f64,
            sec,
            g_lat_deg: lat,
            g_lon_deg: lon,
            lst_h: sec / HOUR_S + lon / 15.0,
            ..base()
        })
        .unwrap()
        .d[5];
    assert!((rho / direct - 1.0).abs() < 1e-9, "{rho:e} {direct:e}");
    assert_eq!(m.density_kg_m3(&epoch, &r, 6000e3, &sw), 0.0);
    assert_eq!(m.density_kg_m3(&epoch, &r, f64::NAN, &sw), 0.0);
    assert!(m.density_kg_m3(&epoch, &itrf_of(0.0, 0.0, -50.0), -50.0, &sw) > 1.0);
    let bad_sw = SpaceWeatherAt {
        f107: f64::NAN,
        ..sw
    };
    assert_eq!(m.density_kg_m3(&epoch, &r, h, &bad_sw), 0.0);
    let cont = Nrlmsise00::new().with_continuous_doy(true);
    let rc = cont.density_kg_m3(&epoch, &r, h, &sw);
    assert!(rc > 0.0 && rc != rho);
}

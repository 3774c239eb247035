//! NRLMSISE-00 driven by the shipped CSSI table: with continuous day of year and PCHIP indices
//! (docs/models.md#nrlmsise-00-continuous-time) the density along a time series has no jump at UTC midnight; with the published
//! step indices and integer day of year it does.

use deorbit_core::environment::atmosphere::nrlmsise00::Nrlmsise00;
use deorbit_core::environment::atmosphere::Atmosphere;
use deorbit_core::environment::space_weather::{Interpolation, SpaceWeather, TableSpaceWeather};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;

fn density(model: &Nrlmsise00, src: &TableSpaceWeather, epoch: &Epoch, alt_m: f64) -> f64 {
    // A point over lat ~0, lon 45 deg (spherical placement is fine: alt_m is what the model uses).
    let r = Vector3::new(1.0, 1.0, 0.0).normalize() * (6_378_137.0 + alt_m);
    model.density_kg_m3(epoch, &r, alt_m, &src.at(epoch))
}

/// Largest relative change between consecutive samples 1 s apart across a midnight, and the
/// largest over the same number of samples at mid-day (the smooth background variation).
fn jumps(model: &Nrlmsise00, src: &TableSpaceWeather, midnight: &str, alt_m: f64) -> (f64, f64) {
    let m = Epoch::from_iso(midnight).unwrap();
    let series = |t0: Epoch| {
        let rho: Vec<f64> = (-30..=30)
            .map(|i| density(model, src, &t0.plus_seconds(i as f64 - 0.5), alt_m))
            .collect();
        rho.windows(2)
            .map(|w| (w[1] / w[0] - 1.0).abs())
            .fold(0.0, f64::max)
    };
    (series(m), series(m.plus_seconds(43_200.0)))
}

#[test]
fn continuous_mode_has_no_midnight_jump() {
    let cont = Nrlmsise00::new().with_continuous_doy(true);
    let cubic = TableSpaceWeather::shipped(Interpolation::Cubic, true);
    let classic = Nrlmsise00::new();
    let step = TableSpaceWeather::shipped(Interpolation::Step, true);
    // Geomagnetically active days (October 2003) and quiet ones; 110 km (history mode matters
    // most) and 400 km.
    for day in [
        "2003-10-29T00:00:00Z",
        "2003-10-30T00:00:00Z",
        "2019-06-15T00:00:00Z",
    ] {
        for alt_m in [110e3, 400e3] {
            let (jc, bg) = jumps(&cont, &cubic, day, alt_m);
            let (js, _) = jumps(&classic, &step, day, alt_m);
            println!("{day} {:.0} km: continuous max step {jc:.2e} (mid-day {bg:.2e}), step mode {js:.2e}", alt_m / 1e3);
            // The residue (a few 1e-5 at most) comes from the model's rounded 2π constants: its
            // local-time and UT harmonics are not exactly periodic over 24 h, so the wrap of
            // UT seconds and local time at midnight leaves a tiny step. Compare with the step mode
            // (1e-2 to 1e-1) and the change over one second at mid-day.
            assert!(jc < 5e-5, "{day} {alt_m}: {jc:e} vs background {bg:e}");
            assert!(js > 10.0 * jc, "step mode should jump at midnight: {js:e}");
        }
    }
}

#[test]
fn cubic_indices_track_the_published_daily_values() {
    let cubic = TableSpaceWeather::shipped(Interpolation::Cubic, false);
    let step = TableSpaceWeather::shipped(Interpolation::Step, false);
    let noon = Epoch::from_iso("2003-10-29T12:00:00Z").unwrap();
    let (a, b) = (cubic.at(&noon), step.at(&noon));
    assert!((a.f107 - b.f107).abs() < 1e-9 && (a.ap_daily - b.ap_daily).abs() < 1e-9);
    assert!(b.ap_daily > 100.0, "Halloween storm day: Ap {}", b.ap_daily);
}

//! P1 with NRLMSISE-00 reads its indices from the configured space-weather provider: constant
//! indices or the shipped CSSI table, and a table that does not cover the run is refused.

use deorbit_core::constants::MU_EARTH_M3_S2;
use deorbit_core::environment::atmosphere::AtmosphereModel;
use deorbit_core::environment::space_weather::Interpolation;
use deorbit_core::frames::KeplerElements;
use deorbit_core::sim::p1::{simulate_p1, P1Config};
use deorbit_core::sim::{InitialState, SpaceWeatherConfig as SpaceWeatherSpec};
use deorbit_core::time::Epoch;

fn low_orbit(epoch: &str, atmosphere: AtmosphereModel, sw: SpaceWeatherSpec) -> P1Config {
    let el = KeplerElements {
        a_m: 6_378_137.0 + 350.0e3,
        e: 1e-4,
        i_rad: 65f64.to_radians(),
        raan_rad: 45f64.to_radians(),
        argp_rad: 90f64.to_radians(),
        ta_rad: 45f64.to_radians(),
    };
    let (r, v) = el.to_state(MU_EARTH_M3_S2).unwrap();
    let mut c = P1Config::new(InitialState::new(Epoch::from_iso(epoch).unwrap(), r, v));
    c.simulation.duration_s = 0.25 * 86_400.0;
    c.simulation.sample_interval_s = 600.0;
    c.environment.atmosphere = atmosphere;
    c.environment.space_weather = sw;
    c
}

/// Energy semi-major axis (two-body) at the end of the run, m.
fn final_sma_m(c: &P1Config) -> f64 {
    let res = simulate_p1(c, &mut |_| true).unwrap();
    let r = res.series.r_gcrf_m.last().unwrap();
    let v = res.series.v_gcrf_m_s.last().unwrap();
    let rn = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    -MU_EARTH_M3_S2 / (2.0 * (0.5 * v2 - MU_EARTH_M3_S2 / rn))
}

fn constant(f107: f64) -> SpaceWeatherSpec {
    SpaceWeatherSpec::Constant {
        f107,
        f107a: f107,
        ap: 4.0,
        continuous_time: false,
    }
}

#[test]
fn drag_decay_follows_the_configured_indices() {
    let epoch = "2018-01-01T00:00:00Z";
    let vacuum = final_sma_m(&low_orbit(epoch, AtmosphereModel::None, constant(150.0)));
    let decay = |sw| vacuum - final_sma_m(&low_orbit(epoch, AtmosphereModel::Nrlmsise00, sw));
    let quiet = decay(constant(70.0));
    let active = decay(constant(250.0));
    let table = decay(SpaceWeatherSpec::Table {
        text: None,
        interpolation: Interpolation::Cubic,
        ap_history: false,
    });
    assert!(
        quiet > 0.0 && active > 3.0 * quiet,
        "quiet {quiet} m, active {active} m"
    );
    // January 2018 was at solar minimum (F10.7 ≈ 70): the table run is close to the quiet one
    // but not identical to it.
    assert!(
        (table / quiet - 1.0).abs() < 0.3,
        "table {table} m vs quiet {quiet} m"
    );
    assert!(table != quiet);
}

#[test]
fn a_table_that_does_not_cover_the_run_is_refused_naming_the_epoch() {
    let c = low_orbit(
        "1950-01-01T00:00:00Z",
        AtmosphereModel::Nrlmsise00,
        SpaceWeatherSpec::Table {
            text: None,
            interpolation: Interpolation::Step,
            ap_history: false,
        },
    );
    let err = simulate_p1(&c, &mut |_| true).unwrap_err().to_string();
    assert!(
        err.contains("epoch") && err.contains("space-weather"),
        "{err}"
    );
    // US76 reads no indices: the same epoch is fine without them
    let mut us76 = c.clone();
    us76.environment.atmosphere = AtmosphereModel::Us76;
    us76.simulation.duration_s = 600.0;
    assert!(simulate_p1(&us76, &mut |_| true).is_ok());
}

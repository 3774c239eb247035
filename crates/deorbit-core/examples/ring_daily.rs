//! The ring-averaged drag rate da/dt of a fixed mean orbit over one day (its variation with the
//! Earth's rotation): `cargo run --release -p deorbit-core --example ring_daily`. Constant indices
//! unless TABLE is set (the shipped table); NODES=N sets the node count; PLAIN=1 evaluates every
//! node at the ring's instant (no Earth-rotation lattice); SERIES=1 prints the hourly values.
use deorbit_core::constants::R_EARTH_EQ_M;
use deorbit_core::environment::atmosphere::Nrlmsise00;
use deorbit_core::environment::space_weather::{
    ConstantSpaceWeather, Interpolation, SpaceWeatherAt, TableSpaceWeather,
};
use deorbit_core::lifetime::averaged::{AveragedDynamics, SlowFrame};
use deorbit_core::lifetime::mean::{MeanElements, RadialOffset};
use deorbit_core::time::Epoch;
use deorbit_core::Matrix3;
use std::sync::Arc;

fn main() {
    let nodes = std::env::var("NODES").ok().map(|s| s.parse().unwrap());
    for (alt, e) in [(630.0, 0.009), (450.0, 0.005), (300.0, 0.001)] {
        let mut d = AveragedDynamics {
            epoch0: Epoch::from_iso("2019-06-01T00:00:00Z").unwrap(),
            atmosphere: Arc::new(Nrlmsise00::new().with_continuous_doy(true)),
            space_weather: if std::env::var("TABLE").is_ok() {
                Arc::new(TableSpaceWeather::shipped(Interpolation::Cubic, false))
            } else {
                Arc::new(ConstantSpaceWeather(SpaceWeatherAt {
                    f107: 150.0,
                    f107a: 150.0,
                    ap_daily: 15.0,
                    ap_history: None,
                }))
            },
            frame: SlowFrame::new(),
            dcm_gcrf_f: Matrix3::identity(),
            cb_m2_kg: 0.03,
            radial_offset: RadialOffset::default(),
            n_density_evals: 0,
            nodes,
            third_bodies: None,
            ring: if std::env::var("PLAIN").is_ok() {
                let n = nodes.unwrap_or_else(|| {
                    deorbit_core::lifetime::averaged::node_count(R_EARTH_EQ_M + alt * 1e3, e)
                });
                deorbit_core::lifetime::averaged::ring_nodes(n)
                    .into_iter()
                    .map(|node| deorbit_core::lifetime::averaged::RingNode {
                        dt_s: 0.0,
                        cos_turn: 1.0,
                        sin_turn: 0.0,
                        ..node
                    })
                    .collect()
            } else {
                Vec::new()
            },
        };
        let el = MeanElements {
            a_m: R_EARTH_EQ_M + alt * 1e3,
            ex: e,
            ey: 0.0,
            i_rad: 97.8f64.to_radians(),
            raan_rad: 0.5,
        };
        let v: Vec<f64> = (0..48)
            .map(|k| d.rates(k as f64 * 1800.0, &el)[0])
            .collect();
        if std::env::var("SERIES").is_ok() {
            println!(
                "{}",
                v.iter()
                    .map(|x| format!("{:.4}", x / v[0]))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let (lo, hi) = v
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
        println!(
            "{alt} km e {e}: da/dt mean {mean:.4e} m/s, daily range {:.2}% .. {:.2}%",
            100.0 * (lo / mean - 1.0),
            100.0 * (hi / mean - 1.0)
        );
    }
}

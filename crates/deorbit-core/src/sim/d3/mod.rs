//! The D3 dart (Omar & Bevilacqua 2019 §2): attitude after ISS deployment — B-dot detumble with the
//! D3 torquers, boom deployment, passive aerodynamic and gravity-gradient stabilisation — and the
//! altitude below which the dart is aerodynamically stable (docs/models.md#d3-dart-attitude).

pub mod config;
pub mod forces;
pub mod run;
pub mod stability;

pub use config::{
    BoomCommand, BoomPlan, D3Attitude, D3AttitudeConfig, D3AttitudeDefaults, D3Control,
    D3Simulation,
};
pub use run::{simulate_d3_attitude, D3Result, D3Series, D3Summary};
pub use stability::{StabilitySweep, StabilitySweepResult};

//! P1: electric-thruster deorbit with the geomagnetic field tracker, as a coupled attitude–orbit
//! simulation (P1; docs/models.md#p1-dynamics).

pub mod config;
pub mod dynamics;
pub mod run;

pub use config::{
    AttitudeMode, ControlLaw, P1Attitude, P1Config, P1Control, P1Sensors, P1Simulation,
    P1Spacecraft, P1Thruster,
};
pub use run::{simulate_p1, P1Result, P1Series, P1Summary};

//! Spacecraft hardware models: mass properties, drag geometry, the D3 boom deployer, magnetorquers,
//! thrusters, sensors, and the seeded random number generator the sensors (and Monte Carlo draws)
//! use.

pub mod dart;
pub mod deployer;
pub mod drag_device;
pub mod geometry;
pub mod magnetorquer;
pub mod mass;
pub mod rng;
pub mod sensors;
pub mod thruster;

pub use deployer::{
    Deployer, DeployerConfig, DeployerFault, DeployerTelemetry, Direction, MotorCommand,
};
pub use geometry::{AreaModel, DragArea, Geometry};
pub use magnetorquer::{magnetic_torque_N_m, Magnetorquers, DEFAULT_MAX_DIPOLE_A_M2};
pub use mass::MassProperties;
pub use rng::Rng;
pub use sensors::{Gps, Magnetometer, RateGyro};
pub use thruster::{thrust_force_gcrf_N, ThrustModel, Thruster, ThrusterState, THRUSTER_TAGS};

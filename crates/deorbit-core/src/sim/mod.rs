//! Simulation engines, each wiring of the same seams: an environment built once
//! ([`environment`]), force models (`dynamics::forces`), a propagator object ([`propagate`]) or
//! the sampled-data closed loop ([`sampled`]), from a validated configuration (+ seed).

pub mod config;
pub mod d3;
pub mod environment;
pub mod mission;
pub mod p1;
pub mod p2;
pub mod propagate;
pub mod propagation_input;
pub mod sampled;

pub use config::InitialState;
pub use environment::{Environment, EnvironmentConfig, SpaceWeatherConfig};
pub use propagate::{
    propagate, PropagationConfig, PropagationRequest, PropagationResult, Propagator,
    PropagatorSettings, Trajectory,
};

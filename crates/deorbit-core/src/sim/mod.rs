//! Simulation engines, each a plain function of a validated config (+ seed).

pub mod models;
pub mod p1;
pub mod propagate;

pub use propagate::{propagate, PropagationConfig, PropagationResult, Trajectory};

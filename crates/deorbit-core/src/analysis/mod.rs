//! Analyses.
pub mod floquet;
pub mod floquet_orbit;
pub mod floquet_signal;
pub mod series;

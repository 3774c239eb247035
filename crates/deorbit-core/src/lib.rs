//! deorbit-core: every model, dynamics law, GNC law and simulation engine of the deorbit toolkit.
//!
//! SI units throughout (m, s, kg, rad, T). Names carry their frame (`r_gcrf_m`, `b_body_T`).
//! The core knows nothing about files, TOML or Python: data tables are compiled in with
//! `include_str!` from the repository's `data/` folder and parsed on first use.

// Unit suffixes that cannot be misread are part of the names: `_T`, `_nT`, `_N_m`, `_A_m2`.
#![allow(non_snake_case)]

pub mod vocab;

pub mod analysis;
pub mod constants;
pub mod dynamics;
pub mod environment;
pub mod error;
pub mod frames;
pub mod gnc;
pub mod integrate;
pub mod lifetime;
pub mod limits;
pub mod linalg;
pub mod sim;
pub mod spacecraft;
pub mod time;

pub use error::{DeorbitError, Result};

/// 3-vector of f64 (the core's working vector type).
pub type Vector3 = nalgebra::Vector3<f64>;
/// 3x3 matrix of f64.
pub type Matrix3 = nalgebra::Matrix3<f64>;

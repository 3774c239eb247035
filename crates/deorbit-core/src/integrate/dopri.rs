//! Adaptive embedded Dormand–Prince 5(4) (DOPRI5) and 8(5,3) (DOP853) after Hairer, Nørsett &
//! Wanner, with dense output, events and breakpoints.

use super::dense::DenseSegment;
use super::events::{Event, EventHit};
use super::OdeSystem;
use crate::error::Result;
use nalgebra::SVector;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    DormandPrince54,
    DormandPrince853,
}

#[derive(Clone, Debug)]
pub struct AdaptiveOptions {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
    /// Initial step; None = automatic (Hairer's starting-step heuristic).
    pub h_init: Option<f64>,
    pub h_max: f64,
    pub max_steps: usize,
    /// Times (inside the interval) where the right-hand side is discontinuous: the integrator
    /// lands exactly on each one and restarts there (no step straddles a breakpoint).
    pub breakpoints: Vec<f64>,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        AdaptiveOptions {
            method: Method::DormandPrince853,
            rtol: 1e-10,
            atol: 1e-10,
            h_init: None,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            breakpoints: Vec::new(),
        }
    }
}

/// Result of one integration.
#[derive(Clone, Debug)]
pub struct Outcome<const N: usize> {
    pub t: f64,
    pub y: SVector<f64, N>,
    pub events: Vec<EventHit<N>>,
    /// Index of the terminal event that stopped the integration, if any.
    pub terminated_by: Option<usize>,
    pub n_steps: usize,
    pub n_rejected: usize,
    pub n_evals: usize,
}

/// Integrates from (t0, y0) to t_end (t_end > t0 or < t0). `on_step` sees every accepted step's
/// dense segment (for output sampling); it may return `false` to stop early. Errors (never panics)
/// on non-finite states, step-size underflow or `max_steps`.
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    _sys: &mut S,
    _t0: f64,
    _y0: SVector<f64, N>,
    _t_end: f64,
    _opts: &AdaptiveOptions,
    _events: &mut [&mut dyn Event<N>],
    _on_step: &mut dyn FnMut(&DenseSegment<N>) -> bool,
) -> Result<Outcome<N>> {
    todo!()
}

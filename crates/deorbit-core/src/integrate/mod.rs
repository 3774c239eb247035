//! ODE integrators: fixed-step RK4, adaptive Dormand–Prince 5(4) and 8(5,3) with dense output,
//! event location on the dense output, and restarts at known discontinuities (breakpoints); see
//! docs/models.md#integrators. States are const-generic `SVector<f64, N>`.

pub mod dense;
pub mod dopri;
pub mod events;
pub mod rk4;

use nalgebra::SVector;

pub use dense::DenseSegment;
pub use dopri::{integrate, AdaptiveOptions, Method, Outcome};
pub use events::{Direction, Event, EventHit};
pub use rk4::rk4_step;

/// A first-order system y' = f(t, y).
pub trait OdeSystem<const N: usize> {
    /// The derivative. `&mut self` so systems can cache (frame matrices, look-ups); it must still be
    /// a pure function of (t, y) as far as the integrator is concerned.
    fn derivative(&mut self, t: f64, y: &SVector<f64, N>) -> SVector<f64, N>;
}

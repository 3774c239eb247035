//! Classical fixed-step Runge–Kutta 4.

use super::OdeSystem;
use nalgebra::SVector;

/// One RK4 step of size `h` from (t, y).
pub fn rk4_step<const N: usize, S: OdeSystem<N>>(
    _sys: &mut S,
    _t: f64,
    _y: &SVector<f64, N>,
    _h: f64,
) -> SVector<f64, N> {
    todo!()
}

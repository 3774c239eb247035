//! Dense output of one accepted step (continuous extension of DP5 or DOP853).

use nalgebra::SVector;

/// Interpolant valid on [t0, t1].
#[derive(Clone, Debug)]
pub struct DenseSegment<const N: usize> {
    pub t0: f64,
    pub t1: f64,
    // helper: coefficients
}

impl<const N: usize> DenseSegment<N> {
    /// State at t in [t0, t1] (slightly outside is allowed for root finding).
    pub fn eval(&self, _t: f64) -> SVector<f64, N> {
        todo!()
    }
}

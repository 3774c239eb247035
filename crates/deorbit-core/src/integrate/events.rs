//! Events: sign changes of a scalar g(t, y), located on the dense output (Brent or Illinois to
//! ~1e-9 s), terminal or not, with a crossing direction.

use nalgebra::SVector;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Rising,
    Falling,
    Either,
}

/// An event function.
pub trait Event<const N: usize> {
    fn value(&mut self, t: f64, y: &SVector<f64, N>) -> f64;
    fn direction(&self) -> Direction {
        Direction::Either
    }
    fn terminal(&self) -> bool {
        false
    }
}

/// One located event.
#[derive(Clone, Debug)]
pub struct EventHit<const N: usize> {
    /// Index of the event in the slice passed to `integrate`.
    pub index: usize,
    pub t: f64,
    pub y: SVector<f64, N>,
}

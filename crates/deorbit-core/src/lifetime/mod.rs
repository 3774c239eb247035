//! Orbital lifetime: the decay of an orbit to a re-entry altitude by the numerical propagator
//! (ISO 27852 method 1, [`Propagator`]: J2 + NRLMSISE-00 drag, DOP853) or by the orbit-averaged
//! propagator (method 2, [`averaged`]) that hands over to the numerical one for the last
//! revolutions (docs/models.md#orbit-averaged-propagator).
//!
//! Both read the indices from the same CSSI-format table (the shipped one or the caller's): the
//! numerical propagator as published (daily steps), the averaged one through the table's
//! continuous-time (monotone cubic) interpolation, so that its adaptive steps of days see a
//! smooth right-hand side.

pub mod averaged;
pub mod decay;
pub mod mean;

pub use decay::{predict_decay, DecayConfig, DecayOutcome};

use crate::constants::DAY_S;

crate::tagged_enum! {
    /// Which propagator predicts the decay.
    pub enum DecayMethod: "method" {
        /// The averaged propagator, or the numerical one where the averaged lifetime is below
        /// [`AUTO_NUMERICAL_BELOW_S`] (there the numerical one costs under a second).
        #[default]
        Auto = "auto",
        /// Orbit-averaged mean elements, numerical for the last revolutions.
        Averaged = "averaged",
        /// The numerical propagator all the way.
        Numerical = "numerical",
    }
}

/// `method = auto` runs the numerical propagator when the averaged lifetime is shorter than this.
pub const AUTO_NUMERICAL_BELOW_S: f64 = 30.0 * DAY_S;
/// Default hand-over: when the mean apogee falls this far above the re-entry altitude.
pub const DEFAULT_HANDOVER_MARGIN_M: f64 = 60.0e3;
/// Hand-over also when the mean perigee falls this far above the re-entry altitude.
pub const HANDOVER_PERIGEE_MARGIN_M: f64 = 10.0e3;
/// Samples per revolution of the numerical propagator when its orbit is averaged.
pub const SAMPLES_PER_REVOLUTION: usize = 32;

#[cfg(test)]
mod tests;

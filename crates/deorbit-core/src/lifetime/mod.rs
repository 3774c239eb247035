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
        /// [`AUTO_NUMERICAL_BELOW_S`] (there the numerical one costs under a second), or, for an
        /// orbit more eccentric than [`AUTO_AVERAGED_MAX_E`], spans fewer than
        /// [`AUTO_NUMERICAL_ECCENTRIC_REVOLUTIONS`] revolutions.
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
/// The eccentricity up to which the averaged propagator is validated against the numerical one
/// (within 1 % over 300–800 km, docs/VALIDATION.md); beyond it its ring's near-circular radial
/// offset is wrong at perigee (a GTO decay comes 3.4 % early), and `auto` prefers the numerical
/// propagator where that is affordable ([`AUTO_NUMERICAL_ECCENTRIC_REVOLUTIONS`]).
pub const AUTO_AVERAGED_MAX_E: f64 = 0.05;
/// `method = auto` runs the numerical propagator for an orbit more eccentric than
/// [`AUTO_AVERAGED_MAX_E`] when the averaged decay spans fewer revolutions than this (of the
/// start's period): about 1.5 million integration steps at most, a few seconds.
pub const AUTO_NUMERICAL_ECCENTRIC_REVOLUTIONS: f64 = 1500.0;
/// Default hand-over: when the mean apogee falls this far above the re-entry altitude.
pub const DEFAULT_HANDOVER_MARGIN_M: f64 = 40.0e3;
/// Hand-over also after an averaged step in which the mean semi-major axis fell faster than this
/// per revolution (the averaging assumes the orbit changes little over one revolution; the
/// density's scale height is 25–30 km at 150–200 km).
pub const HANDOVER_DECAY_PER_REVOLUTION_M: f64 = 6.0e3;
/// Hand-over also when the mean perigee falls this far above the re-entry altitude.
pub const HANDOVER_PERIGEE_MARGIN_M: f64 = 10.0e3;
/// The averaged propagator's integrator: Bogacki–Shampine 3(2), three ring evaluations a step.
/// DOPRI5's six evaluations a step bought nothing: on the 25 Delfi-n3Xt forecast members (J2 only, before J3 was
/// added) it had rms 0.18 % (largest 0.78 %) against a converged reference with 13.8 k density
/// evaluations a decay, this one rms 0.07 % (largest 0.30 %) with 11.2 k at [`AVERAGED_RTOL`]; with J3,
/// rms 0.077 % (largest 0.34 %) with 11.5 k (benchmarks/BENCHMARKS.md). What holds its steps there
/// (measured with J3) is the tolerance on a, not the quarter-long-period cap
/// ([`averaged::STEPS_PER_LONG_PERIOD`]: at 3 steps a period 181 steps a decay instead of 186) nor
/// the day-to-day indices (a constant forecast still takes ≈ 15-day steps).
pub const AVERAGED_METHOD: crate::integrate::Method = crate::integrate::Method::BogackiShampine32;
/// Default tolerance of the averaged integration (on the scaled state of
/// [`averaged::STATE_SCALE`]; relative in a). At 1e-6 the methods table of docs/VALIDATION.md
/// reaches 1.23 % (goal 1 %; 1.12 % with J3); at 5e-7 the forecast members' largest error is 0.85 %
/// (J2 only).
pub const AVERAGED_RTOL: f64 = 3.0e-7;
/// Samples per revolution of the numerical propagator when its orbit is averaged.
pub const SAMPLES_PER_REVOLUTION: usize = 32;

#[cfg(test)]
mod tests;

//! The drag re-entry guidance of Omar & Bevilacqua 2019 (the D3 mission): the analytic pieces, as
//! pure functions over a recorded "old" trajectory (docs/models.md#drag-re-entry-targeting).
//!
//! * [`phase`]: the phase-scaling prediction of a new (C_b1, C_b2, t_s) profile (eqs 3–5, Fig 5)
//!   and the closed-form control parameters (eqs 6–8).
//! * [`targeting`]: the target argument of latitude and the time candidates (eqs 9–10), the joint
//!   solve for along-track and longitude, the ground point of a predicted state, great-circle
//!   distance, and the choice among candidate solutions.
//!
//! The propagation of the old trajectory, the shrinking horizon and the drag-work enforcement are
//! the caller's (they need the propagator).

pub mod phase;
pub mod targeting;

pub use phase::{
    closed_form_controls, predict, Amounts, Band, Controls, OldTrajectory, Prediction, TrackSample,
    TwoBands,
};
pub use targeting::{
    choose_candidate, geocentric_latitude, great_circle_distance_m, ground_point, joint_candidates,
    joint_solve, phase_candidates, relative_change, right_ascension_from_node,
    target_arguments_of_latitude, time_candidates, wrap_pi, CbBounds, Choice, GroundPoint,
    JointSolution, JointTarget, LongitudeRate, OldArrival, Pass, PhaseCandidate,
};

#[cfg(test)]
pub(crate) mod test_support {
    use super::phase::{Amounts, OldTrajectory, TrackSample};

    /// A synthetic old track: mean motion rising by 4 % from n0 as the orbit decays, the node
    /// drifting at a fixed rate, the energy falling; `k` samples up to the terminal point.
    pub(crate) fn synthetic_old(cb1: f64, cb2: f64, swap_frac: f64) -> OldTrajectory {
        let (n0, growth, raan_rate) = (1.13e-3, 0.04, -1.0e-6);
        let term = 1.2e6;
        let k = 4001;
        let track = (0..k)
            .map(|i| {
                let t = term * i as f64 / (k - 1) as f64;
                TrackSample {
                    t_s: t,
                    u_rad: 0.3 + n0 * t * (1.0 + 0.5 * growth * t / term),
                    raan_rad: 1.0 + raan_rate * t,
                    energy_J_kg: -2.9e7 - 1.0e-2 * t - 1.0e-9 * t * t,
                }
            })
            .collect();
        let p4 = Amounts {
            dt_s: 2.0e4,
            du_rad: 25.0,
            draan_rad: -0.02,
        };
        OldTrajectory::new(cb1, cb2, swap_frac * term, track, p4).unwrap()
    }
}

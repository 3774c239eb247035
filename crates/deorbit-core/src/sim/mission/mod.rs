//! The mission's core parts (docs/mission.md): the pieces the mission simulation steps from
//! outside with the flight software in the loop — the P2 truth orbit, GPS, onboard mean
//! semi-major axis, guidance with its replayed track and the EKF + LQR tracker ([`orbit`]), the
//! D3 dart's attitude plant ([`attitude`]) — and the mission-level figures and checks: the C_b
//! of four booms and the truth's crossings scored against the target and the guidance (the P2
//! closed loop's own [`CrossingMetrics`]).

pub mod attitude;
pub mod orbit;
pub mod score;

pub use crate::sim::p2::metrics::{CrossingMetrics, MaxTrackingError};
pub use crate::sim::p2::tracker::{TrackCommand, Tracker};
pub use attitude::{AttitudeSample, AttitudeStepper};
pub use orbit::{cb_from_boom_lengths, Guidance, OrbitSample, OrbitStepper};

use crate::error::{invalid, Result};
use crate::spacecraft::dart::N_BOOMS;
use crate::spacecraft::drag_device::DragDeviceConfig;
use serde::Serialize;

/// [`cb_from_boom_lengths`] of the four booms' lengths, each checked (`lengths_m[i]` in the
/// boom-length range and within the device's `boom_length_max_m`), the device validated.
pub fn checked_cb_from_boom_lengths(device: &DragDeviceConfig, lengths_m: &[f64]) -> Result<f64> {
    device.validate()?;
    if lengths_m.len() != N_BOOMS {
        return Err(invalid(
            "lengths_m",
            format!(
                "must hold the {N_BOOMS} boom lengths, got {}",
                lengths_m.len()
            ),
        ));
    }
    for (i, l) in lengths_m.iter().enumerate() {
        crate::limits::check_named_as("drag_device.boom_length_m", &format!("lengths_m[{i}]"), *l)?;
        if *l > device.boom_length_max_m {
            return Err(invalid(
                format!("lengths_m[{i}]"),
                format!(
                    "must be <= the device's boom_length_max_m {} m; got {l}",
                    device.boom_length_max_m
                ),
            ));
        }
    }
    Ok(cb_from_boom_lengths(device, lengths_m))
}

/// The truth's crossings of a mission scored as the P2 closed loop scores them: at the de-orbit
/// altitude (if crossed) and at the final altitude (if reached; the truth stops there).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ReentryMetrics {
    pub deorbit_altitude: Option<CrossingMetrics>,
    pub final_altitude: Option<CrossingMetrics>,
}

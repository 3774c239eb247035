//! The D3 mission's success score (Omar & Bevilacqua 2019 §8.2, Fig. 22): four objectives, 100 %
//! in all. The numbers are computed here; the Python layer (`deorbit.analysis.score`) names the
//! items and writes their notes.
//!
//! * the D3 changes the drag area (30 %): the largest ballistic coefficient reached matches the
//!   full-deployment expectation (25 %); the spacecraft de-orbits within the interval (5 %);
//! * the D3 detumbles and stabilises the attitude (20 %): below 1 RPM with the D3 torquers (5 %,
//!   see [`RPM_WEIGHT_PCT`]); velocity vector within 15° (13 %); nadir within 15° (2 %);
//! * rendezvous with a fictitious satellite (20 %): ⌊(210 km − e_track) / 10 km⌋ %, in [0, 20];
//! * de-orbit near the target at 90 km (30 %): ⌊(1900 km − e_target) / 20 km⌋ %, in [0, 30],
//!   less 5 % when the tracking did not reach 120 km and 5 % more when it did not reach 90 km,
//!   never below 0.
//!
//! The figure's attitude items read 3 + 13 + 2 = 18 % while the objective carries 20 %, and both
//! worked examples of the paper (60 % and 95 %) need the full 20 %: "< 1 RPM" is taken as 5 %
//! ([`RPM_WEIGHT_AS_PRINTED_PCT`] scores it as printed). The distances are in km and the angles in
//! degrees, the paper's units (the score's own inputs, as `deorbit score` reads them).

use crate::error::{invalid, Result};
use serde::{Deserialize, Serialize};

pub const CB_WEIGHT_PCT: f64 = 25.0;
pub const INTERVAL_WEIGHT_PCT: f64 = 5.0;
pub const RPM_WEIGHT_PCT: f64 = 5.0;
pub const RPM_WEIGHT_AS_PRINTED_PCT: f64 = 3.0;
pub const VELOCITY_WEIGHT_PCT: f64 = 13.0;
pub const NADIR_WEIGHT_PCT: f64 = 2.0;
pub const ALIGNMENT_LIMIT_DEG: f64 = 15.0;
pub const RDV_START_KM: f64 = 210.0;
pub const RDV_STEP_KM: f64 = 10.0;
pub const RDV_MAX_PCT: f64 = 20.0;
pub const TGT_START_KM: f64 = 1900.0;
pub const TGT_STEP_KM: f64 = 20.0;
pub const TGT_MAX_PCT: f64 = 30.0;
pub const TRACKING_PENALTY_PCT: f64 = 5.0;
/// How close the largest C_b reached must be to the full-deployment value ("corresponds").
pub const CB_TOLERANCE_FRACTION: f64 = 0.05;

/// What a mission achieved; None = not known (the item scores 0).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionOutcome {
    pub cb_max_m2_kg: Option<f64>,
    pub cb_expected_m2_kg: Option<f64>,
    pub deorbited_in_interval: Option<bool>,
    pub detumbled_below_1rpm: Option<bool>,
    pub velocity_alignment_error_deg: Option<f64>,
    pub nadir_error_deg: Option<f64>,
    pub tracking_error_km: Option<f64>,
    pub target_error_km_at_90km: Option<f64>,
    pub tracking_held_to_120km: Option<bool>,
    pub tracking_held_to_90km: Option<bool>,
}

/// The score of each item (percent; 0 when not reported) and the total.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MissionScore {
    pub cb_pct: f64,
    pub interval_pct: f64,
    pub rpm_pct: f64,
    pub velocity_pct: f64,
    pub nadir_pct: f64,
    pub rendezvous_pct: f64,
    pub target_pct: f64,
    pub total_pct: f64,
}

impl MissionOutcome {
    /// Every number finite and >= 0, each error naming its field; tracking held to 90 km needs it
    /// held to 120 km.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("cb_max_m2_kg", self.cb_max_m2_kg),
            ("cb_expected_m2_kg", self.cb_expected_m2_kg),
            (
                "velocity_alignment_error_deg",
                self.velocity_alignment_error_deg,
            ),
            ("nadir_error_deg", self.nadir_error_deg),
            ("tracking_error_km", self.tracking_error_km),
            ("target_error_km_at_90km", self.target_error_km_at_90km),
        ] {
            if let Some(v) = value {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(invalid(
                        name,
                        format!("must be a finite number >= 0, got {v}"),
                    ));
                }
            }
        }
        if self.tracking_held_to_90km == Some(true) && self.tracking_held_to_120km == Some(false) {
            return Err(invalid(
                "tracking_held_to_90km",
                "true needs tracking_held_to_120km true as well",
            ));
        }
        Ok(())
    }
}

/// 1 % per full 10 km below 210 km, between 0 and 20 %.
pub fn rendezvous_pct(tracking_error_km: f64) -> f64 {
    ((RDV_START_KM - tracking_error_km) / RDV_STEP_KM)
        .floor()
        .clamp(0.0, RDV_MAX_PCT)
}

/// 1 % per full 20 km below 1900 km (at most 30 %), less 5 % per tracking altitude not reached,
/// never below 0.
pub fn target_pct(target_error_km: f64, held_to_120km: bool, held_to_90km: bool) -> f64 {
    let steps = ((TGT_START_KM - target_error_km) / TGT_STEP_KM)
        .floor()
        .clamp(0.0, TGT_MAX_PCT);
    let penalty = TRACKING_PENALTY_PCT
        * (f64::from(u8::from(!held_to_120km)) + f64::from(u8::from(!held_to_90km)));
    (steps - penalty).max(0.0)
}

/// Each item's score and the total (percent), `rpm_weight_pct` the weight of "< 1 RPM" and
/// `cb_tolerance_fraction` how close the largest C_b must be to the expected one.
pub fn score(
    o: &MissionOutcome,
    rpm_weight_pct: f64,
    cb_tolerance_fraction: f64,
) -> Result<MissionScore> {
    o.validate()?;
    for (name, v) in [
        ("rpm_weight_pct", rpm_weight_pct),
        ("cb_tolerance_fraction", cb_tolerance_fraction),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(
                name,
                format!("must be a finite number >= 0, got {v}"),
            ));
        }
    }
    let flag = |weight: f64, v: Option<bool>| if v == Some(true) { weight } else { 0.0 };
    let within = |weight: f64, e: Option<f64>| match e {
        Some(e) if e <= ALIGNMENT_LIMIT_DEG => weight,
        _ => 0.0,
    };
    let cb_pct = match (o.cb_max_m2_kg, o.cb_expected_m2_kg) {
        (Some(max), Some(expected))
            if (max - expected).abs() <= cb_tolerance_fraction * expected =>
        {
            CB_WEIGHT_PCT
        }
        _ => 0.0,
    };
    let s = MissionScore {
        cb_pct,
        interval_pct: flag(INTERVAL_WEIGHT_PCT, o.deorbited_in_interval),
        rpm_pct: flag(rpm_weight_pct, o.detumbled_below_1rpm),
        velocity_pct: within(VELOCITY_WEIGHT_PCT, o.velocity_alignment_error_deg),
        nadir_pct: within(NADIR_WEIGHT_PCT, o.nadir_error_deg),
        rendezvous_pct: o.tracking_error_km.map(rendezvous_pct).unwrap_or(0.0),
        target_pct: o
            .target_error_km_at_90km
            .map(|e| {
                target_pct(
                    e,
                    o.tracking_held_to_120km == Some(true),
                    o.tracking_held_to_90km == Some(true),
                )
            })
            .unwrap_or(0.0),
        total_pct: 0.0,
    };
    // summed per objective, then the objectives, in the order the score lists them
    let total = (s.cb_pct + s.interval_pct)
        + (s.rpm_pct + s.velocity_pct + s.nadir_pct)
        + s.rendezvous_pct
        + s.target_pct;
    Ok(MissionScore {
        total_pct: total,
        ..s
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_s_worked_examples_and_the_bounds() {
        // every objective met: 100 %
        let all = MissionOutcome {
            cb_max_m2_kg: Some(0.1),
            cb_expected_m2_kg: Some(0.1),
            deorbited_in_interval: Some(true),
            detumbled_below_1rpm: Some(true),
            velocity_alignment_error_deg: Some(10.0),
            nadir_error_deg: Some(5.0),
            tracking_error_km: Some(5.0),
            target_error_km_at_90km: Some(10.0),
            tracking_held_to_120km: Some(true),
            tracking_held_to_90km: Some(true),
        };
        assert_eq!(
            score(&all, RPM_WEIGHT_PCT, CB_TOLERANCE_FRACTION)
                .unwrap()
                .total_pct,
            100.0
        );
        assert_eq!(rendezvous_pct(0.0), 20.0);
        assert_eq!(rendezvous_pct(205.0), 0.0);
        assert_eq!(rendezvous_pct(1e6), 0.0);
        assert_eq!(target_pct(1300.0, true, false), 25.0);
        assert_eq!(target_pct(1890.0, false, false), 0.0);
        let e = score(
            &MissionOutcome {
                tracking_error_km: Some(f64::NAN),
                ..Default::default()
            },
            RPM_WEIGHT_PCT,
            CB_TOLERANCE_FRACTION,
        )
        .unwrap_err();
        assert!(e.to_string().contains("tracking_error_km"), "{e}");
        assert_eq!(
            score(&MissionOutcome::default(), 5.0, 0.05)
                .unwrap()
                .total_pct,
            0.0
        );
    }
}

//! Local orbital frames. Each returns the rotation FRAME <- GCRF whose rows are the frame's axes
//! expressed in GCRF. Errors on degenerate (r ∥ v or zero) states.
//!
//! * LVLH_P1 (P1, SPEC A.1): z = −r̂ (nadir), y = −ĥ, x = y × z.
//! * LVLH_P2 (P2, SPEC B.9): x = r̂ (zenith), z = ĥ, y = z × x.
//! * RSW: R = r̂, W = ĥ, S = W × R (identical axes to LVLH_P2, kept as its own name).

use crate::error::Result;
use crate::{Matrix3, Vector3};

pub fn dcm_lvlh_p1_gcrf(_r_gcrf_m: &Vector3, _v_gcrf_m_s: &Vector3) -> Result<Matrix3> {
    todo!()
}

pub fn dcm_lvlh_p2_gcrf(_r_gcrf_m: &Vector3, _v_gcrf_m_s: &Vector3) -> Result<Matrix3> {
    todo!()
}

pub fn dcm_rsw_gcrf(_r_gcrf_m: &Vector3, _v_gcrf_m_s: &Vector3) -> Result<Matrix3> {
    todo!()
}

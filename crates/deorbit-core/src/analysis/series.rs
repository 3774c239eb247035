//! Derived series of a sampled trajectory: osculating elements with perigee and apogee
//! altitudes, and the "energy" semi-major axis (docs/models.md#keplerian-elements).

use crate::constants::{MU_EARTH_M3_S2, R_EARTH_EQ_M};
use crate::dynamics::forces::pole_gcrf;
use crate::environment::gravity::{Gravity, GravityModel};
use crate::error::{invalid, Result};
use crate::frames::{KeplerElements, TerrestrialFrame};
use crate::time::Epoch;
use crate::Vector3;

/// Osculating elements of one sample: a (m), e, i, Ω, ω, ν (rad), perigee and apogee altitudes
/// above the equatorial radius (m). NaN for a state with no elements (e.g. r = 0).
pub type ElementsRow = [f64; 8];

/// Column names of [`ElementsRow`].
pub const ELEMENT_COLUMNS: [&str; 8] = [
    "a_m",
    "e",
    "i_rad",
    "raan_rad",
    "argp_rad",
    "ta_rad",
    "perigee_alt_m",
    "apogee_alt_m",
];

fn check_shapes(r: &[[f64; 3]], v: &[[f64; 3]]) -> Result<()> {
    if r.len() != v.len() {
        return Err(invalid("r", "r and v must have the same number of rows"));
    }
    Ok(())
}

/// Osculating elements (two-body, μ of the Earth) of every sample.
pub fn elements_series(r: &[[f64; 3]], v: &[[f64; 3]]) -> Result<Vec<ElementsRow>> {
    check_shapes(r, v)?;
    Ok(r.iter()
        .zip(v)
        .map(|(r, v)| {
            match KeplerElements::from_state(&Vector3::from(*r), &Vector3::from(*v), MU_EARTH_M3_S2)
            {
                Ok(el) => [
                    el.a_m,
                    el.e,
                    el.i_rad,
                    el.raan_rad,
                    el.argp_rad,
                    el.ta_rad,
                    el.perigee_radius_m() - R_EARTH_EQ_M,
                    el.apogee_radius_m() - R_EARTH_EQ_M,
                ],
                Err(_) => [f64::NAN; 8],
            }
        })
        .collect())
}

/// "Energy" semi-major axis a_E = −μ / (2E), E = v²/2 + U_J2 with J2 about the true pole: constant
/// under gravity alone, so it shows only what thrust and drag do (P1 Fig 6's staircase).
pub fn energy_semi_major_axis_series(
    epoch: &Epoch,
    t_s: &[f64],
    r: &[[f64; 3]],
    v: &[[f64; 3]],
) -> Result<Vec<f64>> {
    check_shapes(r, v)?;
    if t_s.len() != r.len() {
        return Err(invalid(
            "t_s",
            "t, r and v must have the same number of rows",
        ));
    }
    let g = Gravity::new(GravityModel::J2);
    let mut frame = TerrestrialFrame::new(true);
    Ok((0..t_s.len())
        .map(|k| {
            let pole = pole_gcrf(&frame.dcm_itrf_gcrf(&epoch.plus_seconds(t_s[k])));
            let rv = Vector3::from(r[k]);
            let vv = Vector3::from(v[k]);
            let e = 0.5 * vv.norm_squared() + g.potential(&rv, &pole);
            -MU_EARTH_M3_S2 / (2.0 * e)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_equatorial_orbit_and_shape_errors() {
        let a = 7.0e6;
        let vc = (MU_EARTH_M3_S2 / a).sqrt();
        let rows = elements_series(&[[a, 0.0, 0.0]], &[[0.0, vc, 0.0]]).unwrap();
        assert!((rows[0][0] - a).abs() < 1e-6 && rows[0][1] < 1e-12);
        assert!((rows[0][6] - (a - R_EARTH_EQ_M)).abs() < 1e-6);
        assert!(elements_series(&[[a, 0.0, 0.0]], &[]).is_err());
        let bad = elements_series(&[[0.0; 3]], &[[0.0; 3]]).unwrap();
        assert!(bad[0][0].is_nan());
        let e = Epoch::from_iso("2018-01-01").unwrap();
        let ae =
            energy_semi_major_axis_series(&e, &[0.0], &[[a, 0.0, 0.0]], &[[0.0, vc, 0.0]]).unwrap();
        // J2 at the equator lowers the potential: a_E differs from a by O(J2 R²/a) ≈ 6 km
        assert!((ae[0] - a).abs() < 1.0e4, "{}", ae[0]);
        assert!(
            energy_semi_major_axis_series(&e, &[], &[[a, 0.0, 0.0]], &[[0.0, vc, 0.0]]).is_err()
        );
    }
}

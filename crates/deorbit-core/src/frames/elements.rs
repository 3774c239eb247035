//! Classical Keplerian elements <-> Cartesian state.
//!
//! Angles are returned in [0, 2π) (inclination in [0, π]). Special cases follow the usual
//! conventions (Vallado, *Fundamentals of Astrodynamics and Applications*, §2.5):
//! * circular (e < 1e-11): argp = 0 and the true anomaly is the argument of latitude
//!   (measured from the ascending node);
//! * equatorial (i < 1e-11 or > π − 1e-11): raan = 0 and argp is the longitude of periapsis
//!   (measured from the x axis);
//! * circular equatorial: raan = argp = 0 and the true anomaly is the true longitude.

use crate::error::{check_positive, check_range, invalid, Result};
use crate::Vector3;
use std::f64::consts::{PI, TAU};

/// Below this eccentricity / inclination (rad) the orbit is treated as circular / equatorial.
const SMALL: f64 = 1e-11;

/// Osculating classical elements (angles in rad, a in m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeplerElements {
    pub a_m: f64,
    pub e: f64,
    pub i_rad: f64,
    pub raan_rad: f64,
    pub argp_rad: f64,
    /// True anomaly.
    pub ta_rad: f64,
}

/// Angle in [0, 2π).
fn wrap(x: f64) -> f64 {
    let w = x.rem_euclid(TAU);
    if w >= TAU {
        0.0
    } else {
        w
    }
}

/// Angle between two vectors, robust at 0 and π.
fn angle(a: &Vector3, b: &Vector3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Eccentric anomaly from the mean anomaly (elliptic Kepler equation, Newton's method).
/// Returns E in [0, 2π). `e` outside [0, 1) or non-finite input gives `m_rad` unchanged (wrapped).
pub fn eccentric_from_mean_anomaly(m_rad: f64, e: f64) -> f64 {
    if !(m_rad.is_finite() && e.is_finite() && (0.0..1.0).contains(&e)) {
        return if m_rad.is_finite() { wrap(m_rad) } else { 0.0 };
    }
    let m = wrap(m_rad);
    // Start at E = π for high eccentricity (always converges), else at M + e sin M.
    let mut big_e = if e > 0.8 { PI } else { m + e * m.sin() };
    for _ in 0..50 {
        let (s, c) = big_e.sin_cos();
        let f = big_e - e * s - m;
        let step = f / (1.0 - e * c);
        big_e -= step;
        if step.abs() < 1e-15 * (1.0 + big_e.abs()) {
            break;
        }
    }
    wrap(big_e)
}

/// True anomaly in [0, 2π) of a mean anomaly `m_rad` given from outside the core: `e` in [0, 1)
/// (`eccentricity`) and `m_rad` within `elements.angle_rad` (limits.rs) are checked.
pub fn true_from_mean_anomaly_checked(e: f64, m_rad: f64) -> Result<f64> {
    if !(0.0..1.0).contains(&e) {
        return Err(invalid(
            "eccentricity",
            format!("must be in [0, 1), got {e}"),
        ));
    }
    crate::limits::check_named_as("elements.angle_rad", "m_rad", m_rad)?;
    Ok(true_from_eccentric_anomaly(
        eccentric_from_mean_anomaly(m_rad, e),
        e,
    ))
}

/// Mean anomaly from the eccentric anomaly, in [0, 2π).
pub fn mean_from_eccentric_anomaly(e_anom_rad: f64, e: f64) -> f64 {
    wrap(e_anom_rad - e * e_anom_rad.sin())
}

/// True anomaly from the eccentric anomaly (elliptic), in [0, 2π).
pub fn true_from_eccentric_anomaly(e_anom_rad: f64, e: f64) -> f64 {
    let (s, c) = e_anom_rad.sin_cos();
    wrap(((1.0 - e * e).max(0.0).sqrt() * s).atan2(c - e))
}

/// Eccentric anomaly from the true anomaly (elliptic), in [0, 2π).
pub fn eccentric_from_true_anomaly(ta_rad: f64, e: f64) -> f64 {
    let (s, c) = ta_rad.sin_cos();
    wrap(((1.0 - e * e).max(0.0).sqrt() * s).atan2(e + c))
}

impl KeplerElements {
    /// From a Cartesian state (any inertial frame). Handles circular/equatorial cases with the usual
    /// conventions (argp = 0 for e ≈ 0; raan = 0 for i ≈ 0). Errors on non-elliptic or degenerate states.
    pub fn from_state(r_m: &Vector3, v_m_s: &Vector3, mu: f64) -> Result<KeplerElements> {
        check_positive("mu", mu)?;
        if !(r_m.iter().chain(v_m_s.iter()).all(|c| c.is_finite())) {
            return Err(invalid("r_m/v_m_s", "state components must be finite"));
        }
        let r = r_m.norm();
        if r <= 0.0 {
            return Err(invalid("r_m", "position must be non-zero"));
        }
        let h = r_m.cross(v_m_s);
        let hn = h.norm();
        if hn <= 1e-12 * r * v_m_s.norm() || hn == 0.0 {
            return Err(invalid(
                "v_m_s",
                "velocity must be non-zero and not parallel to the position",
            ));
        }
        let energy = v_m_s.norm_squared() / 2.0 - mu / r;
        if energy >= 0.0 {
            return Err(invalid(
                "v_m_s",
                format!("orbit must be elliptic (specific energy {energy} J/kg >= 0)"),
            ));
        }
        let a = -mu / (2.0 * energy);
        let e_vec = v_m_s.cross(&h) / mu - r_m / r;
        let e = e_vec.norm();
        if e >= 1.0 {
            return Err(invalid(
                "v_m_s",
                format!("orbit must be elliptic (e = {e})"),
            ));
        }
        let i = angle(&h, &Vector3::z());
        let node = Vector3::z().cross(&h); // |node| = hn sin i
        let circular = e < SMALL;
        let equatorial = !(SMALL..=PI - SMALL).contains(&i);
        let (raan, argp, ta);
        if !equatorial {
            raan = wrap(node.y.atan2(node.x));
            if !circular {
                argp = signed_angle(&node, &e_vec, &h);
                ta = signed_angle(&e_vec, r_m, &h);
            } else {
                argp = 0.0;
                ta = signed_angle(&node, r_m, &h);
            }
        } else {
            raan = 0.0;
            // Angles in the equatorial plane from the x axis, positive in the sense of motion.
            if !circular {
                argp = signed_angle(&Vector3::x(), &e_vec, &h);
                ta = signed_angle(&e_vec, r_m, &h);
            } else {
                argp = 0.0;
                ta = signed_angle(&Vector3::x(), r_m, &h);
            }
        }
        Ok(KeplerElements {
            a_m: a,
            e,
            i_rad: i,
            raan_rad: raan,
            argp_rad: argp,
            ta_rad: ta,
        })
    }

    /// To a Cartesian state. Errors on a <= 0, e outside [0, 1).
    pub fn to_state(&self, mu: f64) -> Result<(Vector3, Vector3)> {
        check_positive("mu", mu)?;
        check_positive("a_m", self.a_m)?;
        if !(self.e.is_finite() && (0.0..1.0).contains(&self.e)) {
            return Err(invalid("e", format!("must be in [0, 1), got {}", self.e)));
        }
        check_range("i_rad", self.i_rad, 0.0, PI)?;
        for (name, v) in [
            ("raan_rad", self.raan_rad),
            ("argp_rad", self.argp_rad),
            ("ta_rad", self.ta_rad),
        ] {
            if !v.is_finite() {
                return Err(invalid(name, format!("must be finite, got {v}")));
            }
        }
        let p = self.a_m * (1.0 - self.e * self.e);
        let (st, ct) = self.ta_rad.sin_cos();
        let r = p / (1.0 + self.e * ct);
        let r_pqw = Vector3::new(r * ct, r * st, 0.0);
        let k = (mu / p).sqrt();
        let v_pqw = Vector3::new(-k * st, k * (self.e + ct), 0.0);
        let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), self.raan_rad)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), self.i_rad)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), self.argp_rad);
        Ok((rot * r_pqw, rot * v_pqw))
    }

    /// [`KeplerElements::to_state`] of elements given from outside the core (a binding): the
    /// semi-major axis and every angle are first checked against `elements.a_m` and
    /// `elements.angle_rad` (limits.rs), each error naming its argument.
    pub fn to_state_checked(&self, mu: f64) -> Result<(Vector3, Vector3)> {
        crate::limits::check_named_as("elements.a_m", "a_m", self.a_m)?;
        for (name, x) in [
            ("i_rad", self.i_rad),
            ("raan_rad", self.raan_rad),
            ("argp_rad", self.argp_rad),
            ("ta_rad", self.ta_rad),
        ] {
            crate::limits::check_named_as("elements.angle_rad", name, x)?;
        }
        self.to_state(mu)
    }

    /// Mean anomaly from the true anomaly (elliptic).
    pub fn mean_anomaly_rad(&self) -> f64 {
        mean_from_eccentric_anomaly(eccentric_from_true_anomaly(self.ta_rad, self.e), self.e)
    }

    /// Elements with the true anomaly computed from a mean anomaly (Kepler's equation, Newton).
    pub fn with_mean_anomaly(self, m_rad: f64) -> KeplerElements {
        let big_e = eccentric_from_mean_anomaly(m_rad, self.e);
        KeplerElements {
            ta_rad: true_from_eccentric_anomaly(big_e, self.e),
            ..self
        }
    }
    /// Argument of latitude u = argp + ta.
    pub fn arg_of_latitude_rad(&self) -> f64 {
        self.argp_rad + self.ta_rad
    }
    pub fn perigee_radius_m(&self) -> f64 {
        self.a_m * (1.0 - self.e)
    }
    pub fn apogee_radius_m(&self) -> f64 {
        self.a_m * (1.0 + self.e)
    }
}

/// Angle from `a` to `b` about the axis `n` (right-handed), in [0, 2π).
fn signed_angle(a: &Vector3, b: &Vector3, n: &Vector3) -> f64 {
    let c = a.cross(b);
    let s = c.dot(&n.normalize());
    wrap(s.atan2(a.dot(b)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::MU_EARTH_M3_S2;

    /// The field and the limit key of an out-of-bound error.
    fn refused(e: crate::DeorbitError) -> (String, &'static str) {
        match e {
            crate::DeorbitError::InvalidInput {
                field,
                bound: Some(b),
                ..
            } => (field, b.limit),
            other => panic!("not a bound error: {other}"),
        }
    }

    #[test]
    fn checked_conversions_take_their_bounds_from_the_limits() {
        let el = KeplerElements {
            a_m: 7.0e6,
            e: 0.01,
            i_rad: 0.9,
            raan_rad: 0.1,
            argp_rad: 0.2,
            ta_rad: 0.3,
        };
        assert_eq!(
            el.to_state_checked(MU_EARTH_M3_S2).unwrap(),
            el.to_state(MU_EARTH_M3_S2).unwrap()
        );
        let a = crate::limits::limit("elements.a_m");
        let small = KeplerElements {
            a_m: 0.5 * a.lo,
            ..el
        };
        assert_eq!(
            refused(small.to_state_checked(MU_EARTH_M3_S2).unwrap_err()),
            ("a_m".to_string(), "elements.a_m")
        );
        let turns = crate::limits::limit("elements.angle_rad").hi;
        let spun = KeplerElements {
            ta_rad: 1.5 * turns,
            ..el
        };
        assert_eq!(
            refused(spun.to_state_checked(MU_EARTH_M3_S2).unwrap_err()),
            ("ta_rad".to_string(), "elements.angle_rad")
        );
        assert_eq!(
            true_from_mean_anomaly_checked(0.1, 1.0).unwrap(),
            KeplerElements { e: 0.1, ..el }
                .with_mean_anomaly(1.0)
                .ta_rad
        );
        assert_eq!(
            refused(true_from_mean_anomaly_checked(0.1, -1.5 * turns).unwrap_err()),
            ("m_rad".to_string(), "elements.angle_rad")
        );
        assert!(true_from_mean_anomaly_checked(1.0, 0.0).is_err());
    }

    #[test]
    fn kepler_equation_vallado_example_2_1() {
        // Vallado Example 2-1: M = 235.4 deg, e = 0.4 -> E = 220.512 074 767 522 deg.
        let big_e = eccentric_from_mean_anomaly(235.4_f64.to_radians(), 0.4);
        assert!((big_e.to_degrees() - 220.512_074_767_522).abs() < 1e-9);
        assert!((mean_from_eccentric_anomaly(big_e, 0.4).to_degrees() - 235.4).abs() < 1e-10);
    }

    #[test]
    fn kepler_equation_residual_is_tiny_for_all_eccentricities() {
        for &e in &[0.0, 1e-6, 0.1, 0.5, 0.9, 0.99, 0.999_999] {
            for k in 0..64 {
                let m = k as f64 * TAU / 64.0;
                let big_e = eccentric_from_mean_anomaly(m, e);
                let resid = wrap(big_e - e * big_e.sin() - m + PI) - PI;
                assert!(resid.abs() < 1e-12, "e={e} M={m}: {resid}");
            }
        }
    }

    #[test]
    fn special_cases_follow_the_conventions() {
        let mu = MU_EARTH_M3_S2;
        // Circular inclined: argp = 0, ta = argument of latitude.
        let el = KeplerElements {
            a_m: 7.0e6,
            e: 0.0,
            i_rad: 0.9,
            raan_rad: 1.0,
            argp_rad: 0.0,
            ta_rad: 2.0,
        };
        let (r, v) = el.to_state(mu).unwrap();
        let back = KeplerElements::from_state(&r, &v, mu).unwrap();
        assert!(back.e < 1e-12 && back.argp_rad == 0.0);
        assert!((back.ta_rad - 2.0).abs() < 1e-12 && (back.raan_rad - 1.0).abs() < 1e-12);
        // Elliptic equatorial: raan = 0, argp = longitude of periapsis.
        let el = KeplerElements {
            a_m: 8.0e6,
            e: 0.1,
            i_rad: 0.0,
            raan_rad: 0.0,
            argp_rad: 0.5,
            ta_rad: 1.5,
        };
        let (r, v) = el.to_state(mu).unwrap();
        let back = KeplerElements::from_state(&r, &v, mu).unwrap();
        assert!(back.raan_rad == 0.0 && (back.argp_rad - 0.5).abs() < 1e-12);
        assert!((back.ta_rad - 1.5).abs() < 1e-12);
        // Circular equatorial: ta = true longitude.
        let r = Vector3::new(0.0, -7.0e6, 0.0);
        let v = Vector3::new((mu / 7.0e6).sqrt(), 0.0, 0.0);
        let back = KeplerElements::from_state(&r, &v, mu).unwrap();
        assert!(
            (back.ta_rad - 1.5 * PI).abs() < 1e-12 && back.raan_rad == 0.0 && back.argp_rad == 0.0
        );
    }

    #[test]
    fn invalid_states_and_elements_error() {
        let mu = MU_EARTH_M3_S2;
        let r = Vector3::new(7.0e6, 0.0, 0.0);
        assert!(KeplerElements::from_state(&r, &Vector3::new(0.0, 12e3, 0.0), mu).is_err()); // hyperbolic
        assert!(KeplerElements::from_state(&r, &Vector3::new(10.0, 0.0, 0.0), mu).is_err()); // radial
        assert!(KeplerElements::from_state(&Vector3::zeros(), &r, mu).is_err());
        assert!(KeplerElements::from_state(&r, &Vector3::new(0.0, 7e3, 0.0), -1.0).is_err());
        let good = KeplerElements {
            a_m: 7.0e6,
            e: 0.01,
            i_rad: 1.0,
            raan_rad: 0.0,
            argp_rad: 0.0,
            ta_rad: 0.0,
        };
        assert!(KeplerElements { e: 1.0, ..good }.to_state(mu).is_err());
        assert!(KeplerElements { a_m: -1.0, ..good }.to_state(mu).is_err());
        assert!(KeplerElements { i_rad: 4.0, ..good }.to_state(mu).is_err());
        assert!(KeplerElements {
            ta_rad: f64::NAN,
            ..good
        }
        .to_state(mu)
        .is_err());
        assert!(good.with_mean_anomaly(f64::NAN).ta_rad.is_finite());
    }

    #[test]
    fn mean_anomaly_round_trip() {
        let el = KeplerElements {
            a_m: 7.0e6,
            e: 0.3,
            i_rad: 1.0,
            raan_rad: 0.2,
            argp_rad: 0.3,
            ta_rad: 0.0,
        };
        for k in 0..37 {
            let m = k as f64 * 0.17;
            let el2 = el.with_mean_anomaly(m);
            assert!((el2.mean_anomaly_rad() - wrap(m)).abs() < 1e-12);
        }
        // At periapsis and apoapsis M = ta.
        assert_eq!(el.with_mean_anomaly(0.0).ta_rad, 0.0);
        assert!((el.with_mean_anomaly(PI).ta_rad - PI).abs() < 1e-14);
    }
}

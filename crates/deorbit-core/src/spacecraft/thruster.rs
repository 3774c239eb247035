//! Electric thrusters of P1 Table 1 (docs/models.md#p1-thruster-catalogue), engine on-time bookkeeping and the two thrust
//! direction models.
//!
//! Catalogue tags and values (thrust, power, Isp, engine mass) are P1 Table 1. Notes:
//! * `cat`: Table 1 gives the mass as "< 1000 g"; the catalogue stores 1.0 kg as an upper bound.
//! * Lifetimes: P1 quotes ≈ 650 h for the electrospray engine (§IV); the other engines have no
//!   stated lifetime (`None`). A lifetime is only enforced when the caller asks for it
//!   (`ThrusterState::record_firing(.., enforce_lifetime = true)`).
//! * Engine mass is not added to the spacecraft mass (P1 gives only the 3.5 kg total;
//!   docs/models.md#propellant-and-power).

use crate::constants::G0_M_S2;
use crate::error::{check_positive, invalid, Result};
use crate::{Matrix3, Vector3};

/// Catalogue tags, in Table 1 order.
pub const THRUSTER_TAGS: [&str; 5] = ["electrospray", "uppt", "hall", "cat", "ucat"];

/// An electric thruster (SI units). Build with [`Thruster::new`] (validated) or
/// [`Thruster::from_tag`]; the fields are public plain data, [`Thruster::validate`] re-checks them.
#[derive(Clone, Debug, PartialEq)]
pub struct Thruster {
    pub name: String,
    pub thrust_N: f64,
    pub isp_s: f64,
    pub power_W: f64,
    pub mass_kg: f64,
    /// Rated engine lifetime (s of on-time), if known.
    pub lifetime_s: Option<f64>,
}

impl Thruster {
    /// User-defined thruster. Thrust and Isp must be > 0; power and mass >= 0; a lifetime, if
    /// given, > 0. All finite.
    pub fn new(
        name: impl Into<String>,
        thrust_N: f64,
        isp_s: f64,
        power_W: f64,
        mass_kg: f64,
        lifetime_s: Option<f64>,
    ) -> Result<Self> {
        let t = Self {
            name: name.into(),
            thrust_N,
            isp_s,
            power_W,
            mass_kg,
            lifetime_s,
        };
        t.validate()?;
        Ok(t)
    }

    /// Checks the fields (see [`Thruster::new`]).
    pub fn validate(&self) -> Result<()> {
        check_positive("thruster.thrust_N", self.thrust_N)?;
        check_positive("thruster.isp_s", self.isp_s)?;
        for (field, v) in [
            ("thruster.power_W", self.power_W),
            ("thruster.mass_kg", self.mass_kg),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(
                    field,
                    format!("must be a finite number >= 0, got {v}"),
                ));
            }
        }
        if let Some(l) = self.lifetime_s {
            check_positive("thruster.lifetime_s", l)?;
        }
        Ok(())
    }

    /// Catalogue engine by tag (`electrospray`, `uppt`, `hall`, `cat`, `ucat`; case-insensitive).
    pub fn from_tag(tag: &str) -> Result<Self> {
        const H: f64 = crate::constants::HOUR_S;
        // (name, thrust N, power W, Isp s, engine mass kg, lifetime s)
        let (name, thrust_N, power_W, isp_s, mass_kg, lifetime_s) =
            match tag.to_ascii_lowercase().as_str() {
                "electrospray" => ("electrospray", 1.8e-3, 25.0, 1500.0, 1.4, Some(650.0 * H)),
                "uppt" => ("uppt", 0.04e-3, 2.0, 600.0, 0.28, None),
                "hall" => ("hall", 0.1e-3, 3.0, 1500.0, 1.0, None),
                "cat" => ("cat", 0.5e-3, 50.0, 400.0, 1.0, None),
                "ucat" => ("ucat", 0.05e-3, 0.1, 2000.0, 0.2, None),
                _ => {
                    return Err(invalid(
                        "thruster",
                        format!("unknown tag {tag:?}; allowed: {}", THRUSTER_TAGS.join(", ")),
                    ))
                }
            };
        Self::new(name, thrust_N, isp_s, power_W, mass_kg, lifetime_s)
    }

    /// All catalogue engines, Table 1 order.
    pub fn catalogue() -> Vec<Thruster> {
        THRUSTER_TAGS
            .iter()
            .map(|t| Self::from_tag(t).expect("catalogue entry"))
            .collect()
    }

    /// Propellant mass flow while ON, ṁ = T / (Isp g0) (kg/s).
    pub fn mass_flow_kg_s(&self) -> f64 {
        self.thrust_N / (self.isp_s * G0_M_S2)
    }
}

/// Accumulated engine on-time and whether the rated lifetime is used up.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ThrusterState {
    pub on_time_s: f64,
    pub exhausted: bool,
}

impl ThrusterState {
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether the engine may fire (not exhausted).
    pub fn available(&self) -> bool {
        !self.exhausted
    }

    /// Records `dt_s` seconds (>= 0; negative or non-finite values count as 0) of commanded ON
    /// time and returns the seconds actually fired. With `enforce_lifetime` and a rated lifetime,
    /// firing stops when the on-time reaches the lifetime, and the engine becomes exhausted.
    pub fn record_firing(&mut self, thruster: &Thruster, dt_s: f64, enforce_lifetime: bool) -> f64 {
        if self.exhausted || !(dt_s.is_finite() && dt_s > 0.0) {
            return 0.0;
        }
        let mut fired = dt_s;
        if enforce_lifetime {
            if let Some(life) = thruster.lifetime_s {
                let left = (life - self.on_time_s).max(0.0);
                if fired >= left {
                    fired = left;
                    self.exhausted = true;
                }
            }
        }
        self.on_time_s += fired;
        fired
    }

    /// Propellant used so far (kg), on-time × ṁ.
    pub fn propellant_used_kg(&self, thruster: &Thruster) -> f64 {
        self.on_time_s * thruster.mass_flow_kg_s()
    }

    /// Remaining rated on-time (s), `None` if the engine has no rated lifetime.
    pub fn remaining_lifetime_s(&self, thruster: &Thruster) -> Option<f64> {
        thruster.lifetime_s.map(|l| (l - self.on_time_s).max(0.0))
    }
}

crate::tagged_enum! {
    /// Direction model of the thrust while ON.
    pub enum ThrustModel: "thrust_model" {
        /// Engine on the +x face, force F = −T x̂_B (the default; docs/models.md#thrust-models).
        #[default]
        Physical = "physical",
        /// Idealised: full thrust against the inertial velocity, F = −T v̂ (docs/models.md#thrust-models).
        AntiVelocity = "anti_velocity" | "anti-velocity" | "antivelocity",
    }
}

/// Thrust force in the body frame for the physical model, −T x̂_B (N).
#[inline]
pub fn thrust_force_body_N(thrust_N: f64) -> Vector3 {
    Vector3::new(-thrust_N, 0.0, 0.0)
}

/// Thrust force in GCRF (N) while the engine is ON.
///
/// * `dcm_body_gcrf`: attitude matrix A(q) (GCRF → body), so x̂_B in GCRF is its first row.
/// * `v_gcrf_m_s`: inertial velocity (used by `AntiVelocity`; a zero velocity gives zero force).
pub fn thrust_force_gcrf_N(
    model: ThrustModel,
    thrust_N: f64,
    dcm_body_gcrf: &Matrix3,
    v_gcrf_m_s: &Vector3,
) -> Vector3 {
    match model {
        ThrustModel::Physical => dcm_body_gcrf.transpose() * thrust_force_body_N(thrust_N),
        ThrustModel::AntiVelocity => {
            let v = v_gcrf_m_s.norm();
            if v > 0.0 && v.is_finite() {
                -thrust_N * v_gcrf_m_s / v
            } else {
                Vector3::zeros()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_matches_table_1() {
        let cat = Thruster::catalogue();
        assert_eq!(cat.len(), 5);
        let es = Thruster::from_tag("Electrospray").unwrap();
        assert_eq!(
            (es.thrust_N, es.power_W, es.isp_s, es.mass_kg),
            (1.8e-3, 25.0, 1500.0, 1.4)
        );
        assert_eq!(es.lifetime_s, Some(650.0 * 3600.0));
        let rows = [
            ("uppt", 0.04e-3, 2.0, 600.0, 0.28),
            ("hall", 0.1e-3, 3.0, 1500.0, 1.0),
            ("cat", 0.5e-3, 50.0, 400.0, 1.0),
            ("ucat", 0.05e-3, 0.1, 2000.0, 0.2),
        ];
        for (tag, t, p, isp, m) in rows {
            let th = Thruster::from_tag(tag).unwrap();
            assert_eq!(th.name, tag);
            assert!((th.thrust_N - t).abs() < 1e-15 && th.power_W == p && th.isp_s == isp);
            assert!((th.mass_kg - m).abs() < 1e-12);
            assert_eq!(th.lifetime_s, None);
        }
        assert!(Thruster::from_tag("ion")
            .unwrap_err()
            .to_string()
            .contains("electrospray"));
    }

    #[test]
    fn mass_flow() {
        let es = Thruster::from_tag("electrospray").unwrap();
        let mdot = es.mass_flow_kg_s();
        assert!((mdot - 1.8e-3 / (1500.0 * 9.80665)).abs() < 1e-20);
        // ~8 days of firing uses ≈ 0.085 kg (docs/models.md#propellant-and-power)
        let used = mdot * 8.0 * crate::constants::DAY_S;
        assert!((used - 0.085).abs() < 0.002, "{used}");
    }

    #[test]
    fn user_defined_validation() {
        assert!(Thruster::new("x", 1e-3, 1000.0, 10.0, 0.5, Some(3600.0)).is_ok());
        assert!(Thruster::new("x", 0.0, 1000.0, 10.0, 0.5, None).is_err());
        assert!(Thruster::new("x", 1e-3, -1.0, 10.0, 0.5, None).is_err());
        assert!(Thruster::new("x", 1e-3, 1000.0, -1.0, 0.5, None).is_err());
        assert!(Thruster::new("x", 1e-3, 1000.0, 1.0, f64::NAN, None).is_err());
        assert!(Thruster::new("x", 1e-3, 1000.0, 1.0, 0.0, Some(0.0)).is_err());
    }

    #[test]
    fn lifetime_tracking() {
        let th = Thruster::new("t", 1e-3, 1000.0, 1.0, 0.1, Some(10.0)).unwrap();
        let mut s = ThrusterState::new();
        assert_eq!(s.record_firing(&th, 4.0, true), 4.0);
        assert_eq!(s.record_firing(&th, -1.0, true), 0.0);
        assert_eq!(s.remaining_lifetime_s(&th), Some(6.0));
        assert_eq!(s.record_firing(&th, 8.0, true), 6.0);
        assert!(s.exhausted && !s.available());
        assert_eq!(s.record_firing(&th, 1.0, true), 0.0);
        assert_eq!(s.on_time_s, 10.0);
        assert!((s.propellant_used_kg(&th) - 10.0 * th.mass_flow_kg_s()).abs() < 1e-18);
        // not enforced: on-time accumulates past the rating, never exhausted
        let mut s2 = ThrusterState::new();
        assert_eq!(s2.record_firing(&th, 25.0, false), 25.0);
        assert!(!s2.exhausted);
        assert_eq!(s2.remaining_lifetime_s(&th), Some(0.0));
    }

    #[test]
    fn thrust_direction_models() {
        // Body x axis along GCRF +y: A has first row (0, 1, 0).
        let a = Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let v = Vector3::new(7000.0, 0.0, 1000.0);
        let f = thrust_force_gcrf_N(ThrustModel::Physical, 1.8e-3, &a, &v);
        assert!((f - Vector3::new(0.0, -1.8e-3, 0.0)).norm() < 1e-18);
        let f = thrust_force_gcrf_N(ThrustModel::AntiVelocity, 1.8e-3, &a, &v);
        assert!((f.norm() - 1.8e-3).abs() < 1e-15 && f.dot(&v) < 0.0);
        assert!((f.normalize() + v.normalize()).norm() < 1e-12);
        assert_eq!(
            thrust_force_gcrf_N(ThrustModel::AntiVelocity, 1.0, &a, &Vector3::zeros()),
            Vector3::zeros()
        );
        assert_eq!(
            ThrustModel::from_tag("anti_velocity").unwrap(),
            ThrustModel::AntiVelocity
        );
        assert!(ThrustModel::from_tag("forward").is_err());
    }
}

//! Ballistic coefficient C_b = C_d A / (2 m) (P2 eq 1; docs/models.md#ballistic-coefficient), constant or piecewise constant in time
//! (P2 guidance profiles). Drag acceleration a = −C_b ρ |v∞| v∞.

use crate::error::{invalid, Result};

#[derive(Clone, Debug, PartialEq)]
pub enum BallisticSchedule {
    /// No drag.
    None,
    /// Constant C_b (m^2/kg).
    Constant(f64),
    /// Piecewise constant: `values[k]` holds from `switch_times_s[k-1]` (or −∞) to
    /// `switch_times_s[k]` (or +∞). `switch_times_s` strictly increasing, one shorter than values.
    Piecewise {
        switch_times_s: Vec<f64>,
        values: Vec<f64>,
    },
}

impl BallisticSchedule {
    /// From drag coefficient, area and mass: C_b = Cd A / (2 m).
    pub fn from_cd_area_mass(cd: f64, area_m2: f64, mass_kg: f64) -> Result<BallisticSchedule> {
        if !(cd.is_finite() && cd >= 0.0) {
            return Err(invalid(
                "cd",
                format!("must be a finite number >= 0, got {cd}"),
            ));
        }
        if !(area_m2.is_finite() && area_m2 >= 0.0) {
            return Err(invalid(
                "area_m2",
                format!("must be a finite number >= 0, got {area_m2}"),
            ));
        }
        if !(mass_kg.is_finite() && mass_kg > 0.0) {
            return Err(invalid(
                "mass_kg",
                format!("must be a finite number > 0, got {mass_kg}"),
            ));
        }
        Ok(BallisticSchedule::Constant(cd * area_m2 / (2.0 * mass_kg)))
    }

    /// Piecewise-constant schedule, validated.
    pub fn piecewise(switch_times_s: Vec<f64>, values: Vec<f64>) -> Result<BallisticSchedule> {
        if values.len() != switch_times_s.len() + 1 {
            return Err(invalid(
                "ballistic_schedule",
                "needs exactly one more C_b value than switch times",
            ));
        }
        if values.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(invalid(
                "ballistic_schedule",
                "C_b values must be finite and >= 0 (m^2/kg)",
            ));
        }
        if switch_times_s
            .windows(2)
            .any(|w| w[1] <= w[0] || w[1].is_nan())
            || switch_times_s.iter().any(|t| !t.is_finite())
        {
            return Err(invalid(
                "ballistic_schedule",
                "switch times must be finite and strictly increasing",
            ));
        }
        Ok(BallisticSchedule::Piecewise {
            switch_times_s,
            values,
        })
    }

    /// C_b (m^2/kg) in force at time `t_s` (right-continuous).
    #[inline]
    pub fn at(&self, t_s: f64) -> f64 {
        match self {
            BallisticSchedule::None => 0.0,
            BallisticSchedule::Constant(c) => *c,
            BallisticSchedule::Piecewise {
                switch_times_s,
                values,
            } => {
                let k = switch_times_s.partition_point(|&s| s <= t_s);
                values[k]
            }
        }
    }

    /// Times where C_b jumps (integration breakpoints).
    pub fn discontinuities(&self) -> Vec<f64> {
        match self {
            BallisticSchedule::Piecewise { switch_times_s, .. } => switch_times_s.clone(),
            _ => Vec::new(),
        }
    }

    pub fn is_none(&self) -> bool {
        matches!(self, BallisticSchedule::None)
            || matches!(self, BallisticSchedule::Constant(c) if *c == 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_lookup_and_validation() {
        let s = BallisticSchedule::piecewise(vec![10.0, 20.0], vec![0.1, 0.2, 0.05]).unwrap();
        assert_eq!(s.at(-5.0), 0.1);
        assert_eq!(s.at(10.0), 0.2);
        assert_eq!(s.at(19.9), 0.2);
        assert_eq!(s.at(25.0), 0.05);
        assert!(BallisticSchedule::piecewise(vec![10.0, 5.0], vec![0.1, 0.2, 0.3]).is_err());
        assert!(BallisticSchedule::piecewise(vec![10.0], vec![0.1]).is_err());
        let c = BallisticSchedule::from_cd_area_mass(2.2, 0.05, 2.6).unwrap();
        assert!((c.at(0.0) - 2.2 * 0.05 / 5.2).abs() < 1e-15);
        let e = BallisticSchedule::from_cd_area_mass(2.2, 0.05, 0.0).unwrap_err();
        assert!(e.to_string().contains("mass_kg"));
    }
}

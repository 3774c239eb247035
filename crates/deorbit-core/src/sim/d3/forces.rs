//! The D3 dart's aerodynamics on the force/torque seam ([`ForceModel`]): the facet model of the
//! bus and booms (`DartState::aero_force_torque_body`) in the co-rotating atmosphere, with the
//! density and the boom geometry held over one step (sim/d3/run.rs).

use crate::dynamics::forces::{ForceInput, ForceModel, Wrench};
use crate::spacecraft::dart::DartState;

/// Facet drag of the dart: the force always, the torque about the centre of mass when `torque`.
/// The air-relative velocity uses the input's Earth rotation vector (the frame's, as every other
/// dynamics of the core).
pub struct DartDrag<'a> {
    pub dart: &'a DartState,
    /// Held over the step (evaluated at its start).
    pub rho_kg_m3: f64,
    pub torque: bool,
}

impl ForceModel for DartDrag<'_> {
    fn name(&self) -> &'static str {
        "dart_drag"
    }

    #[inline]
    fn evaluate(&self, x: &ForceInput) -> Wrench {
        let Some(a_bg) = x.dcm_body_gcrf else {
            return Wrench::default();
        };
        let v_rel = x.v_air_gcrf_m_s();
        let (f_aero, t_aero) = self
            .dart
            .aero_force_torque_body(&(a_bg * v_rel), self.rho_kg_m3);
        Wrench {
            accel_gcrf_m_s2: a_bg.transpose() * f_aero / x.mass_kg,
            torque_body_N_m: if self.torque {
                t_aero
            } else {
                Default::default()
            },
            density_kg_m3: self.rho_kg_m3,
            ..Default::default()
        }
    }
}

//! Drag geometry of the spacecraft: a rectangular box (or a constant reference area) and the
//! aerodynamic force and torque in body axes.
//!
//! Box model (docs/models.md#p1-drag-geometry): dimensions (lx, ly, lz) along body x/y/z; the face with normal ±x̂_B has
//! area ly·lz, etc. The projected area seen by the flow along unit v̂ (body axes) of a convex box is
//! A(v̂) = Σ_i A_i |v̂·ê_i|; for the P1 3U (0.3 × 0.1 × 0.1 m) this is
//! A = 0.01·|v̂·x̂_B| + 0.03·(|v̂·ŷ_B| + |v̂·ẑ_B|) m².
//!
//! Force and torque (flat-plate, drag only): each face whose outward normal n̂ faces the flow
//! (n̂·v̂ > 0, v = velocity of the spacecraft relative to the atmosphere) receives
//! F_i = −½ ρ C_d |v|² A_i (n̂·v̂) v̂, applied at the face centre. The torque about the centre of
//! mass is Σ_i (c_i − r_com) × F_i, with c_i the face centre and r_com the CoM offset from the
//! geometric centre. For a box the face terms about the geometric centre cancel exactly
//! (l_i/2 · A_i equals half the volume for every face), so the centre of pressure is the
//! geometric centre and the torque is −r_com × F; the code still sums per face. Lift and shear
//! (tangential momentum exchange) are neglected. A constant-area model applies its force at the
//! geometric centre too, so both models give torque = −r_com × F.

use crate::error::{check_positive, invalid, Result};
use crate::Vector3;

crate::tagged_enum! {
    /// How the drag area is modelled (the scenario's choice; [`AreaModel`] holds its data).
    pub enum DragArea: "drag_area" {
        /// Rectangular box: attitude-dependent projected area.
        #[default]
        Box = "box",
        /// Attitude-independent reference area.
        Constant = "constant",
    }
}

/// Area model of the drag geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum AreaModel {
    /// Rectangular box with edge lengths along body x, y, z (m).
    Box { dims_m: Vector3 },
    /// Attitude-independent reference area (m²), e.g. the 0.02 m² fallback of docs/models.md#drag-coefficient-and-area.
    Constant { area_m2: f64 },
}

/// Drag geometry: area model plus the centre-of-mass offset from the geometric centre (body, m).
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    area: AreaModel,
    com_offset_body_m: Vector3,
}

impl Geometry {
    /// Box with edges `lx`, `ly`, `lz` (m) along body x, y, z; CoM at the geometric centre.
    pub fn box_m(lx: f64, ly: f64, lz: f64) -> Result<Self> {
        check_positive("spacecraft.dims_m[x]", lx)?;
        check_positive("spacecraft.dims_m[y]", ly)?;
        check_positive("spacecraft.dims_m[z]", lz)?;
        Ok(Self {
            area: AreaModel::Box {
                dims_m: Vector3::new(lx, ly, lz),
            },
            com_offset_body_m: Vector3::zeros(),
        })
    }

    /// The P1 3U box, 0.3 × 0.1 × 0.1 m with the long axis along body x
    /// (docs/models.md#drag-coefficient-and-area).
    pub fn p1_3u() -> Self {
        Self::box_m(0.3, 0.1, 0.1).expect("valid constant")
    }

    /// Constant reference area (m²).
    pub fn constant_area(area_m2: f64) -> Result<Self> {
        check_positive("spacecraft.area_m2", area_m2)?;
        Ok(Self {
            area: AreaModel::Constant { area_m2 },
            com_offset_body_m: Vector3::zeros(),
        })
    }

    /// Sets the offset of the centre of mass from the geometric centre (body axes, m); this is
    /// what produces an aerodynamic torque.
    pub fn with_com_offset(mut self, com_offset_body_m: Vector3) -> Result<Self> {
        if com_offset_body_m.iter().any(|x| !x.is_finite()) {
            return Err(invalid("spacecraft.com_offset_body_m", "must be finite"));
        }
        self.com_offset_body_m = com_offset_body_m;
        Ok(self)
    }

    pub fn area_model(&self) -> &AreaModel {
        &self.area
    }

    pub fn com_offset_body_m(&self) -> &Vector3 {
        &self.com_offset_body_m
    }

    /// Face areas (m²) of the faces with normals ±x̂, ±ŷ, ±ẑ (box only).
    fn face_areas_m2(dims_m: &Vector3) -> Vector3 {
        Vector3::new(
            dims_m.y * dims_m.z,
            dims_m.x * dims_m.z,
            dims_m.x * dims_m.y,
        )
    }

    /// Area projected on the plane normal to the flow direction `v_rel_body` (body axes; any
    /// non-zero length, normalised here). A zero vector gives 0.
    pub fn projected_area_m2(&self, v_rel_body: &Vector3) -> f64 {
        match &self.area {
            AreaModel::Constant { area_m2 } => *area_m2,
            AreaModel::Box { dims_m } => {
                let n = v_rel_body.norm();
                if n == 0.0 || !n.is_finite() {
                    return 0.0;
                }
                let u = v_rel_body / n;
                Self::face_areas_m2(dims_m).dot(&u.abs())
            }
        }
    }

    /// Aerodynamic force (N) and torque about the CoM (N·m), body axes, for the spacecraft velocity
    /// relative to the atmosphere `v_rel_body_m_s`, density `rho_kg_m3` and drag coefficient `cd`.
    /// See the module notes for the flat-plate model.
    pub fn aero_force_torque_body(
        &self,
        v_rel_body_m_s: &Vector3,
        rho_kg_m3: f64,
        cd: f64,
    ) -> (Vector3, Vector3) {
        let speed = v_rel_body_m_s.norm();
        if speed == 0.0 || !speed.is_finite() {
            return (Vector3::zeros(), Vector3::zeros());
        }
        let u = v_rel_body_m_s / speed;
        let q_cd = 0.5 * rho_kg_m3 * cd * speed * speed;
        match &self.area {
            AreaModel::Constant { area_m2 } => {
                let f = -q_cd * area_m2 * u;
                (f, (-self.com_offset_body_m).cross(&f))
            }
            AreaModel::Box { dims_m } => {
                let areas = Self::face_areas_m2(dims_m);
                let mut force = Vector3::zeros();
                let mut torque = Vector3::zeros();
                for i in 0..3 {
                    let c = u[i];
                    if c == 0.0 {
                        continue;
                    }
                    // The face facing the flow has outward normal sign(c)·ê_i.
                    let mut centre = Vector3::zeros();
                    centre[i] = 0.5 * dims_m[i] * c.signum();
                    let f_i = -q_cd * areas[i] * c.abs() * u;
                    force += f_i;
                    torque += (centre - self.com_offset_body_m).cross(&f_i);
                }
                (force, torque)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u1_area_formula() {
        let g = Geometry::p1_3u();
        assert!((g.projected_area_m2(&Vector3::x()) - 0.01).abs() < 1e-15);
        assert!((g.projected_area_m2(&-Vector3::y()) - 0.03).abs() < 1e-15);
        let v = Vector3::new(1.0, -2.0, 0.5);
        let u = v.normalize();
        let expected = 0.01 * u.x.abs() + 0.03 * (u.y.abs() + u.z.abs());
        assert!((g.projected_area_m2(&(v * 7.0)) - expected).abs() < 1e-15);
        assert_eq!(g.projected_area_m2(&Vector3::zeros()), 0.0);
        let c = Geometry::constant_area(0.02).unwrap();
        assert_eq!(c.projected_area_m2(&v), 0.02);
    }

    #[test]
    fn force_is_drag_with_projected_area() {
        let g = Geometry::p1_3u();
        let v = Vector3::new(5000.0, 4000.0, -3000.0);
        let (rho, cd) = (1e-12, 2.2);
        let (f, t) = g.aero_force_torque_body(&v, rho, cd);
        let expected = -0.5 * rho * cd * g.projected_area_m2(&v) * v.norm() * v;
        assert!((f - expected).norm() < 1e-12 * expected.norm());
        assert!(
            t.norm() < 1e-14 * f.norm(),
            "centred box has no aero torque: {t}"
        );
    }

    #[test]
    fn torque_from_com_offset() {
        let off = Vector3::new(0.02, -0.005, 0.001);
        let v = Vector3::new(-7000.0, 1000.0, 2500.0);
        for g in [Geometry::p1_3u(), Geometry::constant_area(0.02).unwrap()] {
            let g = g.with_com_offset(off).unwrap();
            let (f, t) = g.aero_force_torque_body(&v, 3e-12, 2.2);
            let expected = (-off).cross(&f);
            assert!((t - expected).norm() < 1e-12 * expected.norm().max(1e-30));
            assert!(t.norm() > 0.0);
            // CoM ahead of the centre of pressure (along the flow) gives a restoring torque: the
            // torque tends to rotate the offset toward the velocity vector.
        }
        // weathervane: CoM displaced toward +x, flow slightly off +x: torque turns +x toward v.
        let g = Geometry::p1_3u()
            .with_com_offset(Vector3::new(0.05, 0.0, 0.0))
            .unwrap();
        let v = Vector3::new(7000.0, 700.0, 0.0);
        let (_, t) = g.aero_force_torque_body(&v, 1e-12, 2.2);
        // rotation of x̂ toward v̂ (in +y) is a positive rotation about +z
        assert!(t.z > 0.0, "{t}");
    }

    #[test]
    fn validation() {
        assert!(Geometry::box_m(0.0, 0.1, 0.1).is_err());
        assert!(Geometry::box_m(0.3, f64::NAN, 0.1).is_err());
        assert!(Geometry::constant_area(-0.02).is_err());
        assert!(Geometry::p1_3u()
            .with_com_offset(Vector3::new(f64::INFINITY, 0.0, 0.0))
            .is_err());
        let (f, t) = Geometry::p1_3u().aero_force_torque_body(&Vector3::zeros(), 1.0, 2.2);
        assert_eq!((f, t), (Vector3::zeros(), Vector3::zeros()));
    }
}

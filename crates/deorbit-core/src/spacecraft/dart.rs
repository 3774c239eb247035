//! The D3 "dart": the 2U bus with four tape-spring booms swept back at 20° from the face the
//! device is attached to (Omar & Bevilacqua 2019 §2; docs/models.md#d3-dart-attitude). Mass
//! properties and the free-molecular facet model of the aerodynamic force and torque, both from
//! the four boom lengths.
//!
//! Body axes (the paper's Fig 1): +z is the axis the dart aligns with the velocity (the 1U face
//! without the device leads), the device sits on the −z face and the booms leave it along +x, +y,
//! −x, −y (boom k along ê_k), each swept back toward −z by the boom angle β:
//! d_k = cos β ê_k − sin β ẑ. Lengths are measured from the root r0_k = r_root ê_k − (l_z/2) ẑ
//! (the edge of the −z face). Positions are relative to the geometric centre of the bus.
//!
//! Mass: the bus (everything but the four strips) is a uniform box; each strip of mass m_s and full
//! length L_max has linear density λ = m_s/L_max; its deployed part (length L) is a thin uniform rod
//! from the root along d_k, the coiled remainder λ(L_max − L) a point mass at the root. So the
//! total mass is constant and the inertia (about the moving centre of mass) follows the lengths.
//!
//! Aerodynamics (flat plates, drag only, as in `geometry.rs`): a facet of area A, unit normal n̂ and
//! centre c in a flow seen from the body as the spacecraft moving along û (û = v_rel/|v_rel|,
//! v_rel relative to the atmosphere) receives F = −½ ρ C_d |v|² A |n̂·û| û at c, if exposed; the
//! torque about the centre of mass is Σ (c − r_com) × F. Bus faces are exposed when their outward
//! normal faces the flow (n̂·û > 0); a boom is a thin strip (both sides, |n̂·û|) of width w whose
//! plane holds d_k and the tangential direction ẑ × ê_k, cut into equal segments. Shadowing rule: a
//! boom segment is hidden when the ray from its centre upstream (along +û) passes through the bus
//! box, i.e. the flow reaches the bus first. Booms do not shadow each other or the bus (they are
//! 4 cm wide strips); lift, shear and the facet velocity ω × c (≲ 1 cm/s against 7.7 km/s) are
//! neglected.

use crate::error::{invalid, Result};
use crate::limits::{check, check_at};
use crate::spacecraft::drag_device::D3_BOOM_LENGTH_M;
use crate::spacecraft::MassProperties;
use crate::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Boom angle to the x–y face (rad): 20° (Omar & Bevilacqua 2019 §2).
pub const D3_BOOM_ANGLE_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// Width of one boom strip (m): 4 cm.
pub const D3_BOOM_WIDTH_M: f64 = 0.04;
/// Mass of one full 3.7 m strip (kg): ≈ 95 g.
pub const D3_BOOM_STRIP_MASS_KG: f64 = 0.095;
/// Total spacecraft mass (kg), the component budget's total (as the drag-device map).
pub const D3_TOTAL_MASS_KG: f64 = 2.612;
/// The 2U bus: a ClydeSpace 1U structure plus the adapter, 225 mm long (m).
pub const D3_BUS_DIMS_M: [f64; 3] = [0.1, 0.1, 0.225];
/// Number of booms.
pub const N_BOOMS: usize = 4;

/// Geometry and mass of the dart (SI).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DartConfig {
    /// Bus edges along body x, y, z (m).
    pub bus_dims_m: [f64; 3],
    /// Bus mass: everything but the four strips (kg).
    pub bus_mass_kg: f64,
    /// Mass of one full strip (kg).
    pub boom_mass_kg: f64,
    /// Full strip length (m).
    pub boom_length_max_m: f64,
    /// Strip width (m).
    pub boom_width_m: f64,
    /// Sweep of the booms from the x–y face toward −z (rad).
    pub boom_angle_rad: f64,
    /// Distance of a boom root from the bus axis (m).
    pub boom_root_radius_m: f64,
    /// Drag coefficient of every facet.
    pub cd: f64,
    /// Facets per boom (the shadowing and torque resolution).
    pub boom_segments: usize,
}

impl Default for DartConfig {
    /// The D3 CubeSat: 2.612 kg in total with four 95 g strips, 0.1 × 0.1 × 0.225 m bus, 3.7 m ×
    /// 4 cm booms at 20°, roots at the bus edge (5 cm from the axis), C_d 2.2, 20 facets per boom.
    fn default() -> Self {
        DartConfig {
            bus_dims_m: D3_BUS_DIMS_M,
            bus_mass_kg: D3_TOTAL_MASS_KG - N_BOOMS as f64 * D3_BOOM_STRIP_MASS_KG,
            boom_mass_kg: D3_BOOM_STRIP_MASS_KG,
            boom_length_max_m: D3_BOOM_LENGTH_M,
            boom_width_m: D3_BOOM_WIDTH_M,
            boom_angle_rad: D3_BOOM_ANGLE_RAD,
            boom_root_radius_m: 0.05,
            cd: 2.2,
            boom_segments: 20,
        }
    }
}

/// One flat facet: area (m²), unit normal, centre (body, from the bus centre), whether it is a
/// thin two-sided boom strip (else a bus face, exposed on its outward side only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facet {
    pub area_m2: f64,
    pub normal: Vector3,
    pub centre_m: Vector3,
    pub two_sided: bool,
}

/// The dart at one set of boom lengths: mass properties, centre of mass and facets.
#[derive(Clone, Debug)]
pub struct DartState {
    pub lengths_m: [f64; N_BOOMS],
    pub mass: MassProperties,
    /// Centre of mass from the bus's geometric centre (body, m).
    pub com_m: Vector3,
    pub facets: Vec<Facet>,
    half_bus_m: Vector3,
    cd: f64,
}

/// The dart model.
#[derive(Clone, Debug, PartialEq)]
pub struct Dart {
    pub config: DartConfig,
}

/// Radial unit vector of boom k (+x, +y, −x, −y).
pub fn boom_radial(k: usize) -> Vector3 {
    match k % N_BOOMS {
        0 => Vector3::x(),
        1 => Vector3::y(),
        2 => -Vector3::x(),
        _ => -Vector3::y(),
    }
}

/// Inertia of a point mass m at offset r about the origin: m(|r|² I − r rᵀ).
fn point_inertia(m: f64, r: &Vector3) -> Matrix3 {
    (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m
}

/// Whether the ray p + s u (s > 0) passes through the box |x_i| <= h_i (slab test).
pub fn ray_hits_box(p: &Vector3, u: &Vector3, half: &Vector3) -> bool {
    let (mut t0, mut t1) = (0.0_f64, f64::INFINITY);
    for i in 0..3 {
        if u[i].abs() < 1e-15 {
            if p[i].abs() > half[i] {
                return false;
            }
            continue;
        }
        let a = (-half[i] - p[i]) / u[i];
        let b = (half[i] - p[i]) / u[i];
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        t0 = t0.max(lo);
        t1 = t1.min(hi);
        if t0 > t1 {
            return false;
        }
    }
    t1 > 0.0
}

impl Dart {
    /// Validated model (errors name the `dart.` field).
    pub fn new(config: DartConfig) -> Result<Self> {
        let c = &config;
        for (i, a) in ["x", "y", "z"].iter().enumerate() {
            check_at(
                &format!("dart.bus_dims_m[{a}]"),
                "dart.bus_dims_m",
                c.bus_dims_m[i],
            )?;
        }
        check("dart.bus_mass_kg", c.bus_mass_kg)?;
        check("dart.boom_mass_kg", c.boom_mass_kg)?;
        // the strips' length: that of the drag device, at most the 3.7 m strips
        check_at(
            "dart.boom_length_max_m",
            "drag_device.boom_length_max_m",
            c.boom_length_max_m,
        )?;
        check("dart.boom_width_m", c.boom_width_m)?;
        check("dart.boom_angle_rad", c.boom_angle_rad)?;
        check("dart.boom_root_radius_m", c.boom_root_radius_m)?;
        check("dart.cd", c.cd)?;
        check("dart.boom_segments", c.boom_segments as f64)?;
        Ok(Dart { config })
    }

    /// Unit direction of boom k (root to tip).
    pub fn boom_direction(&self, k: usize) -> Vector3 {
        let (s, c) = self.config.boom_angle_rad.sin_cos();
        boom_radial(k) * c - Vector3::z() * s
    }

    /// Root of boom k (body, from the bus centre).
    pub fn boom_root_m(&self, k: usize) -> Vector3 {
        boom_radial(k) * self.config.boom_root_radius_m
            - Vector3::z() * (0.5 * self.config.bus_dims_m[2])
    }

    /// Errors unless every length is in [0, L_max] (field `dart.boom_lengths_m[k]`).
    pub fn check_lengths(&self, lengths_m: &[f64; N_BOOMS]) -> Result<()> {
        let max = self.config.boom_length_max_m;
        for (k, &l) in lengths_m.iter().enumerate() {
            if !(l.is_finite() && (0.0..=max).contains(&l)) {
                return Err(invalid(
                    format!("dart.boom_lengths_m[{k}]"),
                    format!("must be between 0 and the strip length {max} m, got {l} m"),
                ));
            }
        }
        Ok(())
    }

    /// Mass, inertia about the centre of mass and the centre of mass (from the bus centre).
    pub fn mass_properties(&self, lengths_m: &[f64; N_BOOMS]) -> Result<(MassProperties, Vector3)> {
        self.check_lengths(lengths_m)?;
        let c = &self.config;
        let lambda = c.boom_mass_kg / c.boom_length_max_m;
        // (mass, position, inertia about its own centre)
        let mut parts: Vec<(f64, Vector3, Matrix3)> = Vec::with_capacity(1 + 2 * N_BOOMS);
        let [lx, ly, lz] = c.bus_dims_m;
        let mb = c.bus_mass_kg;
        parts.push((
            mb,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(
                mb * (ly * ly + lz * lz) / 12.0,
                mb * (lx * lx + lz * lz) / 12.0,
                mb * (lx * lx + ly * ly) / 12.0,
            )),
        ));
        for (k, &l) in lengths_m.iter().enumerate() {
            let root = self.boom_root_m(k);
            let d = self.boom_direction(k);
            let m_out = lambda * l;
            let m_coil = c.boom_mass_kg - m_out;
            if m_coil > 0.0 {
                parts.push((m_coil, root, Matrix3::zeros()));
            }
            if m_out > 0.0 {
                let rod = (Matrix3::identity() - d * d.transpose()) * (m_out * l * l / 12.0);
                parts.push((m_out, root + d * (0.5 * l), rod));
            }
        }
        let mass: f64 = parts.iter().map(|p| p.0).sum();
        let com = parts.iter().map(|p| p.1 * p.0).sum::<Vector3>() / mass;
        let j = parts
            .iter()
            .map(|(m, r, j0)| j0 + point_inertia(*m, &(r - com)))
            .sum::<Matrix3>();
        Ok((MassProperties::new(mass, j)?, com))
    }

    /// The bus faces and the boom facets at these lengths.
    pub fn facets(&self, lengths_m: &[f64; N_BOOMS]) -> Vec<Facet> {
        let c = &self.config;
        let dims = Vector3::from(c.bus_dims_m);
        let mut out = Vec::with_capacity(6 + N_BOOMS * c.boom_segments);
        for i in 0..3 {
            let area = dims[(i + 1) % 3] * dims[(i + 2) % 3];
            for sign in [1.0, -1.0] {
                let mut n = Vector3::zeros();
                n[i] = sign;
                out.push(Facet {
                    area_m2: area,
                    normal: n,
                    centre_m: n * (0.5 * dims[i]),
                    two_sided: false,
                });
            }
        }
        for (k, &l) in lengths_m.iter().enumerate() {
            if l <= 0.0 {
                continue;
            }
            let d = self.boom_direction(k);
            let t = Vector3::z().cross(&boom_radial(k));
            let n = d.cross(&t).normalize();
            let root = self.boom_root_m(k);
            let seg = l / c.boom_segments as f64;
            for s in 0..c.boom_segments {
                out.push(Facet {
                    area_m2: seg * c.boom_width_m,
                    normal: n,
                    centre_m: root + d * (seg * (s as f64 + 0.5)),
                    two_sided: true,
                });
            }
        }
        out
    }

    /// Everything that depends on the lengths (validated).
    pub fn state(&self, lengths_m: &[f64; N_BOOMS]) -> Result<DartState> {
        let (mass, com_m) = self.mass_properties(lengths_m)?;
        Ok(DartState {
            lengths_m: *lengths_m,
            mass,
            com_m,
            facets: self.facets(lengths_m),
            half_bus_m: Vector3::from(self.config.bus_dims_m) * 0.5,
            cd: self.config.cd,
        })
    }
}

impl DartState {
    /// Aerodynamic force (N) and torque about the centre of mass (N·m), body axes, for the
    /// spacecraft velocity relative to the atmosphere `v_rel_body_m_s` and density `rho_kg_m3`
    /// (module notes: flat plates, the bus shadowing the booms).
    pub fn aero_force_torque_body(
        &self,
        v_rel_body_m_s: &Vector3,
        rho_kg_m3: f64,
    ) -> (Vector3, Vector3) {
        let speed = v_rel_body_m_s.norm();
        if !(speed > 0.0 && speed.is_finite() && rho_kg_m3 > 0.0) {
            return (Vector3::zeros(), Vector3::zeros());
        }
        let u = v_rel_body_m_s / speed;
        let q_cd = 0.5 * rho_kg_m3 * speed * speed * self.cd;
        let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
        for f in &self.facets {
            let c = f.normal.dot(&u);
            let exposure = if f.two_sided { c.abs() } else { c.max(0.0) };
            if exposure <= 0.0 {
                continue;
            }
            if f.two_sided && ray_hits_box(&f.centre_m, &u, &self.half_bus_m) {
                continue;
            }
            let fi = u * (-q_cd * f.area_m2 * exposure);
            force += fi;
            torque += (f.centre_m - self.com_m).cross(&fi);
        }
        (force, torque)
    }

    /// Area projected normal to the flow by the exposed facets (m²) for flow direction `u_body`.
    pub fn projected_area_m2(&self, u_body: &Vector3) -> f64 {
        let (f, _) = self.aero_force_torque_body(&(u_body.normalize() * 1.0), 2.0 / self.cd);
        f.norm()
    }

    /// Unit vector of the minimum principal axis of inertia (sign arbitrary).
    pub fn min_inertia_axis(&self) -> Vector3 {
        let e = self.mass.inertia_kg_m2().symmetric_eigen();
        let k = e.eigenvalues.imin();
        e.eigenvectors.column(k).into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: [f64; 4] = [D3_BOOM_LENGTH_M; 4];

    fn dart() -> Dart {
        Dart::new(DartConfig::default()).unwrap()
    }

    /// Flow at angle of attack `alpha` from +z, in the plane of +z and `side` (unit, ⊥ z).
    fn flow(alpha: f64, side: &Vector3) -> Vector3 {
        (Vector3::z() * alpha.cos() + side * alpha.sin()) * 7600.0
    }

    #[test]
    fn mass_is_conserved_and_the_area_matches_the_paper() {
        let d = dart();
        for l in [[0.0; 4], FULL, [1.0, 3.7, 0.5, 3.7]] {
            let (mp, _) = d.mass_properties(&l).unwrap();
            assert!((mp.mass_kg() - D3_TOTAL_MASS_KG).abs() < 1e-12);
        }
        // ram area of the four booms: 4 · 3.7 · 0.04 · cos 20° = 0.556 m², plus the 1U face
        let s = d.state(&FULL).unwrap();
        let a = s.projected_area_m2(&Vector3::z());
        let expected = 0.01 + 4.0 * 3.7 * 0.04 * D3_BOOM_ANGLE_RAD.cos();
        assert!((a - expected).abs() < 1e-9, "{a} vs {expected}");
        // retracted: the bus alone
        let s0 = d.state(&[0.0; 4]).unwrap();
        assert!((s0.projected_area_m2(&Vector3::z()) - 0.01).abs() < 1e-12);
    }

    #[test]
    fn four_equal_booms_give_a_symmetric_inertia() {
        let d = dart();
        for l in [0.0, 1.2, D3_BOOM_LENGTH_M] {
            let (mp, com) = d.mass_properties(&[l; 4]).unwrap();
            let j = mp.inertia_kg_m2();
            assert!((j[(0, 0)] - j[(1, 1)]).abs() < 1e-12 * j.max());
            for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                assert!(j[(a, b)].abs() < 1e-12 * j.max(), "{j}");
            }
            assert!(com.x.abs() < 1e-15 && com.y.abs() < 1e-15);
        }
        // deployed: an oblate dart, z the axis of largest inertia, CoM moved back toward the booms
        let (mp, com) = d.mass_properties(&FULL).unwrap();
        let j = mp.inertia_kg_m2();
        assert!(j[(2, 2)] > 1.4 * j[(0, 0)], "{j}");
        assert!(com.z < -0.1, "{com}");
        // extension grows every moment
        let (mp0, _) = d.mass_properties(&[0.0; 4]).unwrap();
        for i in 0..3 {
            assert!(j[(i, i)] > 20.0 * mp0.inertia_kg_m2()[(i, i)]);
        }
    }

    #[test]
    fn two_opposite_booms_retracted_give_a_clear_minimum_axis_along_the_deployed_pair() {
        let d = dart();
        let s = d.state(&[1.0, 3.7, 1.0, 3.7]).unwrap();
        let p = s.mass.principal_moments_kg_m2();
        assert!(p[1] > 4.0 * p[0], "{p:?}");
        let axis = s.min_inertia_axis();
        assert!(axis.y.abs() > 0.999, "{axis}");
        // and the largest axis is x (normal to the deployed pair and to the flow axis z): the
        // Lagrange gravity-gradient configuration with y nadir, z along track, x orbit normal
        let j = s.mass.inertia_kg_m2();
        assert!(j[(0, 0)] > j[(2, 2)] && j[(2, 2)] > j[(1, 1)], "{j}");
    }

    #[test]
    fn no_aerodynamic_torque_at_zero_angle_of_attack() {
        let s = dart().state(&FULL).unwrap();
        let (f, t) = s.aero_force_torque_body(&flow(0.0, &Vector3::x()), 1e-12);
        assert!(f.z < 0.0 && f.x.abs() < 1e-12 * f.norm());
        assert!(t.norm() < 1e-12 * f.norm(), "{t}");
    }

    #[test]
    fn tilted_dart_weathervanes_back_to_the_velocity() {
        let s = dart().state(&FULL).unwrap();
        let rho = 1e-12;
        let mut peak: f64 = 0.0;
        for deg in [2.0, 10.0, 30.0, 60.0, 89.0] {
            let a = f64::to_radians(deg);
            for side in [
                Vector3::x(),
                Vector3::y(),
                Vector3::new(1.0, 1.0, 0.0).normalize(),
            ] {
                let v = flow(a, &side);
                let (_, t) = s.aero_force_torque_body(&v, rho);
                // the restoring direction turns +z toward the velocity: about ẑ × v̂
                let restoring = Vector3::z().cross(&v.normalize()).normalize();
                let along = t.dot(&restoring);
                assert!(along > 0.0, "{deg}° {side}: {t}");
                // and nothing about the flow axis or off the plane of the tilt
                assert!((t - restoring * along).norm() < 1e-6 * along, "{deg}° {t}");
                peak = peak.max(along);
            }
        }
        // order of magnitude: q C_d A_booms × lever ≈ (½ ρ v²) 2.2 · 0.5 m² · 0.6 m
        let q = 0.5 * rho * 7600.0_f64.powi(2);
        assert!(peak > 0.2 * q && peak < 2.0 * q, "{peak} vs q {q}");
        // a forward-swept (−20°) dart is unstable: the centre of pressure moves ahead of the CoM
        let fwd = Dart::new(DartConfig {
            boom_angle_rad: -D3_BOOM_ANGLE_RAD,
            ..Default::default()
        })
        .unwrap();
        let s = fwd.state(&FULL).unwrap();
        let v = flow(0.2, &Vector3::x());
        let (_, t) = s.aero_force_torque_body(&v, rho);
        assert!(t.dot(&Vector3::y()) < 0.0, "{t}");
    }

    #[test]
    fn the_bus_shadows_the_boom_behind_it() {
        let d = dart();
        // flow 60° off +z toward +x: the root part of the −x boom is behind the bus
        let s = d.state(&FULL).unwrap();
        let u = flow(f64::to_radians(60.0), &Vector3::x()).normalize();
        let hidden: Vec<_> = s
            .facets
            .iter()
            .filter(|f| f.two_sided && ray_hits_box(&f.centre_m, &u, &s.half_bus_m))
            .collect();
        assert!(!hidden.is_empty());
        assert!(hidden
            .iter()
            .all(|f| f.centre_m.x < 0.0 && f.centre_m.y == 0.0));
        // ... and the torque is smaller than without the shadowing, not of another sign
        let v = u * 7600.0;
        let (_, t) = s.aero_force_torque_body(&v, 1e-12);
        assert!(t.y > 0.0);
        // nothing hides at zero angle of attack (the booms are outside the bus's cross-section)
        assert!(s
            .facets
            .iter()
            .all(|f| !(f.two_sided && ray_hits_box(&f.centre_m, &Vector3::z(), &s.half_bus_m))));
        assert!(ray_hits_box(
            &Vector3::new(0.0, 0.0, -1.0),
            &Vector3::z(),
            &Vector3::repeat(0.05)
        ));
        assert!(!ray_hits_box(
            &Vector3::new(0.0, 0.0, 1.0),
            &Vector3::z(),
            &Vector3::repeat(0.05)
        ));
    }

    #[test]
    fn bad_lengths_and_configs_are_refused_by_name() {
        let d = dart();
        let e = d.mass_properties(&[0.0, 3.8, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("dart.boom_lengths_m[1]"), "{e}");
        assert!(d.state(&[-0.1, 0.0, 0.0, 0.0]).is_err());
        let e = Dart::new(DartConfig {
            bus_mass_kg: -1.0,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("dart.bus_mass_kg"));
        let e = Dart::new(DartConfig {
            boom_segments: 0,
            ..Default::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("dart.boom_segments"));
    }
}

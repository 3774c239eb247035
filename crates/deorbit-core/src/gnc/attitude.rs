//! Attitude kinematics and rigid-body dynamics in the P1 convention (P1 eqs 1–3;
//! docs/models.md#p1-attitude-kinematics).
//!
//! Quaternion `Quat` = [q1 q2 q3 q4]: vector part first, scalar last (Shuster / JPL form),
//! the attitude of the body frame B relative to GCRF. Stored as a plain `nalgebra::Vector4`
//! (deliberately not nalgebra's `UnitQuaternion`, which is scalar-first and active).
//!
//! * Attitude matrix (GCRF → B): A(q) = (q4² − |q_v|²) I + 2 q_v q_vᵀ − 2 q4 [q_v×], b_B = A b_GCRF.
//!   Its rows are the body axes expressed in GCRF.
//! * Kinematics (eq 2): q̇ = ½ Ω(ω) q, Ω(ω) = [ −[ω×] ω ; −ωᵀ 0 ], ω = body rate w.r.t. GCRF in B.
//!   Equivalently Ȧ = −[ω×] A.
//! * Composition: A(q_a ⊗ q_b) = A(q_a) A(q_b).
//! * Euler (eq 3): ω̇ = J⁻¹(τ − ω × Jω). Gravity gradient: τ_gg = (3μ/|r|⁵) r_B × J r_B.

use crate::constants::MU_EARTH_M3_S2;
use crate::error::{invalid, Result};
use crate::spacecraft::mass::MassProperties;
use crate::spacecraft::rng::Rng;
use crate::{Matrix3, Vector3};
use nalgebra::{Matrix4, Vector4};

/// Attitude quaternion [q1, q2, q3, q4] (vector first, scalar last).
pub type Quat = Vector4<f64>;

/// The identity attitude (body axes = GCRF axes).
pub fn quat_identity() -> Quat {
    Quat::new(0.0, 0.0, 0.0, 1.0)
}

/// Cross-product matrix: `skew(a) * b == a.cross(b)`.
#[inline]
pub fn skew(a: &Vector3) -> Matrix3 {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[inline]
fn vec_part(q: &Quat) -> Vector3 {
    Vector3::new(q[0], q[1], q[2])
}

/// Attitude matrix A(q), GCRF → body. `q` should be unit norm (see [`quat_normalize`]).
pub fn dcm_body_gcrf(q: &Quat) -> Matrix3 {
    let v = vec_part(q);
    let q4 = q[3];
    Matrix3::identity() * (q4 * q4 - v.norm_squared()) + v * v.transpose() * 2.0
        - skew(&v) * (2.0 * q4)
}

/// Ω(ω) of eq 2, so that q̇ = ½ Ω(ω) q.
pub fn omega_matrix(omega_body_rad_s: &Vector3) -> Matrix4<f64> {
    let w = omega_body_rad_s;
    Matrix4::new(
        0.0, w.z, -w.y, w.x, //
        -w.z, 0.0, w.x, w.y, //
        w.y, -w.x, 0.0, w.z, //
        -w.x, -w.y, -w.z, 0.0,
    )
}

/// Quaternion derivative q̇ = ½ Ω(ω) q (eq 2).
#[inline]
pub fn quat_derivative(q: &Quat, omega_body_rad_s: &Vector3) -> Quat {
    omega_matrix(omega_body_rad_s) * q * 0.5
}

/// Unit quaternion in the same direction. Errors on a zero or non-finite quaternion.
pub fn quat_normalize(q: &Quat) -> Result<Quat> {
    let n = q.norm();
    if n.is_finite() && n > 0.0 {
        Ok(q / n)
    } else {
        Err(invalid(
            "attitude.quaternion",
            "must be finite and non-zero",
        ))
    }
}

/// Sign convention q4 >= 0 (q and −q are the same attitude).
pub fn quat_canonical(q: &Quat) -> Quat {
    if q[3] < 0.0 {
        -q
    } else {
        *q
    }
}

/// Composition: A(quat_compose(qa, qb)) = A(qa) A(qb) (first rotate by qb, then by qa).
pub fn quat_compose(qa: &Quat, qb: &Quat) -> Quat {
    let (va, vb) = (vec_part(qa), vec_part(qb));
    let v = vb * qa[3] + va * qb[3] - va.cross(&vb);
    Quat::new(v.x, v.y, v.z, qa[3] * qb[3] - va.dot(&vb))
}

/// Conjugate (inverse of a unit quaternion): A(q*) = A(q)ᵀ.
pub fn quat_conjugate(q: &Quat) -> Quat {
    Quat::new(-q[0], -q[1], -q[2], q[3])
}

/// Quaternion of the frame rotated by `angle_rad` (right hand) about unit `axis`:
/// A = cos θ I + (1 − cos θ) e eᵀ − sin θ [e×]. Errors on a zero/non-finite axis or angle.
pub fn quat_from_axis_angle(axis: &Vector3, angle_rad: f64) -> Result<Quat> {
    let n = axis.norm();
    let ok = n.is_finite() && n > 0.0 && angle_rad.is_finite();
    if !ok {
        return Err(invalid(
            "attitude.axis",
            "axis must be finite and non-zero, angle finite",
        ));
    }
    let e = axis / n;
    let (s, c) = (0.5 * angle_rad).sin_cos();
    Ok(Quat::new(e.x * s, e.y * s, e.z * s, c))
}

/// Quaternion from an attitude matrix A (GCRF → body) by Shepperd's method, with q4 >= 0.
/// Errors unless A is finite and orthonormal with det +1 (tolerance 1e-6).
pub fn quat_from_dcm(a: &Matrix3) -> Result<Quat> {
    if a.iter().any(|x| !x.is_finite()) {
        return Err(invalid("attitude.dcm", "must be finite"));
    }
    let ortho = (a * a.transpose() - Matrix3::identity()).abs().max();
    if ortho > 1e-6 || (a.determinant() - 1.0).abs() > 1e-6 {
        return Err(invalid(
            "attitude.dcm",
            "must be a proper rotation matrix (orthonormal, det +1)",
        ));
    }
    let tr = a.trace();
    let (a11, a22, a33) = (a[(0, 0)], a[(1, 1)], a[(2, 2)]);
    let q = if tr >= a11 && tr >= a22 && tr >= a33 {
        let q4 = 0.5 * (1.0 + tr).sqrt();
        let f = 0.25 / q4;
        Quat::new(
            (a[(1, 2)] - a[(2, 1)]) * f,
            (a[(2, 0)] - a[(0, 2)]) * f,
            (a[(0, 1)] - a[(1, 0)]) * f,
            q4,
        )
    } else if a11 >= a22 && a11 >= a33 {
        let q1 = 0.5 * (1.0 + 2.0 * a11 - tr).sqrt();
        let f = 0.25 / q1;
        Quat::new(
            q1,
            (a[(0, 1)] + a[(1, 0)]) * f,
            (a[(0, 2)] + a[(2, 0)]) * f,
            (a[(1, 2)] - a[(2, 1)]) * f,
        )
    } else if a22 >= a33 {
        let q2 = 0.5 * (1.0 + 2.0 * a22 - tr).sqrt();
        let f = 0.25 / q2;
        Quat::new(
            (a[(0, 1)] + a[(1, 0)]) * f,
            q2,
            (a[(1, 2)] + a[(2, 1)]) * f,
            (a[(2, 0)] - a[(0, 2)]) * f,
        )
    } else {
        let q3 = 0.5 * (1.0 + 2.0 * a33 - tr).sqrt();
        let f = 0.25 / q3;
        Quat::new(
            (a[(0, 2)] + a[(2, 0)]) * f,
            (a[(1, 2)] + a[(2, 1)]) * f,
            q3,
            (a[(0, 1)] - a[(1, 0)]) * f,
        )
    };
    Ok(quat_canonical(&quat_normalize(&q)?))
}

/// An attitude whose body +x axis makes `angle_rad` with the GCRF unit direction `u_gcrf`
/// (docs/models.md#initial-attitude: 100° from the field direction). The x axis is turned from `u` toward the GCRF axis
/// least aligned with `u` (deterministic); body y is normal to that plane.
pub fn quat_x_axis_at_angle(u_gcrf: &Vector3, angle_rad: f64) -> Result<Quat> {
    let n = u_gcrf.norm();
    let ok = n.is_finite() && n > 0.0 && angle_rad.is_finite();
    if !ok {
        return Err(invalid(
            "attitude.reference_direction",
            "must be finite and non-zero",
        ));
    }
    let u = u_gcrf / n;
    let k = u.abs().imin();
    let mut e = Vector3::zeros();
    e[k] = 1.0;
    let w = u.cross(&e).normalize(); // ⊥ u
    let p = w.cross(&u); // ⊥ u, in the plane of u and e
    let (s, c) = angle_rad.sin_cos();
    let x_b = u * c + p * s;
    let y_b = w;
    let z_b = x_b.cross(&y_b);
    let a = Matrix3::from_rows(&[x_b.transpose(), y_b.transpose(), z_b.transpose()]);
    quat_from_dcm(&a)
}

/// Uniformly distributed random attitude (Shoemake 1992, subgroup algorithm), q4 >= 0.
pub fn quat_random_uniform(rng: &mut Rng) -> Quat {
    let u1 = rng.uniform();
    let (s2, c2) = (std::f64::consts::TAU * rng.uniform()).sin_cos();
    let (s3, c3) = (std::f64::consts::TAU * rng.uniform()).sin_cos();
    let a = (1.0 - u1).sqrt();
    let b = u1.sqrt();
    quat_canonical(&Quat::new(a * s2, a * c2, b * s3, b * c3))
}

/// Angle (rad, in [0, π]) between two non-zero vectors, robust near 0 and π. Zero vectors give 0.
pub fn angle_between_rad(a: &Vector3, b: &Vector3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Euler's equation (eq 3) with explicit J and J⁻¹: ω̇ = J⁻¹(τ − ω × Jω).
#[inline]
pub fn omega_dot_body(
    inertia_kg_m2: &Matrix3,
    inertia_inv: &Matrix3,
    omega_body_rad_s: &Vector3,
    torque_body_N_m: &Vector3,
) -> Vector3 {
    inertia_inv * (torque_body_N_m - omega_body_rad_s.cross(&(inertia_kg_m2 * omega_body_rad_s)))
}

/// Euler's equation (eq 3) using cached mass properties.
#[inline]
pub fn euler_omega_dot(
    mp: &MassProperties,
    omega_body_rad_s: &Vector3,
    torque_body_N_m: &Vector3,
) -> Vector3 {
    omega_dot_body(
        mp.inertia_kg_m2(),
        mp.inertia_inv(),
        omega_body_rad_s,
        torque_body_N_m,
    )
}

/// Gravity-gradient torque (N·m, body): τ = (3μ/|r|⁵) r_B × J r_B, `r_body_m` = position of the
/// spacecraft from the Earth's centre in body axes. Zero for r = 0.
pub fn gravity_gradient_torque_body_N_m(r_body_m: &Vector3, inertia_kg_m2: &Matrix3) -> Vector3 {
    let r2 = r_body_m.norm_squared();
    if !(r2 > 0.0 && r2.is_finite()) {
        return Vector3::zeros();
    }
    let r5 = r2 * r2 * r2.sqrt();
    r_body_m.cross(&(inertia_kg_m2 * r_body_m)) * (3.0 * MU_EARTH_M3_S2 / r5)
}

/// Rotational kinetic energy ½ ωᵀJω (J).
pub fn kinetic_energy_J(inertia_kg_m2: &Matrix3, omega_body_rad_s: &Vector3) -> f64 {
    0.5 * omega_body_rad_s.dot(&(inertia_kg_m2 * omega_body_rad_s))
}

/// Angular momentum in GCRF, H = A(q)ᵀ J ω (N·m·s).
pub fn angular_momentum_gcrf(
    q: &Quat,
    inertia_kg_m2: &Matrix3,
    omega_body_rad_s: &Vector3,
) -> Vector3 {
    dcm_body_gcrf(q).transpose() * (inertia_kg_m2 * omega_body_rad_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_quats() -> Vec<Quat> {
        let mut rng = Rng::new(11);
        (0..200).map(|_| quat_random_uniform(&mut rng)).collect()
    }

    #[test]
    fn dcm_is_proper_rotation_and_matches_axis_angle() {
        for q in sample_quats() {
            let a = dcm_body_gcrf(&q);
            assert!((a * a.transpose() - Matrix3::identity()).abs().max() < 1e-14);
            assert!((a.determinant() - 1.0).abs() < 1e-14);
        }
        // 90° about z: the body x axis is GCRF +y, so A maps GCRF y to body x.
        let q = quat_from_axis_angle(&Vector3::z(), std::f64::consts::FRAC_PI_2).unwrap();
        let a = dcm_body_gcrf(&q);
        assert!((a * Vector3::y() - Vector3::x()).norm() < 1e-15);
        assert!((a.row(0).transpose() - Vector3::y()).norm() < 1e-15);
        assert_eq!(dcm_body_gcrf(&quat_identity()), Matrix3::identity());
    }

    #[test]
    fn shepperd_round_trip_all_branches() {
        let mut qs = sample_quats();
        // near-π rotations about each axis exercise the non-trace branches
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            qs.push(quat_from_axis_angle(&axis, 3.1).unwrap());
        }
        for q in qs {
            let back = quat_from_dcm(&dcm_body_gcrf(&q)).unwrap();
            assert!((back - quat_canonical(&q)).norm() < 1e-13, "{q} vs {back}");
        }
        assert!(quat_from_dcm(&(Matrix3::identity() * 2.0)).is_err());
        assert!(quat_from_dcm(&-Matrix3::identity()).is_err());
    }

    #[test]
    fn composition_and_conjugate() {
        let qs = sample_quats();
        for w in qs.windows(2) {
            let (qa, qb) = (w[0], w[1]);
            let lhs = dcm_body_gcrf(&quat_compose(&qa, &qb));
            let rhs = dcm_body_gcrf(&qa) * dcm_body_gcrf(&qb);
            assert!((lhs - rhs).abs().max() < 1e-14);
            let i = dcm_body_gcrf(&quat_compose(&qa, &quat_conjugate(&qa)));
            assert!((i - Matrix3::identity()).abs().max() < 1e-14);
        }
    }

    #[test]
    fn derivative_matches_adot() {
        // Ȧ = −[ω×] A, checked by central differences of A(q + q̇ h).
        let q = sample_quats()[3];
        let w = Vector3::new(0.02, -0.05, 0.1);
        let h = 1e-5;
        let qd = quat_derivative(&q, &w);
        let a_dot = (dcm_body_gcrf(&(q + qd * h)) - dcm_body_gcrf(&(q - qd * h))) / (2.0 * h);
        let expected = -skew(&w) * dcm_body_gcrf(&q);
        assert!((a_dot - expected).abs().max() < 1e-9, "{a_dot} {expected}");
        // q̇ is orthogonal to q, so the norm is preserved to first order.
        assert!(qd.dot(&q).abs() < 1e-16);
    }

    #[test]
    fn x_axis_at_angle() {
        for (u, deg) in [
            (Vector3::new(0.3, -0.4, 0.8), 100.0),
            (Vector3::z(), 0.0),
            (Vector3::x() * 3.0, 180.0),
            (Vector3::new(-1.0, 2.0, 0.5), 37.0),
        ] {
            let q = quat_x_axis_at_angle(&u, f64::to_radians(deg)).unwrap();
            let x_b = dcm_body_gcrf(&q).row(0).transpose();
            let ang = angle_between_rad(&x_b, &u).to_degrees();
            assert!((ang - deg).abs() < 1e-9, "{ang} vs {deg}");
            // and in body axes the direction is at the same angle from +x
            let u_b = dcm_body_gcrf(&q) * u;
            assert!((angle_between_rad(&Vector3::x(), &u_b).to_degrees() - deg).abs() < 1e-9);
        }
        assert!(quat_x_axis_at_angle(&Vector3::zeros(), 1.0).is_err());
    }

    #[test]
    fn shoemake_is_unit_and_uniform() {
        let mut rng = Rng::new(5);
        let n = 40_000;
        let mut mean_x = Vector3::zeros();
        let mut mean_sq = nalgebra::Vector4::zeros();
        for _ in 0..n {
            let q = quat_random_uniform(&mut rng);
            assert!((q.norm() - 1.0).abs() < 1e-14 && q[3] >= 0.0);
            mean_x += dcm_body_gcrf(&q).row(0).transpose();
            mean_sq += q.component_mul(&q);
        }
        mean_x /= n as f64;
        mean_sq /= n as f64;
        // body x axis uniform on the sphere: mean ≈ 0 (σ of the mean ≈ 0.0029 per axis)
        assert!(mean_x.norm() < 0.015, "{mean_x}");
        // uniform on S³: E[q_i²] = 1/4
        for i in 0..4 {
            assert!((mean_sq[i] - 0.25).abs() < 0.006, "{mean_sq}");
        }
    }

    #[test]
    fn gravity_gradient_pitch_formula() {
        // Body rotated by θ about y from the local vertical: |τ_y| = 3μ/r³ (Jz − Jx) sinθ cosθ.
        let j = Matrix3::from_diagonal(&Vector3::new(0.01, 0.0506, 0.0506 + 0.01));
        let r = 7.278e6;
        let th = 0.3_f64;
        let r_b = Vector3::new(th.sin(), 0.0, th.cos()) * r;
        let t = gravity_gradient_torque_body_N_m(&r_b, &j);
        let mag = 3.0 * MU_EARTH_M3_S2 / r.powi(3) * (j[(2, 2)] - j[(0, 0)]) * th.sin() * th.cos();
        assert!((t.y.abs() - mag).abs() < 1e-12 * mag && t.x == 0.0 && t.z == 0.0);
        // Sign: τ = r²(0, sinθ cosθ (Jx − Jz), 0), i.e. about −y, which turns the body x axis
        // (minimum inertia) toward r̂ ≈ z: (−ŷ) × x̂ = ẑ. A sign error would flip this.
        assert!(t.y < 0.0);
        assert_eq!(
            gravity_gradient_torque_body_N_m(&Vector3::zeros(), &j),
            Vector3::zeros()
        );
        // spherical body: no torque
        let t0 = gravity_gradient_torque_body_N_m(&r_b, &(Matrix3::identity() * 0.05));
        assert!(t0.norm() < 1e-20);
    }
}

//! Property tests of the attitude helpers and control laws.

use deorbit_core::gnc::attitude::*;
use deorbit_core::gnc::field_tracker::{tracker_dipole_gyro, tracking_error_deg};
use deorbit_core::spacecraft::Magnetorquers;
use deorbit_core::Vector3;
use proptest::prelude::*;

fn vec3(lo: f64, hi: f64) -> impl Strategy<Value = Vector3> {
    (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn unit_quat() -> impl Strategy<Value = Quat> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-degenerate", |(a, b, c, d)| {
            a * a + b * b + c * c + d * d > 1e-3
        })
        .prop_map(|(a, b, c, d)| quat_normalize(&Quat::new(a, b, c, d)).unwrap())
}

proptest! {
    #[test]
    fn dcm_quat_round_trip(q in unit_quat()) {
        let a = dcm_body_gcrf(&q);
        prop_assert!((a * a.transpose() - deorbit_core::Matrix3::identity()).abs().max() < 1e-13);
        let back = quat_from_dcm(&a).unwrap();
        prop_assert!((back - quat_canonical(&q)).norm() < 1e-12);
    }

    #[test]
    fn saturated_tracker_torque_is_perpendicular_to_b(
        b in vec3(-5e-5, 5e-5), w in vec3(-0.2, 0.2)
    ) {
        prop_assume!(b.norm() > 1e-7);
        let m = Magnetorquers::default().clip(&tracker_dipole_gyro(0.5, 25.0, &b.normalize(), &w));
        let tau = m.cross(&b);
        prop_assert!(tau.dot(&b).abs() <= 1e-12 * tau.norm() * b.norm() + 1e-30);
    }

    #[test]
    fn x_axis_at_angle_is_exact(u in vec3(-1.0, 1.0), deg in 0.0..180.0f64) {
        prop_assume!(u.norm() > 1e-3);
        let q = quat_x_axis_at_angle(&u, deg.to_radians()).unwrap();
        let err = tracking_error_deg(&(dcm_body_gcrf(&q) * u));
        prop_assert!((err - deg).abs() < 1e-8);
    }
}

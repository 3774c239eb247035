//! Guidance, navigation and control laws: for P1 the attitude kinematics/dynamics helpers, the
//! geomagnetic field tracker, B-dot detumbling, the magnetorquer/magnetometer duty cycle and the
//! thrust on/off rule; for the drag re-entry targeting (Omar & Bevilacqua 2019) the analytic
//! guidance pieces ([`guidance`]), the relative state in the guidance's LVLH frame, the
//! Schweighart–Sedwick model, LQR tracking and the navigation EKF.

pub mod attitude;
pub mod bdot;
pub mod duty_cycle;
pub mod field_tracker;
pub mod guidance;
pub mod thrust_logic;

pub use attitude::{
    dcm_body_gcrf, euler_omega_dot, gravity_gradient_torque_body_N_m, quat_derivative,
    quat_from_dcm, quat_normalize, quat_random_uniform, quat_x_axis_at_angle, Quat,
};
pub use bdot::BDot;
pub use duty_cycle::{DutyCycle, DutyPhase};
pub use field_tracker::{tracking_error_deg, FieldTracker, TrackerMode};
pub use thrust_logic::{b_lvlh_p1, thrust_on};

// drag re-entry tracking and navigation (Omar & Bevilacqua 2019, eqs 13–19)
pub mod ekf;
pub mod relative;
pub mod schweighart_sedwick;
pub mod tracking;

#[cfg(test)]
mod tests {
    fn assert_traits<T: Clone + std::fmt::Debug + Send + Sync>() {}

    #[test]
    fn public_types_are_clone_debug_send_sync() {
        use crate::spacecraft::*;
        assert_traits::<super::FieldTracker>();
        assert_traits::<super::TrackerMode>();
        assert_traits::<super::BDot>();
        assert_traits::<super::DutyCycle>();
        assert_traits::<super::DutyPhase>();
        assert_traits::<super::Quat>();
        assert_traits::<MassProperties>();
        assert_traits::<Geometry>();
        assert_traits::<AreaModel>();
        assert_traits::<Magnetorquers>();
        assert_traits::<Thruster>();
        assert_traits::<ThrusterState>();
        assert_traits::<ThrustModel>();
        assert_traits::<Magnetometer>();
        assert_traits::<RateGyro>();
        assert_traits::<Gps>();
        assert_traits::<Rng>();
        assert_traits::<super::relative::GuidanceFrame>();
        assert_traits::<super::schweighart_sedwick::SsModel>();
        assert_traits::<super::tracking::LqrTracker>();
        assert_traits::<super::ekf::Ekf>();
    }
}

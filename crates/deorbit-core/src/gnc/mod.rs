//! Guidance, navigation and control laws of P1: attitude kinematics/dynamics helpers, the
//! geomagnetic field tracker, B-dot detumbling, the magnetorquer/magnetometer duty cycle and the
//! thrust on/off rule.

pub mod attitude;
pub mod bdot;
pub mod duty_cycle;
pub mod field_tracker;
pub mod thrust_logic;

pub use attitude::{
    dcm_body_gcrf, euler_omega_dot, gravity_gradient_torque_body_nm, quat_derivative,
    quat_from_dcm, quat_normalize, quat_random_uniform, quat_x_axis_at_angle, Quat,
};
pub use bdot::BDot;
pub use duty_cycle::{DutyCycle, DutyPhase};
pub use field_tracker::{tracking_error_deg, FieldTracker, TrackerMode};
pub use thrust_logic::{b_lvlh_p1, thrust_on};

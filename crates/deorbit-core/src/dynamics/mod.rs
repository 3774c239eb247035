//! Equations of motion on one force-model seam ([`forces`]): translational Cowell dynamics
//! ([`orbit`]) and the ballistic-coefficient schedules of drag ([`ballistic`]). The coupled
//! attitude–orbit dynamics of P1 (`sim::p1::dynamics`) uses the same force models.

pub mod ballistic;
pub mod forces;
pub mod orbit;

pub use ballistic::BallisticSchedule;
pub use forces::{
    Actuation, BallisticSource, DragForce, ForceInput, ForceModel, ForceSet, GravityForce,
    MagneticTorque, ThrustForce, Wrench,
};
pub use orbit::{OrbitDynamics, OrbitState, ORBIT_STATE_DIM};

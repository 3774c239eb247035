//! Equations of motion: translational (Cowell, GCRF) with selectable forces, and — in `coupled` —
//! attitude and orbit together for P1.

pub mod ballistic;
pub mod orbit;

pub use ballistic::BallisticSchedule;
pub use orbit::{OrbitDynamics, OrbitForces, ORBIT_STATE_DIM};

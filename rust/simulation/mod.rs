//! The flight simulator's numerical core (thesis chapter 5): the MPC tracker of each UAV (`mpc`), the UAV's
//! controller and thrust (`plant`), the object hanging from both grippers (`load`: its parameters and statics),
//! the coupled mechanics of UAVs and object (`mechanics`), the two stepped together (`pair`) and the
//! trajectories the trackers sample (`trajectory`). The loop, the setpoint handshake, the gripper boards and the
//! mission are Python (`dualcarry.simulation`); each control step calls in here once per UAV and once for the pair.

pub mod load;
pub mod mechanics;
pub mod mpc;
pub mod pair;
pub mod plant;
pub mod trajectory;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_load;

pub use load::{swing_angle, Formation, Geometry, Hang, LoadParams, G};
pub use mechanics::{Body, Joint, Link, Mechanics};
pub use mpc::{AxisLimits, MpcParams, StepOutcome, Tracker, TrackerStats};
pub use pair::{Event, PairFlight, Sample, CAPTURE_RADIUS, CONTACT_TOLERANCE};
pub use plant::{Command, Plant, PlantParams, Wind};
pub use trajectory::{TimeScaling, Trajectory};

//! Forward kinematics and geometric Jacobians of serial chains ([`KinematicsData`]), and the
//! relative kinematics of two arms ([`DualArmData`], eq. 2-4), written into preallocated buffers
//! without heap allocation.

mod forward;
mod relative;

pub use forward::{KinematicsData, KinematicsError};
pub use relative::{Arm, ArmId, ArmKinematicsError, DualArm, DualArmData};

//! Forward kinematics and geometric Jacobians of serial chains, written into preallocated
//! buffers ([`KinematicsData`]) without heap allocation.

mod forward;

pub use forward::{KinematicsData, KinematicsError};

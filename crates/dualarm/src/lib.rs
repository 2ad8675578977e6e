//! # dualarm
//!
//! Cooperative control of two robot arms that hold one object.

pub mod controller;
pub mod files;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod spatial;

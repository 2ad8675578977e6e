//! Physics in the loop (cargo feature `mujoco`): the experiment's arms and the held object as rigid
//! bodies in MuJoCo 3.17 (through `mujoco-rs`).
//!
//! * [`mjcf`]: the MJCF model generated from our own arm models and their dynamics files;
//! * [`plant`]: the simulated robots of `[robot] model = "mujoco"`: servoed joints, gravity
//!   compensation, the object welded to every arm's tool, and the internal wrench on the object.
//!
//! `docs/physics.md` explains the model.

pub mod mjcf;
pub mod plant;

pub use plant::{PhysicsError, PhysicsPlant};

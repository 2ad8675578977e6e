//! The integration tests of `dualarm-sim`, in one test binary: the shipped scenario files, the
//! paper's claims, determinism and the allocation-free simulation step.

mod bad_input;
mod determinism;
mod fuzz;
mod golden;
#[cfg(feature = "mujoco")]
mod mujoco;
mod paper_claims;
mod physics_files;
mod scenario_files;
mod sim_allocation;

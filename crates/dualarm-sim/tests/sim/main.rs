//! The integration tests of `dualarm-sim`, in one test binary: the shipped scenario files, the
//! paper's claims, determinism, the allocation-free simulation step and runs written into a
//! directory.

mod bad_input;
mod determinism;
mod fuzz;
mod golden;
mod hard_bounds;
mod lower_levels;
#[cfg(feature = "mujoco")]
mod mujoco;
mod output_dir;
mod own_arms;
mod paper_claims;
mod physics_files;
mod scenario_files;
mod sim_allocation;

//! The integration tests of `dualarm-sim`, in one test binary: the shipped scenario files, the
//! paper's claims, determinism and the allocation-free simulation step.

mod bad_input;
mod determinism;
mod fuzz;
mod golden;
mod paper_claims;
mod scenario_files;
mod sim_allocation;

//! The integration tests of the `dualarm` core crate, in one test binary (one link instead of one
//! per file). Each module holds one contract; `common` and `pair` are the shared fixtures.

mod common;
mod eigen_job;
mod pair;

mod activation;
mod allocation;
mod bad_input;
mod bounded_runs;
mod bounded_steps;
mod dh_vs_urdf;
mod hierarchy;
mod jacobian_fd;
mod kinematics_reference;
mod model_files;
mod promotion;
mod relative_jacobian;
mod samples;
mod singularity;
mod sns_qp;
mod strict_hierarchy;
mod task_jacobians;
mod threads;
mod versus_eigen;

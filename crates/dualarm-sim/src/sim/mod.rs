//! The simulator: runs a [`crate::scenario::Scenario`] step by step and measures it.
//!
//! One step k (time `t_k = k·Δt`):
//! 1. the reference generator samples arm A's trajectory at `t_k` (position, feed-forward
//!    velocity, held orientation) beside the held relative pose;
//! 2. the joint sensors report the true positions, with noise in the hardware model
//!    ([`plant`]);
//! 3. the [`dualarm::controller::Controller`] computes the joint velocities of eq. (16);
//! 4. the errors are measured on the true state and accumulated ([`metrics`]); a log row may be
//!    written ([`log`]);
//! 5. the robots respond to the command over one period: exactly (ideal), through delay,
//!    saturation and a first-order lag (hardware), or as rigid bodies in MuJoCo holding the object
//!    (physics, cargo feature `mujoco`; the internal wrench on the object: [`wrench`]).
//!
//! [`Simulation::step`] never allocates; a full run gives a [`Summary`] (`summary.json`), and
//! [`claims`] checks the paper's claims attached to the scenario. [`run_into_dir`] writes a run's
//! log and summary into a directory that changes all at once ([`output`]).

pub mod claims;
mod describe;
mod independent;
pub mod log;
pub mod metrics;
#[cfg(feature = "mujoco")]
pub mod mujoco;
pub mod output;
pub mod plant;
mod robots;
mod simulation;
pub mod wrench;

pub use claims::{evaluate_all, ClaimResult, RunKey};
pub use describe::describe;
pub use log::CsvLog;
pub use metrics::{JointLimitSummary, PhysicsSummary, StepErrors, Summary};
pub use output::{run_into_dir, Kind, OutputError, RunOutcome, Staging};
pub use simulation::{no_progress, run_summary, Divergence, FailedStep, Simulation, StepRecord};

use crate::scenario::ScenarioError;
use dualarm::controller::ConfigError;

/// A run that could not be done.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The controller rejected the scenario's configuration (validation should have caught it).
    #[error("scenario {scenario}: {source}")]
    Controller {
        /// Scenario name.
        scenario: String,
        /// The controller's error.
        source: ConfigError,
    },
    /// A reference of the scenario is not a valid target (validation should have caught it).
    #[error("scenario {scenario}: {message}")]
    Target {
        /// Scenario name.
        scenario: String,
        /// What is wrong.
        message: String,
    },
    /// Another scenario a claim needs could not be loaded.
    #[error(transparent)]
    Scenario(ScenarioError),
    /// The physics model could not be built (cargo feature `mujoco`).
    #[error("scenario {scenario}: {message}")]
    Physics {
        /// Scenario name.
        scenario: String,
        /// What went wrong.
        message: String,
    },
    /// The log could not be written.
    #[error("cannot write the log: {0}")]
    Log(std::io::Error),
    /// The run diverged: a joint position, a command or an error left the simulator's bound.
    #[error("scenario {scenario}: the run diverged at {divergence}")]
    Diverged {
        /// Scenario name.
        scenario: String,
        /// Where and what.
        divergence: Divergence,
    },
    /// The run was stopped by its progress callback ([`Simulation::run`]), at its end too; nothing
    /// of it is written ([`run_into_dir`]).
    #[error("scenario {scenario}: the run was stopped after {done} of {total} steps; nothing is written")]
    Stopped {
        /// Scenario name.
        scenario: String,
        /// Steps done.
        done: usize,
        /// Steps in the run (the initial state included).
        total: usize,
    },
    /// The run's summary holds a number that is not finite (JSON would print it as `null`), so it
    /// is not written ([`run_into_dir`]).
    #[error(
        "scenario {scenario}: the run's {key} is {value}, not a finite number; no summary is written"
    )]
    NonFiniteSummary {
        /// Scenario name.
        scenario: String,
        /// The summary's key path (`joint_limits[0].min_margin_rad`).
        key: String,
        /// Its value.
        value: f64,
    },
    /// An output directory that cannot take the run, or a file of it that cannot be written
    /// ([`output`]).
    #[error(transparent)]
    Output(#[from] OutputError),
}

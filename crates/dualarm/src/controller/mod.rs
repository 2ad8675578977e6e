//! The cooperative controller of the paper (eq. 8, 13-18): configuration, joint-limit repulsion,
//! priority promotion and the control step.

pub mod config;
pub mod cooperative;
pub mod limits;
pub mod priority;

pub use config::{ConfigError, ControllerConfig};
pub use cooperative::{Controller, Reference, StepOutcome, StepStatus};
pub use limits::{smooth_activation, Activation, JointLimit, Repulsion};
pub use priority::{analyse_redundancy, PriorityMode, Promotion, RedundancyAnalysis};

//! The controller: a strict hierarchy of tasks over a rig of arms ([`Controller`], built from a
//! [`StackConfig`] of [`Task`]s), the joint-limit repulsion of eq. (13)-(15) ([`JointLimit`],
//! placed by a [`JointLimitTerm`]), the priority promotion of eq. (18) ([`ArmSet`],
//! [`PriorityMode`]), hard joint bounds kept by saturation in the null space ([`JointBounds`]),
//! and the paper's cooperative controller as one configuration of it ([`CooperativeConfig`]).

pub mod bounds;
pub mod cooperative;
pub mod limits;
pub mod priority;
mod stack;
mod step;
pub mod task;

pub use bounds::{
    braking_speed, BoundError, BoundField, BoundsError, BoxReport, JointBound, JointBounds,
};
pub use cooperative::{CooperativeConfig, RelativeSpec};
pub use limits::{
    cubic_activation, smooth_activation, Activation, JointLimit, LimitError, LimitField, Repulsion,
    RepulsionTarget,
};
pub use priority::{analyse_redundancy, ArmSet, PriorityMode, RedundancyAnalysis};
pub use stack::{
    ConfigError, JointLimitTerm, StackConfig, TargetError, DEFAULT_MAX_JOINT_SPEED, MAX_LEVELS,
};
pub use step::{BoundsStatus, Controller, StepOutcome, StepStatus, TaskId, TaskLayout};
pub use task::{Target, Task, TaskKind, ROTATION_TOLERANCE};

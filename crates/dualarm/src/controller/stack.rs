//! The description of a stack of tasks, validated once when a [`crate::controller::Controller`] is
//! built: levels of tasks (highest priority first), the joint-limit term and where each arm's part
//! of it sits, the form of the hierarchy, the inverse and the speed bound.

use crate::controller::bounds::{BoundsError, JointBounds};
use crate::controller::limits::{Activation, JointLimit, LimitError, RepulsionTarget};
use crate::controller::priority::{ArmSet, PriorityMode};
use crate::controller::task::{Task, TaskKind};
use crate::kinematics::Rig;
use crate::linalg::{HierarchyForm, InverseError, InverseMethod};
use crate::spatial::{Components, OrientationError};

/// The largest number of priority levels (so that [`crate::controller::StepStatus`] has a fixed
/// size and stays `Copy`).
pub const MAX_LEVELS: usize = 8;

/// The speed bound (rad/s or m/s) of a stack that does not set one: the command is scaled down
/// uniformly (direction kept) so that no joint exceeds it. A safety net against a runaway command,
/// not a model of any arm: set your robot's own bound.
pub const DEFAULT_MAX_JOINT_SPEED: f64 = 10.0;

/// The joint-limit repulsion of eq. (13)-(15) and where it sits.
///
/// For each limited joint, `q̇⁺ = h·w(α)·(q_T − q)` (see [`JointLimit`]). Each arm's block of `q̇⁺` is
/// either *promoted* — added as a joint-space velocity at level `promote_to`, so that it is kept by
/// the levels above and competes with that level — or placed *below* every level:
///
/// * paper form (eq. 16): projected onto the null space of the arm's own task rows
///   (`P_X = I − J_X⁺J_X`, `J_X` the arm's tool Jacobian in the world frame on the rows
///   `own_task_rows[X]`), then added at the innermost level, inside the projectors of the levels
///   above it, as eq. (16) writes `P_R·P_AB·q̇⁺`;
/// * exact form: projected onto the null space of every level (`Pᴬ_L·q̇⁺`).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimitTerm {
    /// One entry per joint of the rig, stacked (`None`: no repulsion).
    pub limits: Vec<Option<JointLimit>>,
    /// Smooth (eq. 15), binary or cubic activation.
    pub activation: Activation,
    /// What the repulsion pulls towards: the nearer threshold (eq. 13) or the range's centre.
    pub target: RepulsionTarget,
    /// Which arms are promoted ([`PriorityMode::Auto`]: from the redundancy left by levels
    /// `0..=promote_to`).
    pub priority: PriorityMode,
    /// The level (from 0) a promoted arm's repulsion is added at; the paper's is 1 (arm A's task).
    pub promote_to: usize,
    /// Per arm: the rows of its world tool Jacobian that define its own-task projector in the
    /// paper form (the paper's `P_A` from A's task rows and `P_B` from B's).
    pub own_task_rows: Vec<Components>,
}

impl JointLimitTerm {
    /// No limit yet on a rig of `arms` arms with `dof` joints: smooth activation towards the
    /// thresholds, automatic priority, promotion to level 1, own-task rows of all six components.
    pub fn new(dof: usize, arms: usize) -> JointLimitTerm {
        JointLimitTerm {
            limits: vec![None; dof],
            activation: Activation::Smooth,
            target: RepulsionTarget::Threshold,
            priority: PriorityMode::Auto,
            promote_to: 1,
            own_task_rows: vec![Components::ALL; arms],
        }
    }
}

/// Everything that shapes a [`crate::controller::Controller`].
#[derive(Clone, Debug, PartialEq)]
pub struct StackConfig {
    /// The priority levels, highest first; each one or more tasks whose rows are stacked.
    pub levels: Vec<Vec<Task>>,
    /// The joint-limit repulsion, if any.
    pub joint_limits: Option<JointLimitTerm>,
    /// The paper's hierarchy form or the exact one.
    pub form: HierarchyForm,
    /// How the levels' Jacobians are inverted.
    pub inverse: InverseMethod,
    /// The orientation error of every pose task (the rotation rows of `e` in `ẋ_d + K·e`): the
    /// log map `log(R_d·Rᵀ)` (the default) or the first-order `½·Σ rᵢ × r_dᵢ`.
    pub orientation_error: OrientationError,
    /// The uniform speed bound (rad/s or m/s), finite and > 0. Without hard bounds the command is
    /// scaled down uniformly to respect it; with them it caps every joint's `max_velocity`.
    pub max_joint_speed: f64,
    /// Hard joint bounds (position, speed, acceleration) that no command crosses, kept by saturation
    /// in the null space ([`JointBounds`], docs/controller.md); `None`: only the soft repulsion and
    /// the uniform speed bound.
    pub bounds: Option<JointBounds>,
}

impl StackConfig {
    /// A stack of `levels`, no joint limits, the paper's form, the damped inverse, the log-map
    /// orientation error, the default speed bound.
    pub fn new(levels: Vec<Vec<Task>>) -> StackConfig {
        StackConfig {
            levels,
            joint_limits: None,
            form: HierarchyForm::Paper,
            inverse: InverseMethod::DAMPED,
            orientation_error: OrientationError::Log,
            max_joint_speed: DEFAULT_MAX_JOINT_SPEED,
            bounds: None,
        }
    }

    /// Checks the configuration against `rig`; the error names the task, joint or field.
    pub fn validate(&self, rig: &Rig) -> Result<(), ConfigError> {
        if self.levels.is_empty() {
            return Err(ConfigError::NoLevel);
        }
        if self.levels.len() > MAX_LEVELS {
            return Err(ConfigError::TooManyLevels(self.levels.len()));
        }
        let mut names: Vec<&str> = Vec::new();
        for (l, tasks) in self.levels.iter().enumerate() {
            if tasks.is_empty() {
                return Err(ConfigError::EmptyLevel(l));
            }
            for task in tasks {
                if task.name.is_empty() {
                    return Err(ConfigError::TaskName {
                        level: l,
                        message: "a task needs a name".into(),
                    });
                }
                if names.contains(&task.name.as_str()) {
                    return Err(ConfigError::TaskName {
                        level: l,
                        message: format!("two tasks are named '{}'", task.name),
                    });
                }
                names.push(&task.name);
                validate_task(task, rig)?;
            }
        }
        if let Some(term) = &self.joint_limits {
            if term.limits.len() != rig.dof() {
                return Err(ConfigError::LimitCount {
                    expected: rig.dof(),
                    got: term.limits.len(),
                });
            }
            for (index, limit) in term.limits.iter().enumerate() {
                if let Some(limit) = limit {
                    limit
                        .validate()
                        .map_err(|error| ConfigError::JointLimit { index, error })?;
                }
            }
            if term.promote_to >= self.levels.len() {
                return Err(ConfigError::PromotionLevel {
                    level: term.promote_to,
                    levels: self.levels.len(),
                });
            }
            if term.own_task_rows.len() != rig.arm_count() {
                return Err(ConfigError::OwnTaskRows {
                    expected: rig.arm_count(),
                    got: term.own_task_rows.len(),
                });
            }
            if let PriorityMode::Explicit(set) = term.priority {
                if set.span() > rig.arm_count() {
                    return Err(ConfigError::PromotedArm {
                        promoted: set,
                        arms: rig.arm_count(),
                    });
                }
            }
        }
        self.inverse.validate().map_err(ConfigError::Inverse)?;
        if !(self.max_joint_speed.is_finite() && self.max_joint_speed > 0.0) {
            return Err(ConfigError::MaxJointSpeed(self.max_joint_speed));
        }
        if let Some(bounds) = &self.bounds {
            bounds.validate(rig.dof()).map_err(ConfigError::Bounds)?;
        }
        Ok(())
    }
}

fn validate_task(task: &Task, rig: &Rig) -> Result<(), ConfigError> {
    let bad = |message: String| ConfigError::Task {
        task: task.name.clone(),
        message,
    };
    let arm_ok = |arm: usize| {
        if arm < rig.arm_count() {
            Ok(())
        } else {
            Err(bad(format!(
                "arm {arm} does not exist: the rig has {} arms",
                rig.arm_count()
            )))
        }
    };
    match &task.kind {
        TaskKind::RelativePose { arm, reference } => {
            arm_ok(*arm)?;
            arm_ok(*reference)?;
            if arm == reference {
                return Err(bad(
                    "the relative pose of an arm in its own tool frame".into()
                ));
            }
        }
        TaskKind::ToolPose { arm } => arm_ok(*arm)?,
        TaskKind::Posture { joints } => {
            if joints.is_empty() {
                return Err(bad("a posture task needs at least one joint".into()));
            }
            for (k, &j) in joints.iter().enumerate() {
                if j >= rig.dof() {
                    return Err(bad(format!(
                        "joint index {j} does not exist: the rig has {} joints",
                        rig.dof()
                    )));
                }
                if joints[..k].contains(&j) {
                    return Err(bad(format!("joint index {j} is listed twice")));
                }
            }
        }
    }
    let expected = if task.is_pose() { 6 } else { task.rows() };
    if task.is_pose() && task.components.count() == 0 {
        return Err(bad(
            "a pose task needs at least one component (x, y, z, rx, ry, rz)".into(),
        ));
    }
    if task.gain.len() != expected {
        return Err(bad(format!(
            "expected {expected} gains, got {}",
            task.gain.len()
        )));
    }
    if let Some((i, g)) = task
        .gain
        .iter()
        .enumerate()
        .find(|(_, g)| !(g.is_finite() && **g >= 0.0))
    {
        return Err(ConfigError::Gain {
            task: task.name.clone(),
            row: i,
            value: *g,
        });
    }
    if let Some(target) = &task.target {
        crate::controller::step::check_target(task, target).map_err(|error| {
            ConfigError::Target {
                task: task.name.clone(),
                error,
            }
        })?;
    }
    Ok(())
}

/// A configuration that makes no controller; each variant names what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// No level.
    #[error("the stack needs at least one level")]
    NoLevel,
    /// More than [`MAX_LEVELS`] levels.
    #[error("the stack holds at most {MAX_LEVELS} levels, got {0}")]
    TooManyLevels(usize),
    /// A level without a task.
    #[error("level {0} (from 0) has no task")]
    EmptyLevel(usize),
    /// A missing or repeated task name.
    #[error("level {level} (from 0): {message}")]
    TaskName {
        /// The level.
        level: usize,
        /// What is wrong.
        message: String,
    },
    /// A task that does not fit the rig.
    #[error("task '{task}': {message}")]
    Task {
        /// The task's name.
        task: String,
        /// What is wrong.
        message: String,
    },
    /// A negative or non-finite gain.
    #[error("task '{task}': gain[{row}] must be finite and >= 0, got {value}")]
    Gain {
        /// The task's name.
        task: String,
        /// The row of the gain (`[x, y, z, rx, ry, rz]` or the posture's joints).
        row: usize,
        /// The value.
        value: f64,
    },
    /// An initial target that does not fit its task.
    #[error("task '{task}': target: {error}")]
    Target {
        /// The task's name.
        task: String,
        /// What is wrong.
        error: TargetError,
    },
    /// The joint-limit list does not have one entry per joint.
    #[error("joint limits: one entry per joint of the rig ({expected}), got {got}")]
    LimitCount {
        /// The rig's joints.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A joint limit that breaks its ordering.
    #[error("joint limit of stacked joint {index} (from 0): {error}")]
    JointLimit {
        /// The stacked joint index.
        index: usize,
        /// What is wrong, naming the field.
        error: LimitError,
    },
    /// A promotion level past the last level.
    #[error("joint limits: promote_to = {level}, but the stack has {levels} levels")]
    PromotionLevel {
        /// The level given.
        level: usize,
        /// The stack's levels.
        levels: usize,
    },
    /// Own-task rows not given per arm.
    #[error("joint limits: own_task_rows needs one entry per arm ({expected}), got {got}")]
    OwnTaskRows {
        /// The rig's arms.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A promoted arm that does not exist.
    #[error(
        "joint limits: the promotion of the arms {promoted} names an arm the rig does not have \
         (it has {arms}: indices 0 to {last})",
        last = .arms.saturating_sub(1)
    )]
    PromotedArm {
        /// The promoted arms (by index).
        promoted: ArmSet,
        /// The rig's arms.
        arms: usize,
    },
    /// A bad inverse parameter.
    #[error("inverse: {0}")]
    Inverse(InverseError),
    /// A speed bound that is not finite and positive.
    #[error("max_joint_speed must be finite and > 0, got {0}")]
    MaxJointSpeed(f64),
    /// Hard joint bounds that do not fit the rig or break their ranges.
    #[error("bounds: {0}")]
    Bounds(BoundsError),
    /// The rig itself.
    #[error("rig: {0}")]
    Rig(#[from] crate::kinematics::RigError),
}

/// A target that does not fit its task.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TargetError {
    /// A pose target for a posture task or joint targets for a pose task.
    #[error("a {expected} target is needed for this task")]
    WrongKind {
        /// `pose` or `joint`.
        expected: &'static str,
    },
    /// A NaN or infinite entry.
    #[error("a target entry is not finite")]
    NonFinite,
    /// A rotation that is not one: its columns not orthonormal within
    /// [`crate::controller::ROTATION_TOLERANCE`] (a rotation integrated or composed many times
    /// drifts: re-orthonormalise it first, e.g. with nalgebra's `Rotation3::renormalize`), or a
    /// reflection (`det R = −1`).
    #[error("the rotation is not a rotation matrix: {}", not_a_rotation(*.deviation))]
    NotARotation {
        /// The deviation found.
        deviation: f64,
    },
    /// Joint targets of the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    WrongLength {
        /// The task's joints.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// No task with this id.
    #[error("no task {0}")]
    UnknownTask(usize),
}

/// The reason of [`TargetError::NotARotation`] for the deviation `max |RᵀR − I|` found.
fn not_a_rotation(deviation: f64) -> String {
    let tolerance = crate::controller::task::ROTATION_TOLERANCE;
    if deviation <= tolerance {
        format!(
            "its columns are orthonormal (max |RᵀR − I| = {deviation:e}) but det R = −1 (a \
             reflection)"
        )
    } else {
        format!(
            "max |RᵀR − I| = {deviation:e}, above the tolerance {tolerance:e}; re-orthonormalise \
             it (e.g. nalgebra's Rotation3::renormalize)"
        )
    }
}

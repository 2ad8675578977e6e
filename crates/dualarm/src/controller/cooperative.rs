//! The paper's cooperative controller (eq. 16-18) as one configuration of the stack, for a rig of
//! any number of arms: one *master* arm whose tool follows a world trajectory, every other arm held
//! at a relative pose to the master's tool.
//!
//! ```text
//! level 1: the relative pose of every held arm X in the master's tool frame (rows stacked)
//! level 2: the master's tool pose in the world
//! levels 3…: any further tasks (e.g. a held arm's tool orientation)
//! joint limits: each arm's repulsion promoted to level 2 or below with its own-task projection
//! ```
//!
//! With two arms, master A and held B, this is exactly eq. (16):
//! `q̇ = J_R⁺(ẋ_Rd + K_R·e_R) + P_R([J_A 0]⁺(ẋ_Ad + K·e_A) + P_X·H·W·(q_T − q))`, with the
//! promotion `P_X` of eq. (18) chosen explicitly or from the redundancy left to each arm.

use crate::controller::bounds::JointBounds;
use crate::controller::limits::{Activation, JointLimit, RepulsionTarget};
use crate::controller::priority::PriorityMode;
use crate::controller::stack::{ConfigError, JointLimitTerm, StackConfig, DEFAULT_MAX_JOINT_SPEED};
use crate::controller::task::{Target, Task};
use crate::kinematics::Rig;
use crate::linalg::{HierarchyForm, InverseMethod};
use crate::spatial::{Components, OrientationError, Pose};

/// The relative task of one held arm (level 1).
#[derive(Clone, Debug, PartialEq)]
pub struct RelativeSpec {
    /// The rows controlled, in the master's tool frame.
    pub components: Components,
    /// `K_R` per row `[x, y, z, rx, ry, rz]` (1/s).
    pub gain: [f64; 6],
    /// The desired pose of the arm's tool in the master's tool frame (the task's initial target);
    /// `None`: set it with [`crate::controller::Controller::set_pose_target`] before the first step.
    pub pose: Option<Pose>,
}

/// The paper's controller for a rig: which arm is the master, the tasks' rows and gains, the joint
/// limits and the options. [`CooperativeConfig::stack`] turns it into a [`StackConfig`].
#[derive(Clone, Debug, PartialEq)]
pub struct CooperativeConfig {
    /// The master arm (index in the rig): its tool follows the world trajectory.
    pub master: usize,
    /// Per arm, in rig order, its relative task (the master's entry is ignored).
    pub relative: Vec<RelativeSpec>,
    /// The rows of the master's world task (level 2), in the world frame.
    pub master_components: Components,
    /// `K` per row (1/s).
    pub master_gain: [f64; 6],
    /// Levels below level 2, highest first (tasks named uniquely, not `relative_*` or `tool_*` of
    /// the preset's own).
    pub lower_levels: Vec<Vec<Task>>,
    /// One entry per joint of the rig, stacked.
    pub joint_limits: Vec<Option<JointLimit>>,
    /// Smooth (eq. 15), binary or cubic activation.
    pub activation: Activation,
    /// What the repulsion pulls towards: the nearer threshold (eq. 13) or the range's centre.
    pub repulsion_target: RepulsionTarget,
    /// Which arms' repulsion is promoted to level 2 (eq. 18), or automatic.
    pub priority: PriorityMode,
    /// Per arm, the rows of its world Jacobian that define its own-task projector `P_X` in the
    /// paper form (the master's: its task rows; the held arms have no task of their own in eq. 16,
    /// so these rows only shape the projector).
    pub projector_components: Vec<Components>,
    /// The paper's hierarchy form or the exact one.
    pub hierarchy: HierarchyForm,
    /// How Jacobians are inverted.
    pub inverse: InverseMethod,
    /// The orientation error of the relative and master tasks: `log(R_d·Rᵀ)` (the paper's) or
    /// `½·Σ rᵢ × r_dᵢ`.
    pub orientation_error: OrientationError,
    /// The uniform speed bound (rad/s or m/s).
    pub max_joint_speed: f64,
    /// Hard joint bounds kept by saturation in the null space (`None`: the paper's controller).
    pub bounds: Option<JointBounds>,
}

impl CooperativeConfig {
    /// The paper's settings for 3-D arms: full relative poses and a full master pose, gains 10/s, no
    /// joint limits, smooth activation towards the thresholds, automatic priority, the paper's form,
    /// the damped inverse, the log-map orientation error, the default speed bound.
    pub fn new(rig: &Rig, master: usize) -> CooperativeConfig {
        let arms = rig.arm_count();
        CooperativeConfig {
            master,
            relative: vec![
                RelativeSpec {
                    components: Components::ALL,
                    gain: [10.0; 6],
                    pose: None,
                };
                arms
            ],
            master_components: Components::ALL,
            master_gain: [10.0; 6],
            lower_levels: Vec::new(),
            joint_limits: vec![None; rig.dof()],
            activation: Activation::Smooth,
            repulsion_target: RepulsionTarget::Threshold,
            priority: PriorityMode::Auto,
            projector_components: vec![Components::ALL; arms],
            hierarchy: HierarchyForm::Paper,
            inverse: InverseMethod::DAMPED,
            orientation_error: OrientationError::Log,
            max_joint_speed: DEFAULT_MAX_JOINT_SPEED,
            bounds: None,
        }
    }

    /// The same for planar arms: every task on `x, y, rz`.
    pub fn planar(rig: &Rig, master: usize) -> CooperativeConfig {
        let mut config = CooperativeConfig::new(rig, master);
        for spec in &mut config.relative {
            spec.components = Components::PLANAR;
        }
        config.master_components = Components::PLANAR;
        config.projector_components.fill(Components::PLANAR);
        config
    }

    /// The name of arm `arm`'s relative task: `relative_<name>`.
    pub fn relative_task_name(rig: &Rig, arm: usize) -> String {
        format!("relative_{}", rig.name(arm).unwrap_or("?"))
    }

    /// The name of the master's world task: `tool_<name>`.
    pub fn master_task_name(&self, rig: &Rig) -> String {
        format!("tool_{}", rig.name(self.master).unwrap_or("?"))
    }

    /// The stack: level 1 the relative tasks of the held arms (in rig order), level 2 the master's
    /// tool pose, then `lower_levels`; the joint limits promoted to level 2 or placed below.
    pub fn stack(&self, rig: &Rig) -> Result<StackConfig, ConfigError> {
        let arms = rig.arm_count();
        if self.master >= arms {
            return Err(ConfigError::Task {
                task: self.master_task_name(rig),
                message: format!(
                    "master arm {} does not exist: the rig has {arms} arms",
                    self.master
                ),
            });
        }
        if arms < 2 {
            return Err(ConfigError::Task {
                task: self.master_task_name(rig),
                message: "cooperative manipulation needs at least two arms".into(),
            });
        }
        if self.relative.len() != arms || self.projector_components.len() != arms {
            return Err(ConfigError::OwnTaskRows {
                expected: arms,
                got: self.relative.len().min(self.projector_components.len()),
            });
        }
        let mut relative = Vec::with_capacity(arms - 1);
        for arm in (0..arms).filter(|&a| a != self.master) {
            let spec = &self.relative[arm];
            let mut task =
                Task::relative_pose(Self::relative_task_name(rig, arm), arm, self.master)
                    .with_components(spec.components)
                    .with_gains(&spec.gain);
            if let Some(pose) = spec.pose {
                task = task.with_target(Target::hold(pose));
            }
            relative.push(task);
        }
        let master = Task::tool_pose(self.master_task_name(rig), self.master)
            .with_components(self.master_components)
            .with_gains(&self.master_gain);
        let mut levels = vec![relative, vec![master]];
        levels.extend(self.lower_levels.iter().cloned());
        // Always present, limits or not: the promotion is decided (and reported) either way.
        let mut own = self.projector_components.clone();
        own[self.master] = self.master_components;
        let joint_limits = Some(JointLimitTerm {
            limits: self.joint_limits.clone(),
            activation: self.activation,
            target: self.repulsion_target,
            priority: self.priority,
            promote_to: 1,
            own_task_rows: own,
        });
        Ok(StackConfig {
            levels,
            joint_limits,
            form: self.hierarchy,
            inverse: self.inverse,
            orientation_error: self.orientation_error,
            max_joint_speed: self.max_joint_speed,
            bounds: self.bounds.clone(),
        })
    }
}

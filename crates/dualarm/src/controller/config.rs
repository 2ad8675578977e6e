//! The controller's configuration, validated once at construction.

use crate::controller::limits::{Activation, JointLimit};
use crate::controller::priority::PriorityMode;
use crate::linalg::{HierarchyForm, InverseMethod};
use crate::spatial::Components;

/// Everything that shapes the controller of eq. (16), validated by
/// [`crate::controller::Controller::new`].
///
/// Gains are diagonal, one entry per twist component `[x, y, z, rx, ry, rz]` (1/s); the entries of
/// unselected components are ignored. The paper uses `K = K_R = 10·I` (paper note 2).
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Rows of the relative task (level 1), in A's tool frame. `ALL` in 3-D, `PLANAR` for planar
    /// arms.
    pub relative_components: Components,
    /// Rows of arm A's world task (level 2), in the world frame. `ALL` for a full pose task; e.g.
    /// `PLANAR_POSITION` for the paper's Case II.
    pub arm_a_components: Components,
    /// Rows of arm B's Jacobian (world frame) that define `P_B` in the paper's form (paper note 3:
    /// B has no task of its own in eq. 16; these rows only shape the projector).
    pub arm_b_components: Components,
    /// `K_R`: gain of the relative-pose feedback (CLIK, eq. 8), 1/s.
    pub relative_gain: [f64; 6],
    /// `K`: gain of arm A's world-pose feedback, 1/s.
    pub arm_a_gain: [f64; 6],
    /// Limits of arm A's joints (`None`: no limit, `q̇⁺ = 0`); length n_a.
    pub joint_limits_a: Vec<Option<JointLimit>>,
    /// Limits of arm B's joints; length n_b.
    pub joint_limits_b: Vec<Option<JointLimit>>,
    /// Smooth (eq. 15) or binary activation.
    pub activation: Activation,
    /// Where the joint-limit term sits (eq. 16 / 18, or automatic).
    pub priority: PriorityMode,
    /// The paper's hierarchy form or the exact one.
    pub hierarchy: HierarchyForm,
    /// How Jacobians are inverted.
    pub inverse: InverseMethod,
    /// If set, the command is scaled down uniformly (direction kept) so that no joint exceeds this
    /// speed (rad/s or m/s); the status reports the scale.
    pub max_joint_speed: Option<f64>,
}

impl ControllerConfig {
    /// The paper's settings for two 3-D arms with `n_a`, `n_b` joints: full relative pose, full pose of
    /// A, gains 10, no joint limits, smooth activation, automatic priority, the paper's hierarchy form,
    /// damped inverse.
    pub fn new(n_a: usize, n_b: usize) -> ControllerConfig {
        ControllerConfig {
            relative_components: Components::ALL,
            arm_a_components: Components::ALL,
            arm_b_components: Components::ALL,
            relative_gain: [10.0; 6],
            arm_a_gain: [10.0; 6],
            joint_limits_a: vec![None; n_a],
            joint_limits_b: vec![None; n_b],
            activation: Activation::Smooth,
            priority: PriorityMode::Auto,
            hierarchy: HierarchyForm::Paper,
            inverse: InverseMethod::DAMPED,
            max_joint_speed: None,
        }
    }

    /// The same for planar arms: relative and world tasks on `x, y, rz`.
    pub fn planar(n_a: usize, n_b: usize) -> ControllerConfig {
        ControllerConfig {
            relative_components: Components::PLANAR,
            arm_a_components: Components::PLANAR,
            arm_b_components: Components::PLANAR,
            ..ControllerConfig::new(n_a, n_b)
        }
    }
}

/// A configuration that makes no controller. The message names the field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("controller configuration: {field}: {message}")]
pub struct ConfigError {
    /// The field, e.g. `relative_gain[2]` or `joint_limits_b (joint 1)`.
    pub field: String,
    /// What is wrong, with the valid range.
    pub message: String,
}

impl ConfigError {
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> ConfigError {
        ConfigError {
            field: field.into(),
            message: message.into(),
        }
    }
}

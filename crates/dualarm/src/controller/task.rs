//! The task vocabulary of the stack: what a task controls, its rows, its error, its Jacobian and its
//! target (mink's and pink's small vocabulary, with priorities left to the stack).
//!
//! Every task has r rows, an error `e` (r entries), a Jacobian `J` (r × the rig's joints, columns
//! in the rig's stacked joint order) and a desired task velocity `v = ẋ_d + K·e` (feed-forward plus a
//! diagonal gain K, 1/s). The error is defined so that moving along `J·q̇ = v` drives it to zero:
//!
//! | kind | rows | error e | Jacobian J |
//! |---|---|---|---|
//! | [`TaskKind::RelativePose`] (eq. 2-4, 8) | the selected `[x, y, z, rx, ry, rz]` | `[P_d − P; log(R_d·Rᵀ)]`, `P`, `R` the pose of `arm`'s tool in `reference`'s tool frame, expressed there | `J_R = [−Ψ·Ω_R·J_R, Ω_X·J_X]` in the reference tool frame |
//! | [`TaskKind::ToolPose`] | the selected `[x, y, z, rx, ry, rz]` | `[p_d − p; log(R_d·Rᵀ)]` of `arm`'s tool in the world | the tool Jacobian rotated into the world frame |
//! | [`TaskKind::Posture`] | one per listed joint | `q_d − q` | the rows of the identity at those joints |
//!
//! The position rows of the pose errors are exactly `−∂e/∂q = J`; the rotation rows are the
//! rotation vector of `R_d·Rᵀ`, whose derivative is `−J_r⁻¹(e)·J_ω` (`J_r` the right Jacobian of
//! SO(3)), equal to `−J_ω` at `e = 0`: the standard CLIK error (Siciliano's "angle-axis" error),
//! tested against finite differences in both forms.
//!
//! The joint-limit repulsion of eq. (13)-(15) is not a task of this list: it is a joint-space
//! velocity placed by the stack (see [`crate::controller::JointLimitTerm`]).

use crate::spatial::{Components, Pose, Twist};

/// What a task controls. Arms are indices into the rig, joints indices into its stacked joint
/// vector.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum TaskKind {
    /// The pose of `arm`'s tool in `reference`'s tool frame (the relative task, eq. 2-4 and 8).
    RelativePose {
        /// The arm whose tool is held (B in the paper).
        arm: usize,
        /// The arm in whose tool frame the pose is expressed (the master, A in the paper).
        reference: usize,
    },
    /// The pose of `arm`'s tool in the world frame.
    ToolPose {
        /// The arm.
        arm: usize,
    },
    /// The positions of the listed joints (stacked indices, each at most once).
    Posture {
        /// The joints, in row order.
        joints: Vec<usize>,
    },
}

/// A task's target: what its error is measured against, with the feed-forward velocity.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// For pose tasks: the desired pose (`reference_tool_from_tool` or `world_from_tool`) and the
    /// desired twist `[v; ω]` in the task's frame (m/s, rad/s).
    Pose {
        /// The desired pose; its rotation must be a rotation matrix (within 1e-6).
        pose: Pose,
        /// The feed-forward twist.
        twist: Twist,
    },
    /// For posture tasks: desired positions (rad or m) and feed-forward velocities, one per joint of
    /// the task.
    Joints {
        /// `q_d`.
        positions: Vec<f64>,
        /// `q̇_d`.
        velocities: Vec<f64>,
    },
}

impl Target {
    /// Hold a pose: zero feed-forward.
    pub fn hold(pose: Pose) -> Target {
        Target::Pose {
            pose,
            twist: Twist::zeros(),
        }
    }

    /// Hold joint positions: zero feed-forward.
    pub fn hold_joints(positions: &[f64]) -> Target {
        Target::Joints {
            positions: positions.to_vec(),
            velocities: vec![0.0; positions.len()],
        }
    }
}

/// One task of a stack: a name (unique in the stack, for messages, logs and bindings), what it
/// controls, its rows, gains and initial target.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Unique in the stack.
    pub name: String,
    /// What it controls.
    pub kind: TaskKind,
    /// Pose tasks: the rows `[x, y, z, rx, ry, rz]` controlled, in the task's frame. Ignored by
    /// posture tasks (their rows are their joints).
    pub components: Components,
    /// The diagonal feedback gain K (1/s): six entries `[x, y, z, rx, ry, rz]` for pose tasks
    /// (unselected rows ignored), one per joint for posture tasks.
    pub gain: Vec<f64>,
    /// The target at construction; `None` leaves the task without one, and every step reports
    /// [`crate::controller::StepOutcome::MissingTarget`] (zero command) until it is set.
    pub target: Option<Target>,
}

impl Task {
    /// The pose of `arm`'s tool in `reference`'s tool frame, all six rows, gain 10/s (the paper's).
    /// Its target is [`crate::kinematics::RigData::relative_pose`]`(reference, arm)` (note the
    /// order there: the reference first).
    pub fn relative_pose(name: impl Into<String>, arm: usize, reference: usize) -> Task {
        Task {
            name: name.into(),
            kind: TaskKind::RelativePose { arm, reference },
            components: Components::ALL,
            gain: vec![10.0; 6],
            target: None,
        }
    }

    /// The pose of `arm`'s tool in the world, all six rows, gain 10/s.
    pub fn tool_pose(name: impl Into<String>, arm: usize) -> Task {
        Task {
            name: name.into(),
            kind: TaskKind::ToolPose { arm },
            components: Components::ALL,
            gain: vec![10.0; 6],
            target: None,
        }
    }

    /// The positions of `joints` (stacked indices), gain 1/s.
    pub fn posture(name: impl Into<String>, joints: Vec<usize>) -> Task {
        let rows = joints.len();
        Task {
            name: name.into(),
            kind: TaskKind::Posture { joints },
            components: Components::NONE,
            gain: vec![1.0; rows],
            target: None,
        }
    }

    /// The same task on the rows `components` (pose tasks).
    pub fn with_components(mut self, components: Components) -> Task {
        self.components = components;
        self
    }

    /// The same task with gain `k` (1/s) on every row.
    pub fn with_gain(mut self, k: f64) -> Task {
        self.gain.fill(k);
        self
    }

    /// The same task with one gain per row (six for pose tasks, one per joint for posture).
    pub fn with_gains(mut self, gains: &[f64]) -> Task {
        self.gain = gains.to_vec();
        self
    }

    /// The same task with an initial target.
    pub fn with_target(mut self, target: Target) -> Task {
        self.target = Some(target);
        self
    }

    /// The number of task rows r.
    pub fn rows(&self) -> usize {
        match &self.kind {
            TaskKind::RelativePose { .. } | TaskKind::ToolPose { .. } => self.components.count(),
            TaskKind::Posture { joints } => joints.len(),
        }
    }

    /// Whether the task's rows are twist components (a pose task).
    pub fn is_pose(&self) -> bool {
        !matches!(self.kind, TaskKind::Posture { .. })
    }
}

/// The largest deviation `max |RᵀR − I|` (and a positive determinant) accepted for a target
/// rotation: a rotation matrix up to rounding of a few operations.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// Whether `pose` is finite and its rotation a proper rotation within [`ROTATION_TOLERANCE`]
/// (columns of unit length and mutually orthogonal, `max |RᵀR − I|`, and the third the cross
/// product of the first two, which makes `det R = +1`); `Err` gives the deviation found.
pub fn check_pose(pose: &Pose) -> Result<(), f64> {
    if !crate::spatial::pose_is_finite(pose) {
        return Err(f64::INFINITY);
    }
    let r = pose.rotation.matrix();
    let (x, y, z) = (r.column(0), r.column(1), r.column(2));
    let deviation = [
        x.dot(&x) - 1.0,
        y.dot(&y) - 1.0,
        z.dot(&z) - 1.0,
        x.dot(&y),
        y.dot(&z),
        z.dot(&x),
    ]
    .iter()
    .fold(0.0f64, |m, v| m.max(v.abs()));
    // With orthonormal columns, z = ±x × y; the sign is the determinant's.
    let handed = x.cross(&y).dot(&z) > 0.0;
    if deviation <= ROTATION_TOLERANCE && handed {
        Ok(())
    } else {
        Err(deviation)
    }
}

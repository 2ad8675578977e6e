//! The paper's claims attached to a scenario (`[[expect]]`), typed. They are written once, in the
//! shipped scenario files, and checked by `dualarm reproduce` and by the tests
//! (`crate::sim::claims` evaluates them).

use std::path::PathBuf;

/// A value of a run's [`Summary`](crate::sim::Summary) that a claim can name: one of its scalars,
/// the smallest margin of one limited joint, the largest relative error of one held arm, or an error
/// of one task below level 2. The names are written here once: they are the keys of `summary.json`
/// for the scalars (a test holds every scalar to the key of the same value), the names scenario
/// files use (`metric = "max_path_error_m"`) and the labels of results.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Metric {
    /// `max_relative_position_error_m` (m), over every held arm.
    MaxRelativePositionError,
    /// `max_relative_orientation_error_rad` (rad), over every held arm.
    MaxRelativeOrientationError,
    /// `max_path_error_m` (m): the master's tool from its path.
    MaxPathError,
    /// `final_path_error_m` (m).
    FinalPathError,
    /// `max_path_error_before_critical_m` (m).
    MaxPathErrorBeforeCritical,
    /// `max_path_error_while_critical_m` (m).
    MaxPathErrorWhileCritical,
    /// `max_arm_a_orientation_error_rad` (rad): the master's tool orientation (arm A in the paper).
    MaxArmAOrientationError,
    /// `max_joint_velocity_rad_s` (rad/s).
    MaxJointVelocity,
    /// `max_joint_velocity_jump_rad_s` (rad/s).
    MaxJointVelocityJump,
    /// `max_joint_acceleration_jump_rad_s2` (rad/s²).
    MaxJointAccelerationJump,
    /// `time_critical_s` (s).
    TimeCritical,
    /// `failed_steps` (a count).
    FailedSteps,
    /// `min_relative_singular_value`.
    MinRelativeSingularValue,
    /// `max_damping`.
    MaxDamping,
    /// `max_bound_violation_rad` (rad): how far a limited joint went beyond its limits (0: kept).
    MaxBoundViolation,
    /// `time_saturated_s` (s): time in which hard bounds changed the command.
    TimeSaturated,
    /// `max_internal_force_n` (N): physics runs only ([`crate::sim::wrench`]).
    MaxInternalForce,
    /// `rms_internal_force_n` (N): physics runs only.
    RmsInternalForce,
    /// `max_internal_torque_nm` (N·m): physics runs only.
    MaxInternalTorque,
    /// `rms_internal_torque_nm` (N·m): physics runs only.
    RmsInternalTorque,
    /// `physics_warnings` (a count of MuJoCo's warnings): physics runs only.
    PhysicsWarnings,
    /// The smallest margin of a limited joint to its limits (rad; negative: crossed), the
    /// `min_margin_rad` of its `joint_limits` entry; named `q_<arm><joint>_min_margin_rad`, e.g.
    /// `q_b1_min_margin_rad`.
    JointMargin {
        /// The arm's name.
        arm: String,
        /// Joint number from 1.
        joint: usize,
    },
    /// One held arm's largest relative error: `relative_<arm>_max_position_error_m` or
    /// `relative_<arm>_max_orientation_error_rad`.
    Relative {
        /// The held arm's name.
        arm: String,
        /// Orientation (rad) rather than position (m).
        orientation: bool,
    },
    /// An error of a task below level 2: `task_<name>_<max|final>_<position_error_m |
    /// orientation_error_rad | joint_error_rad>`.
    Task {
        /// The task's name.
        name: String,
        /// Which of its errors.
        error: TaskError,
    },
    /// How well the command met a priority level (from 1), over the steps whose command was
    /// computed: `level_<k>_max_residual` (the largest `‖J·q̇ − v‖`, task-space units) or
    /// `level_<k>_steps_not_met` (a count).
    Level {
        /// The level, from 1.
        level: usize,
        /// The count of steps not met rather than the largest residual.
        steps_not_met: bool,
    },
    /// The smallest scale factor hard bounds gave a priority level (from 1):
    /// `level_<k>_min_scale` (1: never scaled).
    LevelScale {
        /// The level, from 1.
        level: usize,
    },
}

/// Which error of a task a [`Metric::Task`] names: the largest over the run or the last, of its
/// position rows (m), rotation rows (rad) or posture joints (rad); each is the norm over the task's
/// rows of that kind (0 when it has none).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TaskError {
    /// `max_position_error_m`.
    MaxPosition,
    /// `final_position_error_m`.
    FinalPosition,
    /// `max_orientation_error_rad`.
    MaxOrientation,
    /// `final_orientation_error_rad`.
    FinalOrientation,
    /// `max_joint_error_rad`.
    MaxJoint,
    /// `final_joint_error_rad`.
    FinalJoint,
}

impl TaskError {
    /// Every task error, in the order of `summary.json`'s task entries.
    pub const ALL: [TaskError; 6] = [
        TaskError::MaxPosition,
        TaskError::FinalPosition,
        TaskError::MaxOrientation,
        TaskError::FinalOrientation,
        TaskError::MaxJoint,
        TaskError::FinalJoint,
    ];

    /// The key in a task's `summary.json` entry.
    pub fn key(self) -> &'static str {
        match self {
            TaskError::MaxPosition => "max_position_error_m",
            TaskError::FinalPosition => "final_position_error_m",
            TaskError::MaxOrientation => "max_orientation_error_rad",
            TaskError::FinalOrientation => "final_orientation_error_rad",
            TaskError::MaxJoint => "max_joint_error_rad",
            TaskError::FinalJoint => "final_joint_error_rad",
        }
    }
}

impl Metric {
    /// Every scalar of a summary, in the order of `summary.json`.
    pub const SCALARS: [Metric; 16] = [
        Metric::MaxRelativePositionError,
        Metric::MaxRelativeOrientationError,
        Metric::MaxPathError,
        Metric::FinalPathError,
        Metric::MaxPathErrorBeforeCritical,
        Metric::MaxPathErrorWhileCritical,
        Metric::MaxArmAOrientationError,
        Metric::MaxJointVelocity,
        Metric::MaxJointVelocityJump,
        Metric::MaxJointAccelerationJump,
        Metric::TimeCritical,
        Metric::FailedSteps,
        Metric::MinRelativeSingularValue,
        Metric::MaxDamping,
        Metric::MaxBoundViolation,
        Metric::TimeSaturated,
    ];

    /// The scalars of physics runs only (`[robot] model = "mujoco"`; absent from other summaries).
    pub const PHYSICS: [Metric; 5] = [
        Metric::MaxInternalForce,
        Metric::RmsInternalForce,
        Metric::MaxInternalTorque,
        Metric::RmsInternalTorque,
        Metric::PhysicsWarnings,
    ];

    /// The `summary.json` key of a scalar; `None` for the named kinds (joint margins, per-arm
    /// relative errors, task errors), which sit in the summary's lists.
    pub fn key(&self) -> Option<&'static str> {
        Some(match self {
            Metric::MaxRelativePositionError => "max_relative_position_error_m",
            Metric::MaxRelativeOrientationError => "max_relative_orientation_error_rad",
            Metric::MaxPathError => "max_path_error_m",
            Metric::FinalPathError => "final_path_error_m",
            Metric::MaxPathErrorBeforeCritical => "max_path_error_before_critical_m",
            Metric::MaxPathErrorWhileCritical => "max_path_error_while_critical_m",
            Metric::MaxArmAOrientationError => "max_arm_a_orientation_error_rad",
            Metric::MaxJointVelocity => "max_joint_velocity_rad_s",
            Metric::MaxJointVelocityJump => "max_joint_velocity_jump_rad_s",
            Metric::MaxJointAccelerationJump => "max_joint_acceleration_jump_rad_s2",
            Metric::TimeCritical => "time_critical_s",
            Metric::FailedSteps => "failed_steps",
            Metric::MinRelativeSingularValue => "min_relative_singular_value",
            Metric::MaxDamping => "max_damping",
            Metric::MaxBoundViolation => "max_bound_violation_rad",
            Metric::TimeSaturated => "time_saturated_s",
            Metric::MaxInternalForce => "max_internal_force_n",
            Metric::RmsInternalForce => "rms_internal_force_n",
            Metric::MaxInternalTorque => "max_internal_torque_nm",
            Metric::RmsInternalTorque => "rms_internal_torque_nm",
            Metric::PhysicsWarnings => "physics_warnings",
            Metric::JointMargin { .. }
            | Metric::Relative { .. }
            | Metric::Task { .. }
            | Metric::LevelScale { .. }
            | Metric::Level { .. } => return None,
        })
    }

    /// The metric of a name (see [`std::fmt::Display`]): a scalar's key,
    /// `q_<arm><joint>_min_margin_rad`, `relative_<arm>_max_<position_error_m|orientation_error_rad>`
    /// or `task_<name>_<error>`. Only the form is checked here; the scenario checks that the arm,
    /// joint or task exists.
    pub fn parse(name: &str) -> Option<Metric> {
        if let Some(m) = Metric::SCALARS
            .into_iter()
            .chain(Metric::PHYSICS)
            .find(|m| m.key() == Some(name))
        {
            return Some(m);
        }
        if let Some(rest) = name
            .strip_prefix("q_")
            .and_then(|r| r.strip_suffix("_min_margin_rad"))
        {
            let split = rest.trim_end_matches(|c: char| c.is_ascii_digit()).len();
            let (arm, digits) = rest.split_at(split);
            if !is_arm_name(arm) || digits.is_empty() || digits.starts_with('0') {
                return None;
            }
            return Some(Metric::JointMargin {
                arm: arm.to_string(),
                joint: digits.parse().ok()?,
            });
        }
        if let Some(rest) = name.strip_prefix("relative_") {
            for (suffix, orientation) in [
                ("_max_position_error_m", false),
                ("_max_orientation_error_rad", true),
            ] {
                if let Some(arm) = rest.strip_suffix(suffix) {
                    return is_arm_name(arm).then(|| Metric::Relative {
                        arm: arm.to_string(),
                        orientation,
                    });
                }
            }
            return None;
        }
        if let Some(rest) = name.strip_prefix("level_") {
            if let Some(digits) = rest.strip_suffix("_min_scale") {
                if digits.is_empty()
                    || digits.starts_with('0')
                    || !digits.bytes().all(|b| b.is_ascii_digit())
                {
                    return None;
                }
                return Some(Metric::LevelScale {
                    level: digits.parse().ok()?,
                });
            }
            for (suffix, steps_not_met) in [("_max_residual", false), ("_steps_not_met", true)] {
                if let Some(digits) = rest.strip_suffix(suffix) {
                    if digits.is_empty()
                        || digits.starts_with('0')
                        || !digits.bytes().all(|b| b.is_ascii_digit())
                    {
                        return None;
                    }
                    return Some(Metric::Level {
                        level: digits.parse().ok()?,
                        steps_not_met,
                    });
                }
            }
            return None;
        }
        if let Some(rest) = name.strip_prefix("task_") {
            for error in TaskError::ALL {
                if let Some(task) = rest.strip_suffix(&format!("_{}", error.key())) {
                    return is_task_name(task).then(|| Metric::Task {
                        name: task.to_string(),
                        error,
                    });
                }
            }
        }
        None
    }

    /// The valid names, for error messages: every scalar, then the patterns of the named kinds.
    pub fn choices() -> String {
        let mut s: Vec<&str> = Metric::SCALARS
            .iter()
            .chain(&Metric::PHYSICS)
            .filter_map(|m| m.key())
            .collect();
        s.extend([
            "q_<arm><joint>_min_margin_rad",
            "relative_<arm>_max_position_error_m",
            "relative_<arm>_max_orientation_error_rad",
            "task_<name>_<max|final>_<position_error_m|orientation_error_rad|joint_error_rad>",
            "level_<k>_max_residual",
            "level_<k>_steps_not_met",
            "level_<k>_min_scale",
        ]);
        s.join(", ")
    }
}

/// Whether `name` can name an arm in files, logs and metrics: a lower-case letter, then lower-case
/// letters, digits and `_`, not ending in a digit (joint numbers follow arm names in `q_b1`).
pub fn is_arm_name(name: &str) -> bool {
    is_task_name(name) && !name.ends_with(|c: char| c.is_ascii_digit())
}

/// Whether `name` can name a task: a lower-case letter, then lower-case letters, digits and `_`.
pub fn is_task_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

impl std::fmt::Display for Metric {
    /// The name: the `summary.json` key of a scalar, `q_b1_min_margin_rad` for a joint margin,
    /// `relative_c_max_position_error_m`, `task_b_orientation_final_orientation_error_rad`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Metric::JointMargin { arm, joint } => write!(f, "q_{arm}{joint}_min_margin_rad"),
            Metric::Relative { arm, orientation } => write!(
                f,
                "relative_{arm}_max_{}",
                if *orientation {
                    "orientation_error_rad"
                } else {
                    "position_error_m"
                }
            ),
            Metric::Task { name, error } => write!(f, "task_{name}_{}", error.key()),
            Metric::Level {
                level,
                steps_not_met,
            } => write!(
                f,
                "level_{level}_{}",
                if *steps_not_met {
                    "steps_not_met"
                } else {
                    "max_residual"
                }
            ),
            Metric::LevelScale { level } => write!(f, "level_{level}_min_scale"),
            m => f.write_str(m.key().unwrap_or_default()),
        }
    }
}

/// Inclusive bounds; either may be absent.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Bounds {
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
}

impl Bounds {
    /// Whether `value` lies within (NaN never does).
    pub fn contains(&self, value: f64) -> bool {
        !value.is_nan()
            && self.min.is_none_or(|m| value >= m)
            && self.max.is_none_or(|m| value <= m)
    }
}

impl std::fmt::Display for Bounds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.min, self.max) {
            (Some(a), Some(b)) => write!(f, "in [{a:e}, {b:e}]"),
            (Some(a), None) => write!(f, "≥ {a:e}"),
            (None, Some(b)) => write!(f, "≤ {b:e}"),
            (None, None) => write!(f, "any"),
        }
    }
}

/// What a claim checks.
#[derive(Clone, Debug, PartialEq)]
pub enum Check {
    /// A summary value within bounds.
    Metric {
        /// The value.
        metric: Metric,
        /// Bounds.
        bounds: Bounds,
    },
    /// The smallest margin of a limited joint (rad, or m for a prismatic joint; negative: the
    /// limit was crossed).
    JointMargin {
        /// The arm's name.
        arm: String,
        /// Joint number from 1.
        joint: usize,
        /// The unit of the joint's position: `"rad"`, or `"m"` for a prismatic joint.
        unit: &'static str,
        /// Bounds of the margin.
        bounds: Bounds,
        /// Measured on a run with every repulsion gain set to 0.
        without_avoidance: bool,
    },
    /// The ratio of two summary values of this run.
    Ratio {
        /// The numerator.
        numerator: Metric,
        /// The denominator.
        denominator: Metric,
        /// Bounds of the ratio.
        bounds: Bounds,
    },
    /// This run's value over another scenario's.
    Compare {
        /// The value compared.
        metric: Metric,
        /// The other scenario file (absolute, or relative to the current directory).
        other: PathBuf,
        /// Bounds of this / other.
        bounds: Bounds,
    },
    /// Values shown in the results (`results.md`), not checked: not a test.
    Report {
        /// The values.
        metrics: Vec<Metric>,
    },
}

impl Check {
    /// Whether the claim is checked: every kind but [`Check::Report`], whose values are only shown.
    pub fn is_checked(&self) -> bool {
        !matches!(self, Check::Report { .. })
    }
}

/// One claim.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectation {
    /// Identifier, unique in its file.
    pub id: String,
    /// The paper's claim, in words.
    pub paper: String,
    /// What is checked.
    pub check: Check,
}

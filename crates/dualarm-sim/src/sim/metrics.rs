//! What a run measured: accumulated step by step without allocation, reported as a [`Summary`]
//! (`summary.json`).

use serde::Serialize;

use crate::scenario::{Coordination, LimitedJoint, Metric, Scenario, TaskError};
use crate::sim::simulation::FailedStep;
use crate::sim::wrench::InternalWrenchSummary;
use crate::sim::SimError;
use dualarm::controller::{JointBound, StepOutcome, StepStatus};

/// The figures of one joint limit over a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointLimitSummary {
    /// The arm's name (`arms.NAME`).
    pub arm: String,
    /// Joint number from 1.
    pub joint: usize,
    /// `q_Lmin` (rad).
    pub lower_rad: f64,
    /// `q_Lmax` (rad).
    pub upper_rad: f64,
    /// `q_Tmin` (rad).
    pub lower_threshold_rad: f64,
    /// `q_Tmax` (rad).
    pub upper_threshold_rad: f64,
    /// The smallest distance to the nearer limit over the run (rad); negative: the limit was
    /// crossed.
    pub min_margin_rad: f64,
    /// Whether the limit was crossed.
    pub violated: bool,
    /// Whether the joint crossed a threshold (became critical) at some step.
    pub threshold_crossed: bool,
    /// Time spent past a threshold (s).
    pub time_critical_s: f64,
    /// The smallest and largest joint position over the run (rad).
    pub min_q_rad: f64,
    /// See `min_q_rad`.
    pub max_q_rad: f64,
}

/// With hard bounds: one joint's bounds and how the run kept them. Positions in the joint's unit
/// (`unit`: rad for a revolute joint, m for a prismatic one), speeds in that unit per second,
/// accelerations per second squared. A bound the joint does not have is absent (a summary holds no
/// infinite number and no `null`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BoundedJointSummary {
    /// The arm's name (`arms.NAME`).
    pub arm: String,
    /// Joint number from 1.
    pub joint: usize,
    /// `"rad"` or `"m"`.
    pub unit: &'static str,
    /// `q_min`, the lower position bound the controller kept (the model's range narrowed by a
    /// `joint_limits` entry); absent for none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// `q_max`; absent for none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// The speed bound `v` (always finite).
    pub max_velocity: f64,
    /// The acceleration bound `a`; absent for none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_acceleration: Option<f64>,
    /// `min_k min(q_k − q_min, q_max − q_k)` over the run, on the true positions; negative: a bound
    /// was crossed. Absent when the joint has no position bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_margin: Option<f64>,
    /// Whether the joint's true position went beyond a position bound (`min_margin < 0`).
    pub violated: bool,
    /// The largest commanded speed `max_k |q̇_k|`.
    pub max_speed: f64,
    /// Whether a command exceeded the speed bound (`max_speed > max_velocity`).
    pub speed_exceeded: bool,
    /// With an acceleration bound: the largest change of the command per second between
    /// consecutive steps, `max_k |q̇_k − q̇_{k−1}|/Δt`, the first step's from rest (`q̇_{−1} = 0`,
    /// the controller's previous command at construction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_command_change_per_s: Option<f64>,
}

/// The summary of a run. Errors are measured on the true joint positions (not the noisy ones the
/// controller sees), the velocities on the commanded joint velocities.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// The scenario file (absolute where it can be resolved): `dualarm plot` reloads the arms from
    /// it to draw them.
    pub scenario_path: String,
    /// `ideal`, `hardware` or `mujoco`.
    pub robot: String,
    /// `paper` or `exact`.
    pub hierarchy: String,
    /// `smooth`, `binary` or `cubic`.
    pub activation: String,
    /// The pose tasks' orientation error: `log` (the paper's) or `cross`.
    pub orientation_error: String,
    /// What the joint-limit repulsion pulls towards: `threshold` (eq. 13) or `centre`.
    pub repulsion_target: String,
    /// The promotion in force: with two arms the paper's `P_AB`, `P_IB`, `P_IA` or `I` (the master
    /// as arm A); otherwise the promoted arms' names joined by `+`, or `none`.
    pub priority: String,
    /// Control steps evaluated (the periods plus the final state).
    pub steps: usize,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Control period (s).
    pub period_s: f64,
    /// Largest ‖P_Rd − P_R‖ over the relative task's position rows (m).
    pub max_relative_position_error_m: f64,
    /// Largest relative orientation error over the relative task's rotation rows (rad).
    pub max_relative_orientation_error_rad: f64,
    /// Largest distance of A's tool from its desired path position, over A's position rows (m).
    pub max_path_error_m: f64,
    /// The path error at the end (m).
    pub final_path_error_m: f64,
    /// Largest path error before any limited joint first crossed its threshold (m); the whole run
    /// if none did.
    pub max_path_error_before_critical_m: f64,
    /// Largest path error at steps where some limited joint was past its threshold (m); 0 if none.
    pub max_path_error_while_critical_m: f64,
    /// Largest orientation error of A's tool over its task's rotation rows (rad).
    pub max_arm_a_orientation_error_rad: f64,
    /// Largest commanded joint speed of any joint (rad/s).
    pub max_joint_velocity_rad_s: f64,
    /// Largest `|q̇_k − q̇_{k−1}|` of any joint, steps where the reference steps excluded (rad/s).
    pub max_joint_velocity_jump_rad_s: f64,
    /// Largest `|a_k − a_{k−1}|`, `a_k = (q̇_k − q̇_{k−1})/Δt`, of any joint, steps where the
    /// reference steps excluded (rad/s²).
    pub max_joint_acceleration_jump_rad_s2: f64,
    /// The times where A's reference velocity steps (s).
    pub reference_step_times_s: Vec<f64>,
    /// Time with some limited joint past its threshold (s).
    pub time_critical_s: f64,
    /// First time a limited joint was past its threshold (s); absent (never `null`) if none was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_critical_time_s: Option<f64>,
    /// Last time a limited joint was past its threshold (s); absent if none was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub last_critical_time_s: Option<f64>,
    /// Steps whose controller outcome was not `Ok` (the command was zero).
    pub failed_steps: usize,
    /// The smallest singular value of the relative task's Jacobian over the steps that succeeded
    /// (an estimate with the damped inverse); 0 if none did. With `coordination = "independent"`
    /// (no relative task), of the level of the arms' own world poses.
    pub min_relative_singular_value: f64,
    /// The largest damping λ the inverse applied at level 1 or 2 (0: never near a singularity);
    /// with `coordination = "independent"`, at the level of the arms' own world poses (level 2).
    pub max_damping: f64,
    /// Whether the controller kept hard joint bounds (`controller.hard_bounds`).
    pub hard_bounds: bool,
    /// With hard bounds: the periods of latency they were kept for (`controller.latency_periods`);
    /// absent without hard bounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub latency_periods: Option<usize>,
    /// With hard bounds and a rise limit: how fast a level's scale could rise, per second
    /// (`controller.max_scale_rise_per_s`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_scale_rise_per_s: Option<f64>,
    /// The largest distance of a joint beyond its limits over the run (rad, m for a prismatic
    /// joint; 0 when every limit was kept): `max(0, −min_margin)` over the `joint_limits` entries
    /// and, with hard bounds, over every position bound of `bounded_joints`.
    pub max_bound_violation_rad: f64,
    /// Time in which the command without hard bounds left their box, so that saturation in the
    /// null space changed it (s).
    pub time_saturated_s: f64,
    /// Per limited joint.
    pub joint_limits: Vec<JointLimitSummary>,
    /// With hard bounds, per joint of the rig (stacked order): its bounds and how they were kept;
    /// absent without hard bounds.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bounded_joints: Vec<BoundedJointSummary>,
    /// The arms, in the order of the stacked joint vector.
    pub arms: Vec<String>,
    /// The master arm (its tool follows the path).
    pub master: String,
    /// Per held arm: its largest relative errors (the top-level maxima are the largest of these).
    pub relative_tasks: Vec<RelativeTaskSummary>,
    /// Per task below level 2.
    pub tasks: Vec<TaskSummary>,
    /// Per priority level of the stack run, numbered as the scenario file numbers them
    /// ([`Scenario::levels`]: from 2 with `coordination = "independent"`): how well the commands
    /// met it.
    pub levels: Vec<LevelSummary>,
    /// Physics runs only (`[robot] model = "mujoco"`; the keys are absent otherwise).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub physics: Option<PhysicsSummary>,
}

/// The summary keys of a physics run: the internal wrench on the held object over every physics
/// step ([`crate::sim::wrench`]) and MuJoCo's warning count.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhysicsSummary {
    /// `max_internal_force_n`, `rms_internal_force_n`, `max_internal_torque_nm`,
    /// `rms_internal_torque_nm`: the object's internal wrench (the largest over the grasps at each
    /// physics step, [`crate::sim::wrench::InternalWrenches::object`]).
    #[serde(flatten)]
    pub internal_wrench: InternalWrenchSummary,
    /// MuJoCo's warnings (instabilities, bad accelerations) over the run: 0 in a sound run.
    pub physics_warnings: usize,
    /// With more than two arms, per arm (rig order) the same four figures of its own grasp
    /// (`internal_wrench_arms`; absent with two arms, whose grasps have the same figures).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub internal_wrench_arms: Vec<ArmInternalWrench>,
}

/// One arm's grasp: its internal wrench's maxima and RMS over every physics step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArmInternalWrench {
    /// The arm's name.
    pub arm: String,
    /// `max_internal_force_n`, `rms_internal_force_n`, `max_internal_torque_nm`,
    /// `rms_internal_torque_nm` of its grasp.
    #[serde(flatten)]
    pub internal_wrench: InternalWrenchSummary,
}

/// How well the commands met one priority level, over the steps whose command was computed
/// (measured on the command sent, after any scaling).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LevelSummary {
    /// The level, as the scenario file numbers it (from 1; from 2 without relative tasks).
    pub level: usize,
    /// Its task rows.
    pub rows: usize,
    /// The largest residual `‖J·q̇ − v‖` (task-space units).
    pub max_residual: f64,
    /// Steps whose command did not meet it (residual above `1e-6·(1 + ‖v‖)`): the paper form's lag
    /// of a lower level, a conflict with the levels above, a singularity or a scaled command.
    pub steps_not_met: usize,
    /// The largest damping of its inverse.
    pub max_damping: f64,
    /// The smallest scale factor hard bounds gave the level (1: never scaled).
    pub min_scale: f64,
    /// Steps in which hard bounds scaled the level (scale < 1).
    pub steps_scaled: usize,
}

/// The relative errors of one held arm over a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RelativeTaskSummary {
    /// The held arm.
    pub arm: String,
    /// Largest position error over its relative task's rows (m).
    pub max_position_error_m: f64,
    /// Largest orientation error over its relative task's rows (rad).
    pub max_orientation_error_rad: f64,
}

/// The errors of one task below level 2 over a run: each the norm over the task's rows of that
/// kind (0 when it has none).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskSummary {
    /// Its name.
    pub name: String,
    /// Its level, from 1 as in files (3 or more).
    pub level: usize,
    /// Its arm.
    pub arm: String,
    /// Largest and last position errors (m).
    pub max_position_error_m: f64,
    /// See `max_position_error_m`.
    pub final_position_error_m: f64,
    /// Largest and last orientation errors (rad).
    pub max_orientation_error_rad: f64,
    /// See `max_orientation_error_rad`.
    pub final_orientation_error_rad: f64,
    /// Largest and last posture errors (rad or m).
    pub max_joint_error_rad: f64,
    /// See `max_joint_error_rad`.
    pub final_joint_error_rad: f64,
}

impl TaskSummary {
    /// The value of one of its errors.
    pub fn error(&self, error: TaskError) -> f64 {
        match error {
            TaskError::MaxPosition => self.max_position_error_m,
            TaskError::FinalPosition => self.final_position_error_m,
            TaskError::MaxOrientation => self.max_orientation_error_rad,
            TaskError::FinalOrientation => self.final_orientation_error_rad,
            TaskError::MaxJoint => self.max_joint_error_rad,
            TaskError::FinalJoint => self.final_joint_error_rad,
        }
    }
}

impl Summary {
    /// The value of `metric` in this summary; `None` for a joint, arm or task it does not have.
    pub fn value(&self, metric: &Metric) -> Option<f64> {
        Some(match metric {
            Metric::MaxRelativePositionError => self.max_relative_position_error_m,
            Metric::MaxRelativeOrientationError => self.max_relative_orientation_error_rad,
            Metric::MaxPathError => self.max_path_error_m,
            Metric::FinalPathError => self.final_path_error_m,
            Metric::MaxPathErrorBeforeCritical => self.max_path_error_before_critical_m,
            Metric::MaxPathErrorWhileCritical => self.max_path_error_while_critical_m,
            Metric::MaxArmAOrientationError => self.max_arm_a_orientation_error_rad,
            Metric::MaxJointVelocity => self.max_joint_velocity_rad_s,
            Metric::MaxBoundViolation => self.max_bound_violation_rad,
            Metric::TimeSaturated => self.time_saturated_s,
            Metric::MaxJointVelocityJump => self.max_joint_velocity_jump_rad_s,
            Metric::MaxJointAccelerationJump => self.max_joint_acceleration_jump_rad_s2,
            Metric::TimeCritical => self.time_critical_s,
            Metric::FailedSteps => self.failed_steps as f64,
            Metric::MinRelativeSingularValue => self.min_relative_singular_value,
            Metric::MaxDamping => self.max_damping,
            Metric::MaxInternalForce => self.physics.as_ref()?.internal_wrench.max_internal_force_n,
            Metric::RmsInternalForce => self.physics.as_ref()?.internal_wrench.rms_internal_force_n,
            Metric::MaxInternalTorque => {
                self.physics
                    .as_ref()?
                    .internal_wrench
                    .max_internal_torque_nm
            }
            Metric::RmsInternalTorque => {
                self.physics
                    .as_ref()?
                    .internal_wrench
                    .rms_internal_torque_nm
            }
            Metric::PhysicsWarnings => self.physics.as_ref()?.physics_warnings as f64,
            Metric::JointMargin { arm, joint } => self.joint_limit(arm, *joint)?.min_margin_rad,
            Metric::Relative { arm, orientation } => {
                let r = self.relative_tasks.iter().find(|r| &r.arm == arm)?;
                if *orientation {
                    r.max_orientation_error_rad
                } else {
                    r.max_position_error_m
                }
            }
            Metric::Task { name, error } => {
                self.tasks.iter().find(|t| &t.name == name)?.error(*error)
            }
            Metric::Level {
                level,
                steps_not_met,
            } => {
                let l = self.levels.iter().find(|l| l.level == *level)?;
                if *steps_not_met {
                    l.steps_not_met as f64
                } else {
                    l.max_residual
                }
            }
            Metric::LevelScale { level } => {
                self.levels.iter().find(|l| l.level == *level)?.min_scale
            }
        })
    }

    /// `Ok` when every number of the summary is finite, else [`SimError::NonFiniteSummary`]
    /// naming the first that is not ([`Summary::first_non_finite`]): such a summary is not
    /// written, nor handed on.
    pub fn ensure_finite(&self) -> Result<(), SimError> {
        match self.first_non_finite() {
            None => Ok(()),
            Some((key, value)) => Err(SimError::NonFiniteSummary {
                scenario: self.scenario.clone(),
                key,
                value,
            }),
        }
    }

    /// The first number of the summary that is not finite, by its key path
    /// (`joint_limits[0].min_margin_rad`), if any: such a summary is not written (JSON would
    /// print it as `null`).
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        let mut numbers: Vec<(String, f64)> = Metric::SCALARS
            .iter()
            .filter_map(|m| self.value(m).map(|v| (m.to_string(), v)))
            .collect();
        numbers.push(("duration_s".into(), self.duration_s));
        numbers.push(("period_s".into(), self.period_s));
        for (key, v) in [
            ("first_critical_time_s", self.first_critical_time_s),
            ("last_critical_time_s", self.last_critical_time_s),
        ] {
            numbers.extend(v.map(|v| (key.to_string(), v)));
        }
        for (i, t) in self.reference_step_times_s.iter().enumerate() {
            numbers.push((format!("reference_step_times_s[{i}]"), *t));
        }
        for (i, j) in self.joint_limits.iter().enumerate() {
            for (key, v) in [
                ("lower_rad", j.lower_rad),
                ("upper_rad", j.upper_rad),
                ("lower_threshold_rad", j.lower_threshold_rad),
                ("upper_threshold_rad", j.upper_threshold_rad),
                ("min_margin_rad", j.min_margin_rad),
                ("time_critical_s", j.time_critical_s),
                ("min_q_rad", j.min_q_rad),
                ("max_q_rad", j.max_q_rad),
            ] {
                numbers.push((format!("joint_limits[{i}].{key}"), v));
            }
        }
        for (i, j) in self.bounded_joints.iter().enumerate() {
            for (key, v) in [
                ("lower", j.lower),
                ("upper", j.upper),
                ("max_velocity", Some(j.max_velocity)),
                ("max_acceleration", j.max_acceleration),
                ("min_margin", j.min_margin),
                ("max_speed", Some(j.max_speed)),
                ("max_command_change_per_s", j.max_command_change_per_s),
            ] {
                numbers.extend(v.map(|v| (format!("bounded_joints[{i}].{key}"), v)));
            }
        }
        for (i, r) in self.relative_tasks.iter().enumerate() {
            for (key, v) in [
                ("max_position_error_m", r.max_position_error_m),
                ("max_orientation_error_rad", r.max_orientation_error_rad),
            ] {
                numbers.push((format!("relative_tasks[{i}].{key}"), v));
            }
        }
        for (i, t) in self.tasks.iter().enumerate() {
            for error in TaskError::ALL {
                numbers.push((format!("tasks[{i}].{}", error.key()), t.error(error)));
            }
        }
        for (i, l) in self.levels.iter().enumerate() {
            numbers.push((format!("levels[{i}].max_residual"), l.max_residual));
            numbers.push((format!("levels[{i}].max_damping"), l.max_damping));
        }
        numbers.into_iter().find(|(_, v)| !v.is_finite())
    }

    /// The figures of joint `joint` (from 1) of the arm named `arm`.
    pub fn joint_limit(&self, arm: &str, joint: usize) -> Option<&JointLimitSummary> {
        self.joint_limits
            .iter()
            .find(|j| j.arm == arm && j.joint == joint)
    }
}

/// Per limited joint, during the run.
#[derive(Clone, Debug)]
struct JointTrack {
    joint: LimitedJoint,
    min_margin: f64,
    min_q: f64,
    max_q: f64,
    critical_steps: usize,
}

/// Per joint with hard bounds, during the run.
#[derive(Clone, Debug)]
struct BoundTrack {
    arm: String,
    joint: usize,
    index: usize,
    unit: &'static str,
    bound: JointBound,
    min_margin: f64,
    max_speed: f64,
    max_change: f64,
}

/// The running figures of a run.
#[derive(Clone, Debug)]
pub(crate) struct Accumulator {
    period_s: f64,
    /// Step indices at which the reference velocity steps, ascending.
    step_indices: Vec<usize>,
    next_step: usize,
    /// The last reference step index at or before the current step.
    last_reference_step: Option<usize>,
    previous: Vec<f64>,
    before_previous: Vec<f64>,
    steps_seen: usize,
    max_rel_pos: f64,
    max_rel_ori: f64,
    max_path: f64,
    final_path: f64,
    max_path_before: f64,
    max_path_while: f64,
    max_a_ori: f64,
    max_speed: f64,
    max_velocity_jump: f64,
    max_acceleration_jump: f64,
    critical_steps: usize,
    first_critical: Option<f64>,
    last_critical: Option<f64>,
    failed: usize,
    first_failed: Option<FailedStep>,
    min_sigma: f64,
    max_damping: f64,
    /// The stack's levels that stand for the file's levels 1 and 2 (`max_damping`): both with the
    /// relative tasks, the one level of the arms' own poses without them.
    top_levels: usize,
    joints: Vec<JointTrack>,
    /// Per joint, with hard bounds (empty without).
    bounds: Vec<BoundTrack>,
    /// Per arm: the largest relative errors `[position, orientation]`.
    max_relative: Vec<[f64; 2]>,
    /// Per task below level 2: largest and last `[position, orientation, joints]`.
    max_task: Vec<[f64; 3]>,
    final_task: Vec<[f64; 3]>,
    /// Per level: rows, largest residual, steps not met, largest damping.
    levels: Vec<LevelSummary>,
    saturated_steps: usize,
}

/// The errors of one step, measured on the true state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepErrors {
    /// ‖P_Rd − P_R‖ over the relative position rows (m).
    pub relative_position_m: f64,
    /// Relative orientation error over the relative rotation rows (rad).
    pub relative_orientation_rad: f64,
    /// A's path error (m).
    pub path_m: f64,
    /// A's orientation error over its task's rotation rows (rad).
    pub arm_a_orientation_rad: f64,
}

impl Accumulator {
    pub(crate) fn new(scenario: &Scenario) -> Accumulator {
        let n = scenario.rig.dof();
        let dt = scenario.period_s;
        let mut step_indices: Vec<usize> = scenario
            .references
            .master
            .step_times
            .iter()
            .map(|t| (t / dt - 1e-9).ceil().max(0.0) as usize)
            .collect();
        step_indices.dedup();
        Accumulator {
            period_s: dt,
            step_indices,
            next_step: 0,
            last_reference_step: None,
            previous: vec![0.0; n],
            before_previous: vec![0.0; n],
            steps_seen: 0,
            max_rel_pos: 0.0,
            max_rel_ori: 0.0,
            max_path: 0.0,
            final_path: 0.0,
            max_path_before: 0.0,
            max_path_while: 0.0,
            max_a_ori: 0.0,
            max_speed: 0.0,
            max_velocity_jump: 0.0,
            max_acceleration_jump: 0.0,
            critical_steps: 0,
            first_critical: None,
            last_critical: None,
            failed: 0,
            first_failed: None,
            min_sigma: f64::INFINITY,
            max_damping: 0.0,
            top_levels: match scenario.coordination {
                Coordination::Relative => 2,
                Coordination::Independent => 1,
            },
            joints: scenario
                .limited_joints()
                .into_iter()
                .map(|joint| JointTrack {
                    joint,
                    min_margin: f64::INFINITY,
                    min_q: f64::INFINITY,
                    max_q: f64::NEG_INFINITY,
                    critical_steps: 0,
                })
                .collect(),
            bounds: bound_tracks(scenario),
            max_relative: vec![[0.0; 2]; scenario.rig.arm_count()],
            max_task: vec![[0.0; 3]; scenario.tasks.len()],
            final_task: vec![[0.0; 3]; scenario.tasks.len()],
            levels: scenario
                .levels()
                .map(|level| LevelSummary {
                    level,
                    rows: 0,
                    max_residual: 0.0,
                    steps_not_met: 0,
                    max_damping: 0.0,
                    min_scale: 1.0,
                    steps_scaled: 0,
                })
                .collect(),
            saturated_steps: 0,
        }
    }

    /// Whether the reference steps at step `k` (between steps k−1 and k); advances the cursor.
    /// Call once per step, in order.
    pub(crate) fn reference_steps_at(&mut self, k: usize) -> bool {
        let mut hit = false;
        while self.next_step < self.step_indices.len() && self.step_indices[self.next_step] <= k {
            hit |= self.step_indices[self.next_step] == k;
            self.last_reference_step = Some(self.step_indices[self.next_step]);
            self.next_step += 1;
        }
        hit
    }

    /// Records step k: its time, errors (the maxima, and per arm and per task below level 2),
    /// true joint positions `q`, command and the controller's status. Returns whether some limited
    /// joint is past its threshold. Never allocates.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn record(
        &mut self,
        k: usize,
        time_s: f64,
        errors: &StepErrors,
        relative: &[[f64; 2]],
        tasks: &[[f64; 3]],
        q: &[f64],
        command: &[f64],
        status: &StepStatus,
    ) -> bool {
        let failed = status.outcome != StepOutcome::Ok;
        if !failed {
            for (summary, report) in self.levels.iter_mut().zip(status.levels()) {
                summary.rows = report.inverse.rows as usize;
                summary.max_residual = summary.max_residual.max(report.residual);
                summary.steps_not_met += !report.met as usize;
                summary.max_damping = summary.max_damping.max(report.inverse.damping);
                summary.min_scale = summary.min_scale.min(report.scale);
                summary.steps_scaled += (report.scale < 1.0) as usize;
            }
            self.saturated_steps += status.bounds.active as usize;
            // Level 1 is the relative tasks' (the arms' own poses' without them).
            let relative = status.levels[0];
            self.min_sigma = self.min_sigma.min(relative.inverse.smallest_singular_value);
            for level in &status.levels[..self.top_levels] {
                self.max_damping = self.max_damping.max(level.inverse.damping);
            }
        }
        self.max_rel_pos = self.max_rel_pos.max(errors.relative_position_m);
        self.max_rel_ori = self.max_rel_ori.max(errors.relative_orientation_rad);
        self.max_path = self.max_path.max(errors.path_m);
        self.final_path = errors.path_m;
        self.max_a_ori = self.max_a_ori.max(errors.arm_a_orientation_rad);
        for (m, e) in self.max_relative.iter_mut().zip(relative) {
            m[0] = m[0].max(e[0]);
            m[1] = m[1].max(e[1]);
        }
        for ((m, f), e) in self
            .max_task
            .iter_mut()
            .zip(&mut self.final_task)
            .zip(tasks)
        {
            for i in 0..3 {
                m[i] = m[i].max(e[i]);
            }
            *f = *e;
        }
        self.failed += failed as usize;
        if failed && self.first_failed.is_none() {
            self.first_failed = Some(FailedStep {
                index: k,
                time_s,
                outcome: status.outcome,
            });
        }

        let mut critical = false;
        for track in &mut self.joints {
            let qi = q[track.joint.index];
            let limit = &track.joint.limit;
            let margin = (qi - limit.lower).min(limit.upper - qi);
            track.min_margin = track.min_margin.min(margin);
            track.min_q = track.min_q.min(qi);
            track.max_q = track.max_q.max(qi);
            if qi < limit.lower_threshold || qi > limit.upper_threshold {
                track.critical_steps += 1;
                critical = true;
            }
        }
        if critical {
            self.critical_steps += 1;
            self.first_critical.get_or_insert(time_s);
            self.last_critical = Some(time_s);
            self.max_path_while = self.max_path_while.max(errors.path_m);
        }
        if self.first_critical.is_none() {
            self.max_path_before = self.max_path_before.max(errors.path_m);
        }

        for track in &mut self.bounds {
            let (qi, u) = (q[track.index], command[track.index]);
            let b = &track.bound;
            track.min_margin = track.min_margin.min((qi - b.lower).min(b.upper - qi));
            track.max_speed = track.max_speed.max(u.abs());
            // The first step too: the controller starts from the previous command zero (the rig at
            // rest), and its acceleration bound holds the first command within a·Δt of it.
            let change = (u - self.previous[track.index]).abs() / self.period_s;
            track.max_change = track.max_change.max(change);
        }

        // Continuity: the velocity jump at k uses k−1, k; the acceleration jump k−2, k−1, k. Both
        // are left out when the reference stepped inside that window.
        let dt = self.period_s;
        let since_reference_step = self.last_reference_step.map(|s| k - s);
        for (i, &u) in command.iter().enumerate() {
            self.max_speed = self.max_speed.max(u.abs());
            if self.steps_seen >= 1 && since_reference_step.is_none_or(|d| d >= 1) {
                self.max_velocity_jump = self.max_velocity_jump.max((u - self.previous[i]).abs());
            }
            if self.steps_seen >= 2 && since_reference_step.is_none_or(|d| d >= 2) {
                let jump = (u - 2.0 * self.previous[i] + self.before_previous[i]).abs() / dt;
                self.max_acceleration_jump = self.max_acceleration_jump.max(jump);
            }
        }
        self.before_previous.copy_from_slice(&self.previous);
        self.previous.copy_from_slice(command);
        self.steps_seen += 1;
        critical
    }

    /// The first step whose controller outcome was not `Ok`.
    pub(crate) fn first_failed(&self) -> Option<FailedStep> {
        self.first_failed
    }

    pub(crate) fn summary(&self, scenario: &Scenario, priority: &str) -> Summary {
        let dt = self.period_s;
        let c = &scenario.controller;
        Summary {
            scenario: scenario.name.clone(),
            scenario_path: std::fs::canonicalize(&scenario.path)
                .unwrap_or_else(|_| scenario.path.clone())
                .display()
                .to_string(),
            robot: scenario.response.name().into(),
            hierarchy: c.hierarchy.name().into(),
            activation: c.activation.name().into(),
            orientation_error: c.orientation_error.name().into(),
            repulsion_target: c.repulsion_target.name().into(),
            priority: priority.into(),
            steps: self.steps_seen,
            duration_s: scenario.duration_s,
            period_s: dt,
            max_relative_position_error_m: self.max_rel_pos,
            max_relative_orientation_error_rad: self.max_rel_ori,
            max_path_error_m: self.max_path,
            final_path_error_m: self.final_path,
            max_path_error_before_critical_m: self.max_path_before,
            max_path_error_while_critical_m: self.max_path_while,
            max_arm_a_orientation_error_rad: self.max_a_ori,
            max_joint_velocity_rad_s: self.max_speed,
            max_joint_velocity_jump_rad_s: self.max_velocity_jump,
            max_joint_acceleration_jump_rad_s2: self.max_acceleration_jump,
            reference_step_times_s: scenario.references.master.step_times.clone(),
            time_critical_s: self.critical_steps as f64 * dt,
            first_critical_time_s: self.first_critical,
            last_critical_time_s: self.last_critical,
            failed_steps: self.failed,
            min_relative_singular_value: if self.min_sigma.is_finite() {
                self.min_sigma
            } else {
                0.0
            },
            max_damping: self.max_damping,
            hard_bounds: c.bounds.is_some(),
            latency_periods: c.bounds.as_ref().map(|b| b.latency_periods),
            max_scale_rise_per_s: c
                .bounds
                .as_ref()
                .map(|b| b.max_scale_rise_per_s)
                .filter(|r| r.is_finite()),
            max_bound_violation_rad: self
                .joints
                .iter()
                .map(|t| t.min_margin)
                .chain(self.bounds.iter().map(|t| t.min_margin))
                .fold(0.0f64, |m, margin| m.max(-margin)),
            time_saturated_s: self.saturated_steps as f64 * dt,
            joint_limits: self
                .joints
                .iter()
                .map(|t| JointLimitSummary {
                    arm: t.joint.arm_name.clone(),
                    joint: t.joint.joint,
                    lower_rad: t.joint.limit.lower,
                    upper_rad: t.joint.limit.upper,
                    lower_threshold_rad: t.joint.limit.lower_threshold,
                    upper_threshold_rad: t.joint.limit.upper_threshold,
                    min_margin_rad: t.min_margin,
                    violated: t.min_margin < 0.0,
                    threshold_crossed: t.critical_steps > 0,
                    time_critical_s: t.critical_steps as f64 * dt,
                    min_q_rad: t.min_q,
                    max_q_rad: t.max_q,
                })
                .collect(),
            bounded_joints: self.bounds.iter().map(BoundTrack::summary).collect(),
            arms: scenario.rig.names().to_vec(),
            master: scenario.rig.names()[scenario.master].clone(),
            relative_tasks: scenario
                .held_arms()
                .map(|arm| RelativeTaskSummary {
                    arm: scenario.rig.names()[arm].clone(),
                    max_position_error_m: self.max_relative[arm][0],
                    max_orientation_error_rad: self.max_relative[arm][1],
                })
                .collect(),
            tasks: scenario
                .tasks
                .iter()
                .enumerate()
                .map(|(i, task)| TaskSummary {
                    name: task.name.clone(),
                    level: task.level + 1,
                    arm: scenario.rig.names()[task.arm].clone(),
                    max_position_error_m: self.max_task[i][0],
                    final_position_error_m: self.final_task[i][0],
                    max_orientation_error_rad: self.max_task[i][1],
                    final_orientation_error_rad: self.final_task[i][1],
                    max_joint_error_rad: self.max_task[i][2],
                    final_joint_error_rad: self.final_task[i][2],
                })
                .collect(),
            levels: self.levels.clone(),
            physics: None,
        }
    }
}

/// One track per joint of the rig when the controller keeps hard bounds, none otherwise.
fn bound_tracks(scenario: &Scenario) -> Vec<BoundTrack> {
    let Some(bounds) = &scenario.controller.bounds else {
        return Vec::new();
    };
    let rig = &scenario.rig;
    bounds
        .joints
        .iter()
        .enumerate()
        .filter_map(|(index, &bound)| {
            let (arm, local) = rig.arm_of_joint(index)?;
            Some(BoundTrack {
                arm: rig.names()[arm].clone(),
                joint: local + 1,
                index,
                unit: rig.arms()[arm].model.joints()[local].kind.unit(),
                bound,
                min_margin: f64::INFINITY,
                max_speed: 0.0,
                max_change: 0.0,
            })
        })
        .collect()
}

impl BoundTrack {
    fn summary(&self) -> BoundedJointSummary {
        let finite = |v: f64| v.is_finite().then_some(v);
        BoundedJointSummary {
            arm: self.arm.clone(),
            joint: self.joint,
            unit: self.unit,
            lower: finite(self.bound.lower),
            upper: finite(self.bound.upper),
            max_velocity: self.bound.max_velocity,
            max_acceleration: finite(self.bound.max_acceleration),
            min_margin: finite(self.min_margin),
            violated: self.min_margin < 0.0,
            max_speed: self.max_speed,
            speed_exceeded: self.max_speed > self.bound.max_velocity,
            max_command_change_per_s: finite(self.bound.max_acceleration).map(|_| self.max_change),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary whose every number differs from every other, so that a swapped field shows.
    pub(super) fn distinct() -> Summary {
        let limit = |arm: &str, joint, margin| JointLimitSummary {
            arm: arm.into(),
            joint,
            lower_rad: -1.0,
            upper_rad: 1.0,
            lower_threshold_rad: -0.9,
            upper_threshold_rad: 0.9,
            min_margin_rad: margin,
            violated: false,
            threshold_crossed: true,
            time_critical_s: 0.5,
            min_q_rad: -0.95,
            max_q_rad: 0.2,
        };
        Summary {
            scenario: "s".into(),
            scenario_path: "s.toml".into(),
            robot: "ideal".into(),
            hierarchy: "paper".into(),
            activation: "smooth".into(),
            orientation_error: "log".into(),
            repulsion_target: "threshold".into(),
            priority: "P_AB".into(),
            steps: 101,
            duration_s: 0.1,
            period_s: 0.001,
            max_relative_position_error_m: 1.5,
            max_relative_orientation_error_rad: 2.5,
            max_path_error_m: 3.5,
            final_path_error_m: 4.5,
            max_path_error_before_critical_m: 5.5,
            max_path_error_while_critical_m: 6.5,
            max_arm_a_orientation_error_rad: 7.5,
            max_joint_velocity_rad_s: 8.5,
            max_joint_velocity_jump_rad_s: 9.5,
            max_joint_acceleration_jump_rad_s2: 10.5,
            reference_step_times_s: vec![0.0],
            time_critical_s: 11.5,
            first_critical_time_s: Some(0.01),
            last_critical_time_s: Some(0.02),
            failed_steps: 12,
            min_relative_singular_value: 13.5,
            max_damping: 14.5,
            hard_bounds: true,
            latency_periods: Some(2),
            max_scale_rise_per_s: Some(40.5),
            max_bound_violation_rad: 30.5,
            time_saturated_s: 31.5,
            joint_limits: vec![limit("a", 2, 15.5), limit("b", 1, 16.5)],
            bounded_joints: Vec::new(),
            arms: vec!["a".into(), "b".into(), "left".into()],
            master: "a".into(),
            relative_tasks: vec![
                RelativeTaskSummary {
                    arm: "b".into(),
                    max_position_error_m: 17.5,
                    max_orientation_error_rad: 18.5,
                },
                RelativeTaskSummary {
                    arm: "left".into(),
                    max_position_error_m: 19.5,
                    max_orientation_error_rad: 20.5,
                },
            ],
            tasks: vec![TaskSummary {
                name: "left_up".into(),
                level: 3,
                arm: "left".into(),
                max_position_error_m: 21.5,
                final_position_error_m: 22.5,
                max_orientation_error_rad: 23.5,
                final_orientation_error_rad: 24.5,
                max_joint_error_rad: 25.5,
                final_joint_error_rad: 26.5,
            }],
            levels: vec![LevelSummary {
                level: 1,
                rows: 6,
                max_residual: 27.5,
                steps_not_met: 28,
                max_damping: 29.5,
                min_scale: 1.0,
                steps_scaled: 0,
            }],
            physics: Some(PhysicsSummary {
                internal_wrench: InternalWrenchSummary {
                    max_internal_force_n: 30.5,
                    rms_internal_force_n: 31.5,
                    max_internal_torque_nm: 32.5,
                    rms_internal_torque_nm: 33.5,
                },
                physics_warnings: 34,
                internal_wrench_arms: Vec::new(),
            }),
        }
    }

    #[test]
    fn a_bound_the_joint_lacks_has_no_key_and_a_crossed_or_exceeded_bound_says_so() {
        let track = |lower, min_margin, max_acceleration| BoundTrack {
            arm: "left".into(),
            joint: 2,
            index: 1,
            unit: "m",
            bound: JointBound::new(lower, 0.5, 0.2).with_acceleration(max_acceleration),
            min_margin,
            max_speed: 0.25,
            max_change: 3.0,
        };
        let json =
            serde_json::to_value(track(f64::NEG_INFINITY, -0.01, f64::INFINITY).summary()).unwrap();
        for absent in ["lower", "max_acceleration", "max_command_change_per_s"] {
            assert!(json.get(absent).is_none(), "{absent} in {json}");
        }
        assert_eq!(json["upper"], 0.5);
        assert_eq!(json["min_margin"], -0.01);
        assert_eq!(json["unit"], "m");
        assert_eq!(json["violated"], true);
        assert_eq!(json["speed_exceeded"], true);
        let json = serde_json::to_value(track(-0.5, 0.1, 2.0).summary()).unwrap();
        assert_eq!(json["lower"], -0.5);
        assert_eq!(json["max_acceleration"], 2.0);
        assert_eq!(json["max_command_change_per_s"], 3.0);
        assert_eq!(json["violated"], false);
        // No position bound at all (a continuous joint): no margin.
        let mut free = track(f64::NEG_INFINITY, f64::INFINITY, 2.0);
        free.bound.upper = f64::INFINITY;
        let json = serde_json::to_value(free.summary()).unwrap();
        assert!(json.get("min_margin").is_none() && json.get("upper").is_none());
        assert_eq!(json["violated"], false);
    }

    /// The controller starts from the previous command zero and bounds the first command's change
    /// from it: so does `max_command_change_per_s` (a first command of 0.5 rad/s at Δt = 1 ms is a
    /// change of 500 rad/s², however smooth the steps after it).
    #[test]
    fn the_command_change_counts_the_first_step_from_rest() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/paper/case3_pib_exact_hard.toml");
        let mut scenario = Scenario::load(&path).unwrap();
        let joint = 1; // q_A2
        scenario.controller.bounds.as_mut().unwrap().joints[joint].max_acceleration = 2.0;
        let mut accumulator = Accumulator::new(&scenario);
        let n = scenario.rig.dof();
        let relative = vec![[0.0; 2]; scenario.rig.arm_count()];
        let tasks = vec![[0.0; 3]; scenario.tasks.len()];
        let q = scenario.initial_joints.clone();
        let mut command = vec![0.0; n];
        command[joint] = 0.5;
        let status = StepStatus::default();
        for k in 0..3 {
            let t = k as f64 * scenario.period_s;
            let errors = StepErrors::default();
            accumulator.record(k, t, &errors, &relative, &tasks, &q, &command, &status);
        }
        let summary = accumulator.summary(&scenario, "P_AB");
        let change = summary.bounded_joints[joint].max_command_change_per_s;
        assert_eq!(change, Some(0.5 / scenario.period_s));
    }

    #[test]
    fn every_physics_metric_is_the_summary_json_key_of_the_same_value_and_absent_elsewhere() {
        let mut summary = distinct();
        let json = serde_json::to_value(&summary).unwrap();
        for metric in Metric::PHYSICS {
            let key = metric.key().unwrap();
            assert_eq!(Metric::parse(key), Some(metric.clone()));
            let stored = json[key].as_f64().unwrap_or_else(|| panic!("no key {key}"));
            assert_eq!(summary.value(&metric), Some(stored), "{key}");
        }
        summary.physics = None;
        let json = serde_json::to_value(&summary).unwrap();
        for metric in Metric::PHYSICS {
            let key = metric.key().unwrap();
            assert!(
                json.get(key).is_none(),
                "{key} in a summary without physics"
            );
            assert_eq!(summary.value(&metric), None);
        }
    }

    #[test]
    fn every_scalar_metric_is_the_summary_json_key_of_the_same_value() {
        let summary = distinct();
        let json = serde_json::to_value(&summary).unwrap();
        let mut seen = Vec::new();
        for metric in Metric::SCALARS {
            let key = metric.key().unwrap();
            assert_eq!(metric.to_string(), key);
            assert_eq!(Metric::parse(key), Some(metric.clone()));
            let stored = json[key].as_f64().unwrap_or_else(|| panic!("no key {key}"));
            assert_eq!(summary.value(&metric), Some(stored), "{key}");
            seen.push(stored);
        }
        seen.sort_by(f64::total_cmp);
        seen.dedup();
        assert_eq!(
            seen.len(),
            Metric::SCALARS.len(),
            "two metrics read one field"
        );
    }

    #[test]
    fn a_joint_margin_is_named_by_arm_and_joint() {
        let summary = distinct();
        let b1 = Metric::parse("q_b1_min_margin_rad").unwrap();
        assert_eq!(
            b1,
            Metric::JointMargin {
                arm: "b".into(),
                joint: 1
            }
        );
        assert_eq!(b1.to_string(), "q_b1_min_margin_rad");
        assert_eq!(summary.value(&b1), Some(16.5));
        assert_eq!(
            summary.value(&Metric::parse("q_a2_min_margin_rad").unwrap()),
            Some(15.5)
        );
        // A joint without a limit, or an arm the run does not have, has no margin.
        for none in ["q_a1_min_margin_rad", "q_c1_min_margin_rad"] {
            assert_eq!(summary.value(&Metric::parse(none).unwrap()), None, "{none}");
        }
        for bad in [
            "q_a_min_margin_rad",
            "q_1_min_margin_rad",
            "q_a01_min_margin_rad",
            "q_b1_margin",
            "max_path",
        ] {
            assert_eq!(Metric::parse(bad), None, "{bad}");
        }
    }
}

#[cfg(test)]
mod named_metrics {
    use super::tests::distinct as distinct_summary;
    use super::*;

    #[test]
    fn per_arm_relative_and_task_metrics_round_trip_and_read_their_entries() {
        let summary = distinct_summary();
        for (name, value) in [
            ("relative_b_max_position_error_m", 17.5),
            ("relative_left_max_orientation_error_rad", 20.5),
            ("task_left_up_max_position_error_m", 21.5),
            ("task_left_up_final_position_error_m", 22.5),
            ("task_left_up_max_orientation_error_rad", 23.5),
            ("task_left_up_final_orientation_error_rad", 24.5),
            ("task_left_up_max_joint_error_rad", 25.5),
            ("task_left_up_final_joint_error_rad", 26.5),
            ("q_left_up1_min_margin_rad", f64::NAN),
            ("level_1_max_residual", 27.5),
            ("level_1_steps_not_met", 28.0),
            ("level_2_max_residual", f64::NAN),
        ] {
            let metric = Metric::parse(name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(metric.to_string(), name);
            match summary.value(&metric) {
                Some(v) => assert_eq!(v, value, "{name}"),
                None => assert!(value.is_nan(), "{name}"),
            }
        }
        for bad in [
            "relative_b_max_error",
            "relative_b1_max_position_error_m",
            "task__max_joint_error_rad",
            "task_Left_max_joint_error_rad",
            "level_0_max_residual",
            "level__steps_not_met",
        ] {
            assert_eq!(Metric::parse(bad), None, "{bad}");
        }
    }
}

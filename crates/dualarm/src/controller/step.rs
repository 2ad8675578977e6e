//! The controller: a stack of tasks over a rig of arms, built once ([`Controller::new`] sizes every
//! buffer), stepped without allocation ([`Controller::step`]).

use nalgebra::{Matrix6xX, Vector6};

use crate::controller::bounds::BoundState;
use crate::controller::limits::{Activation, JointLimit, RepulsionTarget};
use crate::controller::priority::{analyse_redundancy, ArmSet, PriorityMode, RedundancyAnalysis};
use crate::controller::stack::{ConfigError, StackConfig, TargetError, MAX_LEVELS};
use crate::controller::task::{check_pose, Target, Task, TaskKind};
use crate::kinematics::{Rig, RigData};
use crate::linalg::{
    Hierarchy, HierarchyForm, Level, LevelReport, LevelShape, RowInverse, TaskInverse, TaskMatrix,
    VelocityBox,
};
use crate::spatial::{Components, OrientationError, Pose, Twist};

/// A task of a controller, by its place in the stack (levels in order, tasks in order within a
/// level). [`Controller::task_id`] finds one by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TaskId(pub usize);

/// Where one task's rows sit in its level ([`Controller::task_layout`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskLayout {
    /// The level, from 0.
    pub level: usize,
    /// Per task row: (row of the level's Jacobian, index into the task's error).
    pub rows: Vec<(usize, usize)>,
}

/// How a step ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum StepOutcome {
    /// A command was computed.
    #[default]
    Ok,
    /// A joint position was NaN or infinite: the command is zero.
    NonFiniteInput,
    /// A slice had the wrong length: the command (as far as it fits) is zero.
    WrongLength,
    /// A task has no valid target (none given, or the last one given was refused): the command is
    /// zero. [`Controller::missing_target`] names the task.
    MissingTarget,
    /// The computation produced a non-finite value (it should not): the command is zero.
    NonFiniteOutput,
    /// The hierarchy's buffers did not fit its levels (a bug): the command is zero.
    Internal,
}

/// What the hard joint bounds did in one step ([`crate::controller::JointBounds`]). `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundsStatus {
    /// Whether the stack has hard bounds.
    pub enabled: bool,
    /// Whether the command without bounds left the box, so that the levels were solved again by
    /// saturation in the null space (their scales and saturated joints are in
    /// [`StepStatus::levels`]). SNS also runs, with `active` false, while a rise limit
    /// ([`crate::controller::JointBounds::max_scale_rise_per_s`]) holds a level below 1: that
    /// level's scale says so.
    pub active: bool,
    /// Whether every joint's box was non-empty. `false`: some joint could not keep its position
    /// bound within its speed and acceleration bounds (it got their nearest admissible velocity),
    /// or its previous command lay beyond its speed bound by more than `a·Δt` (it got its speed
    /// bound, a larger change than `a·Δt`).
    pub feasible: bool,
    /// The joints whose box was empty.
    pub infeasible_joints: u16,
    /// The joints outside their position bounds at this step (being brought back).
    pub outside_joints: u16,
    /// The joints at an edge of their box in the command sent.
    pub at_edge: u16,
    /// The smallest scale over the levels and the term below them (1: every level fits; 0 in a
    /// failed step, whose command is zero or braking).
    pub min_scale: f64,
}

impl Default for BoundsStatus {
    fn default() -> BoundsStatus {
        BoundsStatus {
            enabled: false,
            active: false,
            feasible: true,
            infeasible_joints: 0,
            outside_joints: 0,
            at_edge: 0,
            min_scale: 1.0,
        }
    }
}

/// What happened in one step. `Copy`, no heap.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[must_use]
pub struct StepStatus {
    /// Whether a command was computed.
    pub outcome: StepOutcome,
    /// Per level, highest first (`levels[..level_count]`): the inverse's rank, σ_min and damping,
    /// and the residual of the command actually written (after the speed bound) and whether it
    /// meets the level.
    pub levels: [LevelReport; MAX_LEVELS],
    /// The number of levels.
    pub level_count: usize,
    /// The number of limited joints past a threshold.
    pub critical_joints: usize,
    /// Whether any limited joint is beyond a limit.
    pub limit_violated: bool,
    /// The arms whose joint-limit repulsion is promoted.
    pub promoted: ArmSet,
    /// The factor (≤ 1) by which the command was scaled to respect the speed bound; 1 if not
    /// (always 1 with hard bounds, which keep every joint's speed bound themselves).
    pub velocity_scale: f64,
    /// The hard joint bounds' part of the step.
    pub bounds: BoundsStatus,
}

impl StepStatus {
    /// The levels' reports, highest first.
    pub fn levels(&self) -> &[LevelReport] {
        &self.levels[..self.level_count.min(MAX_LEVELS)]
    }

    /// Whether the step computed a command and every level is met.
    pub fn all_met(&self) -> bool {
        self.outcome == StepOutcome::Ok && self.levels().iter().all(|l| l.met)
    }
}

#[derive(Clone, Debug)]
enum SlotKind {
    Relative { arm: usize, reference: usize },
    Tool { arm: usize },
    Posture { joints: Vec<usize> },
}

/// A task as the controller runs it.
#[derive(Clone, Debug)]
struct Slot {
    name: String,
    kind: SlotKind,
    components: Components,
    gain: [f64; 6],
    posture_gain: Vec<f64>,
    level: usize,
    /// First row in the level's matrix (packed and dense levels).
    row: usize,
    /// The only task of a `Six` level, written in twist-row order.
    native: bool,
    /// The stack's orientation error (pose tasks).
    orientation: OrientationError,
    pose: Pose,
    twist: Twist,
    q_d: Vec<f64>,
    qdot_d: Vec<f64>,
    has_target: bool,
    /// The last error: pose tasks all six rows `[position; rotation vector]`, posture one per joint.
    error: Vec<f64>,
}

#[derive(Clone, Debug)]
struct LevelBuffers {
    matrix: TaskMatrix,
    desired: Vec<f64>,
    joint_velocity: Option<Vec<f64>>,
}

#[derive(Clone, Debug)]
struct LimitState {
    limits: Vec<Option<JointLimit>>,
    activation: Activation,
    target: RepulsionTarget,
    promote_to: usize,
    promoted: ArmSet,
    limited_arms: ArmSet,
    own_rows: Vec<Components>,
    own_inverses: Vec<RowInverse>,
    /// Per arm, paper form: the level whose only task is the arm's tool pose on its own-task rows,
    /// whose factor is therefore the own-task projector's (used instead of factoring it again).
    own_level: Vec<Option<usize>>,
    weights: Vec<f64>,
    repulsive: Vec<f64>,
    promoted_part: Vec<f64>,
    lower_part: Vec<f64>,
}

/// A strict hierarchy of tasks over a rig of arms (docs/controller.md):
///
/// ```text
/// q̇ = J₁⁺v₁ + P₁( J₂⁺v₂ + u₂ + P₂( ··· ) )              (paper form)
/// q̇_i = q̇_{i−1} + (J_i·Pᴬ_{i−1})⁺(v_i − J_i·q̇_{i−1}) + …  (exact form)
/// ```
///
/// with `v_i = ẋ_d + K·e` of the level's tasks (rows stacked) and the joint-limit repulsion of
/// eq. (13)-(15) promoted to a level or placed below every level ([`crate::controller::JointLimitTerm`]).
/// The paper's controller (eq. 16-18) is one configuration of it:
/// [`crate::controller::CooperativeConfig`].
#[derive(Clone, Debug)]
pub struct Controller {
    rig: Rig,
    data: RigData,
    config: StackConfig,
    slots: Vec<Slot>,
    levels: Vec<LevelBuffers>,
    hierarchy: Hierarchy,
    /// Per arm, 6×n_X: the tool Jacobian in the world frame, computed for the arms in
    /// `world_needed`.
    world_jacobians: Vec<Matrix6xX<f64>>,
    world_needed: ArmSet,
    /// 6×n: relative Jacobians of tasks in packed or dense levels.
    scratch: Matrix6xX<f64>,
    limits: Option<LimitState>,
    redundancy: Option<RedundancyAnalysis>,
    command: Vec<f64>,
    missing: Option<usize>,
    bounds: Option<BoundState>,
    /// Whether the last step sent its solve's command (its levels' saturated joints stand).
    sent: bool,
}

/// Checks that `target` fits `task` (kind, length, finite, a proper rotation).
pub(crate) fn check_target(task: &Task, target: &Target) -> Result<(), TargetError> {
    match (target, &task.kind) {
        (
            Target::Pose { pose, twist },
            TaskKind::RelativePose { .. } | TaskKind::ToolPose { .. },
        ) => check_pose_and_twist(pose, twist),
        (
            Target::Joints {
                positions,
                velocities,
            },
            TaskKind::Posture { joints },
        ) => check_joints(joints.len(), positions, velocities),
        (_, TaskKind::Posture { .. }) => Err(TargetError::WrongKind { expected: "joint" }),
        _ => Err(TargetError::WrongKind { expected: "pose" }),
    }
}

fn check_pose_and_twist(pose: &Pose, twist: &Twist) -> Result<(), TargetError> {
    if !twist.iter().all(|v| v.is_finite()) {
        return Err(TargetError::NonFinite);
    }
    check_pose(pose).map_err(|deviation| {
        if deviation.is_finite() {
            TargetError::NotARotation { deviation }
        } else {
            TargetError::NonFinite
        }
    })
}

fn check_joints(n: usize, positions: &[f64], velocities: &[f64]) -> Result<(), TargetError> {
    for list in [positions, velocities] {
        if list.len() != n {
            return Err(TargetError::WrongLength {
                expected: n,
                got: list.len(),
            });
        }
    }
    if positions.iter().chain(velocities).all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(TargetError::NonFinite)
    }
}

fn pose_error(desired: &Pose, actual: &Pose, orientation: OrientationError) -> Vector6<f64> {
    let e_p = desired.translation.vector - actual.translation.vector;
    let e_o = orientation.of(&desired.rotation, &actual.rotation);
    Vector6::new(e_p.x, e_p.y, e_p.z, e_o.x, e_o.y, e_o.z)
}

impl Controller {
    /// Allocates: validates `config` against `rig`, lays the levels out and sizes every buffer; with
    /// [`PriorityMode::Auto`] analyses the redundancy each arm keeps.
    pub fn new(rig: &Rig, config: StackConfig) -> Result<Controller, ConfigError> {
        config.validate(rig)?;
        let n = rig.dof();
        let mut slots = Vec::new();
        let mut levels = Vec::new();
        let mut shapes = Vec::new();
        for (l, tasks) in config.levels.iter().enumerate() {
            let rows: usize = tasks.iter().map(Task::rows).sum();
            let native = tasks.len() == 1 && tasks[0].is_pose();
            let shape = LevelShape::for_rows(rows);
            let mut matrix = TaskMatrix::zeros(shape, n);
            if let TaskMatrix::Six { rows: mask, .. } = &mut matrix {
                *mask = if native {
                    tasks[0].components
                } else {
                    Components::first(rows)
                };
            }
            let mut row = 0;
            for task in tasks {
                slots.push(Slot::new(task, l, row, native, config.orientation_error));
                if let TaskKind::Posture { joints } = &task.kind {
                    for (k, &j) in joints.iter().enumerate() {
                        matrix.set(row + k, j, 1.0);
                    }
                }
                row += task.rows();
            }
            shapes.push(shape);
            levels.push(LevelBuffers {
                desired: vec![0.0; matrix.height()],
                matrix,
                joint_velocity: None,
            });
        }
        // Arms whose world Jacobian is needed apart from their levels: a tool task packed with
        // others (a native one is rotated straight into its level) or, below, an own-task
        // projector.
        let mut world_needed = ArmSet::EMPTY;
        for slot in &slots {
            if let SlotKind::Tool { arm } = slot.kind {
                if !slot.native {
                    world_needed = world_needed.with(arm);
                }
            }
        }
        let mut redundancy = None;
        let limits = match &config.joint_limits {
            None => None,
            Some(term) => {
                let promoted = match term.priority {
                    PriorityMode::Explicit(set) => set,
                    PriorityMode::Auto => {
                        let analysis = analyse_redundancy(rig, |data, _q, rows| {
                            for slot in slots.iter().filter(|s| s.level <= term.promote_to) {
                                slot.append_rows(rig, data, rows);
                            }
                        });
                        let set = analysis.promotion();
                        redundancy = Some(analysis);
                        set
                    }
                };
                let mut limited_arms = ArmSet::EMPTY;
                for (i, limit) in term.limits.iter().enumerate() {
                    if limit.is_some() {
                        if let Some((arm, _)) = rig.arm_of_joint(i) {
                            limited_arms = limited_arms.with(arm);
                        }
                    }
                }
                let innermost = levels.len() - 1;
                // A promoted part that is always zero (no promoted arm has a limited joint) is left
                // out rather than added, or projected in the exact form, at every step.
                if limited_arms.iter().any(|a| promoted.contains(a)) {
                    levels[term.promote_to].joint_velocity = Some(vec![0.0; n]);
                }
                let mut own_level = vec![None; rig.arm_count()];
                if config.form == HierarchyForm::Paper {
                    levels[innermost].joint_velocity = Some(vec![0.0; n]);
                    for arm in limited_arms.iter().filter(|a| !promoted.contains(*a)) {
                        own_level[arm] = slots.iter().find_map(|slot| match slot.kind {
                            SlotKind::Tool { arm: a }
                                if a == arm
                                    && slot.native
                                    && slot.components == term.own_task_rows[arm] =>
                            {
                                Some(slot.level)
                            }
                            _ => None,
                        });
                        if own_level[arm].is_none() {
                            world_needed = world_needed.with(arm);
                        }
                    }
                }
                Some(LimitState {
                    limits: term.limits.clone(),
                    activation: term.activation,
                    target: term.target,
                    promote_to: term.promote_to,
                    promoted,
                    limited_arms,
                    own_rows: term.own_task_rows.clone(),
                    own_inverses: vec![RowInverse::new(config.inverse); rig.arm_count()],
                    own_level,
                    weights: vec![0.0; n],
                    repulsive: vec![0.0; n],
                    promoted_part: vec![0.0; n],
                    lower_part: vec![0.0; n],
                })
            }
        };
        let bounds = config
            .bounds
            .as_ref()
            .map(|b| BoundState::new(b, config.max_joint_speed, levels.len()));
        Ok(Controller {
            bounds,
            hierarchy: Hierarchy::new(n, &shapes, config.form, config.inverse),
            world_jacobians: rig
                .arms()
                .iter()
                .map(|a| Matrix6xX::zeros(a.model.dof()))
                .collect(),
            world_needed,
            scratch: Matrix6xX::zeros(n),
            data: RigData::new(rig),
            rig: rig.clone(),
            config,
            slots,
            levels,
            limits,
            redundancy,
            command: vec![0.0; n],
            missing: None,
            sent: false,
        })
    }

    /// One control step: joint positions `q` of the whole rig (stacked, rad or m) → joint
    /// velocities written into `out` (same length, rad/s or m/s). Never allocates, never panics; on
    /// a wrong length, a non-finite position or a task without a valid target it writes zeros and
    /// says so in the status. With hard bounds that bound a joint's acceleration, a failed step
    /// brakes that joint as hard as its bound allows instead (its previous command moved towards
    /// zero by `a·Δt`), so that a robot at speed is not told to stop within one period. A failed
    /// step, with or without hard bounds, reports every level's scale and `bounds.min_scale` as 0
    /// and no level met (the command holds nothing of them); the levels' rank, σ_min and residual
    /// are not measured in it (their last values or 0).
    /// A step that cannot write its command (`out` of the wrong length) counts as one that sent
    /// the braking command: the next step's acceleration bound starts from it.
    pub fn step(&mut self, q: &[f64], out: &mut [f64]) -> StepStatus {
        let mut status = self.step_inner(q, out);
        if let Some(bounds) = self.bounds.as_mut() {
            // The acceleration bound of the next step is taken from the command sent, and so is
            // the latency's prediction.
            let ok = status.outcome == StepOutcome::Ok;
            if !ok && out.len() == bounds.previous.len() {
                bounds.brake(out);
            }
            bounds.record(out);
            if ok {
                // The rise limit of the next step starts from these scales; a failed step leaves
                // the last good ones (its braking is the acceleration bound's business, and a
                // single bad reading must not hold the relative task back).
                let count = status.level_count.min(MAX_LEVELS);
                bounds.record_scales(status.levels[..count].iter().map(|l| l.scale));
            }
        }
        if status.outcome != StepOutcome::Ok {
            // The zero or braking command holds nothing of any level: say so rather than leave the
            // defaults (scale 1: "the level fits") or a solve's report of a command not sent; with
            // or without hard bounds.
            let count = status.level_count.min(MAX_LEVELS);
            for level in &mut status.levels[..count] {
                level.scale = 0.0;
                level.saturated = 0;
                level.limiting_joint = None;
                level.met = false;
            }
            status.bounds.active = false;
            status.bounds.at_edge = 0;
            status.bounds.min_scale = 0.0;
        }
        self.sent = status.outcome == StepOutcome::Ok;
        status
    }

    /// The joints (stacked indices) that level `level` (from 0) held at an edge of the velocity
    /// box in the last step, in the order it saturated them: as many as that step's
    /// `levels[level].saturated`. Each is at its edge in the command after that level; a level
    /// below may move it back inside, within the level's null space (the command sent may hold
    /// fewer at an edge: `bounds.at_edge`). Empty without hard bounds, when the command fitted the
    /// box, for a level that fitted without saturating a joint, and after a failed step (which
    /// sent no level's command); `None` for a level the stack does not have. Valid until the next
    /// step; never allocates.
    pub fn saturated_joints(&self, level: usize) -> Option<&[usize]> {
        if level >= self.level_count() {
            return None;
        }
        Some(if self.sent {
            self.hierarchy.saturated_joints(level)
        } else {
            &[]
        })
    }

    /// Sets the command the acceleration bound of the next step starts from (rad/s or m/s, one per
    /// joint; at construction it is zero: the rig at rest): e.g. the rig's measured velocities when
    /// the controller takes over a moving rig. With a latency ([`crate::controller::JointBounds::latency_periods`])
    /// the commands still in flight are taken to be this one too. Never allocates. Without hard
    /// bounds it has no effect, but the values are checked all the same (a wrong length or a
    /// non-finite value is an error with or without bounds, so that turning bounds on later does
    /// not turn a silent mistake into a failing call).
    pub fn set_previous_command(&mut self, qdot: &[f64]) -> Result<(), TargetError> {
        if qdot.len() != self.dof() {
            return Err(TargetError::WrongLength {
                expected: self.dof(),
                got: qdot.len(),
            });
        }
        if !qdot.iter().all(|v| v.is_finite()) {
            return Err(TargetError::NonFinite);
        }
        let Some(bounds) = self.bounds.as_mut() else {
            return Ok(());
        };
        bounds.assume_executing(qdot);
        Ok(())
    }

    /// The box of admissible joint velocities of the last step (lower, upper; rad/s or m/s), or
    /// `None` without hard bounds. A step that failed before computing its box (wrong length,
    /// non-finite position, missing target) leaves the box of the step before, which the command it
    /// sent (zero, or braking) need not lie in.
    pub fn velocity_box(&self) -> Option<(&[f64], &[f64])> {
        self.bounds
            .as_ref()
            .map(|b| (b.lower.as_slice(), b.upper.as_slice()))
    }

    #[inline(always)]
    fn step_inner(&mut self, q: &[f64], out: &mut [f64]) -> StepStatus {
        let level_count = self.levels.len();
        let mut status = StepStatus {
            level_count,
            promoted: self.limits.as_ref().map_or(ArmSet::EMPTY, |l| l.promoted),
            velocity_scale: 1.0,
            ..StepStatus::default()
        };
        status.bounds.enabled = self.bounds.is_some();
        let n = self.rig.dof();
        if q.len() != n || out.len() != n {
            out.fill(0.0);
            status.outcome = StepOutcome::WrongLength;
            return status;
        }
        if !q.iter().all(|v| v.is_finite()) {
            out.fill(0.0);
            status.outcome = StepOutcome::NonFiniteInput;
            return status;
        }
        self.missing = self.slots.iter().position(|s| !s.has_target);
        if self.missing.is_some() {
            out.fill(0.0);
            status.outcome = StepOutcome::MissingTarget;
            return status;
        }
        if self.data.update(&self.rig, q).is_err() {
            out.fill(0.0);
            status.outcome = StepOutcome::NonFiniteInput;
            return status;
        }
        let Controller {
            rig,
            data,
            slots,
            levels,
            hierarchy,
            world_jacobians,
            world_needed,
            scratch,
            limits,
            command,
            config,
            bounds,
            ..
        } = self;

        for arm in world_needed.iter() {
            data.write_world_jacobian(rig, arm, &mut world_jacobians[arm], 0);
        }
        for slot in slots.iter_mut() {
            let level = &mut levels[slot.level];
            slot.evaluate(rig, data, q, world_jacobians, scratch, level);
        }

        let mut bottom = None;
        if let Some(lim) = limits.as_mut() {
            lim.repulsion(rig, q, &mut status);
            match config.form {
                HierarchyForm::Paper => {
                    if lim.own_level.iter().any(Option::is_some) {
                        // The levels factored now, so that an arm whose task is a level takes its
                        // own-task projector from that level's factor (the solve reuses them).
                        let views = level_views(levels);
                        if hierarchy.factor(&views[..levels.len()]).is_err() {
                            out.fill(0.0);
                            status.outcome = StepOutcome::Internal;
                            return status;
                        }
                    }
                    // The own-task projection P_X of eq. (16) on each non-promoted arm's part.
                    for arm in lim.limited_arms.iter() {
                        if lim.promoted.contains(arm) {
                            continue;
                        }
                        let part = &mut lim.lower_part[rig.joints(arm)];
                        if let Some(level) = lim.own_level[arm] {
                            if let (
                                Some(TaskInverse::Six(inverse)),
                                TaskMatrix::Six { matrix, .. },
                            ) = (hierarchy.inverse(level), &levels[level].matrix)
                            {
                                inverse.project_columns(matrix, rig.offset(arm), part);
                                continue;
                            }
                            // Not reached (a native slot's level is a `Six` level, factored
                            // above); were it, no projector would be at hand: say so.
                            out.fill(0.0);
                            status.outcome = StepOutcome::Internal;
                            return status;
                        }
                        let jacobian = &world_jacobians[arm];
                        lim.own_inverses[arm].factor(jacobian, lim.own_rows[arm]);
                        lim.own_inverses[arm].project(jacobian, part);
                    }
                    let innermost = levels.len() - 1;
                    if lim.promote_to == innermost {
                        // Eq. (16) with two levels: u₂ = q̇⁺_promoted + P_X·q̇⁺_others.
                        if let Some(u) = levels[innermost].joint_velocity.as_mut() {
                            for ((u, p), l) in
                                u.iter_mut().zip(&lim.promoted_part).zip(&lim.lower_part)
                            {
                                *u = p + l;
                            }
                        }
                    } else {
                        copy(
                            &mut levels[lim.promote_to].joint_velocity,
                            &lim.promoted_part,
                        );
                        copy(&mut levels[innermost].joint_velocity, &lim.lower_part);
                    }
                }
                HierarchyForm::Exact => {
                    copy(
                        &mut levels[lim.promote_to].joint_velocity,
                        &lim.promoted_part,
                    );
                    bottom = Some(&lim.lower_part[..]);
                }
            }
        }

        let views = level_views(levels);
        let views = &views[..level_count];
        if let Some(bounds) = bounds.as_mut() {
            let report = bounds.update(q);
            bounds.limit_scales();
            status.bounds.feasible = report.infeasible == 0;
            status.bounds.infeasible_joints = report.infeasible.min(u16::MAX as usize) as u16;
            status.bounds.outside_joints = report.outside.min(u16::MAX as usize) as u16;
            let velocity_box = VelocityBox {
                lower: &bounds.lower,
                upper: &bounds.upper,
            };
            match hierarchy.solve_bounded_limited(
                views,
                bottom,
                &velocity_box,
                bounds.scale_limits(),
                command,
            ) {
                Ok(solve) => {
                    status.bounds.active = solve.active;
                    status.bounds.at_edge = solve.at_edge.min(u16::MAX as usize) as u16;
                    status.bounds.min_scale = hierarchy
                        .reports()
                        .iter()
                        .fold(solve.bottom_scale, |m, r| m.min(r.scale));
                }
                Err(_) => {
                    out.fill(0.0);
                    status.outcome = StepOutcome::Internal;
                    return status;
                }
            }
            if !command.iter().all(|v| v.is_finite()) {
                out.fill(0.0);
                status.outcome = StepOutcome::NonFiniteOutput;
                return status;
            }
            out.copy_from_slice(command);
        } else {
            if hierarchy.solve(views, bottom, command).is_err() {
                out.fill(0.0);
                status.outcome = StepOutcome::Internal;
                return status;
            }
            if !command.iter().all(|v| v.is_finite()) {
                out.fill(0.0);
                status.outcome = StepOutcome::NonFiniteOutput;
                return status;
            }
            let largest = command.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if largest > config.max_joint_speed {
                status.velocity_scale = config.max_joint_speed / largest;
            }
            for (o, c) in out.iter_mut().zip(command.iter()) {
                *o = c * status.velocity_scale;
            }
        }
        hierarchy.evaluate(views, out);
        for (s, r) in status.levels.iter_mut().zip(hierarchy.reports()) {
            *s = *r;
        }
        status
    }

    /// Sets the target of a pose task: the desired pose (`reference_tool_from_tool` for a relative
    /// task, `world_from_tool` for a tool task) and feed-forward twist `[v; ω]` in the task's frame.
    /// Never allocates. A refused target (not finite, not a rotation, wrong kind) leaves the task
    /// without one: steps report [`StepOutcome::MissingTarget`] until a valid one is set.
    pub fn set_pose_target(
        &mut self,
        task: TaskId,
        pose: &Pose,
        twist: &Twist,
    ) -> Result<(), TargetError> {
        let slot = self
            .slots
            .get_mut(task.0)
            .ok_or(TargetError::UnknownTask(task.0))?;
        if matches!(slot.kind, SlotKind::Posture { .. }) {
            slot.has_target = false;
            return Err(TargetError::WrongKind { expected: "joint" });
        }
        match check_pose_and_twist(pose, twist) {
            Ok(()) => {
                slot.pose = *pose;
                slot.twist = *twist;
                slot.has_target = true;
                Ok(())
            }
            Err(e) => {
                slot.has_target = false;
                Err(e)
            }
        }
    }

    /// Sets the target of a posture task: desired positions and feed-forward velocities, one per
    /// joint of the task. Never allocates; a refused target leaves the task without one.
    pub fn set_joint_target(
        &mut self,
        task: TaskId,
        positions: &[f64],
        velocities: &[f64],
    ) -> Result<(), TargetError> {
        let slot = self
            .slots
            .get_mut(task.0)
            .ok_or(TargetError::UnknownTask(task.0))?;
        let n = match &slot.kind {
            SlotKind::Posture { joints } => joints.len(),
            _ => {
                slot.has_target = false;
                return Err(TargetError::WrongKind { expected: "pose" });
            }
        };
        match check_joints(n, positions, velocities) {
            Ok(()) => {
                slot.q_d.copy_from_slice(positions);
                slot.qdot_d.copy_from_slice(velocities);
                slot.has_target = true;
                Ok(())
            }
            Err(e) => {
                slot.has_target = false;
                Err(e)
            }
        }
    }

    /// Sets a target of either kind (see [`Controller::set_pose_target`] and
    /// [`Controller::set_joint_target`]).
    pub fn set_target(&mut self, task: TaskId, target: &Target) -> Result<(), TargetError> {
        match target {
            Target::Pose { pose, twist } => self.set_pose_target(task, pose, twist),
            Target::Joints {
                positions,
                velocities,
            } => self.set_joint_target(task, positions, velocities),
        }
    }

    /// The task named `name`.
    pub fn task_id(&self, name: &str) -> Option<TaskId> {
        self.slots.iter().position(|s| s.name == name).map(TaskId)
    }

    /// The name of task `task`.
    pub fn task_name(&self, task: TaskId) -> Option<&str> {
        self.slots.get(task.0).map(|s| s.name.as_str())
    }

    /// The number of tasks.
    pub fn task_count(&self) -> usize {
        self.slots.len()
    }

    /// The level (from 0) of task `task`.
    pub fn level_of(&self, task: TaskId) -> Option<usize> {
        self.slots.get(task.0).map(|s| s.level)
    }

    /// The error of task `task` at the last step: pose tasks all six rows
    /// `[position (m); rotation vector (rad)]` in the task's frame (selected or not), posture tasks
    /// `q_d − q` per joint. `None` for an id that names no task of this controller.
    pub fn task_error(&self, task: TaskId) -> Option<&[f64]> {
        self.slots.get(task.0).map(|s| s.error.as_slice())
    }

    /// Where task `task`'s rows sit: its level and, per task row in order, the row of the level's
    /// Jacobian ([`Controller::level_jacobian`]) and the index of [`Controller::task_error`] it
    /// holds. For inspection and tests (allocates).
    pub fn task_layout(&self, task: TaskId) -> Option<TaskLayout> {
        let slot = self.slots.get(task.0)?;
        let rows = match &slot.kind {
            SlotKind::Posture { joints } => (0..joints.len()).map(|k| (slot.row + k, k)).collect(),
            _ => slot
                .components
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    let component = c as usize;
                    (
                        if slot.native { component } else { slot.row + k },
                        component,
                    )
                })
                .collect(),
        };
        Some(TaskLayout {
            level: slot.level,
            rows,
        })
    }

    /// The Jacobian of level `level` (from 0) at the last step, rows × the rig's joints.
    pub fn level_jacobian(&self, level: usize) -> Option<&TaskMatrix> {
        self.levels.get(level).map(|l| &l.matrix)
    }

    /// The desired velocity `ẋ_d + K·e` of level `level` at the last step
    /// ([`TaskMatrix::height`] entries).
    pub fn level_desired(&self, level: usize) -> Option<&[f64]> {
        self.levels.get(level).map(|l| l.desired.as_slice())
    }

    /// The number of levels.
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// The task without a valid target that stopped the last step, if any.
    pub fn missing_target(&self) -> Option<TaskId> {
        self.missing.map(TaskId)
    }

    /// The rig.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// The configuration.
    pub fn config(&self) -> &StackConfig {
        &self.config
    }

    /// The arms whose joint-limit repulsion is promoted (resolved from the automatic mode at
    /// construction).
    pub fn promotion(&self) -> ArmSet {
        self.limits.as_ref().map_or(ArmSet::EMPTY, |l| l.promoted)
    }

    /// The promotion by its name ([`ArmSet::promotion_name`]): with two arms the paper's
    /// (`P_AB`, `P_IB`, `P_IA`, `I`), its arm A being the frame of the first relative-pose task
    /// (the master; arm 0 when the stack has none); otherwise the promoted arms' names.
    pub fn promotion_name(&self) -> String {
        let master = self
            .config
            .levels
            .iter()
            .flatten()
            .find_map(|task| match task.kind {
                TaskKind::RelativePose { reference, .. } => Some(reference),
                _ => None,
            })
            .unwrap_or(0);
        self.promotion().promotion_name(self.rig().names(), master)
    }

    /// The redundancy the automatic mode decided from (None for an explicit promotion or without
    /// joint limits).
    pub fn redundancy(&self) -> Option<&RedundancyAnalysis> {
        self.redundancy.as_ref()
    }

    /// The kinematics of the last step.
    pub fn kinematics(&self) -> &RigData {
        &self.data
    }

    /// The activation weights w of the last step, stacked (0 for joints without a limit).
    pub fn activation_weights(&self) -> &[f64] {
        self.limits.as_ref().map_or(&[], |l| l.weights.as_slice())
    }

    /// The repulsive velocities q̇⁺ of the last step before any projection, stacked (rad/s).
    pub fn repulsive_velocity(&self) -> &[f64] {
        self.limits.as_ref().map_or(&[], |l| l.repulsive.as_slice())
    }

    /// The number of joints of the rig.
    pub fn dof(&self) -> usize {
        self.rig.dof()
    }
}

/// The levels as the hierarchy reads them (the first `levels.len()` of the array).
fn level_views(levels: &[LevelBuffers]) -> [Level<'_>; MAX_LEVELS] {
    std::array::from_fn(|i| {
        let b = &levels[i.min(levels.len() - 1)];
        Level {
            jacobian: &b.matrix,
            desired: &b.desired,
            joint_velocity: b.joint_velocity.as_deref(),
        }
    })
}

fn copy(target: &mut Option<Vec<f64>>, values: &[f64]) {
    if let Some(u) = target {
        u.copy_from_slice(values);
    }
}

impl LimitState {
    /// `q̇⁺ = H·W·(q_T − q)` per limited joint (eq. 13-15), split into the promoted arms' part and
    /// the others'.
    fn repulsion(&mut self, rig: &Rig, q: &[f64], status: &mut StepStatus) {
        let (activation, target) = (self.activation, self.target);
        for (i, limit) in self.limits.iter().enumerate() {
            match limit {
                Some(limit) => {
                    // The paper's target (the default) by eq. (13)'s own function.
                    let rep = match target {
                        RepulsionTarget::Threshold => limit.repulsion(q[i], activation),
                        RepulsionTarget::Centre => {
                            limit.repulsion_towards(q[i], activation, target)
                        }
                    };
                    self.weights[i] = rep.weight;
                    self.repulsive[i] = rep.velocity;
                    status.critical_joints += rep.critical as usize;
                    status.limit_violated |= rep.margin < 0.0;
                }
                None => {
                    self.weights[i] = 0.0;
                    self.repulsive[i] = 0.0;
                }
            }
        }
        for arm in 0..rig.arm_count() {
            let promoted = self.promoted.contains(arm);
            for i in rig.joints(arm) {
                if promoted {
                    self.promoted_part[i] = self.repulsive[i];
                    self.lower_part[i] = 0.0;
                } else {
                    self.promoted_part[i] = 0.0;
                    self.lower_part[i] = self.repulsive[i];
                }
            }
        }
    }
}

impl Slot {
    fn new(
        task: &Task,
        level: usize,
        row: usize,
        native: bool,
        orientation: OrientationError,
    ) -> Slot {
        let kind = match &task.kind {
            TaskKind::RelativePose { arm, reference } => SlotKind::Relative {
                arm: *arm,
                reference: *reference,
            },
            TaskKind::ToolPose { arm } => SlotKind::Tool { arm: *arm },
            TaskKind::Posture { joints } => SlotKind::Posture {
                joints: joints.clone(),
            },
        };
        let rows = task.rows();
        let mut slot = Slot {
            name: task.name.clone(),
            components: task.components,
            gain: [0.0; 6],
            posture_gain: Vec::new(),
            level,
            row,
            native,
            orientation,
            pose: Pose::identity(),
            twist: Twist::zeros(),
            q_d: Vec::new(),
            qdot_d: Vec::new(),
            has_target: false,
            error: Vec::new(),
            kind,
        };
        if task.is_pose() {
            slot.gain.copy_from_slice(&task.gain);
            slot.error = vec![0.0; 6];
        } else {
            slot.posture_gain = task.gain.clone();
            slot.q_d = vec![0.0; rows];
            slot.qdot_d = vec![0.0; rows];
            slot.error = vec![0.0; rows];
        }
        match &task.target {
            Some(Target::Pose { pose, twist }) => {
                slot.pose = *pose;
                slot.twist = *twist;
                slot.has_target = true;
            }
            Some(Target::Joints {
                positions,
                velocities,
            }) => {
                slot.q_d.copy_from_slice(positions);
                slot.qdot_d.copy_from_slice(velocities);
                slot.has_target = true;
            }
            None => {}
        }
        slot
    }

    /// Writes the task's Jacobian rows, desired velocity `ẋ_d + K·e` and error for the rig's state.
    fn evaluate(
        &mut self,
        rig: &Rig,
        data: &RigData,
        q: &[f64],
        world_jacobians: &[Matrix6xX<f64>],
        scratch: &mut Matrix6xX<f64>,
        level: &mut LevelBuffers,
    ) {
        match self.kind {
            SlotKind::Relative { arm, reference } => {
                let actual = data.relative_pose(reference, arm);
                let e = pose_error(&self.pose, &actual, self.orientation);
                self.error.copy_from_slice(e.as_slice());
                match (&mut level.matrix, self.native) {
                    (TaskMatrix::Six { matrix, .. }, true) => {
                        data.write_relative_jacobian(rig, reference, arm, &actual, matrix);
                        self.write_native_desired(&e, &mut level.desired);
                    }
                    (matrix, _) => {
                        data.write_relative_jacobian(rig, reference, arm, &actual, scratch);
                        let columns = [rig.joints(reference), rig.joints(arm)];
                        self.write_packed(&e, scratch, &columns, matrix, &mut level.desired);
                    }
                }
            }
            SlotKind::Tool { arm } => {
                let actual = data.world_from_tool(arm);
                let e = pose_error(&self.pose, actual, self.orientation);
                self.error.copy_from_slice(e.as_slice());
                let offset = rig.offset(arm);
                match (&mut level.matrix, self.native) {
                    (TaskMatrix::Six { matrix, .. }, true) => {
                        data.write_world_jacobian(rig, arm, matrix, offset);
                        self.write_native_desired(&e, &mut level.desired);
                    }
                    (matrix, _) => {
                        let source = &world_jacobians[arm];
                        let mut row = self.row;
                        for component in 0..6 {
                            if !self.components.contains_row(component) {
                                continue;
                            }
                            for c in 0..source.ncols() {
                                matrix.set(row, offset + c, source[(component, c)]);
                            }
                            level.desired[row] =
                                self.twist[component] + self.gain[component] * e[component];
                            row += 1;
                        }
                    }
                }
            }
            SlotKind::Posture { ref joints } => {
                for (k, &j) in joints.iter().enumerate() {
                    let e = self.q_d[k] - q[j];
                    self.error[k] = e;
                    level.desired[self.row + k] = self.qdot_d[k] + self.posture_gain[k] * e;
                }
            }
        }
    }

    /// `v[r] = ẋ_d[r] + K[r]·e[r]` on the selected rows of a native level, 0 elsewhere.
    fn write_native_desired(&self, e: &Vector6<f64>, desired: &mut [f64]) {
        for r in 0..6 {
            desired[r] = if self.components.contains_row(r) {
                self.twist[r] + self.gain[r] * e[r]
            } else {
                0.0
            };
        }
    }

    /// The selected rows of a 6×n Jacobian (only the given columns) and their desired velocities,
    /// packed from the task's first row of a packed or dense level.
    fn write_packed(
        &self,
        e: &Vector6<f64>,
        source: &Matrix6xX<f64>,
        columns: &[std::ops::Range<usize>; 2],
        matrix: &mut TaskMatrix,
        desired: &mut [f64],
    ) {
        let mut row = self.row;
        for component in 0..6 {
            if !self.components.contains_row(component) {
                continue;
            }
            for range in columns {
                for c in range.clone() {
                    matrix.set(row, c, source[(component, c)]);
                }
            }
            desired[row] = self.twist[component] + self.gain[component] * e[component];
            row += 1;
        }
    }

    /// Appends the task's rows (each n long) at the rig's state in `data` (construction only).
    fn append_rows(&self, rig: &Rig, data: &RigData, rows: &mut Vec<Vec<f64>>) {
        let n = rig.dof();
        let mut full = Matrix6xX::zeros(n);
        match &self.kind {
            SlotKind::Relative { arm, reference } => {
                let actual = data.relative_pose(*reference, *arm);
                data.write_relative_jacobian(rig, *reference, *arm, &actual, &mut full);
            }
            SlotKind::Tool { arm } => {
                data.write_world_jacobian(rig, *arm, &mut full, rig.offset(*arm))
            }
            SlotKind::Posture { joints } => {
                for &j in joints {
                    let mut row = vec![0.0; n];
                    row[j] = 1.0;
                    rows.push(row);
                }
                return;
            }
        }
        for component in 0..6 {
            if self.components.contains_row(component) {
                rows.push((0..n).map(|c| full[(component, c)]).collect());
            }
        }
    }
}

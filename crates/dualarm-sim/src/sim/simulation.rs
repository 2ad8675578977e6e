//! The simulation loop: reference → sensing → controller → metrics → robot response, once per
//! control period.

use std::io::Write;
use std::ops::ControlFlow;

use nalgebra::Vector3;

use crate::scenario::ranges::DIVERGENCE_BOUND;
use crate::scenario::{Coordination, ExtraTaskKind, LimitedJoint, Scenario, Trajectory};
use crate::sim::independent::{held_task_name, independent_stack};
use crate::sim::log::CsvLog;
use crate::sim::metrics::{Accumulator, ArmInternalWrench, PhysicsSummary, StepErrors, Summary};
use crate::sim::robots::Robots;
use crate::sim::wrench::InternalWrenches;
use crate::sim::SimError;
use dualarm::controller::{Controller, CooperativeConfig, StepOutcome, StepStatus, TaskId};
use dualarm::kinematics::{Rig, RigData};
use dualarm::spatial::{orientation_error, Components, Twist};

/// What one step produced (besides the joint vectors, see [`Simulation`]'s accessors). Sized once
/// for the scenario; rewritten in place every step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepRecord {
    /// Step index k (0 = the initial state).
    pub index: usize,
    /// `t_k = k·Δt` (s).
    pub time_s: f64,
    /// Errors on the true state.
    pub errors: StepErrors,
    /// Per arm (rig order): the desired tool position in the world (m): the master's path, and for
    /// a held arm the path composed with its desired relative pose.
    pub desired_positions: Vec<Vector3<f64>>,
    /// Per arm: the actual tool position in the world (m).
    pub actual_positions: Vec<Vector3<f64>>,
    /// Per arm: its relative errors `[position (m), orientation (rad)]` over its relative task's
    /// rows (zero for the master).
    pub relative_errors: Vec<[f64; 2]>,
    /// Per task below level 2 ([`Scenario::tasks`]): `[position (m), orientation (rad), joints
    /// (rad)]`, each the norm over the task's rows of that kind (0 where it has none).
    pub task_errors: Vec<[f64; 3]>,
    /// Whether some limited joint is past its threshold (true state).
    pub critical: bool,
    /// Whether the master's reference velocity stepped between steps k−1 and k.
    pub reference_step: bool,
    /// The controller's status.
    pub status: StepStatus,
    /// The internal wrench at this step, per grasp (rig order) and for the held object (physics
    /// runs only).
    pub internal: Option<InternalWrenches>,
}

/// The first step whose controller outcome was not `Ok` (its command was zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FailedStep {
    /// Step index k.
    pub index: usize,
    /// `t_k` (s).
    pub time_s: f64,
    /// What the controller reported.
    pub outcome: StepOutcome,
}

/// What made a run diverge: a value of step k beyond ±[`DIVERGENCE_BOUND`] or not finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Divergence {
    /// Step index k.
    pub index: usize,
    /// `t_k` (s).
    pub time_s: f64,
    /// What it is: `joint position`, `joint velocity command`, or one of the measured errors.
    pub quantity: &'static str,
    /// The arm of the joint (index into the rig; 0 for an error).
    pub arm: usize,
    /// The arm's name, for messages (empty for an error): its first bytes, padded with spaces.
    pub arm_name: [u8; 16],
    /// Joint number from 1 within its arm (0 for an error).
    pub joint: usize,
    /// The value.
    pub value: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "step {} (t = {} s): {}",
            self.index, self.time_s, self.quantity
        )?;
        if self.joint > 0 {
            let name = std::str::from_utf8(&self.arm_name)
                .unwrap_or("?")
                .trim_end();
            write!(f, " of q_{}{}", name.to_uppercase(), self.joint)?;
        }
        write!(
            f,
            " is {}, beyond ±{:e} or not finite",
            self.value, DIVERGENCE_BOUND
        )
    }
}

/// A running simulation of one scenario. Built once ([`Simulation::new`] allocates every buffer);
/// [`Simulation::step`] never allocates.
#[derive(Clone, Debug)]
pub struct Simulation {
    controller: Controller,
    plant: Robots,
    trajectory: Trajectory,
    cursor: usize,
    /// The rig the controller runs.
    rig: Rig,
    master: usize,
    /// The master's world task (level 2), whose target follows the trajectory.
    master_task: TaskId,
    /// In the independent stack only, per arm: its own world task (the master's entry `None`),
    /// whose target is the master's desired pose composed with the arm's desired relative pose.
    held_tasks: Vec<Option<TaskId>>,
    /// Per arm, its relative task's rows (the master's entry unused).
    relative_rows: Vec<Components>,
    task_rows: Components,
    /// Kinematics of the true state when the controller sees noisy positions.
    truth: RigData,
    steps: usize,
    period_s: f64,
    next: usize,
    q: Vec<f64>,
    /// `q` at the last evaluated step (before its command was applied).
    q_step: Vec<f64>,
    measured: Vec<f64>,
    command: Vec<f64>,
    record: StepRecord,
    metrics: Accumulator,
    limited: Vec<LimitedJoint>,
    diverged: Option<Divergence>,
    scenario: Scenario,
}

impl Simulation {
    /// Allocates: the controller, the plant and every buffer for `scenario`.
    pub fn new(scenario: &Scenario) -> Result<Simulation, SimError> {
        let rig = scenario.rig.clone();
        let target_error = |message: String| SimError::Target {
            scenario: scenario.name.clone(),
            message,
        };
        let independent = scenario.coordination == Coordination::Independent;
        let stack = if independent {
            independent_stack(&scenario.controller, &rig)
        } else {
            scenario.controller.stack(&rig)
        };
        let mut controller = stack
            .and_then(|stack| Controller::new(&rig, stack))
            .map_err(|source| SimError::Controller {
                scenario: scenario.name.clone(),
                source,
            })?;
        let mut held_tasks = vec![None; rig.arm_count()];
        for arm in scenario.held_arms().filter(|_| independent) {
            let name = held_task_name(&rig, arm);
            held_tasks[arm] = Some(
                controller
                    .task_id(&name)
                    .ok_or_else(|| target_error(format!("the stack has no task {name}")))?,
            );
        }
        for arm in scenario.held_arms().filter(|_| !independent) {
            let name = CooperativeConfig::relative_task_name(&rig, arm);
            let task = controller
                .task_id(&name)
                .ok_or_else(|| target_error(format!("the stack has no task {name}")))?;
            let pose = scenario.references.relative[arm]
                .ok_or_else(|| target_error(format!("no relative pose for arm {arm}")))?;
            controller
                .set_pose_target(task, &pose, &Twist::zeros())
                .map_err(|e| target_error(e.to_string()))?;
        }
        let master_name = scenario.controller.master_task_name(&rig);
        let master_task = controller
            .task_id(&master_name)
            .ok_or_else(|| target_error(format!("the stack has no task {master_name}")))?;
        let n = rig.dof();
        let q = scenario.initial_joints.clone();
        let arms = rig.arm_count();
        Ok(Simulation {
            controller,
            plant: Robots::new(scenario)?,
            trajectory: scenario.references.master.clone(),
            cursor: 0,
            master: scenario.master,
            master_task,
            held_tasks,
            relative_rows: scenario
                .controller
                .relative
                .iter()
                .map(|r| r.components)
                .collect(),
            task_rows: scenario.controller.master_components,
            truth: RigData::new(&rig),
            rig,
            steps: scenario.steps,
            period_s: scenario.period_s,
            next: 0,
            q_step: q.clone(),
            q,
            measured: vec![0.0; n],
            command: vec![0.0; n],
            record: StepRecord {
                desired_positions: vec![Vector3::zeros(); arms],
                actual_positions: vec![Vector3::zeros(); arms],
                relative_errors: vec![[0.0; 2]; arms],
                task_errors: vec![[0.0; 3]; scenario.tasks.len()],
                internal: match scenario.response {
                    crate::scenario::RobotResponse::Mujoco(_) => Some(InternalWrenches::new(arms)),
                    _ => None,
                },
                ..StepRecord::default()
            },
            metrics: Accumulator::new(scenario),
            limited: scenario.limited_joints(),
            diverged: None,
            scenario: scenario.clone(),
        })
    }

    /// The number of steps a full run evaluates: the periods plus the final state.
    pub fn total_steps(&self) -> usize {
        self.steps + 1
    }

    /// Whether every step has been evaluated.
    pub fn finished(&self) -> bool {
        self.next > self.steps
    }

    /// Evaluates step k (the next one) and applies its command over one period (except after the
    /// last). Returns `None` when the run is over, or has diverged ([`Simulation::divergence`]):
    /// the step whose joint positions, command or errors leave ±[`DIVERGENCE_BOUND`] is returned,
    /// but neither measured nor applied, and is the last. Never allocates.
    pub fn step(&mut self) -> Option<&StepRecord> {
        let k = self.next;
        if k > self.steps || self.diverged.is_some() {
            return None;
        }
        let t = k as f64 * self.period_s;
        let sample = self.trajectory.sample(t, &mut self.cursor);
        let feed_forward = Twist::new(
            sample.velocity.x,
            sample.velocity.y,
            sample.velocity.z,
            0.0,
            0.0,
            0.0,
        );
        self.plant.measure(&self.q, &mut self.measured);
        // A trajectory sample is a pose by construction; were it not, the step would say so.
        let _ = self
            .controller
            .set_pose_target(self.master_task, &sample.pose, &feed_forward);
        for (task, relative) in self
            .held_tasks
            .iter()
            .zip(&self.scenario.references.relative)
        {
            if let (Some(task), Some(relative)) = (task, relative) {
                // The master's orientation is held, so a held arm's desired pose moves with the
                // master's linear velocity.
                let _ = self.controller.set_pose_target(
                    *task,
                    &(sample.pose * relative),
                    &feed_forward,
                );
            }
        }
        let status = self.controller.step(&self.measured, &mut self.command);

        // Errors on the true state: the controller's own kinematics when it saw the truth.
        let data = if self.plant.exact_sensing() && status.outcome == StepOutcome::Ok {
            self.controller.kinematics()
        } else {
            // The true state is finite (it only integrates finite commands).
            let _ = self.truth.update(&self.rig, &self.q);
            &self.truth
        };
        let m = self.master;
        let record = &mut self.record;
        let mut errors = StepErrors::default();
        for arm in 0..self.rig.arm_count() {
            record.actual_positions[arm] = data.world_from_tool(arm).translation.vector;
            let Some(desired) = &self.scenario.references.relative[arm] else {
                record.desired_positions[arm] = sample.pose.translation.vector;
                continue;
            };
            let actual = data.relative_pose(m, arm);
            let e_p = desired.translation.vector - actual.translation.vector;
            let e_o = orientation_error(&desired.rotation, &actual.rotation);
            let rows = self.relative_rows[arm];
            let e = [rows.linear_norm(&e_p), rows.angular_norm(&e_o)];
            record.relative_errors[arm] = e;
            errors.relative_position_m = errors.relative_position_m.max(e[0]);
            errors.relative_orientation_rad = errors.relative_orientation_rad.max(e[1]);
            record.desired_positions[arm] = (sample.pose * desired).translation.vector;
        }
        let world_m = data.world_from_tool(m);
        let a_p = sample.pose.translation.vector - world_m.translation.vector;
        let a_o = orientation_error(&sample.pose.rotation, &world_m.rotation);
        errors.path_m = self.task_rows.linear_norm(&a_p);
        errors.arm_a_orientation_rad = self.task_rows.angular_norm(&a_o);
        for (task, out) in self
            .scenario
            .tasks
            .iter()
            .zip(record.task_errors.iter_mut())
        {
            *out = match &task.kind {
                ExtraTaskKind::ToolPose { components, target } => {
                    let actual = data.world_from_tool(task.arm);
                    let e_p = target.translation.vector - actual.translation.vector;
                    let e_o = orientation_error(&target.rotation, &actual.rotation);
                    [
                        components.linear_norm(&e_p),
                        components.angular_norm(&e_o),
                        0.0,
                    ]
                }
                ExtraTaskKind::Posture { joints, targets } => {
                    let s: f64 = joints
                        .iter()
                        .zip(targets)
                        .map(|(&j, &t)| (t - self.q[j]).powi(2))
                        .sum();
                    [0.0, 0.0, s.sqrt()]
                }
            };
        }
        record.index = k;
        record.time_s = t;
        record.errors = errors;
        record.reference_step = self.metrics.reference_steps_at(k);
        record.status = status;
        if let (Some(out), Some(w)) = (&mut record.internal, self.plant.internal_wrenches()) {
            out.copy_from(w);
        }
        record.critical = false;
        if let Some(d) = divergence_at(&self.rig, k, t, &self.q, &self.command, &record.errors) {
            self.diverged = Some(d);
            self.q_step.copy_from_slice(&self.q);
            self.next = k + 1;
            return Some(&self.record);
        }
        let record = &mut self.record;
        record.critical = self.metrics.record(
            k,
            t,
            &record.errors,
            &record.relative_errors,
            &record.task_errors,
            &self.q,
            &self.command,
            &status,
        );
        self.q_step.copy_from_slice(&self.q);
        if k < self.steps {
            self.plant.advance(&self.command, &mut self.q);
        }
        self.next = k + 1;
        Some(&self.record)
    }

    /// Why the run stopped early, if it did (see [`Simulation::step`]).
    pub fn divergence(&self) -> Option<&Divergence> {
        self.diverged.as_ref()
    }

    /// The first step whose controller outcome was not `Ok`, if any.
    pub fn first_failed_step(&self) -> Option<FailedStep> {
        self.metrics.first_failed()
    }

    /// Runs the remaining steps, writing a log row every `log_every_steps` steps (and the last)
    /// if `log` is given, and calling `progress(done, total)` every 1000 steps and at the end
    /// ([`no_progress`] when there is nothing to show). A run that diverges
    /// ([`Simulation::step`]) is an error, [`SimError::Diverged`]; so is one whose `progress`
    /// returns `ControlFlow::Break`, at any call, the last included ([`SimError::Stopped`]: e.g.
    /// Ctrl-C in Python), with the log written up to there (the caller discards it:
    /// [`crate::sim::run_into_dir`] writes nothing then).
    pub fn run<W: Write>(
        &mut self,
        mut log: Option<&mut CsvLog<W>>,
        progress: &mut dyn FnMut(usize, usize) -> ControlFlow<()>,
    ) -> Result<Summary, SimError> {
        let total = self.total_steps();
        let every = self.scenario.log_every_steps.max(1);
        while let Some(record) = self.step() {
            let k = record.index;
            if let Some(log) = log.as_deref_mut() {
                if k % every == 0 || k == self.steps {
                    log.write_row(self).map_err(SimError::Log)?;
                }
            }
            if (k + 1) % 1000 == 0 && (k + 1) < total && progress(k + 1, total).is_break() {
                return Err(self.stopped(k + 1));
            }
        }
        if let Some(d) = self.diverged {
            return Err(SimError::Diverged {
                scenario: self.scenario.name.clone(),
                divergence: d,
            });
        }
        // A stop asked at the last call is a stop too (nothing written): a caller that stops a
        // run, e.g. on Ctrl-C, gets no output whenever it asks.
        if progress(total, total).is_break() {
            return Err(self.stopped(total));
        }
        if let Some(log) = log {
            log.flush().map_err(SimError::Log)?;
        }
        Ok(self.summary())
    }

    /// [`SimError::Stopped`] after `done` of the run's steps.
    fn stopped(&self, done: usize) -> SimError {
        SimError::Stopped {
            scenario: self.scenario.name.clone(),
            done,
            total: self.total_steps(),
        }
    }

    /// The summary of the steps evaluated so far.
    pub fn summary(&self) -> Summary {
        let mut summary = self
            .metrics
            .summary(&self.scenario, &self.controller.promotion_name());
        summary.physics = self
            .plant
            .internal_stats()
            .map(|(stats, grasps, warnings)| PhysicsSummary {
                internal_wrench: stats.summary(),
                physics_warnings: warnings,
                // With more than two arms, each grasp's figures too (two grasps have the same).
                internal_wrench_arms: if self.scenario.has_per_arm_figures() {
                    self.rig
                        .names()
                        .iter()
                        .zip(grasps)
                        .map(|(arm, s)| ArmInternalWrench {
                            arm: arm.clone(),
                            internal_wrench: s.summary(),
                        })
                        .collect()
                } else {
                    Vec::new()
                },
            });
        summary
    }

    /// The last step's record.
    pub fn record(&self) -> &StepRecord {
        &self.record
    }

    /// True joint positions (stacked) at the last evaluated step (rad), before its command was
    /// applied.
    pub fn joint_positions(&self) -> &[f64] {
        &self.q_step
    }

    /// The actual joint velocities over the last applied period (rad/s): the command for the
    /// ideal robot, the lagged, delayed, saturated one for the hardware model.
    pub fn actual_velocity(&self) -> &[f64] {
        self.plant.velocity()
    }

    /// The last command, stacked (rad/s).
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The controller (its activation weights and repulsive velocities of the last step).
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The limited joints.
    pub fn limited_joints(&self) -> &[LimitedJoint] {
        &self.limited
    }

    /// The scenario and its controller in words, one item per line (what `dualarm check`
    /// prints: [`crate::sim::describe`]).
    pub fn describe(&self) -> String {
        crate::sim::describe(self.scenario(), self.controller())
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
}

/// Runs `scenario` to the end without a log and returns its summary.
pub fn run_summary(scenario: &Scenario) -> Result<Summary, SimError> {
    let mut sim = Simulation::new(scenario)?;
    sim.run::<std::io::Sink>(None, &mut no_progress)
}

/// The progress callback of a run that shows nothing and never stops early
/// ([`Simulation::run`], [`crate::sim::run_into_dir`]).
pub fn no_progress(_done: usize, _total: usize) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

/// The first value of step k beyond the divergence bound, if any: true joint positions, the
/// command, the measured errors. Never allocates.
fn divergence_at(
    rig: &Rig,
    k: usize,
    t: f64,
    q: &[f64],
    command: &[f64],
    errors: &StepErrors,
) -> Option<Divergence> {
    let beyond = |v: f64| v.is_nan() || v.abs() > DIVERGENCE_BOUND;
    let joint = |quantity, i: usize, value| {
        let (arm, j) = rig.arm_of_joint(i).unwrap_or((0, i));
        let mut arm_name = [b' '; 16];
        let name = rig.name(arm).unwrap_or("?").as_bytes();
        let len = name.len().min(16);
        arm_name[..len].copy_from_slice(&name[..len]);
        Divergence {
            index: k,
            time_s: t,
            quantity,
            arm,
            arm_name,
            joint: j + 1,
            value,
        }
    };
    if let Some(i) = q.iter().position(|v| beyond(*v)) {
        return Some(joint("joint position", i, q[i]));
    }
    if let Some(i) = command.iter().position(|v| beyond(*v)) {
        return Some(joint("joint velocity command", i, command[i]));
    }
    [
        ("relative position error (m)", errors.relative_position_m),
        (
            "relative orientation error (rad)",
            errors.relative_orientation_rad,
        ),
        ("path error (m)", errors.path_m),
        (
            "orientation error of the master arm (rad)",
            errors.arm_a_orientation_rad,
        ),
    ]
    .into_iter()
    .find(|(_, v)| beyond(*v))
    .map(|(quantity, value)| Divergence {
        index: k,
        time_s: t,
        quantity,
        arm: 0,
        arm_name: [b' '; 16],
        joint: 0,
        value,
    })
}

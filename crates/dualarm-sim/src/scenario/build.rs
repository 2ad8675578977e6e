//! From the file as written ([`super::schema`]) to a typed [`Scenario`]: every value checked, with
//! the key path in the message, before the first step.

mod physics;
mod planar;

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};

use crate::scenario::expect::{is_arm_name, is_task_name, Bounds, Check, Expectation, Metric};
use crate::scenario::ranges::{self, ValueRange};
use crate::scenario::reference::{Path as SegmentPath, Profile, References, Segment, Trajectory};
use crate::scenario::response::{ArmHardware, HardwareResponse, RobotResponse};
use crate::scenario::schema::*;
use crate::scenario::{ik, ExtraTask, ExtraTaskKind, LoadOptions, Note, Scenario, ScenarioError};
use dualarm::controller::{
    Activation, ArmSet, ConfigError, Controller, CooperativeConfig, JointBounds, JointLimit,
    PriorityMode, RelativeSpec, RepulsionTarget, Target, Task, DEFAULT_MAX_JOINT_SPEED,
};
use dualarm::kinematics::{Arm, KinematicsData, Rig, RigData};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::model::dh::XyzRpy;
use dualarm::model::{load_model, ChainSelection, JointRange, ModelError, SerialChain};
use dualarm::spatial::{unit_vector, Component, Components, OrientationError, Pose};

type Result<T> = std::result::Result<T, ScenarioError>;

/// Builds the scenario from its parsed file. `path` is the scenario file (for messages and to
/// resolve relative paths).
pub(crate) fn build(file: ScenarioFile, path: &Path, options: &LoadOptions) -> Result<Scenario> {
    let b = Builder {
        path,
        period_s: f64::NAN,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();

    let duration_s = b.range(file.duration_s, &ranges::DURATION_S, "duration_s")?;
    let period_s = b.range(file.period_s, &ranges::PERIOD_S, "period_s")?;
    let steps = b.steps(duration_s, period_s, options.max_steps)?;
    // From here on, ranges may depend on the control period.
    let b = Builder { path, period_s };

    // Arms, in the alphabetical order of their names.
    let names: Vec<String> = file.arms.keys().cloned().collect();
    if names.len() < 2 {
        return Err(b.invalid(
            "arms",
            format!(
                "cooperative manipulation needs at least two arms ([arms.a], [arms.b], …), got {}",
                names.len()
            ),
        ));
    }
    for name in &names {
        if !is_arm_name(name) {
            return Err(b.invalid(
                format!("arms.{name}"),
                "an arm's name is a lower-case letter, then lower-case letters, digits and _, \
                 not ending in a digit (joint numbers follow it: q_b1)",
            ));
        }
    }
    let files: Vec<&ArmFile> = file.arms.values().collect();
    let mut placed = Vec::with_capacity(names.len());
    for (name, arm) in names.iter().zip(&files) {
        let key = format!("arms.{name}");
        placed.push((
            name.clone(),
            Arm {
                model: b.model(arm, &dir, &key)?,
                world_from_base: b.pose(arm.base.as_ref(), &format!("{key}.base"))?,
            },
        ));
    }
    let rig = Rig::new(placed).map_err(|e| b.invalid("arms", e.to_string()))?;
    let master = match &file.task.arm {
        Some(name) => rig.index_of(name).ok_or_else(|| {
            b.invalid(
                "task.arm",
                format!("no arm '{name}'; the arms are {}", names.join(", ")),
            )
        })?,
        None => rig.index_of("a").unwrap_or(0),
    };
    let master_name = names[master].clone();
    let held: Vec<usize> = (0..names.len()).filter(|&i| i != master).collect();

    // Tasks.
    let relative_components =
        b.components(file.relative.components.as_deref(), "relative.components")?;
    if relative_components.count() == 0 {
        return Err(b.invalid(
            "relative.components",
            "the relative task needs at least one component of x, y, z, rx, ry, rz",
        ));
    }
    let task_components = b.components(file.task.components.as_deref(), "task.components")?;
    if task_components.count() == 0 {
        return Err(b.invalid(
            "task.components",
            "the master's task needs at least one component of x, y, z, rx, ry, rz",
        ));
    }
    if files[master].projector_components.is_some() {
        return Err(b.invalid(
            format!("arms.{master_name}.projector_components"),
            "the master arm's projector rows are its task's components (task.components); \
             projector_components is for the held arms",
        ));
    }
    if files[master].relative_pose.is_some() {
        return Err(b.invalid(
            format!("arms.{master_name}.relative_pose"),
            "the master arm has no relative pose: the held arms' are in its tool frame",
        ));
    }
    let mut projector = vec![task_components; names.len()];
    for &i in &held {
        if let Some(list) = &files[i].projector_components {
            projector[i] = b.components(
                Some(list),
                &format!("arms.{}.projector_components", names[i]),
            )?;
        }
    }
    // Planar arms: a row they can never move is no task (build/planar.rs).
    let planes: Vec<Option<Vector3<f64>>> = rig.arms().iter().map(planar::plane_normal).collect();
    let mut notes = Vec::new();
    let independent = matches!(file.controller.coordination, CoordinationName::Independent);
    if let Some(n) = &planes[master] {
        b.planar_rows(
            task_components,
            n,
            "task.components",
            "the master's task (level 2)",
            &format!("arm {master_name} moves only in a plane"),
            "the world",
        )?;
    }
    for &i in &held {
        let name = &names[i];
        let Some(n) = &planes[i] else { continue };
        if independent {
            b.planar_rows(
                task_components,
                n,
                "task.components",
                &format!("arm {name}'s own world task (coordination = \"independent\")"),
                &format!("arm {name} moves only in a plane"),
                "the world",
            )?;
        } else if let Some(m) = planes[master].filter(|m| planar::parallel(m, n)) {
            let master_arm = &rig.arms()[master];
            let mut data = KinematicsData::new(&master_arm.model);
            data.update(&master_arm.model, &vec![0.0; master_arm.model.dof()])
                .map_err(|e| b.invalid(format!("arms.{master_name}"), e.to_string()))?;
            // The normal in the master's tool frame is the same at every configuration.
            let tool = master_arm.world_from_base * data.base_from_tool();
            b.planar_rows(
                relative_components,
                &planar::in_frame(&m, tool.rotation.matrix()),
                "relative.components",
                &format!("arm {name}'s relative task (level 1)"),
                &format!("arms {master_name} and {name} move only in parallel planes"),
                &format!("{master_name}'s tool frame"),
            )?;
        }
        if files[i].projector_components.is_some() {
            notes.extend(b.planar_projector(
                projector[i],
                n,
                &format!("arms.{name}.projector_components"),
                name,
            ));
        }
    }
    let relative_gain = b.gain(file.relative.gain.as_ref(), "relative.gain")?;
    let task_gain = b.gain(file.task.gain.as_ref(), "task.gain")?;

    // Joint limits, stacked.
    let mut joint_limits: Vec<Option<JointLimit>> = Vec::with_capacity(rig.dof());
    for (i, arm) in files.iter().enumerate() {
        let n = rig.joints(i).len();
        joint_limits.extend(b.joint_limits(&arm.joint_limits, n, &format!("arms.{}", names[i]))?);
    }

    // Controller options.
    let c = &file.controller;
    let inverse = match c.inverse {
        None => InverseMethod::DAMPED,
        Some(InverseFile::Exact { relative_tolerance }) => InverseMethod::Exact {
            relative_tolerance: b.range(
                relative_tolerance.unwrap_or(1e-6),
                &ranges::RELATIVE_TOLERANCE,
                "controller.inverse.relative_tolerance",
            )?,
        },
        Some(InverseFile::Damped {
            threshold,
            max_damping,
        }) => InverseMethod::Damped {
            threshold: b.range(
                threshold.unwrap_or(0.04),
                &ranges::DAMPING_THRESHOLD,
                "controller.inverse.threshold",
            )?,
            max_damping: b.range(
                max_damping.unwrap_or(0.04),
                &ranges::MAX_DAMPING,
                "controller.inverse.max_damping",
            )?,
        },
    };
    let max_joint_speed = match c.max_joint_speed {
        Some(v) => b.range(v, &ranges::MAX_SPEED, "controller.max_joint_speed")?,
        None => DEFAULT_MAX_JOINT_SPEED,
    };
    let paper_priority = |promoted: &[usize]| {
        if held.len() == 1 {
            Ok(PriorityMode::Explicit(ArmSet::of(promoted)))
        } else {
            Err(b.invalid(
                "controller.priority",
                format!(
                    "P_AB, P_IB, P_IA and I name the paper's two arms; with {} arms use auto",
                    names.len()
                ),
            ))
        }
    };
    let priority = match c.priority {
        PriorityName::Auto => PriorityMode::Auto,
        PriorityName::PAb => paper_priority(&[])?,
        PriorityName::PIb => paper_priority(&[master])?,
        PriorityName::PIa => paper_priority(&held)?,
        PriorityName::Identity => paper_priority(&[master, held[0]])?,
    };
    let mut controller = CooperativeConfig::new(&rig, master);
    for &i in &held {
        controller.relative[i] = RelativeSpec {
            components: relative_components,
            gain: relative_gain,
            pose: None,
        };
    }
    controller.master_components = task_components;
    controller.master_gain = task_gain;
    controller.joint_limits = joint_limits;
    controller.projector_components = projector;
    controller.activation = match c.activation {
        ActivationName::Smooth => Activation::Smooth,
        ActivationName::Binary => Activation::Binary,
        ActivationName::Cubic => Activation::Cubic,
    };
    controller.repulsion_target = match c.repulsion_target {
        RepulsionTargetName::Threshold => RepulsionTarget::Threshold,
        RepulsionTargetName::Centre => RepulsionTarget::Centre,
    };
    controller.orientation_error = match c.orientation_error {
        OrientationErrorName::Log => OrientationError::Log,
        OrientationErrorName::Cross => OrientationError::Cross,
    };
    controller.priority = priority;
    controller.hierarchy = match c.hierarchy {
        HierarchyName::Paper => HierarchyForm::Paper,
        HierarchyName::Exact => HierarchyForm::Exact,
    };
    controller.inverse = inverse;
    controller.max_joint_speed = max_joint_speed;
    controller.bounds = b.hard_bounds(c.hard_bounds, &rig, &files, &names, max_joint_speed)?;
    if let Some(d) = c.latency_periods {
        let key = "controller.latency_periods";
        let d = b.whole(d, ranges::LATENCY_PERIODS, key)? as usize;
        match controller.bounds.as_mut() {
            Some(bounds) => bounds.latency_periods = d,
            None => return Err(b.invalid(key, ONLY_WITH_HARD_BOUNDS)),
        }
    }
    if let Some(r) = c.max_scale_rise_per_s {
        let key = "controller.max_scale_rise_per_s";
        let r = b.range(r, &ranges::SCALE_RISE_PER_S, key)?;
        match controller.bounds.as_mut() {
            Some(bounds) => bounds.max_scale_rise_per_s = r,
            None => return Err(b.invalid(key, ONLY_WITH_HARD_BOUNDS)),
        }
    }

    // Initial configuration: the given joints of every arm first, each checked against its ranges
    // before any inverse kinematics starts from it; then the master's solved from its initial
    // tool, then each held arm's (from its initial tool or its desired relative pose to the
    // master's tool), each solve kept inside the arm's ranges (the model's, narrowed by its joint
    // limits).
    let check_given = |i: usize, q: &[f64]| -> Result<()> {
        let name = &names[i];
        let upper = name.to_uppercase();
        let arm = &rig.arms()[i];
        for (j, (&qj, joint)) in q.iter().zip(arm.model.joints()).enumerate() {
            let range = &joint.range;
            let beyond = if !range.contains(qj) {
                format!(
                    "outside the model's range [{}, {}] of joint '{}'",
                    range.lower, range.upper, joint.name
                )
            } else {
                match &controller.joint_limits[rig.offset(i) + j] {
                    Some(limit) if qj < limit.lower || qj > limit.upper => format!(
                        "beyond its joint limit [{}, {}] (arms.{name}.joint_limits)",
                        limit.lower, limit.upper
                    ),
                    _ => continue,
                }
            };
            return Err(b.invalid(
                format!("arms.{name}.initial_joints[{j}]"),
                format!("initial q_{upper}{} = {qj} lies {beyond}", j + 1),
            ));
        }
        Ok(())
    };
    let limits_of = |i: usize| &controller.joint_limits[rig.offset(i)..][..rig.joints(i).len()];
    let mut initial: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (i, name) in names.iter().enumerate() {
        if files[i].initial_joints.is_some() {
            initial[i] = b.initial_joints(
                files[i],
                &rig.arms()[i],
                limits_of(i),
                &format!("arms.{name}"),
                Components::ALL,
            )?;
            check_given(i, &initial[i])?;
        }
    }
    let master_arm = &rig.arms()[master];
    if files[master].initial_joints.is_none() {
        initial[master] = b.initial_joints(
            files[master],
            master_arm,
            limits_of(master),
            &format!("arms.{master_name}"),
            Components::ALL,
        )?;
    }
    let world_from_master_tool = {
        let mut data = KinematicsData::new(&master_arm.model);
        data.update(&master_arm.model, &initial[master])
            .map_err(|e| b.invalid(format!("arms.{master_name}"), e.to_string()))?;
        master_arm.world_from_base * data.base_from_tool()
    };
    if file.relative.pose.is_some() && held.len() > 1 {
        return Err(b.invalid(
            "relative.pose",
            format!(
                "with {} held arms give each its own arms.NAME.relative_pose",
                held.len()
            ),
        ));
    }
    let mut desired_relative: Vec<Option<Pose>> = vec![None; names.len()];
    for &i in &held {
        let key = format!("arms.{}.relative_pose", names[i]);
        desired_relative[i] = match (&files[i].relative_pose, &file.relative.pose) {
            (Some(_), Some(_)) => {
                return Err(b.invalid(key, "give relative.pose or this, not both"));
            }
            (Some(p), None) => Some(b.pose(Some(p), &key)?),
            (None, Some(p)) => Some(b.pose(Some(p), "relative.pose")?),
            (None, None) => None,
        };
        if files[i].initial_joints.is_some() {
            continue;
        }
        let arm_key = format!("arms.{}", names[i]);
        let arm = &rig.arms()[i];
        initial[i] = if files[i].initial_tool.is_none() {
            let Some(relative) = desired_relative[i] else {
                return Err(b.invalid(
                    arm_key,
                    format!(
                        "give initial_joints or initial_tool for arm {}, or its relative pose \
                         (relative.pose or arms.{}.relative_pose: its start is then solved from \
                         the master's start and the desired relative pose)",
                        names[i], names[i]
                    ),
                ));
            };
            let target = world_from_master_tool * relative;
            let target_key = if files[i].relative_pose.is_some() {
                format!("arms.{}.relative_pose", names[i])
            } else {
                "relative.pose".to_string()
            };
            b.solve_ik(
                arm,
                &target,
                world_from_master_tool.rotation.matrix(),
                Components::ALL,
                files[i].ik_seed.as_deref(),
                limits_of(i),
                &arm_key,
                &target_key,
            )?
        } else {
            b.initial_joints(files[i], arm, limits_of(i), &arm_key, Components::ALL)?
        };
    }
    let initial_joints: Vec<f64> = initial.concat();
    let mut start = RigData::new(&rig);
    start
        .update(&rig, &initial_joints)
        .map_err(|e| b.invalid("arms", e.to_string()))?;

    // A desired relative pose that planar arms cannot reach from their start (a start given,
    // not solved from it).
    for &i in &held {
        let (Some(desired), Some(n), Some(m)) = (desired_relative[i], &planes[i], &planes[master])
        else {
            continue;
        };
        if independent || !planar::parallel(m, n) {
            continue;
        }
        let key = if files[i].relative_pose.is_some() {
            format!("arms.{}.relative_pose", names[i])
        } else {
            "relative.pose".to_string()
        };
        notes.extend(b.off_plane_pose(
            &desired,
            &start.relative_pose(master, i),
            &planar::in_frame(m, world_from_master_tool.rotation.matrix()),
            &key,
            &format!("arm {}'s relative task", names[i]),
        ));
    }

    // References.
    let trajectory = b.trajectory(&file.task.segments, &world_from_master_tool)?;
    notes.extend(b.segments_after_the_end(&trajectory, duration_s));
    if let Some(n) = &planes[master] {
        for (i, (written, segment)) in file
            .task
            .segments
            .iter()
            .zip(&trajectory.segments)
            .enumerate()
        {
            let key = |field: &str| format!("task.segments[{i}].{field}");
            notes.extend(match (written, &segment.path) {
                (SegmentFile::Line { velocity, .. }, SegmentPath::Line { displacement }) => {
                    let field = if velocity.is_some() { "velocity" } else { "to" };
                    b.off_plane_segment(displacement, n, &key(field), &master_name)
                }
                (SegmentFile::Circle { .. }, SegmentPath::Circle { u, v, .. }) => {
                    b.off_plane_circle(&u.cross(v), n, &key("normal"), &master_name)
                }
                _ => None,
            });
        }
    }
    let references = References {
        relative: (0..names.len())
            .map(|i| {
                (i != master)
                    .then(|| desired_relative[i].unwrap_or_else(|| start.relative_pose(master, i)))
            })
            .collect(),
        master: trajectory,
    };

    // Tasks below level 2, with their targets (default: the initial pose or joints, held).
    let (lower_levels, tasks) = b.extra_tasks(
        &file.tasks,
        &rig,
        &start,
        &initial_joints,
        &planes,
        &mut notes,
    )?;
    controller.lower_levels = lower_levels;
    controller
        .stack(&rig)
        .and_then(|stack| Controller::new(&rig, stack))
        .map_err(|e| b.invalid(stack_key(&e, &rig, &tasks), e.to_string()))?;

    let response = b.response(&file.robot, &rig, &dir, period_s)?;
    let log_every_steps = match file.log.every_steps {
        None => 1,
        Some(v) => b.whole(v, ranges::EVERY_STEPS, "log.every_steps")? as usize,
    };
    let coordination = match c.coordination {
        CoordinationName::Relative => crate::scenario::Coordination::Relative,
        CoordinationName::Independent => crate::scenario::Coordination::Independent,
    };
    let context = Names {
        rig: &rig,
        limits: &controller.joint_limits,
        master,
        tasks: &tasks,
        levels: super::run_levels(&controller, coordination),
    };
    let expectations = b.expectations(&file.expect, &context, &dir)?;

    Ok(Scenario {
        name: file.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        }),
        description: file.description.unwrap_or_default(),
        path: path.to_path_buf(),
        rig,
        master,
        controller,
        initial_joints,
        references,
        tasks,
        response,
        duration_s,
        period_s,
        steps,
        log_every_steps,
        expectations,
        coordination,
        notes,
    })
}

/// What the claims may name: arms, their limited joints, the master, the tasks below level 2.
struct Names<'a> {
    rig: &'a Rig,
    limits: &'a [Option<JointLimit>],
    master: usize,
    tasks: &'a [ExtraTask],
    /// The priority levels the run's stack has, as the file numbers them.
    levels: std::ops::RangeInclusive<usize>,
}

struct Builder<'p> {
    path: &'p Path,
    /// The control period once validated (NaN before): the ranges of gains and segment durations
    /// depend on it.
    period_s: f64,
}

impl Builder<'_> {
    fn invalid(&self, key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
        ScenarioError::invalid(self.path, key, message)
    }

    /// `v` if it lies in `range`; the error names `key` and the range.
    fn range(&self, v: f64, range: &ValueRange, key: &str) -> Result<f64> {
        range.check(v).map_err(|m| self.invalid(key, m))
    }

    /// A whole number in `min..=max`.
    fn whole(&self, v: i64, (min, max): (i64, i64), key: &str) -> Result<i64> {
        if (min..=max).contains(&v) {
            Ok(v)
        } else {
            Err(self.invalid(
                key,
                format!("must be a whole number in {min}..={max}, got {v}"),
            ))
        }
    }

    /// Per-joint speed bounds (rad/s or m/s) from one number or one per joint, each in
    /// [`ranges::MAX_SPEED`]; none given means unbounded (`+inf`).
    fn joint_speeds(&self, file: Option<&Gain>, n: usize, key: &str) -> Result<Vec<f64>> {
        match file {
            None => Ok(vec![f64::INFINITY; n]),
            Some(Gain::Scalar(v)) => Ok(vec![self.range(*v, &ranges::MAX_SPEED, key)?; n]),
            Some(Gain::PerComponent(list)) => {
                if list.len() != n {
                    return Err(self.invalid(
                        key,
                        format!(
                            "expected one number or {n} (one per joint), got {}",
                            list.len()
                        ),
                    ));
                }
                list.iter()
                    .enumerate()
                    .map(|(i, v)| self.range(*v, &ranges::MAX_SPEED, &format!("{key}[{i}]")))
                    .collect()
            }
        }
    }

    /// The number of control periods in `duration_s`: a whole number, at least 1, at most
    /// `max_steps`.
    fn steps(&self, duration_s: f64, period_s: f64, max_steps: usize) -> Result<usize> {
        // Both are in range, so the quotient is finite (≤ 1e12); its rounding error is a few
        // ulps (below 1e-15 relative), far inside the tolerance, which in turn is far below
        // half a step.
        let steps_f = duration_s / period_s;
        let steps = steps_f.round();
        if (steps - steps_f).abs() > 1e-14 * steps.max(1.0) || steps < 1.0 {
            return Err(self.invalid(
                "duration_s",
                format!(
                    "must be a whole number (≥ 1) of control periods period_s = {period_s}: \
                     {duration_s} / {period_s} = {steps_f}"
                ),
            ));
        }
        if steps > max_steps as f64 {
            return Err(self.invalid(
                "duration_s",
                format!(
                    "{duration_s} s at period_s = {period_s} s is {steps} steps, above the limit \
                     of {max_steps} steps; allow more with --max-steps {steps} (or \
                     LoadOptions::max_steps), or shorten the run"
                ),
            ));
        }
        Ok(steps as usize)
    }

    /// `[x, y, z]`, or a planar `[x, y]` with z = 0.
    fn components3(&self, v: &[f64], key: &str) -> Result<Vector3<f64>> {
        match v.len() {
            2 => Ok(Vector3::new(v[0], v[1], 0.0)),
            3 => Ok(Vector3::new(v[0], v[1], v[2])),
            n => Err(self.invalid(
                key,
                format!("expected 3 values [x, y, z] (or 2 for a planar [x, y]), got {n}"),
            )),
        }
    }

    /// A point or velocity `[x, y, z]` (or planar `[x, y]`), each component in `range`.
    fn vector3(&self, v: &[f64], key: &str, range: &ValueRange) -> Result<Vector3<f64>> {
        let out = self.components3(v, key)?;
        for (i, x) in v.iter().enumerate() {
            self.range(*x, range, &format!("{key}[{i}]"))?;
        }
        Ok(out)
    }

    /// A direction: any non-zero finite vector, as its unit vector (normalised with scaling, so
    /// that neither huge nor tiny components overflow).
    fn direction(&self, v: &[f64], key: &str) -> Result<Vector3<f64>> {
        let raw = self.components3(v, key)?;
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.invalid(
                format!("{key}[{i}]"),
                format!("must be finite, got {}", v[i]),
            ));
        }
        unit_vector(&raw).ok_or_else(|| self.invalid(key, "must not be zero"))
    }

    fn pose(&self, p: Option<&XyzRpy>, key: &str) -> Result<Pose> {
        match p {
            None => Ok(Pose::identity()),
            Some(p) => {
                for (name, values, range) in [
                    ("xyz", p.xyz, &ranges::LENGTH_M),
                    ("rpy", p.rpy, &ranges::ANGLE_RAD),
                ] {
                    for (i, v) in values.iter().enumerate() {
                        self.range(*v, range, &format!("{key}.{name}[{i}]"))?;
                    }
                }
                Ok(p.pose())
            }
        }
    }

    fn model(&self, arm: &ArmFile, dir: &Path, key: &str) -> Result<SerialChain> {
        let file = dir.join(&arm.model);
        let selection = ChainSelection {
            base_link: arm.base_link.clone(),
            tip_link: arm.tip_link.clone(),
        };
        load_model(&file, &selection).map_err(|source| {
            // An error of the chain's selection is the selecting key's: a link the URDF does not
            // have, a link given for a DH table (which is one chain), a tree of several leaves
            // and no tip link chosen (the missing `tip_link`); the rest the model's.
            let link_key = match &source {
                ModelError::UnknownLink { link, .. } => {
                    if arm.base_link.as_ref() == Some(link) {
                        Some("base_link")
                    } else if arm.tip_link.as_ref() == Some(link) {
                        Some("tip_link")
                    } else {
                        None
                    }
                }
                ModelError::Selection { .. } if file.extension().is_some_and(|e| e == "toml") => {
                    if arm.base_link.is_some() {
                        Some("base_link")
                    } else {
                        Some("tip_link")
                    }
                }
                ModelError::SeveralLeaves { .. } => Some("tip_link"),
                _ => None,
            };
            ScenarioError::Model {
                path: self.path.to_path_buf(),
                key: format!("{key}.{}", link_key.unwrap_or("model")),
                line: None,
                source: Box::new(source),
            }
        })
    }

    fn components(&self, list: Option<&[String]>, key: &str) -> Result<Components> {
        let Some(list) = list else {
            return Ok(Components::ALL);
        };
        let mut parsed = Vec::with_capacity(list.len());
        for (i, name) in list.iter().enumerate() {
            let Some(c) = Component::parse(name) else {
                return Err(self.invalid(
                    format!("{key}[{i}]"),
                    format!("unknown component '{name}', expected one of x, y, z, rx, ry, rz (or yaw for rz)"),
                ));
            };
            if parsed.contains(&c) {
                return Err(self.invalid(
                    format!("{key}[{i}]"),
                    format!("component '{name}' is listed twice"),
                ));
            }
            parsed.push(c);
        }
        Ok(Components::from_list(&parsed))
    }

    fn gain(&self, gain: Option<&Gain>, key: &str) -> Result<[f64; 6]> {
        let values = match gain {
            None => [10.0; 6],
            Some(Gain::Scalar(g)) => [*g; 6],
            Some(Gain::PerComponent(v)) => {
                if v.len() != 6 {
                    return Err(self.invalid(
                        key,
                        format!(
                            "expected one number or six [x, y, z, rx, ry, rz], got {} values",
                            v.len()
                        ),
                    ));
                }
                [v[0], v[1], v[2], v[3], v[4], v[5]]
            }
        };
        let range = ranges::gain(self.period_s);
        for (i, g) in values.iter().enumerate() {
            let key = match gain {
                Some(Gain::PerComponent(_)) => format!("{key}[{i}]"),
                _ => key.to_string(),
            };
            if gain.is_none() && !range.contains(*g) {
                return Err(self.invalid(
                    key,
                    format!(
                        "the default gain {g} 1/s is above 1/period_s = {} 1/s; give a gain in {range}",
                        1.0 / self.period_s
                    ),
                ));
            }
            self.range(*g, &range, &key)?;
        }
        Ok(values)
    }

    /// With `hard_bounds` (by default where a model or an entry gives a position bound): every
    /// joint's model range narrowed by its `joint_limits` entry, its speed bound (the smallest of
    /// the model's speed limit, `max_joint_speed` and the entry's `max_velocity`) and acceleration
    /// bound; with `hard_bounds = false`, an entry's `max_velocity` or `max_acceleration` is
    /// refused (it would have no effect).
    fn hard_bounds(
        &self,
        hard: Option<bool>,
        rig: &Rig,
        files: &[&ArmFile],
        names: &[String],
        max_joint_speed: f64,
    ) -> Result<Option<JointBounds>> {
        let mut bounds = JointBounds::from_rig(rig, self.period_s, max_joint_speed);
        for (a, file) in files.iter().enumerate() {
            for (i, l) in file.joint_limits.iter().enumerate() {
                let key = |field: &str| format!("arms.{}.joint_limits[{i}].{field}", names[a]);
                let index = rig.offset(a) + (l.joint as usize - 1);
                let joint = &mut bounds.joints[index];
                for (field, value) in [
                    ("max_velocity", l.max_velocity),
                    ("max_acceleration", l.max_acceleration),
                ] {
                    if value.is_some() && hard == Some(false) {
                        return Err(self.invalid(
                            key(field),
                            "has an effect only with controller.hard_bounds = true",
                        ));
                    }
                }
                joint.lower = joint.lower.max(l.lower);
                joint.upper = joint.upper.min(l.upper);
                if joint.lower >= joint.upper {
                    return Err(self.invalid(
                        key("lower"),
                        format!(
                            "[{}, {}] does not meet the model's range of this joint",
                            l.lower, l.upper
                        ),
                    ));
                }
                if let Some(v) = l.max_velocity {
                    // Narrows only: min(model limit, max_joint_speed, the entry's).
                    joint.max_velocity = joint.max_velocity.min(self.range(
                        v,
                        &ranges::MAX_SPEED,
                        &key("max_velocity"),
                    )?);
                }
                if let Some(v) = l.max_acceleration {
                    joint.max_acceleration =
                        self.range(v, &ranges::MAX_ACCELERATION, &key("max_acceleration"))?;
                }
            }
            // The arm's acceleration bound, for its joints whose entry gives none.
            if let Some(v) = file.max_joint_acceleration {
                let key = format!("arms.{}.max_joint_acceleration", names[a]);
                let v = self.range(v, &ranges::MAX_ACCELERATION, &key)?;
                let given = |j: usize| {
                    file.joint_limits
                        .iter()
                        .any(|l| l.joint as usize == j + 1 && l.max_acceleration.is_some())
                };
                let first = rig.offset(a);
                for j in 0..rig.arms()[a].model.dof() {
                    if !given(j) {
                        bounds.joints[first + j].max_acceleration = v;
                    }
                }
            }
        }
        // Without the key: on where the models or the entries give a position bound.
        let hard = hard.unwrap_or_else(|| {
            bounds
                .joints
                .iter()
                .any(|j| j.lower.is_finite() || j.upper.is_finite())
        });
        // An arm's acceleration bound without hard bounds (said off, or off for want of a
        // position bound) would be ignored: refused.
        if !hard {
            if let Some(a) = files
                .iter()
                .position(|f| f.max_joint_acceleration.is_some())
            {
                let key = format!("arms.{}.max_joint_acceleration", names[a]);
                return Err(self.invalid(key, ONLY_WITH_HARD_BOUNDS));
            }
        }
        Ok(hard.then_some(bounds))
    }

    fn joint_limits(
        &self,
        list: &[JointLimitFile],
        n: usize,
        arm_key: &str,
    ) -> Result<Vec<Option<JointLimit>>> {
        let mut out = vec![None; n];
        for (i, l) in list.iter().enumerate() {
            let key = |field: &str| format!("{arm_key}.joint_limits[{i}].{field}");
            if l.joint < 1 || l.joint as usize > n {
                return Err(self.invalid(
                    key("joint"),
                    format!(
                        "joint numbers run from 1 to {n} (the model's joints), got {}",
                        l.joint
                    ),
                ));
            }
            let j = l.joint as usize - 1;
            if out[j].is_some() {
                return Err(self.invalid(
                    key("joint"),
                    format!("joint {} has a limit already", l.joint),
                ));
            }
            let lower = self.range(l.lower, &ranges::JOINT_POSITION, &key("lower"))?;
            let upper = self.range(l.upper, &ranges::JOINT_POSITION, &key("upper"))?;
            let (lower_threshold, upper_threshold) =
                match (l.band, l.lower_threshold, l.upper_threshold) {
                    (Some(band), None, None) => {
                        // (An empty range is the library's to report: `validate` below.)
                        if upper > lower && !(band > 0.0 && 2.0 * band < upper - lower) {
                            return Err(self.invalid(
                                key("band"),
                                format!(
                                "must be in (0, (upper − lower)/2) = (0, {}): the bands of both \
                                 sides must fit in the range, got {band}",
                                0.5 * (upper - lower)
                            ),
                            ));
                        }
                        (lower + band, upper - band)
                    }
                    // Their order (and the range's) is the library's to check: `validate` below.
                    (None, Some(lt), Some(ut)) => (lt, ut),
                    _ => {
                        return Err(self.invalid(
                            format!("{arm_key}.joint_limits[{i}]"),
                            "give either band (β, the same on both sides) or both \
                             lower_threshold and upper_threshold",
                        ))
                    }
                };
            let gain = self.range(l.gain, &ranges::gain(self.period_s), &key("gain"))?;
            let limit = JointLimit {
                lower,
                upper,
                lower_threshold,
                upper_threshold,
                gain,
            };
            limit.validate().map_err(|e| {
                self.invalid(
                    format!("{arm_key}.joint_limits[{i}].{}", e.field().name()),
                    e.to_string(),
                )
            })?;
            out[j] = Some(limit);
        }
        Ok(out)
    }

    fn default_seed(model: &SerialChain) -> Vec<f64> {
        model
            .ranges()
            .map(|r| {
                if r.lower.is_finite() && r.upper.is_finite() {
                    0.5 * (r.lower + r.upper)
                } else if r.lower.is_finite() {
                    r.lower.max(0.0)
                } else if r.upper.is_finite() {
                    r.upper.min(0.0)
                } else {
                    0.0
                }
            })
            .collect()
    }

    fn joint_vector(
        &self,
        q: &[f64],
        n: usize,
        key: &str,
        model: &SerialChain,
    ) -> Result<Vec<f64>> {
        if q.len() != n {
            return Err(self.invalid(
                key,
                format!(
                    "the model '{}' has {n} joints, got {} values",
                    model.name(),
                    q.len()
                ),
            ));
        }
        for (i, v) in q.iter().enumerate() {
            self.range(*v, &ranges::JOINT_POSITION, &format!("{key}[{i}]"))?;
        }
        Ok(q.to_vec())
    }

    fn initial_joints(
        &self,
        file: &ArmFile,
        arm: &Arm,
        limits: &[Option<JointLimit>],
        key: &str,
        rows: Components,
    ) -> Result<Vec<f64>> {
        let n = arm.model.dof();
        match (&file.initial_joints, &file.initial_tool) {
            (Some(q), None) => {
                if file.ik_seed.is_some() {
                    return Err(self.invalid(
                        format!("{key}.ik_seed"),
                        "ik_seed is for initial_tool (inverse kinematics); initial_joints are given",
                    ));
                }
                self.joint_vector(q, n, &format!("{key}.initial_joints"), &arm.model)
            }
            (None, Some(tool)) => {
                let target = self.pose(Some(tool), &format!("{key}.initial_tool"))?;
                self.solve_ik(
                    arm,
                    &target,
                    &Matrix3::identity(),
                    rows,
                    file.ik_seed.as_deref(),
                    limits,
                    key,
                    &format!("{key}.initial_tool"),
                )
            }
            (Some(_), Some(_)) => Err(self.invalid(
                key,
                "give either initial_joints or initial_tool, not both",
            )),
            (None, None) => Err(self.invalid(
                key,
                "give initial_joints (one per joint) or initial_tool (solved by inverse kinematics)",
            )),
        }
    }

    /// The inverse kinematics of `target` for `arm` (the error at `target_key`), kept inside the
    /// model's ranges narrowed by `limits` (the arm's joint limits, one per joint).
    #[allow(clippy::too_many_arguments)]
    fn solve_ik(
        &self,
        arm: &Arm,
        target: &Pose,
        frame: &Matrix3<f64>,
        rows: Components,
        seed: Option<&[f64]>,
        limits: &[Option<JointLimit>],
        arm_key: &str,
        target_key: &str,
    ) -> Result<Vec<f64>> {
        let n = arm.model.dof();
        let given_seed = seed.is_some();
        let seed = match seed {
            Some(s) => {
                let key = format!("{arm_key}.ik_seed");
                let seed = self.joint_vector(s, n, &key, &arm.model)?;
                // A seed picks the solution near it; one outside a joint's range is no start of a
                // solve that keeps to the ranges.
                for (j, (&v, joint)) in seed.iter().zip(arm.model.joints()).enumerate() {
                    if !joint.range.contains(v) {
                        return Err(self.invalid(
                            format!("{key}[{j}]"),
                            format!(
                                "the seed {v} lies outside the model's range [{}, {}] of joint \
                                 '{}': a seed is a start of the inverse kinematics inside the \
                                 ranges, near the solution wanted",
                                joint.range.lower, joint.range.upper, joint.name
                            ),
                        ));
                    }
                }
                seed
            }
            None => Self::default_seed(&arm.model),
        };
        // The model's ranges narrowed by the joint limits (a limit lies inside ±1000, a model's
        // range may be infinite).
        let ranges: Vec<JointRange> = arm
            .model
            .ranges()
            .zip(limits)
            .map(|(r, l)| match l {
                Some(l) => JointRange {
                    lower: r.lower.max(l.lower),
                    upper: r.upper.min(l.upper),
                },
                None => r,
            })
            .collect();
        let name = arm_key.strip_prefix("arms.").unwrap_or(arm_key);
        let upper_name = name.to_uppercase();
        // (Not empty: `hard_bounds`, which runs before any IK, refuses a limit that does not
        // meet its model's range.)
        let solve_within = |ranges: &[JointRange]| {
            ik::solve(
                &arm.model,
                &arm.world_from_base,
                target,
                frame,
                rows,
                &seed,
                ranges,
            )
        };
        let solved = solve_within(&ranges);
        let failure = match solved {
            Ok(q) => {
                debug_assert!(
                    q.iter().zip(&ranges).all(|(v, r)| r.contains(*v)),
                    "the solve keeps every iterate inside the ranges"
                );
                return Ok(q);
            }
            Err(f) => f,
        };
        // A planar arm never leaves its plane: a pose off it is named as such, whatever the
        // solve ended on.
        if let Some(off) = self.off_plane_target(arm, name, target, &seed, target_key) {
            return Err(off);
        }
        if failure.at_edges.is_empty() {
            return Err(ScenarioError::InverseKinematics {
                path: self.path.to_path_buf(),
                key: target_key.to_string(),
                line: None,
                iterations: failure.iterations,
                position_error_m: failure.position_error,
                orientation_error_rad: failure.orientation_error,
            });
        }
        // Each joint on an edge, with the range that edge belongs to.
        let edges: Vec<String> = failure
            .at_edges
            .iter()
            .map(|&(j, v)| {
                let joint = &arm.model.joints()[j];
                let model = joint.range;
                let side = if v <= ranges[j].lower {
                    "lower"
                } else {
                    "upper"
                };
                let from_limit = limits[j].filter(|l| {
                    if side == "lower" {
                        l.lower > model.lower
                    } else {
                        l.upper < model.upper
                    }
                });
                let range = match from_limit {
                    Some(l) => format!(
                        "its joint limit [{}, {}] (arms.{name}.joint_limits)",
                        l.lower, l.upper
                    ),
                    None => format!(
                        "the model's range [{}, {}] of joint '{}'",
                        model.lower, model.upper, joint.name
                    ),
                };
                format!("q_{upper_name}{} = {v} at the {side} end of {range}", j + 1)
            })
            .collect();
        let from = if given_seed {
            format!("{arm_key}.ik_seed")
        } else {
            "the default ik_seed (the middle of each finite range)".to_string()
        };
        // Where the pose is reached outside the ranges: the solve without them, from the same
        // seed, says which joints leave them and by how much (only on this failing path).
        let outside = solve_within(&vec![JointRange::UNBOUNDED; n])
            .map(|q| {
                let beyond: Vec<String> = q
                    .iter()
                    .zip(&ranges)
                    .enumerate()
                    .filter(|(_, (v, r))| !r.contains(**v))
                    .map(|(j, (v, r))| {
                        format!(
                            "q_{upper_name}{} = {v} beyond [{}, {}]",
                            j + 1,
                            r.lower,
                            r.upper
                        )
                    })
                    .collect();
                format!(
                    " (without the ranges the solve from {from} reaches the pose with {})",
                    beyond.join(" and ")
                )
            })
            .unwrap_or_default();
        Err(self.invalid(
            target_key,
            format!(
                "the inverse kinematics of this pose finds no solution inside the joint ranges: \
                 from {from} it ends with {}, {:.3e} m and {:.3e} rad from the pose, and none of \
                 {} other starts inside the ranges reaches it{outside}; move the pose, or give \
                 arms.{name}.initial_joints inside the ranges",
                edges.join(" and "),
                failure.position_error,
                failure.orientation_error,
                failure.starts - 1
            ),
        ))
    }

    /// A note for each segment that ends after the run (the docs leave it open: the run simply
    /// stops inside it, or before it starts). The sum of the durations is rounded, so a segment
    /// ends after the run only beyond a millionth of a period.
    fn segments_after_the_end(&self, trajectory: &Trajectory, duration_s: f64) -> Vec<Note> {
        let tolerance = 1e-6 * self.period_s;
        // Times as written, without the rounding of their sum (to the nanosecond).
        let time = |t: f64| (t * 1e9).round() / 1e9;
        let kind = |s: &Segment| match s.path {
            SegmentPath::Line { .. } => "line",
            SegmentPath::Circle { .. } => "circle",
            SegmentPath::Hold => "hold",
        };
        trajectory
            .segments
            .iter()
            .enumerate()
            .filter(|(_, s)| s.start_time + s.duration > duration_s + tolerance)
            .map(|(i, s)| {
                let (start, end) = (time(s.start_time), time(s.start_time + s.duration));
                let what = if s.start_time >= duration_s - tolerance {
                    format!(
                        "this {} starts at t = {start} s, at or after the end of the run \
                         (duration_s = {duration_s} s): none of it is run",
                        kind(s),
                    )
                } else {
                    format!(
                        "this {} runs from t = {start} s to {end} s, after the end of the run \
                         (duration_s = {duration_s} s): the run stops {} s before its end",
                        kind(s),
                        time(end - duration_s)
                    )
                };
                Note::new(self.path, format!("task.segments[{i}]"), what)
            })
            .collect()
    }

    fn trajectory(&self, segments: &[SegmentFile], world_from_a_tool: &Pose) -> Result<Trajectory> {
        let start = world_from_a_tool.translation.vector;
        let mut out = Vec::with_capacity(segments.len());
        let mut t = 0.0;
        let mut position = start;
        let durations = ranges::segment_duration(self.period_s);
        for (i, s) in segments.iter().enumerate() {
            let key = |field: &str| format!("task.segments[{i}].{field}");
            let profile = |p: ProfileName| match p {
                ProfileName::Constant => Profile::Constant,
                ProfileName::Smooth => Profile::Smooth,
            };
            let segment = match s {
                SegmentFile::Line {
                    velocity,
                    to,
                    duration_s,
                    profile: p,
                } => {
                    let duration = self.range(*duration_s, &durations, &key("duration_s"))?;
                    let displacement = match (velocity, to) {
                        (Some(v), None) => {
                            self.vector3(v, &key("velocity"), &ranges::SPEED_M_S)? * duration
                        }
                        (None, Some(to)) => {
                            self.vector3(to, &key("to"), &ranges::LENGTH_M)? - position
                        }
                        _ => return Err(self.invalid(
                            format!("task.segments[{i}]"),
                            "a line needs either velocity (m/s) or to (an end point, m), not both",
                        )),
                    };
                    Segment {
                        start_time: t,
                        duration,
                        start: position,
                        path: SegmentPath::Line { displacement },
                        profile: profile(*p),
                    }
                }
                SegmentFile::Circle {
                    radius_m,
                    normal,
                    centre,
                    centre_direction,
                    period_s,
                    turns,
                    profile: p,
                } => {
                    let radius = self.range(*radius_m, &ranges::RADIUS_M, &key("radius_m"))?;
                    let normal = self.direction(normal, &key("normal"))?;
                    let period = self.range(*period_s, &durations, &key("period_s"))?;
                    let turns = self.range(turns.unwrap_or(1.0), &ranges::TURNS, &key("turns"))?;
                    let centre = match (centre, centre_direction) {
                        (Some(c), None) => {
                            let c = self.vector3(c, &key("centre"), &ranges::LENGTH_M)?;
                            let offset = position - c;
                            let off_plane = offset.dot(&normal);
                            let in_plane = (offset - normal * off_plane).norm();
                            if off_plane.abs() > 1e-6 || (in_plane - radius).abs() > 1e-6 {
                                return Err(self.invalid(
                                    key("centre"),
                                    format!(
                                        "the segment starts at {:?}, which is not on the circle: \
                                         {in_plane:.6} m from the centre in the plane (radius {radius}) \
                                         and {off_plane:.6} m off the plane; move the centre or use \
                                         centre_direction",
                                        [position.x, position.y, position.z]
                                    ),
                                ));
                            }
                            c
                        }
                        (None, Some(d)) => {
                            let d = self.direction(d, &key("centre_direction"))?;
                            // Both are unit vectors: the part in the plane is well scaled.
                            let in_plane = d - normal * d.dot(&normal);
                            if in_plane.norm() < 1e-12 {
                                return Err(self.invalid(
                                    key("centre_direction"),
                                    "must not be parallel to the normal",
                                ));
                            }
                            position + in_plane.normalize() * radius
                        }
                        _ => {
                            return Err(self.invalid(
                                format!("task.segments[{i}]"),
                                "a circle needs either centre or centre_direction, not both",
                            ))
                        }
                    };
                    let u = (position - centre).normalize();
                    Segment {
                        start_time: t,
                        duration: period * turns,
                        start: position,
                        path: SegmentPath::Circle {
                            centre,
                            u,
                            v: normal.cross(&u),
                            radius,
                            angle: 2.0 * std::f64::consts::PI * turns,
                        },
                        profile: profile(*p),
                    }
                }
                SegmentFile::Hold { duration_s } => Segment {
                    start_time: t,
                    duration: self.range(*duration_s, &durations, &key("duration_s"))?,
                    start: position,
                    path: SegmentPath::Hold,
                    profile: Profile::Constant,
                },
            };
            t += segment.duration;
            position = segment.end();
            if let Some(c) = position.iter().position(|x| !ranges::LENGTH_M.contains(*x)) {
                return Err(self.invalid(
                    format!("task.segments[{i}]"),
                    format!(
                        "the segment ends at [{}, {}, {}] m: its {} coordinate {}",
                        position.x,
                        position.y,
                        position.z,
                        ["x", "y", "z"][c],
                        ranges::LENGTH_M.check(position[c]).unwrap_err()
                    ),
                ));
            }
            out.push(segment);
        }
        Ok(Trajectory::new(world_from_a_tool.rotation, start, out))
    }

    fn response(
        &self,
        robot: &RobotFile,
        rig: &Rig,
        dir: &Path,
        period_s: f64,
    ) -> Result<RobotResponse> {
        match robot {
            RobotFile::Ideal {} => Ok(RobotResponse::Ideal),
            RobotFile::Mujoco(file) => {
                if cfg!(feature = "mujoco") {
                    Ok(RobotResponse::Mujoco(Box::new(
                        self.physics(file, rig, dir, period_s)?,
                    )))
                } else {
                    Err(self.invalid(
                        "robot.model",
                        "\"mujoco\" needs the physics engine, which this build leaves out: build \
                         with the cargo feature `mujoco` (MuJoCo 3.17 from the pinned PyPI wheel), \
                         e.g. `scripts/mujoco.sh cargo run --release --features mujoco -- run FILE`; \
                         see docs/physics.md",
                    ))
                }
            }
            RobotFile::Hardware(file) => {
                if let Some(name) = file.arms.keys().find(|n| rig.index_of(n).is_none()) {
                    return Err(self.invalid(
                        format!("robot.{name}"),
                        format!(
                            "no arm '{name}': the hardware model takes one table per arm, [robot.{}]",
                            rig.names().join("], [robot.")
                        ),
                    ));
                }
                let seed = &file.own.seed;
                let mut arms = Vec::with_capacity(rig.arm_count());
                for (i, name) in rig.names().iter().enumerate() {
                    arms.push(self.arm_hardware(
                        file.arms.get(name),
                        rig.joints(i).len(),
                        &format!("robot.{name}"),
                    )?);
                }
                Ok(RobotResponse::Hardware(HardwareResponse {
                    seed: seed.unwrap_or(0),
                    arms,
                }))
            }
        }
    }

    /// The tasks below level 2 (`[[tasks]]`): their levels (from level 3, index 2 on, with no
    /// level skipped; the tasks may be listed in any order, those of one level keep the order in
    /// which they are listed), and what the summaries and logs need to know of them. Targets default to
    /// the initial pose or joints.
    fn extra_tasks(
        &self,
        list: &[ExtraTaskFile],
        rig: &Rig,
        start: &RigData,
        q0: &[f64],
        planes: &[Option<Vector3<f64>>],
        notes: &mut Vec<Note>,
    ) -> Result<(Vec<Vec<Task>>, Vec<ExtraTask>)> {
        // Each task with its level as written, in the order listed.
        let mut tasks: Vec<(i64, Task)> = Vec::with_capacity(list.len());
        let mut out: Vec<ExtraTask> = Vec::with_capacity(list.len());
        for (i, entry) in list.iter().enumerate() {
            let key = |field: &str| format!("tasks[{i}].{field}");
            let (name, level, arm_name) = match entry {
                ExtraTaskFile::ToolPose {
                    name, level, arm, ..
                }
                | ExtraTaskFile::Posture {
                    name, level, arm, ..
                } => (name, *level, arm),
            };
            if !is_task_name(name) {
                return Err(self.invalid(
                    key("name"),
                    "a task's name is a lower-case letter, then lower-case letters, digits and _",
                ));
            }
            if out.iter().any(|t| &t.name == name) {
                return Err(self.invalid(key("name"), format!("'{name}' is used twice")));
            }
            let arm = rig.index_of(arm_name).ok_or_else(|| {
                self.invalid(
                    key("arm"),
                    format!(
                        "no arm '{arm_name}'; the arms are {}",
                        rig.names().join(", ")
                    ),
                )
            })?;
            if level < 3 {
                return Err(self.invalid(
                    key("level"),
                    format!(
                        "levels 1 and 2 are the relative and the master's tasks; a task here \
                         sits at level 3 or below, got {level}"
                    ),
                ));
            }
            let (task, kind) = match entry {
                ExtraTaskFile::ToolPose {
                    components,
                    gain,
                    pose,
                    ..
                } => {
                    let components = self.components(components.as_deref(), &key("components"))?;
                    if let Some(n) = &planes[arm] {
                        self.planar_rows(
                            components,
                            n,
                            &key("components"),
                            &format!("task '{name}'"),
                            &format!("arm {arm_name} moves only in a plane"),
                            "the world",
                        )?;
                    }
                    let gain = self.gain(gain.as_ref(), &key("gain"))?;
                    let target = match pose {
                        Some(p) => self.pose(Some(p), &key("pose"))?,
                        None => *start.world_from_tool(arm),
                    };
                    if let (Some(n), Some(_)) = (&planes[arm], pose) {
                        notes.extend(self.off_plane_pose(
                            &target,
                            start.world_from_tool(arm),
                            n,
                            &key("pose"),
                            &format!("task '{name}'"),
                        ));
                    }
                    (
                        Task::tool_pose(name.clone(), arm)
                            .with_components(components)
                            .with_gains(&gain)
                            .with_target(Target::hold(target)),
                        ExtraTaskKind::ToolPose { components, target },
                    )
                }
                ExtraTaskFile::Posture {
                    joints,
                    positions,
                    gain,
                    ..
                } => {
                    let n = rig.joints(arm).len();
                    let mut stacked = Vec::with_capacity(joints.len());
                    for (k, &j) in joints.iter().enumerate() {
                        if j < 1 || j as usize > n {
                            return Err(self.invalid(
                                format!("tasks[{i}].joints[{k}]"),
                                format!("joint numbers run from 1 to {n}, got {j}"),
                            ));
                        }
                        let index = rig.offset(arm) + j as usize - 1;
                        if stacked.contains(&index) {
                            return Err(self.invalid(
                                format!("tasks[{i}].joints[{k}]"),
                                format!("joint {j} is listed twice"),
                            ));
                        }
                        stacked.push(index);
                    }
                    let targets = match positions {
                        Some(p) => {
                            if p.len() != joints.len() {
                                return Err(self.invalid(
                                    key("positions"),
                                    format!("expected {} values, got {}", joints.len(), p.len()),
                                ));
                            }
                            for (k, v) in p.iter().enumerate() {
                                self.range(
                                    *v,
                                    &ranges::JOINT_POSITION,
                                    &format!("tasks[{i}].positions[{k}]"),
                                )?;
                            }
                            p.clone()
                        }
                        None => stacked.iter().map(|&j| q0[j]).collect(),
                    };
                    let gain = self.range(
                        gain.unwrap_or(1.0),
                        &ranges::gain(self.period_s),
                        &key("gain"),
                    )?;
                    (
                        Task::posture(name.clone(), stacked.clone())
                            .with_gain(gain)
                            .with_target(Target::hold_joints(&targets)),
                        ExtraTaskKind::Posture {
                            joints: stacked,
                            targets,
                        },
                    )
                }
            };
            tasks.push((level, task));
            out.push(ExtraTask {
                name: name.clone(),
                // Set below, once every level is known to be one of 3..=the deepest.
                level: 0,
                arm,
                kind,
            });
        }
        // The levels of all the tasks, in any order, must fill 3..=the deepest: a skipped level is
        // blamed on the first task listed at the next level used below it.
        let used: std::collections::BTreeSet<i64> = tasks.iter().map(|(l, _)| *l).collect();
        if let Some((missing, next)) = (3..)
            .zip(used.iter().copied())
            .find(|(expected, used)| expected != used)
        {
            // `next` is some task's level (it comes from their set).
            let i = tasks.iter().position(|(l, _)| *l == next).unwrap_or(0);
            return Err(self.invalid(
                format!("tasks[{i}].level"),
                format!(
                    "the tasks' levels must run from 3 with no level skipped, in any order; \
                     no task sits at level {missing}, got {next}"
                ),
            ));
        }
        let mut levels: Vec<Vec<Task>> = (0..used.len()).map(|_| Vec::new()).collect();
        for ((level, task), extra) in tasks.into_iter().zip(out.iter_mut()) {
            let index = (level - 3) as usize;
            levels[index].push(task);
            extra.level = index + 2;
        }
        Ok((levels, out))
    }

    fn arm_hardware(
        &self,
        file: Option<&ArmHardwareFile>,
        n: usize,
        key: &str,
    ) -> Result<ArmHardware> {
        let Some(file) = file else {
            return Ok(ArmHardware::perfect(n));
        };
        let time_constant_s = self.range(
            file.time_constant_s.unwrap_or(0.0),
            &ranges::TIME_CONSTANT_S,
            &format!("{key}.time_constant_s"),
        )?;
        let delay_periods = self.whole(
            file.delay_periods.unwrap_or(0),
            ranges::DELAY_PERIODS,
            &format!("{key}.delay_periods"),
        )? as usize;
        let max_joint_velocity = self.joint_speeds(
            file.max_joint_velocity.as_ref(),
            n,
            &format!("{key}.max_joint_velocity"),
        )?;
        let noise_std = self.range(
            file.noise_std.unwrap_or(0.0),
            &ranges::NOISE_STD,
            &format!("{key}.noise_std"),
        )?;
        Ok(ArmHardware {
            time_constant_s,
            delay_periods,
            max_joint_velocity,
            noise_std,
        })
    }

    /// A metric's name, validated: a summary scalar, the margin of a joint that has a limit, the
    /// relative error of a held arm, or an error of a task below level 2.
    fn metric(&self, name: &str, key: &str, names: &Names<'_>) -> Result<Metric> {
        let metric = Metric::parse(name).ok_or_else(|| {
            self.invalid(
                key,
                format!(
                    "unknown metric '{name}', expected one of {}",
                    Metric::choices()
                ),
            )
        })?;
        match &metric {
            Metric::JointMargin { arm, joint } => {
                self.limited_joint(arm, *joint as i64, names, key)?;
            }
            Metric::Relative { arm, .. }
                if names.rig.index_of(arm).is_none_or(|i| i == names.master) =>
            {
                return Err(self.invalid(
                    key,
                    format!(
                        "'{arm}' is not a held arm (the master is {})",
                        names.rig.names()[names.master]
                    ),
                ));
            }
            Metric::Task { name: task, .. } if !names.tasks.iter().any(|t| &t.name == task) => {
                return Err(self.invalid(key, format!("no task '{task}' under [[tasks]]")));
            }
            Metric::Level { level, .. } | Metric::LevelScale { level }
                if !names.levels.contains(level) =>
            {
                let without = if *names.levels.start() > 1 {
                    " (coordination = \"independent\": no relative tasks, no level 1)"
                } else {
                    ""
                };
                return Err(self.invalid(
                    key,
                    format!(
                        "no level {level}: the stack has levels {} to {}{without}",
                        names.levels.start(),
                        names.levels.end()
                    ),
                ));
            }
            _ => {}
        }
        Ok(metric)
    }

    /// Checks that `joint` (from 1) of the arm named `arm` has a limit under
    /// `arms.NAME.joint_limits`; returns the arm's index.
    fn limited_joint(&self, arm: &str, joint: i64, names: &Names<'_>, key: &str) -> Result<usize> {
        let Some(index) = names.rig.index_of(arm) else {
            return Err(self.invalid(
                key,
                format!(
                    "no arm '{arm}'; the arms are {}",
                    names.rig.names().join(", ")
                ),
            ));
        };
        let range = names.rig.joints(index);
        let limits = &names.limits[range];
        let has_limit =
            joint >= 1 && (joint as usize) <= limits.len() && limits[joint as usize - 1].is_some();
        if has_limit {
            return Ok(index);
        }
        let limited: Vec<String> = limits
            .iter()
            .enumerate()
            .filter(|(_, l)| l.is_some())
            .map(|(j, _)| (j + 1).to_string())
            .collect();
        Err(self.invalid(
            key,
            format!(
                "arm {arm} joint {joint} has no limit under arms.{arm}.joint_limits; \
                 limited joints: [{}]",
                limited.join(", ")
            ),
        ))
    }

    fn bounds(
        &self,
        min: Option<f64>,
        max: Option<f64>,
        key: &str,
        names: [&str; 2],
    ) -> Result<Bounds> {
        if min.is_none() && max.is_none() {
            return Err(self.invalid(key, format!("give {} or {} (or both)", names[0], names[1])));
        }
        for (v, name) in [(min, names[0]), (max, names[1])] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(self.invalid(
                        format!("{key}.{name}"),
                        format!("must be a finite number, got {v}"),
                    ));
                }
            }
        }
        if let (Some(a), Some(b)) = (min, max) {
            if a > b {
                return Err(self.invalid(
                    format!("{key}.{}", names[1]),
                    format!("must be ≥ {} ({a}), got {b}", names[0]),
                ));
            }
        }
        Ok(Bounds { min, max })
    }

    fn expectations(
        &self,
        list: &[ExpectFile],
        names: &Names<'_>,
        dir: &Path,
    ) -> Result<Vec<Expectation>> {
        let mut out: Vec<Expectation> = Vec::with_capacity(list.len());
        for (i, e) in list.iter().enumerate() {
            let key = format!("expect[{i}]");
            let (id, paper, check) = match e {
                ExpectFile::Metric {
                    id,
                    paper,
                    metric,
                    min,
                    max,
                } => (
                    id,
                    paper,
                    Check::Metric {
                        metric: self.metric(metric, &format!("{key}.metric"), names)?,
                        bounds: self.bounds(*min, *max, &key, ["min", "max"])?,
                    },
                ),
                ExpectFile::JointMargin {
                    id,
                    paper,
                    arm,
                    joint,
                    min_rad,
                    max_rad,
                    without_avoidance,
                } => {
                    if names.rig.index_of(arm).is_none() {
                        return Err(self.invalid(
                            format!("{key}.arm"),
                            format!(
                                "unknown arm '{arm}', expected one of {}",
                                names.rig.names().join(", ")
                            ),
                        ));
                    }
                    let index = self.limited_joint(arm, *joint, names, &format!("{key}.joint"))?;
                    let unit = names.rig.arms()[index].model.joints()[*joint as usize - 1]
                        .kind
                        .unit();
                    (
                        id,
                        paper,
                        Check::JointMargin {
                            arm: arm.clone(),
                            joint: *joint as usize,
                            unit,
                            bounds: self.bounds(
                                *min_rad,
                                *max_rad,
                                &key,
                                ["min_rad", "max_rad"],
                            )?,
                            without_avoidance: *without_avoidance,
                        },
                    )
                }
                ExpectFile::Ratio {
                    id,
                    paper,
                    numerator,
                    denominator,
                    min,
                    max,
                } => (
                    id,
                    paper,
                    Check::Ratio {
                        numerator: self.metric(numerator, &format!("{key}.numerator"), names)?,
                        denominator: self.metric(
                            denominator,
                            &format!("{key}.denominator"),
                            names,
                        )?,
                        bounds: self.bounds(*min, *max, &key, ["min", "max"])?,
                    },
                ),
                ExpectFile::Compare {
                    id,
                    paper,
                    metric,
                    other,
                    min_ratio,
                    max_ratio,
                } => {
                    let other_path: PathBuf = dir.join(other);
                    if !other_path.is_file() {
                        return Err(self.invalid(
                            format!("{key}.other"),
                            format!("no scenario file {}", other_path.display()),
                        ));
                    }
                    (
                        id,
                        paper,
                        Check::Compare {
                            metric: self.metric(metric, &format!("{key}.metric"), names)?,
                            other: other_path,
                            bounds: self.bounds(
                                *min_ratio,
                                *max_ratio,
                                &key,
                                ["min_ratio", "max_ratio"],
                            )?,
                        },
                    )
                }
                ExpectFile::Report { id, paper, metrics } => (
                    id,
                    paper,
                    Check::Report {
                        metrics: metrics
                            .iter()
                            .enumerate()
                            .map(|(j, m)| self.metric(m, &format!("{key}.metrics[{j}]"), names))
                            .collect::<Result<Vec<Metric>>>()?,
                    },
                ),
            };
            if id.is_empty() || !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(self.invalid(
                    format!("{key}.id"),
                    format!("must be a non-empty identifier of letters, digits and _, got '{id}'"),
                ));
            }
            if out.iter().any(|x| &x.id == id) {
                return Err(self.invalid(format!("{key}.id"), format!("'{id}' is used twice")));
            }
            out.push(Expectation {
                id: id.clone(),
                paper: paper.clone(),
                check,
            });
        }
        Ok(out)
    }
}

/// Why a key of the hard bounds is refused in a scenario without them.
const ONLY_WITH_HARD_BOUNDS: &str = "has an effect only with hard bounds (controller.hard_bounds = true, or a position bound from a model or an entry)";

/// The scenario key behind an error of the library's stack validation (`Controller::new`, the one
/// validator of a stack): the task's table, the joint's `joint_limits`, or the controller option.
fn stack_key(error: &ConfigError, rig: &Rig, tasks: &[ExtraTask]) -> String {
    let task_key = |task: &str| {
        if let Some(i) = tasks.iter().position(|t| t.name == task) {
            format!("tasks[{i}]")
        } else if let Some(arm) = task.strip_prefix("relative_") {
            format!("arms.{arm}.relative_pose")
        } else {
            "task".to_string()
        }
    };
    match error {
        ConfigError::Task { task, .. }
        | ConfigError::Gain { task, .. }
        | ConfigError::Target { task, .. } => task_key(task),
        ConfigError::JointLimit { index, .. } => match rig.arm_of_joint(*index) {
            Some((arm, _)) => format!("arms.{}.joint_limits", rig.names()[arm]),
            None => "controller".to_string(),
        },
        ConfigError::Inverse(_) => "controller.inverse".to_string(),
        ConfigError::MaxJointSpeed(_) => "controller.max_joint_speed".to_string(),
        ConfigError::Bounds(_) => "controller.hard_bounds".to_string(),
        ConfigError::PromotionLevel { .. }
        | ConfigError::OwnTaskRows { .. }
        | ConfigError::PromotedArm { .. } => "controller.priority".to_string(),
        _ => "controller".to_string(),
    }
}

#[cfg(test)]
mod stack_key_tests {
    use super::*;
    use dualarm::controller::LimitError;
    use dualarm::model::samples;

    /// Errors of the library's validation land on the key a user edits.
    #[test]
    fn stack_errors_name_the_scenario_key() {
        let arm = || Arm {
            model: samples::planar3r(),
            world_from_base: Pose::identity(),
        };
        let rig = Rig::new(vec![("a".to_string(), arm()), ("b".to_string(), arm())]).unwrap();
        let tasks = [ExtraTask {
            name: "b_elbow".to_string(),
            level: 3,
            arm: 1,
            kind: ExtraTaskKind::Posture {
                joints: vec![4],
                targets: vec![0.0],
            },
        }];
        let task = |name: &str| ConfigError::Task {
            task: name.to_string(),
            message: String::new(),
        };
        assert_eq!(stack_key(&task("b_elbow"), &rig, &tasks), "tasks[0]");
        assert_eq!(
            stack_key(&task("relative_b"), &rig, &tasks),
            "arms.b.relative_pose"
        );
        assert_eq!(stack_key(&task("tool_a"), &rig, &tasks), "task");
        let limit = ConfigError::JointLimit {
            index: 4,
            error: LimitError::NegativeGain(-1.0),
        };
        assert_eq!(stack_key(&limit, &rig, &tasks), "arms.b.joint_limits");
        assert_eq!(
            stack_key(&ConfigError::MaxJointSpeed(0.0), &rig, &tasks),
            "controller.max_joint_speed"
        );
        assert_eq!(stack_key(&ConfigError::NoLevel, &rig, &tasks), "controller");
    }
}

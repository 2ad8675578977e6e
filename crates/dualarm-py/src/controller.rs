//! `dualarm.Task`, `dualarm.JointLimit`, `dualarm.JointLimits`, `dualarm.Controller` and the step's
//! `dualarm.StepStatus`: the library's stack of tasks built from Python, stepped with numpy arrays.
//!
//! Tasks and limits hold their arguments as given (arms by index or name, joints by stacked index
//! or `(arm, joint)`); the controller resolves them against its rig and validates the whole stack
//! once, with the library's checks (`ConfigError` names the task, joint or field).

use std::sync::Arc;

use dualarm::controller::{
    Activation, ArmSet, BoundsError, BoundsStatus as LibBoundsStatus,
    ConfigError as LibConfigError, Controller as LibController, JointBound as LibJointBound,
    JointBounds as LibJointBounds, JointLimit as LibJointLimit, JointLimitTerm, PriorityMode,
    RepulsionTarget, StackConfig, StepOutcome, StepStatus as LibStepStatus, Target, TargetError,
    Task as LibTask, TaskId, DEFAULT_MAX_JOINT_SPEED,
};
use dualarm::kinematics::Rig as LibRig;
use dualarm::linalg::{HierarchyForm, InverseMethod, LevelReport};
use dualarm::spatial::{Component, Components, OrientationError, Twist};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use crate::arrays;
use crate::errors::{config_error, input_error};
use crate::rig::{arm_index, Rig};

/// Reads a component list: None (all six), a string of names separated by spaces or commas
/// (`"x y rz"`), or a sequence of names (`["x", "y", "rz"]`); names `x y z rx ry rz` (`yaw` for
/// `rz`).
fn read_components(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Components> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Components::ALL);
    };
    let names: Vec<String> = if let Ok(s) = obj.cast::<PyString>() {
        s.extract::<String>()?
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|p| !p.is_empty())
            .map(String::from)
            .collect()
    } else {
        obj.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}: expected component names (a str such as 'x y rz' or a list of str), got {}",
                arrays::type_name(obj)
            ))
        })?
    };
    let mut list = Vec::with_capacity(names.len());
    for name in &names {
        let c = Component::parse(name).ok_or_else(|| {
            input_error(format!(
                "{what}: unknown component '{name}'; the components are x, y, z, rx, ry, rz"
            ))
        })?;
        list.push(c);
    }
    if list.is_empty() {
        return Err(input_error(format!("{what}: no component given")));
    }
    Ok(Components::from_list(&list))
}

/// Reads gains: a number (every row) or a sequence of `rows` numbers.
fn read_gains(obj: &Bound<'_, PyAny>, rows: usize, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(k) = obj.extract::<f64>() {
        return Ok(vec![k; rows]);
    }
    let mut out = vec![0.0; rows];
    arrays::read_vector(obj, what, &mut out)?;
    Ok(out)
}

/// What a task controls, with arms and joints as given.
enum KindSpec {
    Relative {
        arm: Py<PyAny>,
        reference: Py<PyAny>,
    },
    Tool {
        arm: Py<PyAny>,
    },
    Posture {
        joints: Vec<Py<PyAny>>,
    },
}

/// One task of a stack, built by `Task.relative_pose`, `Task.tool_pose` or `Task.posture` and
/// given to a `dualarm.Controller` in one of its levels. Arms are given by index or name, joints by
/// stacked index or `(arm, joint)`; the controller resolves them against its rig.
///
/// Each task has rows, an error `e`, a Jacobian `J` over the rig's stacked joints and a desired
/// velocity `v = ẋ_d + K·e` (feed-forward plus the diagonal gain K, 1/s):
///
/// * relative pose: rows of `[x, y, z, rx, ry, rz]` of `arm`'s tool pose in `reference`'s tool
///   frame, `e = [P_d − P; log(R_d·Rᵀ)]` there, `J` the relative Jacobian (eq. 2-4);
/// * tool pose: the same for `arm`'s tool in the world frame;
/// * posture: one row per joint, `e = q_d − q`.
#[pyclass(module = "dualarm", name = "Task", frozen)]
pub struct Task {
    name: String,
    kind: KindSpec,
    components: Components,
    gain: Vec<f64>,
    target: Option<Py<PyAny>>,
}

impl Task {
    fn kind_name(&self) -> &'static str {
        match self.kind {
            KindSpec::Relative { .. } => "relative_pose",
            KindSpec::Tool { .. } => "tool_pose",
            KindSpec::Posture { .. } => "posture",
        }
    }

    /// The library's task for `rig`.
    fn resolve(&self, py: Python<'_>, rig: &LibRig) -> PyResult<LibTask> {
        let what = |field: &str| format!("task '{}': {field}", self.name);
        let mut task = match &self.kind {
            KindSpec::Relative { arm, reference } => LibTask::relative_pose(
                self.name.clone(),
                arm_index(rig, arm.bind(py), &what("arm"))?,
                arm_index(rig, reference.bind(py), &what("reference"))?,
            ),
            KindSpec::Tool { arm } => LibTask::tool_pose(
                self.name.clone(),
                arm_index(rig, arm.bind(py), &what("arm"))?,
            ),
            KindSpec::Posture { joints } => {
                let mut indices = Vec::with_capacity(joints.len());
                for (k, j) in joints.iter().enumerate() {
                    indices.push(joint_index(
                        rig,
                        j.bind(py),
                        &what(&format!("joints[{k}]")),
                    )?);
                }
                LibTask::posture(self.name.clone(), indices)
            }
        };
        task.components = if task.is_pose() {
            self.components
        } else {
            Components::NONE
        };
        task.gain = self.gain.clone();
        if let Some(target) = &self.target {
            task.target = Some(read_target(
                target.bind(py),
                task.is_pose(),
                task.rows(),
                &what("target"),
            )?);
        }
        Ok(task)
    }
}

/// A stacked joint index: an int (negative from the end) or `(arm, joint)` with the arm by index
/// or name and the joint from 0 within the arm.
fn joint_index(rig: &LibRig, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<usize> {
    if let Ok(pair) = obj.cast::<PyTuple>() {
        if pair.len() != 2 {
            return Err(input_error(format!(
                "{what}: expected a stacked joint index or (arm, joint), got a tuple of {}",
                pair.len()
            )));
        }
        let arm = arm_index(rig, &pair.get_item(0)?, what)?;
        let joint: usize = pair.get_item(1)?.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}: the joint of (arm, joint) must be an int >= 0"
            ))
        })?;
        let n = rig.joints(arm).len();
        if joint >= n {
            return Err(input_error(format!(
                "{what}: arm '{}' has {n} joints (0..{n}), got {joint}",
                rig.name(arm).unwrap_or("?")
            )));
        }
        return Ok(rig.offset(arm) + joint);
    }
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{what}: expected a stacked joint index (int) or (arm, joint), got bool"
        )));
    }
    let i: isize = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what}: expected a stacked joint index (int) or (arm, joint), got {}",
            arrays::type_name(obj)
        ))
    })?;
    let n = rig.dof() as isize;
    let index = if i < 0 { i + n } else { i };
    if index < 0 || index >= n {
        return Err(input_error(format!(
            "{what}: joint index {i} is out of range for the rig's {n} joints"
        )));
    }
    Ok(index as usize)
}

/// A target as Python gives it: for a pose task a (4, 4) pose or `(pose, twist)` with the twist
/// `[v; ω]` (6,); for a posture task positions (k,) or `(positions, velocities)`.
fn read_target(obj: &Bound<'_, PyAny>, pose: bool, rows: usize, what: &str) -> PyResult<Target> {
    let (first, second) = match obj.cast::<PyTuple>() {
        Ok(t) if t.len() == 2 => (t.get_item(0)?, Some(t.get_item(1)?)),
        Ok(t) => {
            return Err(input_error(format!(
                "{what}: expected a target or (target, feed-forward), got a tuple of {}",
                t.len()
            )))
        }
        Err(_) => (obj.clone(), None),
    };
    if pose {
        // The rotation is checked by the library when the target is set.
        let pose = arrays::read_pose_matrix(&first, what)?;
        let mut twist = Twist::zeros();
        if let Some(t) = second {
            arrays::read_vector(&t, &format!("{what} (twist)"), twist.as_mut_slice())?;
        }
        Ok(Target::Pose { pose, twist })
    } else {
        let mut positions = vec![0.0; rows];
        arrays::read_vector(&first, what, &mut positions)?;
        let mut velocities = vec![0.0; rows];
        if let Some(v) = second {
            arrays::read_vector(&v, &format!("{what} (velocities)"), &mut velocities)?;
        }
        Ok(Target::Joints {
            positions,
            velocities,
        })
    }
}

#[pymethods]
impl Task {
    /// The pose of `arm`'s tool in `reference`'s tool frame (the relative task, eq. 2-4 and 8).
    ///
    /// Args:
    ///     name: unique in the stack (references and statuses name the task by it).
    ///     arm: the arm whose tool is held, index or name.
    ///     reference: the arm in whose tool frame the pose is expressed (the master), index or name.
    ///     components: the rows controlled, in the reference tool frame: None (all six), a str
    ///         such as `"x y rz"` or a list of names among `x y z rx ry rz`.
    ///     gain: K (1/s), one number or six (`[x, y, z, rx, ry, rz]`; unselected rows ignored).
    ///     target: the desired pose `reference_tool_from_tool`, a (4, 4) homogeneous transform, or
    ///         `(pose, twist)` with the feed-forward twist `[v; ω]` (6,) in the reference tool frame.
    #[staticmethod]
    #[pyo3(signature = (name, arm, reference, components = None, gain = None, target = None))]
    fn relative_pose(
        name: String,
        arm: Py<PyAny>,
        reference: Py<PyAny>,
        components: Option<&Bound<'_, PyAny>>,
        gain: Option<&Bound<'_, PyAny>>,
        target: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let what = format!("task '{name}'");
        Ok(Task {
            components: read_components(components, &format!("{what}: components"))?,
            gain: match gain {
                Some(g) => read_gains(g, 6, &format!("{what}: gain"))?,
                None => vec![10.0; 6],
            },
            kind: KindSpec::Relative { arm, reference },
            target: target.filter(|t| !t.is_none()).map(Bound::unbind),
            name,
        })
    }

    /// The pose of `arm`'s tool in the world frame.
    ///
    /// Args:
    ///     name: unique in the stack.
    ///     arm: the arm, index or name.
    ///     components: the rows controlled, in the world frame (None: all six).
    ///     gain: K (1/s), one number or six.
    ///     target: the desired `world_from_tool`, (4, 4), or `(pose, twist)` with the feed-forward
    ///         twist `[v; ω]` (6,) in the world frame.
    #[staticmethod]
    #[pyo3(signature = (name, arm, components = None, gain = None, target = None))]
    fn tool_pose(
        name: String,
        arm: Py<PyAny>,
        components: Option<&Bound<'_, PyAny>>,
        gain: Option<&Bound<'_, PyAny>>,
        target: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let what = format!("task '{name}'");
        Ok(Task {
            components: read_components(components, &format!("{what}: components"))?,
            gain: match gain {
                Some(g) => read_gains(g, 6, &format!("{what}: gain"))?,
                None => vec![10.0; 6],
            },
            kind: KindSpec::Tool { arm },
            target: target.filter(|t| !t.is_none()).map(Bound::unbind),
            name,
        })
    }

    /// The positions of the listed joints (rad or m), one row each.
    ///
    /// Args:
    ///     name: unique in the stack.
    ///     joints: the joints, each a stacked index or `(arm, joint)` (joint from 0 within the arm).
    ///     gain: K (1/s), one number or one per joint.
    ///     target: the desired positions (k,), or `(positions, velocities)`.
    #[staticmethod]
    #[pyo3(signature = (name, joints, gain = None, target = None))]
    fn posture(
        name: String,
        joints: Vec<Py<PyAny>>,
        gain: Option<&Bound<'_, PyAny>>,
        target: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Task> {
        let what = format!("task '{name}'");
        let rows = joints.len();
        Ok(Task {
            components: Components::NONE,
            gain: match gain {
                Some(g) => read_gains(g, rows, &format!("{what}: gain"))?,
                None => vec![1.0; rows],
            },
            kind: KindSpec::Posture { joints },
            target: target.filter(|t| !t.is_none()).map(Bound::unbind),
            name,
        })
    }

    /// The task's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// `"relative_pose"`, `"tool_pose"` or `"posture"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind_name()
    }

    /// The rows controlled (pose tasks), as names among `x y z rx ry rz`; empty for a posture.
    #[getter]
    fn components(&self) -> Vec<&'static str> {
        self.components.iter().map(Component::name).collect()
    }

    /// The gains K (1/s): six for a pose task, one per joint for a posture.
    #[getter]
    fn gain(&self) -> Vec<f64> {
        self.gain.clone()
    }

    fn __repr__(&self) -> String {
        format!("Task({:?}, kind={:?})", self.name, self.kind_name())
    }
}

/// The limits of one joint (Tables 1 and 4 of the paper), in the joint's variable (rad or m):
/// `q_Lmin = lower`, `q_Lmax = upper`, the activation thresholds `q_T = q_L ± band` (or given), and
/// the repulsion gain `h` (1/s) of `q̇⁺ = h·w(α)·(q_T − q)` (eq. 13-15).
///
/// Args:
///     lower, upper: the limits.
///     band: β, the width of the activation band on both sides (`q_Tmin = lower + band`,
///         `q_Tmax = upper − band`); or give `lower_threshold` and `upper_threshold`.
///     gain: h (1/s), ≥ 0.
#[pyclass(module = "dualarm", name = "JointLimit", frozen)]
#[derive(Clone)]
pub struct JointLimit {
    limit: LibJointLimit,
}

#[pymethods]
impl JointLimit {
    #[new]
    #[pyo3(signature = (lower, upper, band = None, gain = 20.0, *, lower_threshold = None, upper_threshold = None))]
    fn new(
        lower: f64,
        upper: f64,
        band: Option<f64>,
        gain: f64,
        lower_threshold: Option<f64>,
        upper_threshold: Option<f64>,
    ) -> PyResult<JointLimit> {
        let (lo, hi) = match (band, lower_threshold, upper_threshold) {
            (Some(b), None, None) => (lower + b, upper - b),
            (None, Some(lo), Some(hi)) => (lo, hi),
            _ => {
                return Err(input_error(
                    "JointLimit: give either band or both lower_threshold and upper_threshold",
                ))
            }
        };
        let limit = LibJointLimit {
            lower,
            upper,
            lower_threshold: lo,
            upper_threshold: hi,
            gain,
        };
        limit
            .validate()
            .map_err(|e| config_error(format!("JointLimit: {e}")))?;
        Ok(JointLimit { limit })
    }

    /// `q_Lmin` (rad or m).
    #[getter]
    fn lower(&self) -> f64 {
        self.limit.lower
    }

    /// `q_Lmax` (rad or m).
    #[getter]
    fn upper(&self) -> f64 {
        self.limit.upper
    }

    /// `q_Tmin` (rad or m).
    #[getter]
    fn lower_threshold(&self) -> f64 {
        self.limit.lower_threshold
    }

    /// `q_Tmax` (rad or m).
    #[getter]
    fn upper_threshold(&self) -> f64 {
        self.limit.upper_threshold
    }

    /// h (1/s).
    #[getter]
    fn gain(&self) -> f64 {
        self.limit.gain
    }

    fn __repr__(&self) -> String {
        let l = &self.limit;
        format!(
            "JointLimit(lower={}, upper={}, lower_threshold={}, upper_threshold={}, gain={})",
            l.lower, l.upper, l.lower_threshold, l.upper_threshold, l.gain
        )
    }
}

/// The joint-limit repulsion of a stack and where it sits (eq. 13-18).
///
/// Each limited joint is pushed back from its limits by `q̇⁺ = h·w(α)·(q_T − q)`. Each arm's part
/// is either promoted (added at level `promote_to`, kept by the levels above it) or placed below
/// every level: in the paper's form projected onto the null space of the arm's own task rows
/// (`own_task_rows`) as eq. (16) writes `P_R·P_AB·q̇⁺`, in the exact form onto the null space of
/// every level.
///
/// Args:
///     limits: a dict from joint (stacked index, or `(arm, joint)`) to `dualarm.JointLimit`.
///     activation: `"smooth"` (eq. 15), `"binary"` or `"cubic"` (the smoothstep `t²(3 − 2t)`,
///         `t = 1 − α/β` clamped to [0, 1]; C¹, not the paper's).
///     target: what the repulsion pulls towards: `"threshold"` (eq. 13: the nearer threshold
///         `q_T`) or `"centre"` (the middle of the joint's range; not the paper's).
///     priority: `"auto"` (promote each arm the levels down to `promote_to` leave no redundancy
///         to), or the promoted arms (a list of indices or names; `[]` promotes none).
///     promote_to: the level (from 0) a promoted arm's repulsion is added at (the paper's: 1).
///     own_task_rows: per arm, the components of its world tool Jacobian that define its own-task
///         projector in the paper's form: a dict from arm to components (default: all six).
#[pyclass(module = "dualarm", name = "JointLimits", frozen)]
pub struct JointLimits {
    limits: Vec<(Py<PyAny>, LibJointLimit)>,
    activation: Activation,
    target: RepulsionTarget,
    priority: Option<Vec<Py<PyAny>>>,
    promote_to: usize,
    own_task_rows: Vec<(Py<PyAny>, Components)>,
}

impl JointLimits {
    fn resolve(&self, py: Python<'_>, rig: &LibRig) -> PyResult<JointLimitTerm> {
        let mut term = JointLimitTerm::new(rig.dof(), rig.arm_count());
        term.activation = self.activation;
        term.target = self.target;
        term.promote_to = self.promote_to;
        for (joint, limit) in &self.limits {
            let i = joint_index(rig, joint.bind(py), "joint_limits.limits")?;
            if term.limits[i].is_some() {
                return Err(input_error(format!(
                    "joint_limits.limits: stacked joint {i} is given twice"
                )));
            }
            term.limits[i] = Some(*limit);
        }
        if let Some(arms) = &self.priority {
            let mut indices = Vec::with_capacity(arms.len());
            for a in arms {
                indices.push(arm_index(rig, a.bind(py), "joint_limits.priority")?);
            }
            term.priority = PriorityMode::Explicit(ArmSet::of(&indices));
        }
        for (arm, rows) in &self.own_task_rows {
            let i = arm_index(rig, arm.bind(py), "joint_limits.own_task_rows")?;
            term.own_task_rows[i] = *rows;
        }
        Ok(term)
    }
}

#[pymethods]
impl JointLimits {
    #[new]
    #[pyo3(signature = (limits, activation = "smooth", priority = None, promote_to = 1, own_task_rows = None, target = "threshold"))]
    fn new(
        limits: &Bound<'_, PyDict>,
        activation: &str,
        priority: Option<&Bound<'_, PyAny>>,
        promote_to: usize,
        own_task_rows: Option<&Bound<'_, PyDict>>,
        target: &str,
    ) -> PyResult<JointLimits> {
        let activation = Activation::from_name(activation).ok_or_else(|| {
            input_error(format!(
                "joint_limits.activation: '{activation}'; the choices are 'smooth', 'binary' and \
                 'cubic'"
            ))
        })?;
        let target = RepulsionTarget::from_name(target).ok_or_else(|| {
            input_error(format!(
                "joint_limits.target: '{target}'; the choices are 'threshold' and 'centre'"
            ))
        })?;
        let mut list = Vec::with_capacity(limits.len());
        for (joint, limit) in limits.iter() {
            let limit: PyRef<'_, JointLimit> = limit.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "joint_limits.limits[{}]: expected a dualarm.JointLimit, got {}",
                    joint.repr().map(|r| r.to_string()).unwrap_or_default(),
                    arrays::type_name(&limit)
                ))
            })?;
            list.push((joint.unbind(), limit.limit));
        }
        let priority = match priority {
            None => None,
            Some(p) if p.is_none() => None,
            Some(p) => match p.cast::<PyString>() {
                Ok(s) if s.extract::<String>()? == "auto" => None,
                Ok(s) => {
                    return Err(input_error(format!(
                        "joint_limits.priority: '{}'; give 'auto' or a list of the promoted arms",
                        s.extract::<String>()?
                    )))
                }
                Err(_) => Some(p.extract::<Vec<Py<PyAny>>>().map_err(|_| {
                    PyTypeError::new_err(
                        "joint_limits.priority: expected 'auto' or a list of arms (index or name)",
                    )
                })?),
            },
        };
        let mut own = Vec::new();
        if let Some(rows) = own_task_rows {
            for (arm, components) in rows.iter() {
                own.push((
                    arm.clone().unbind(),
                    read_components(Some(&components), "joint_limits.own_task_rows")?,
                ));
            }
        }
        Ok(JointLimits {
            limits: list,
            activation,
            target,
            priority,
            promote_to,
            own_task_rows: own,
        })
    }

    fn __repr__(&self) -> String {
        format!("JointLimits({} limited joints)", self.limits.len())
    }
}

/// The hard bounds of one joint (docs/controller.md, "Hard joint bounds"), in the joint's variable
/// (rad or m, and per second): positions `[lower, upper]`, the speed bound `max_velocity` and the
/// acceleration bound `max_acceleration` that no command sent crosses. Given to a controller in a
/// `dualarm.JointBounds`, which checks it.
///
/// Args:
///     lower, upper: `q_min` and `q_max` (rad or m); `-math.inf` or `math.inf` for none.
///     max_velocity: `v`, the largest speed |q̇| (rad/s or m/s), finite and > 0.
///     max_acceleration: `a`, the largest change of the command per second |q̈| (rad/s² or m/s²),
///         > 0; None (or `math.inf`) for none.
#[pyclass(module = "dualarm", name = "JointBound", frozen)]
#[derive(Clone)]
pub struct JointBound {
    bound: LibJointBound,
}

#[pymethods]
impl JointBound {
    #[new]
    #[pyo3(signature = (lower, upper, max_velocity, max_acceleration = None))]
    fn new(lower: f64, upper: f64, max_velocity: f64, max_acceleration: Option<f64>) -> JointBound {
        let mut bound = LibJointBound::new(lower, upper, max_velocity);
        if let Some(a) = max_acceleration {
            bound = bound.with_acceleration(a);
        }
        JointBound { bound }
    }

    /// `q_min` (rad or m; `-inf` for none).
    #[getter]
    fn lower(&self) -> f64 {
        self.bound.lower
    }

    /// `q_max` (rad or m; `inf` for none).
    #[getter]
    fn upper(&self) -> f64 {
        self.bound.upper
    }

    /// `v` (rad/s or m/s).
    #[getter]
    fn max_velocity(&self) -> f64 {
        self.bound.max_velocity
    }

    /// `a` (rad/s² or m/s²; `inf` for none).
    #[getter]
    fn max_acceleration(&self) -> f64 {
        self.bound.max_acceleration
    }

    fn __repr__(&self) -> String {
        let b = &self.bound;
        format!(
            "JointBound(lower={}, upper={}, max_velocity={}, max_acceleration={})",
            b.lower, b.upper, b.max_velocity, b.max_acceleration
        )
    }
}

/// Hard joint bounds of a stack (docs/controller.md, "Hard joint bounds"): each control period the
/// controller turns them into a box of admissible joint velocities (position over Δt, speed,
/// acceleration from the previous command, braking) and keeps the command inside it by saturation
/// in the null space, level by level (a level that does not fit is scaled: `LevelStatus.scale`).
///
/// Every joint of the rig is bounded: by its model's range (none for a continuous joint or a DH
/// table without ranges) and the speed bound `min(model's speed limit, max_velocity)` (the model's
/// `Model.max_velocities`), without an acceleration bound, unless `joints` gives it a
/// `dualarm.JointBound`, whose position bounds then narrow the model's range (as a scenario's
/// `joint_limits` entries do), whose speed bound replaces `max_velocity` (the model's speed limit
/// still holds: the joint's bound is the smaller of the two) and whose acceleration bound replaces
/// the default. The stack's `max_joint_speed` caps every speed bound.
///
/// Args:
///     joints: a dict from joint (stacked index, or `(arm, joint)` with the joint from 0 within the
///         arm) to `dualarm.JointBound`; `{}` for the models' ranges only.
///     period_s: Δt, the control period (s) at which the commands are sent, finite and > 0: the box
///         keeps `q + q̇·Δt` inside the position bounds.
///     max_velocity: the speed bound (rad/s or m/s) of the joints `joints` does not name (below
///         it, a model's speed limit holds).
///     latency_periods: the control periods between sending a command and the joints moving by
///         it (0: at once; at most 100): the position bounds are then kept at the position where
///         the command starts to act, predicted from the commands sent before it (a robot with a
///         delay would otherwise overshoot a bound and oscillate about it).
///     max_scale_rise_per_s: how fast a level's scale may rise, per second (> 0; None, the
///         default, or `inf`: at once): a level that was scaled down comes back to its full
///         velocity over at least `(1 - s) / max_scale_rise_per_s` seconds instead of in one
///         period.
///
/// Raises:
///     dualarm.ConfigError: a period, speed bound or entry out of range (the message names the
///         joint as given and the field); a position bound that does not meet the model's range
///         is refused when the controller is built, naming the arm and joint.
///     TypeError: an entry that is not a `dualarm.JointBound`.
#[pyclass(module = "dualarm", name = "JointBounds", frozen)]
pub struct JointBounds {
    joints: Vec<(Py<PyAny>, String, LibJointBound)>,
    period_s: f64,
    max_velocity: f64,
    latency_periods: usize,
    max_scale_rise_per_s: f64,
}

impl JointBounds {
    /// The library's bounds for `rig`: the models' ranges narrowed by the entries.
    fn resolve(&self, py: Python<'_>, rig: &LibRig) -> PyResult<LibJointBounds> {
        let mut bounds = LibJointBounds::from_rig(rig, self.period_s, self.max_velocity)
            .with_latency(self.latency_periods)
            .with_max_scale_rise(self.max_scale_rise_per_s);
        let mut given = vec![false; rig.dof()];
        for (joint, shown, bound) in &self.joints {
            let what = format!("bounds[{shown}]");
            let i = joint_index(rig, joint.bind(py), &what)?;
            if given[i] {
                return Err(input_error(format!(
                    "{what}: {} is given twice",
                    stacked_joint_name(rig, i)
                )));
            }
            given[i] = true;
            let model = bounds.joints[i];
            let (lower, upper) = (model.lower.max(bound.lower), model.upper.min(bound.upper));
            if lower >= upper {
                return Err(config_error(format!(
                    "bounds: {}: [{}, {}] does not meet the model's range [{}, {}] of this joint",
                    stacked_joint_name(rig, i),
                    bound.lower,
                    bound.upper,
                    model.lower,
                    model.upper
                )));
            }
            // The model's speed limit holds whatever the entry says.
            let model_speed = rig
                .arm_of_joint(i)
                .and_then(|(arm, joint)| rig.arms()[arm].model.joints()[joint].max_velocity)
                .unwrap_or(f64::INFINITY);
            bounds.joints[i] = LibJointBound {
                lower,
                upper,
                max_velocity: bound.max_velocity.min(model_speed),
                ..*bound
            };
        }
        Ok(bounds)
    }
}

/// `arm 'b' joint 1 (stacked joint 4)`: a stacked joint as messages name it (the joint from 0, as
/// `(arm, joint)` takes it).
fn stacked_joint_name(rig: &LibRig, index: usize) -> String {
    match rig.arm_of_joint(index) {
        Some((arm, joint)) => format!(
            "arm '{}' joint {joint} (stacked joint {index})",
            rig.name(arm).unwrap_or("?")
        ),
        None => format!("stacked joint {index}"),
    }
}

#[pymethods]
impl JointBounds {
    #[new]
    #[pyo3(signature = (
        joints,
        period_s,
        max_velocity = 10.0,
        latency_periods = 0,
        max_scale_rise_per_s = None
    ))]
    fn new(
        joints: &Bound<'_, PyDict>,
        period_s: f64,
        max_velocity: f64,
        latency_periods: usize,
        max_scale_rise_per_s: Option<f64>,
    ) -> PyResult<JointBounds> {
        let max_scale_rise_per_s = max_scale_rise_per_s.unwrap_or(f64::INFINITY);
        // The library's checks, on the period, the latency, the scale's rise limit and the
        // default speed bound.
        LibJointBounds {
            period_s,
            joints: Vec::new(),
            latency_periods,
            max_scale_rise_per_s,
        }
        .validate(0)
        .map_err(|e| config_error(format!("bounds: {e}")))?;
        LibJointBound::new(f64::NEG_INFINITY, f64::INFINITY, max_velocity)
            .validate()
            .map_err(|e| config_error(format!("bounds: {e}")))?;
        let mut list = Vec::with_capacity(joints.len());
        for (joint, bound) in joints.iter() {
            let shown = joint.repr().map(|r| r.to_string()).unwrap_or_default();
            let bound: PyRef<'_, JointBound> = bound.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "bounds[{shown}]: expected a dualarm.JointBound, got {}",
                    arrays::type_name(&bound)
                ))
            })?;
            bound
                .bound
                .validate()
                .map_err(|e| config_error(format!("bounds[{shown}]: {e}")))?;
            list.push((joint.unbind(), shown, bound.bound));
        }
        Ok(JointBounds {
            joints: list,
            period_s,
            max_velocity,
            latency_periods,
            max_scale_rise_per_s,
        })
    }

    /// How fast a level's scale may rise, per second (`inf`: at once).
    #[getter]
    fn max_scale_rise_per_s(&self) -> f64 {
        self.max_scale_rise_per_s
    }

    /// The periods between sending a command and the joints moving by it.
    #[getter]
    fn latency_periods(&self) -> usize {
        self.latency_periods
    }

    /// Δt (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.period_s
    }

    /// The speed bound of the joints not named (rad/s or m/s).
    #[getter]
    fn max_velocity(&self) -> f64 {
        self.max_velocity
    }

    fn __repr__(&self) -> String {
        format!(
            "JointBounds({} joints given, period_s={}, max_velocity={}, latency_periods={}, \
             max_scale_rise_per_s={})",
            self.joints.len(),
            self.period_s,
            self.max_velocity,
            self.latency_periods,
            self.max_scale_rise_per_s
        )
    }
}

/// What the hard joint bounds did in one step (the library's `BoundsStatus`; all defaults without
/// bounds: `enabled` false, `feasible` true, `min_scale` 1).
///
/// Attributes:
///     enabled: whether the stack has hard bounds.
///     active: whether the command without bounds left the box, so that the levels were solved
///         again by saturation in the null space (their scales are in `LevelStatus.scale`).
///     feasible: whether every joint's box was non-empty (false: some joint could not keep its
///         position bound within its speed and acceleration bounds and got their nearest value).
///     infeasible_joints: the joints whose box was empty.
///     outside_joints: the joints outside their position bounds at this step (being brought back).
///     at_edge: the joints at an edge of their box in the command sent.
///     min_scale: the smallest scale over the levels and the term below them (1: every level fits;
///         0 in a failed step, whose command is zero or, under acceleration bounds, braking).
#[pyclass(module = "dualarm", name = "BoundsStatus", frozen)]
pub struct BoundsStatus {
    status: LibBoundsStatus,
}

impl BoundsStatus {
    fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let s = &self.status;
        d.set_item("enabled", s.enabled)?;
        d.set_item("active", s.active)?;
        d.set_item("feasible", s.feasible)?;
        d.set_item("infeasible_joints", s.infeasible_joints)?;
        d.set_item("outside_joints", s.outside_joints)?;
        d.set_item("at_edge", s.at_edge)?;
        d.set_item("min_scale", s.min_scale)?;
        Ok(d)
    }
}

#[pymethods]
impl BoundsStatus {
    /// Whether the stack has hard bounds.
    #[getter]
    fn enabled(&self) -> bool {
        self.status.enabled
    }
    /// Whether saturation in the null space ran (the unbounded command left the box).
    #[getter]
    fn active(&self) -> bool {
        self.status.active
    }
    /// Whether every joint's box was non-empty.
    #[getter]
    fn feasible(&self) -> bool {
        self.status.feasible
    }
    /// The joints whose box was empty.
    #[getter]
    fn infeasible_joints(&self) -> u16 {
        self.status.infeasible_joints
    }
    /// The joints outside their position bounds at this step.
    #[getter]
    fn outside_joints(&self) -> u16 {
        self.status.outside_joints
    }
    /// The joints at an edge of their box in the command sent.
    #[getter]
    fn at_edge(&self) -> u16 {
        self.status.at_edge
    }
    /// The smallest scale over the levels and the term below them (1: every level fits).
    #[getter]
    fn min_scale(&self) -> f64 {
        self.status.min_scale
    }
    /// The same as a plain dict.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.dict(py)
    }
    fn __repr__(&self) -> String {
        let s = &self.status;
        let b = |v: bool| if v { "True" } else { "False" };
        format!(
            "BoundsStatus(enabled={}, active={}, feasible={}, infeasible_joints={}, outside_joints={}, at_edge={}, min_scale={:?})",
            b(s.enabled),
            b(s.active),
            b(s.feasible),
            s.infeasible_joints,
            s.outside_joints,
            s.at_edge,
            s.min_scale
        )
    }
}

/// The outcome of a step as a name.
fn outcome_name(outcome: StepOutcome) -> &'static str {
    match outcome {
        StepOutcome::Ok => "ok",
        StepOutcome::NonFiniteInput => "non_finite_input",
        StepOutcome::WrongLength => "wrong_length",
        StepOutcome::MissingTarget => "missing_target",
        StepOutcome::NonFiniteOutput => "non_finite_output",
        StepOutcome::Internal => "internal",
        _ => "unknown",
    }
}

/// What one level of the stack did in a step.
///
/// Attributes:
///     rows: the level's task dimension r.
///     rank: the numerical rank of its (projected, in the exact form) Jacobian.
///     smallest_singular_value: σ_min of that Jacobian (in its units: m or rad per unit joint
///         motion), an estimate away from singularities (see the library's `InverseReport`).
///     damping: the damping λ applied (0 away from singularities and with the exact inverse).
///     residual: `‖J·q̇ − v‖` over its rows for the command written (task units per second).
///     met: whether the command meets the level up to `1e-6·(1 + ‖v‖)`.
///     scale: with hard bounds, the factor s ∈ [0, 1] by which the level's contribution was scaled
///         to keep the command in the box (1: the level fits; always 1 without bounds).
///     saturated: with hard bounds, how many joints the level holds at an edge of the box in the
///         command after it (0 without bounds, or when the level fits without saturating a
///         joint); which: `Controller.saturated_joints(level)`. A level below may move such a
///         joint back inside, within this level's null space.
///     limiting_joint: with hard bounds, the joint (stacked index) whose edge stopped the level's
///         scale below 1 where no saturation could make room for it (e.g. the base joint of a
///         square task), or None.
#[pyclass(module = "dualarm", name = "LevelStatus", frozen)]
pub struct LevelStatus {
    report: LevelReport,
}

impl LevelStatus {
    fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let r = &self.report;
        d.set_item("rows", r.inverse.rows)?;
        d.set_item("rank", r.inverse.rank)?;
        d.set_item("smallest_singular_value", r.inverse.smallest_singular_value)?;
        d.set_item("damping", r.inverse.damping)?;
        d.set_item("residual", r.residual)?;
        d.set_item("met", r.met)?;
        d.set_item("scale", r.scale)?;
        d.set_item("saturated", r.saturated)?;
        d.set_item("limiting_joint", r.limiting_joint)?;
        Ok(d)
    }
}

#[pymethods]
impl LevelStatus {
    /// The level's task dimension r.
    #[getter]
    fn rows(&self) -> u8 {
        self.report.inverse.rows
    }
    /// The numerical rank of the level's Jacobian.
    #[getter]
    fn rank(&self) -> u8 {
        self.report.inverse.rank
    }
    /// σ_min of the level's Jacobian.
    #[getter]
    fn smallest_singular_value(&self) -> f64 {
        self.report.inverse.smallest_singular_value
    }
    /// The damping λ applied.
    #[getter]
    fn damping(&self) -> f64 {
        self.report.inverse.damping
    }
    /// `‖J·q̇ − v‖` for the command written.
    #[getter]
    fn residual(&self) -> f64 {
        self.report.residual
    }
    /// Whether the command meets the level.
    #[getter]
    fn met(&self) -> bool {
        self.report.met
    }
    /// The factor s ∈ [0, 1] hard bounds scaled the level's contribution by (1: it fits).
    #[getter]
    fn scale(&self) -> f64 {
        self.report.scale
    }
    /// The joints the level holds at an edge of the box (hard bounds).
    #[getter]
    fn saturated(&self) -> u16 {
        self.report.saturated
    }
    /// The joint (stacked index) whose edge stopped the level's scale below 1 where no
    /// saturation could make room for it, or None (hard bounds).
    #[getter]
    fn limiting_joint(&self) -> Option<u16> {
        self.report.limiting_joint
    }
    /// The same as a plain dict.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.dict(py)
    }
    fn __repr__(&self) -> String {
        let r = &self.report;
        format!(
            "LevelStatus(rows={}, rank={}, smallest_singular_value={:e}, damping={}, residual={:e}, met={}, scale={:?}, saturated={}, limiting_joint={})",
            r.inverse.rows,
            r.inverse.rank,
            r.inverse.smallest_singular_value,
            r.inverse.damping,
            r.residual,
            if r.met { "True" } else { "False" },
            r.scale,
            r.saturated,
            r.limiting_joint
                .map_or_else(|| "None".to_string(), |j| j.to_string())
        )
    }
}

/// What happened in one `Controller.step`: a read-only record (the library's status, copied; no
/// Python object is built until an attribute is read, so a step stays at microsecond cost).
/// `as_dict()` gives the same as a plain dict.
///
/// Attributes:
///     outcome: `"ok"`, or why the command is zero: `"non_finite_input"`, `"missing_target"`,
///         `"non_finite_output"`, `"internal"`.
///     ok: `outcome == "ok"`.
///     levels: one `dualarm.LevelStatus` per level, highest priority first.
///     all_met: a command was computed and every level is met.
///     critical_joints: the number of limited joints past a threshold.
///     limit_violated: whether a limited joint is beyond a limit.
///     promoted: the names of the arms whose joint-limit repulsion is promoted.
///     velocity_scale: the factor (≤ 1) the command was scaled by to respect the speed bound
///         (always 1 with hard bounds, which keep every joint's speed bound themselves).
///     missing_target: the task without a valid target that stopped the step, or None.
///     bounds: a `dualarm.BoundsStatus`, what the hard joint bounds did.
#[pyclass(module = "dualarm", name = "StepStatus", frozen)]
pub struct StepStatus {
    status: LibStepStatus,
    arm_names: Arc<Vec<String>>,
    missing_target: Option<String>,
}

#[pymethods]
impl StepStatus {
    /// `"ok"` or why the command is zero.
    #[getter]
    fn outcome(&self) -> &'static str {
        outcome_name(self.status.outcome)
    }
    /// Whether a command was computed.
    #[getter]
    fn ok(&self) -> bool {
        self.status.outcome == StepOutcome::Ok
    }
    /// One `LevelStatus` per level, highest first.
    #[getter]
    fn levels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let levels: Vec<LevelStatus> = self
            .status
            .levels()
            .iter()
            .map(|r| LevelStatus { report: *r })
            .collect();
        PyTuple::new(py, levels)
    }
    /// A command was computed and every level is met.
    #[getter]
    fn all_met(&self) -> bool {
        self.status.all_met()
    }
    /// Limited joints past a threshold.
    #[getter]
    fn critical_joints(&self) -> usize {
        self.status.critical_joints
    }
    /// Whether a limited joint is beyond a limit.
    #[getter]
    fn limit_violated(&self) -> bool {
        self.status.limit_violated
    }
    /// The arms whose repulsion is promoted, by name.
    #[getter]
    fn promoted(&self) -> Vec<String> {
        self.status
            .promoted
            .iter()
            .filter_map(|i| self.arm_names.get(i).cloned())
            .collect()
    }
    /// The factor (≤ 1) applied for the speed bound.
    #[getter]
    fn velocity_scale(&self) -> f64 {
        self.status.velocity_scale
    }
    /// The task without a valid target, or None.
    #[getter]
    fn missing_target(&self) -> Option<String> {
        self.missing_target.clone()
    }
    /// What the hard joint bounds did (a `BoundsStatus`).
    #[getter]
    fn bounds(&self) -> BoundsStatus {
        BoundsStatus {
            status: self.status.bounds,
        }
    }
    /// The status as a plain dict (levels and bounds as dicts).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("outcome", self.outcome())?;
        d.set_item("ok", self.ok())?;
        let levels = PyList::empty(py);
        for r in self.status.levels() {
            levels.append(LevelStatus { report: *r }.dict(py)?)?;
        }
        d.set_item("levels", levels)?;
        d.set_item("all_met", self.all_met())?;
        d.set_item("critical_joints", self.critical_joints())?;
        d.set_item("limit_violated", self.limit_violated())?;
        d.set_item("promoted", self.promoted())?;
        d.set_item("velocity_scale", self.velocity_scale())?;
        d.set_item("missing_target", self.missing_target())?;
        d.set_item("bounds", self.bounds().dict(py)?)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let met: Vec<&str> = self
            .status
            .levels()
            .iter()
            .map(|l| if l.met { "met" } else { "not met" })
            .collect();
        format!(
            "StepStatus(outcome={:?}, levels=[{}], critical_joints={}, velocity_scale={})",
            self.outcome(),
            met.join(", "),
            self.status.critical_joints,
            self.status.velocity_scale
        )
    }
}

/// Reads the inverse: `"damped"` (ε = λ_max = 0.04), `"exact"` (relative tolerance 1e-6), or a
/// dict `{"method": "damped", "threshold": ε, "max_damping": λ_max}` /
/// `{"method": "exact", "relative_tolerance": t}`.
fn read_inverse(obj: &Bound<'_, PyAny>) -> PyResult<InverseMethod> {
    if let Ok(s) = obj.cast::<PyString>() {
        return match s.extract::<String>()?.as_str() {
            "damped" => Ok(InverseMethod::DAMPED),
            "exact" => Ok(InverseMethod::EXACT),
            other => Err(input_error(format!(
                "inverse: '{other}'; the choices are 'damped', 'exact' or a dict with 'method'"
            ))),
        };
    }
    let d = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "inverse: expected 'damped', 'exact' or a dict, got {}",
            arrays::type_name(obj)
        ))
    })?;
    let get = |key: &str| -> PyResult<Option<f64>> {
        d.get_item(key)?
            .map(|v| {
                v.extract::<f64>().map_err(|_| {
                    PyTypeError::new_err(format!("inverse['{key}']: expected a number"))
                })
            })
            .transpose()
    };
    let method: String = d
        .get_item("method")?
        .ok_or_else(|| input_error("inverse: the dict needs a 'method' ('damped' or 'exact')"))?
        .extract()?;
    let allowed: &[&str] = match method.as_str() {
        "damped" => &["method", "threshold", "max_damping"],
        "exact" => &["method", "relative_tolerance"],
        other => {
            return Err(input_error(format!(
                "inverse['method']: '{other}'; the choices are 'damped' and 'exact'"
            )))
        }
    };
    for key in d.keys() {
        let key: String = key.extract()?;
        if !allowed.contains(&key.as_str()) {
            return Err(input_error(format!(
                "inverse: unknown key '{key}' for method '{method}'; the keys are {}",
                allowed.join(", ")
            )));
        }
    }
    Ok(match method.as_str() {
        "damped" => {
            let InverseMethod::Damped {
                threshold,
                max_damping,
            } = InverseMethod::DAMPED
            else {
                unreachable!("DAMPED is damped")
            };
            InverseMethod::Damped {
                threshold: get("threshold")?.unwrap_or(threshold),
                max_damping: get("max_damping")?.unwrap_or(max_damping),
            }
        }
        _ => InverseMethod::Exact {
            relative_tolerance: get("relative_tolerance")?.unwrap_or(1e-6),
        },
    })
}

/// A strict hierarchy of tasks over a rig (the library's `Controller`): built once, then `step`
/// maps joint positions to joint velocities without allocating in Rust.
///
/// Args:
///     rig: the `dualarm.Rig` (copied: later changes to it do not reach the controller).
///     levels: the priority levels, highest first; each a `dualarm.Task` or a list of them (their
///         rows stacked).
///     joint_limits: a `dualarm.JointLimits`, or None.
///     form: `"paper"` (eq. 10/16: `J₁⁺v₁ + P₁(J₂⁺v₂ + …)`) or `"exact"` (the recursive form in which
///         a lower level never disturbs a higher one).
///     inverse: `"damped"`, `"exact"` or a dict (see the README).
///     orientation_error: the pose tasks' orientation error: `"log"` (`log(R_d·Rᵀ)`, the paper's)
///         or `"cross"` (the first-order `½·Σ rᵢ × r_dᵢ` = `sin θ·axis`; not the paper's).
///     max_joint_speed: the uniform speed bound (rad/s or m/s): the command is scaled down,
///         direction kept, so that no joint exceeds it. With `bounds` it caps every joint's speed
///         bound instead (no uniform scaling).
///     bounds: a `dualarm.JointBounds`: hard position, speed and acceleration bounds that no
///         command crosses (saturation in the null space), or None (the soft repulsion only).
///
/// Raises:
///     dualarm.ConfigError: a stack that makes no controller (the message names the task, joint or
///         field; for a bound the arm, the joint and the field); dualarm.InputError: an unknown arm
///         or joint; TypeError: a wrong type.
#[pyclass(module = "dualarm", name = "Controller")]
pub struct Controller {
    controller: LibController,
    q: Vec<f64>,
    arm_names: Arc<Vec<String>>,
    task_names: Vec<String>,
    /// Per task, what a reference for it looks like and how messages name it (built once, so
    /// that a step with references formats no string unless it fails).
    tasks: Vec<TaskInfo>,
}

/// Two (n,) arrays: a box's lower and upper ends.
type VectorPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// What `Controller` knows of one task's references.
struct TaskInfo {
    pose: bool,
    rows: usize,
    reference: String,
    target: String,
}

impl Controller {
    pub(crate) fn from_controller(controller: LibController) -> Controller {
        let n = controller.dof();
        let task_names: Vec<String> = (0..controller.task_count())
            .map(|i| controller.task_name(TaskId(i)).unwrap_or("?").to_string())
            .collect();
        let tasks = controller
            .config()
            .levels
            .iter()
            .flatten()
            .zip(&task_names)
            .map(|(task, name)| TaskInfo {
                pose: task.is_pose(),
                rows: task.rows(),
                reference: format!("references['{name}']"),
                target: format!("target of '{name}'"),
            })
            .collect();
        Controller {
            arm_names: Arc::new(controller.rig().names().to_vec()),
            task_names,
            tasks,
            q: vec![0.0; n],
            controller,
        }
    }

    fn task(&self, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<TaskId> {
        if let Ok(name) = obj.cast::<PyString>() {
            let name: String = name.extract()?;
            return self
                .task_names
                .iter()
                .position(|n| *n == name)
                .map(TaskId)
                .ok_or_else(|| {
                    input_error(format!(
                        "{what}: no task named '{name}'; the tasks are: {}",
                        self.task_names.join(", ")
                    ))
                });
        }
        Err(PyTypeError::new_err(format!(
            "{what}: expected a task name (str), got {}",
            arrays::type_name(obj)
        )))
    }

    /// Sets task `task`'s target; `reference` picks the name messages use (a step's `references`
    /// or `set_target`).
    fn set(&mut self, task: TaskId, target: &Bound<'_, PyAny>, reference: bool) -> PyResult<()> {
        let info = &self.tasks[task.0];
        let what = if reference {
            &info.reference
        } else {
            &info.target
        };
        let target = read_target(target, info.pose, info.rows, what)?;
        self.controller
            .set_target(task, &target)
            .map_err(|e| target_error(&e, what))
    }
}

fn target_error(error: &TargetError, what: &str) -> PyErr {
    input_error(format!("{what}: {error}"))
}

#[pymethods]
impl Controller {
    #[new]
    // The default speed bound written as a literal, so that the signature Python shows has it.
    #[pyo3(signature = (rig, levels, joint_limits = None, form = "paper", inverse = None, max_joint_speed = 10.0, bounds = None, orientation_error = "log"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        rig: PyRef<'_, Rig>,
        levels: &Bound<'_, PyAny>,
        joint_limits: Option<PyRef<'_, JointLimits>>,
        form: &str,
        inverse: Option<&Bound<'_, PyAny>>,
        max_joint_speed: f64,
        bounds: Option<PyRef<'_, JointBounds>>,
        orientation_error: &str,
    ) -> PyResult<Controller> {
        let rig = &rig.rig;
        let level_list: Vec<Bound<'_, PyAny>> = levels.extract().map_err(|_| {
            PyTypeError::new_err(
                "levels: expected a list of levels, each a Task or a list of Tasks",
            )
        })?;
        let mut stack_levels = Vec::with_capacity(level_list.len());
        for (l, level) in level_list.iter().enumerate() {
            let tasks: Vec<PyRef<'_, Task>> = if let Ok(task) = level.extract::<PyRef<'_, Task>>() {
                vec![task]
            } else {
                level.extract().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "levels[{l}]: expected a dualarm.Task or a list of them, got {}",
                        arrays::type_name(level)
                    ))
                })?
            };
            let mut resolved = Vec::with_capacity(tasks.len());
            for t in &tasks {
                resolved.push(t.resolve(py, rig)?);
            }
            stack_levels.push(resolved);
        }
        let mut stack = StackConfig::new(stack_levels);
        stack.form = match form {
            "paper" => HierarchyForm::Paper,
            "exact" => HierarchyForm::Exact,
            other => {
                return Err(input_error(format!(
                    "form: '{other}'; the choices are 'paper' and 'exact'"
                )))
            }
        };
        if let Some(inverse) = inverse.filter(|i| !i.is_none()) {
            stack.inverse = read_inverse(inverse)?;
        }
        stack.orientation_error =
            OrientationError::from_name(orientation_error).ok_or_else(|| {
                input_error(format!(
                    "orientation_error: '{orientation_error}'; the choices are 'log' and 'cross'"
                ))
            })?;
        stack.max_joint_speed = max_joint_speed;
        if let Some(limits) = joint_limits {
            stack.joint_limits = Some(limits.resolve(py, rig)?);
        }
        if let Some(bounds) = bounds {
            stack.bounds = Some(bounds.resolve(py, rig)?);
        }
        let controller = LibController::new(rig, stack).map_err(|e| stack_config_error(rig, &e))?;
        Ok(Controller::from_controller(controller))
    }

    /// One control step: joint positions of the whole rig → joint velocities.
    ///
    /// Args:
    ///     q: (dof,) stacked joint positions (rad or m), arms in the rig's order.
    ///     references: new targets before the step, a dict from task name to target: for a pose
    ///         task a (4, 4) pose (`reference_tool_from_tool` or `world_from_tool`) or `(pose,
    ///         twist)` with the feed-forward twist `[v; ω]` (6,) in the task's frame; for a posture
    ///         positions (k,) or `(positions, velocities)`. Tasks not named keep their target.
    ///     out: a preallocated (dof,) float64 C-contiguous writable array to write the command into
    ///         (no allocation); default a new array.
    ///
    /// Returns:
    ///     (qdot, status): the joint velocities (rad/s or m/s; `out` itself when given) and a
    ///     `dualarm.StepStatus`. A non-finite position or a task without a valid target gives a
    ///     zero command and a status that says so, not an exception.
    ///
    /// Raises:
    ///     dualarm.InputError: `q` or `out` of the wrong shape, a reference that is not a pose or
    ///         does not fit its task (that task is then left without a target); TypeError: a
    ///         wrong type or dtype, `out` not writable or not contiguous.
    #[pyo3(signature = (q, references = None, out = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        references: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, StepStatus)> {
        arrays::read_vector(q, "q", &mut self.q)?;
        if let Some(refs) = references.filter(|r| !r.is_none()) {
            let refs = refs.cast::<PyDict>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "references: expected a dict from task name to target, got {}",
                    arrays::type_name(refs)
                ))
            })?;
            for (name, target) in refs.iter() {
                let task = self.task(&name, "references")?;
                self.set(task, &target, true)?;
            }
        }
        let n = self.q.len();
        let (array, status) = match out.filter(|o| !o.is_none()) {
            Some(out) => {
                let array = out.cast::<PyArray1<f64>>().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "out: expected a float64 array of shape ({n},), got {}",
                        arrays::type_name(out)
                    ))
                })?;
                if array.len() != n {
                    return Err(input_error(format!(
                        "out: expected shape ({n},), got shape ({},)",
                        array.len()
                    )));
                }
                if !arrays::is_writeable(array) {
                    return Err(PyTypeError::new_err("out: the array is read-only"));
                }
                // SAFETY: the GIL is held for the whole step and the step does not call into
                // Python, so nothing else reads or writes the array while the slice lives (as
                // in numpy's own C functions with an `out=` argument); `q` was copied before.
                let slice = unsafe { array.as_slice_mut() }.map_err(|_| {
                    PyTypeError::new_err("out: the array must be contiguous and aligned")
                })?;
                let status = self.controller.step(&self.q, slice);
                (out.clone(), status)
            }
            None => {
                let array = PyArray1::<f64>::zeros(py, n, false);
                // SAFETY: a new array no one else holds; the GIL is held for the whole step.
                let slice = unsafe { array.as_slice_mut() }
                    .map_err(|_| PyTypeError::new_err("a new array is contiguous"))?;
                let status = self.controller.step(&self.q, slice);
                (array.into_any(), status)
            }
        };
        let missing_target = if status.outcome == StepOutcome::MissingTarget {
            self.controller
                .missing_target()
                .map(|t| self.task_names[t.0].clone())
        } else {
            None
        };
        Ok((
            array,
            StepStatus {
                status,
                arm_names: Arc::clone(&self.arm_names),
                missing_target,
            },
        ))
    }

    /// Sets the target of task `task` (its name): see `step`'s `references`.
    ///
    /// Raises:
    ///     dualarm.InputError: an unknown task, or a target that does not fit it (the task is then
    ///         left without a target: steps report `"missing_target"` until a valid one is set).
    fn set_target(&mut self, task: &Bound<'_, PyAny>, target: &Bound<'_, PyAny>) -> PyResult<()> {
        let id = self.task(task, "task")?;
        self.set(id, target, false)
    }

    /// The error of task `task` (its name) at the last step: a pose task's six rows
    /// `[position (m); rotation vector (rad)]` in its frame (selected or not), a posture's `q_d − q`.
    fn task_error<'py>(
        &self,
        py: Python<'py>,
        task: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let id = self.task(task, "task")?;
        let error = self.controller.task_error(id).unwrap_or_default();
        Ok(arrays::new_vector(py, error))
    }

    /// Sets the command the acceleration bound of the next step starts from (rad/s or m/s, stacked;
    /// zero when the controller is built: the rig at rest), e.g. the rig's measured velocities when
    /// the controller takes over a moving rig. A failed step sends zero, or under acceleration
    /// bounds each joint's previous command moved towards zero by `a·Δt` (braking), and that is
    /// the next step's previous command.
    /// Without hard bounds it has no effect (the values are still checked).
    ///
    /// Raises:
    ///     dualarm.InputError: `qdot` not of shape (dof,) or not finite; TypeError: a wrong type.
    fn set_previous_command(&mut self, qdot: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut values = vec![0.0; self.controller.dof()];
        arrays::read_vector(qdot, "qdot", &mut values)?;
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(input_error(format!("qdot[{i}] is not finite")));
        }
        self.controller
            .set_previous_command(&values)
            .map_err(|e| input_error(format!("qdot: {e}")))
    }

    /// The joints (stacked indices) that level `level` (from 0) held at an edge of the velocity
    /// box in the last step, in the order it saturated them (as many as that step's
    /// `levels[level].saturated`; at their edge in the command after that level, which a level
    /// below may move back inside): empty without hard bounds, when the command fitted, and after
    /// a failed step.
    ///
    /// Raises:
    ///     dualarm.InputError: no such level.
    fn saturated_joints(&self, level: i64) -> PyResult<Vec<usize>> {
        let count = self.controller.level_count();
        usize::try_from(level)
            .ok()
            .and_then(|l| self.controller.saturated_joints(l))
            .map(<[usize]>::to_vec)
            .ok_or_else(|| {
                input_error(format!(
                    "level {level}: the stack has {count} level{} (from 0)",
                    if count == 1 { "" } else { "s" }
                ))
            })
    }

    /// The box of admissible joint velocities of the last step, `(lower, upper)`, each (dof,)
    /// stacked (rad/s or m/s): the command of that step lies inside it. None without hard bounds.
    /// Before the first step both are zero.
    #[getter]
    fn velocity_box<'py>(&self, py: Python<'py>) -> Option<VectorPair<'py>> {
        self.controller
            .velocity_box()
            .map(|(lower, upper)| (arrays::new_vector(py, lower), arrays::new_vector(py, upper)))
    }

    /// The hard bounds as the controller keeps them, or None: a dict with `period_s` (s),
    /// `latency_periods`, `max_scale_rise_per_s` (1/s; inf for none) and, each (dof,) stacked,
    /// `lower` and `upper` (rad or m; ±inf for none), `max_velocity` (rad/s or m/s; before the cap
    /// of `max_joint_speed`) and `max_acceleration` (rad/s² or m/s²; inf for none).
    #[getter]
    fn hard_bounds<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(bounds) = &self.controller.config().bounds else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("period_s", bounds.period_s)?;
        d.set_item("latency_periods", bounds.latency_periods)?;
        d.set_item("max_scale_rise_per_s", bounds.max_scale_rise_per_s)?;
        let column =
            |f: fn(&LibJointBound) -> f64| -> Vec<f64> { bounds.joints.iter().map(f).collect() };
        d.set_item("lower", arrays::new_vector(py, &column(|b| b.lower)))?;
        d.set_item("upper", arrays::new_vector(py, &column(|b| b.upper)))?;
        d.set_item(
            "max_velocity",
            arrays::new_vector(py, &column(|b| b.max_velocity)),
        )?;
        d.set_item(
            "max_acceleration",
            arrays::new_vector(py, &column(|b| b.max_acceleration)),
        )?;
        Ok(Some(d))
    }

    /// The number of joints of the rig.
    #[getter]
    fn dof(&self) -> usize {
        self.controller.dof()
    }

    /// The task names, levels in order.
    #[getter]
    fn task_names(&self) -> Vec<String> {
        self.task_names.clone()
    }

    /// The number of priority levels.
    #[getter]
    fn level_count(&self) -> usize {
        self.controller.level_count()
    }

    /// The names of the arms whose joint-limit repulsion is promoted (decided at construction).
    #[getter]
    fn promoted(&self) -> Vec<String> {
        self.controller
            .promotion()
            .iter()
            .filter_map(|i| self.arm_names.get(i).cloned())
            .collect()
    }

    /// The promotion by the paper's name for two arms (`P_AB`, `P_IB`, `P_IA`, `I`); for other
    /// rigs the promoted arms' names joined by `+`, or `none`.
    #[getter]
    fn promotion_name(&self) -> String {
        self.controller.promotion_name()
    }

    /// The activation weights w of the last step, stacked (0 for joints without a limit).
    #[getter]
    fn activation_weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let w = self.controller.activation_weights();
        if w.is_empty() {
            arrays::new_vector(py, &vec![0.0; self.controller.dof()])
        } else {
            arrays::new_vector(py, w)
        }
    }

    /// The repulsive velocities q̇⁺ of the last step before any projection, stacked (rad/s).
    #[getter]
    fn repulsive_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self.controller.repulsive_velocity();
        if v.is_empty() {
            arrays::new_vector(py, &vec![0.0; self.controller.dof()])
        } else {
            arrays::new_vector(py, v)
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller({} levels, tasks: {}, dof={})",
            self.controller.level_count(),
            self.task_names.join(", "),
            self.controller.dof()
        )
    }
}

// The literal default of `Controller(max_joint_speed=10.0)` is the library's.
const _: () = assert!(DEFAULT_MAX_JOINT_SPEED == 10.0);

/// A stack the library refuses.
pub fn lib_config_error(error: &LibConfigError) -> PyErr {
    config_error(error.to_string())
}

/// A stack the library refuses for `rig`: a bad joint bound names the arm and the joint.
pub fn stack_config_error(rig: &LibRig, error: &LibConfigError) -> PyErr {
    match error {
        LibConfigError::Bounds(BoundsError::Joint { index, error }) => config_error(format!(
            "bounds: {}: {error}",
            stacked_joint_name(rig, *index)
        )),
        _ => lib_config_error(error),
    }
}

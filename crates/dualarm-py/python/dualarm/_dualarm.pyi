"""Type stubs of the native module dualarm._dualarm (import ``dualarm``).

Conventions: SI units (m, rad, s); twists and Jacobian rows ``[vx, vy, vz, wx, wy, wz]``; a pose
``parent_from_child`` maps child coordinates to parent ones, ``p_parent = R @ p_child + p``.
"""

import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

#: Anything numpy reads as a 1-D or 2-D array of real numbers (float64, integers, float32, lists).
ArrayLike = npt.ArrayLike
#: A float64 array.
FloatArray = npt.NDArray[np.float64]
#: An arm of a rig: its index (negative from the end) or its name.
ArmRef = Union[int, str]
#: A joint of a rig: its stacked index (negative from the end) or ``(arm, joint)``, the joint from
#: 0 within the arm.
JointRef = Union[int, Tuple[ArmRef, int]]
#: Component names: None (all six), ``"x y rz"`` or ``["x", "y", "rz"]`` among x y z rx ry rz.
ComponentsLike = Union[None, str, Sequence[str]]
#: A task's target: for a pose task a (4, 4) pose or ``(pose, twist)``, the twist ``[v; w]`` (6,)
#: in the task's frame; for a posture positions (k,) or ``(positions, velocities)``.
TargetLike = Union[ArrayLike, Tuple[ArrayLike, ArrayLike]]
#: A base pose: None (the world frame), ``[x, y, z, roll, pitch, yaw]`` (m, rad;
#: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``) or a (4, 4) homogeneous transform ``world_from_base``.
PoseLike = Union[None, ArrayLike]

class Error(ValueError):
    """Base of every dualarm error. ``path``: the file concerned, or None; ``key``: the key path
    in it (``joints[2].alpha``), or None."""

    path: Optional[str]
    key: Optional[str]

class ModelError(Error):
    """A model file (DH table in TOML, or URDF) that cannot be read, parsed or built."""

class ScenarioError(Error):
    """A scenario file that cannot be read or validated, or a run that cannot be done."""

class InputError(Error):
    """An argument that does not fit: wrong shape, a non-finite value, a base that is not a rigid
    transform, an unknown arm."""

class ConfigError(Error):
    """A stack of tasks, a joint limit or a controller option that makes no controller."""

class OutputError(Error):
    """An output directory that cannot be replaced by the run (it holds another run, or files that
    are not part of a run, or is a file), or a file of the run that cannot be written."""

class Kinematics:
    """The tool pose and geometric Jacobian of one arm at one configuration, in its base frame."""

    @property
    def position(self) -> FloatArray:
        """(3,) the tool frame's origin in the base frame (m)."""
    @property
    def rotation(self) -> FloatArray:
        """(3, 3) the tool frame's axes (columns) in the base frame: ``base_from_tool``."""
    @property
    def jacobian(self) -> FloatArray:
        """(6, n) rows ``[vx, vy, vz, wx, wy, wz]`` in the base frame, ``v`` of the tool origin
        (m/s, rad/s per unit joint velocity), columns in joint order."""
    @property
    def transform(self) -> FloatArray:
        """(4, 4) homogeneous transform ``base_from_tool`` (m)."""

class Model:
    """An arm: an immutable serial chain from its base frame to its tool frame."""

    @property
    def name(self) -> str:
        """The model's name (the DH table's ``name``, the URDF robot's name)."""
    @property
    def dof(self) -> int:
        """The number of joints n (the length of ``q``)."""
    @property
    def joint_names(self) -> List[str]:
        """The joint names, base to tool."""
    @property
    def joint_kinds(self) -> List[str]:
        """``"revolute"`` (q in rad) or ``"prismatic"`` (q in m) per joint."""
    @property
    def joint_ranges(self) -> FloatArray:
        """(n, 2) ``[lower, upper]`` per joint (rad or m); ``[-inf, inf]`` for a continuous joint."""
    @property
    def max_velocities(self) -> FloatArray:
        """(n,) speed limit per joint from the model (URDF ``<limit velocity>``, DH
        ``max_velocity``), rad/s or m/s; ``inf`` where the model gives none."""
    @property
    def path(self) -> Optional[str]:
        """The file the model was loaded from."""
    def kinematics(self, q: ArrayLike) -> Kinematics:
        """Forward kinematics and the tool's geometric Jacobian at joint positions ``q`` (n,)
        (rad or m). Raises InputError for a wrong shape or a non-finite value, TypeError for a
        wrong dtype."""

class Relative:
    """The pose of one arm's tool frame in a master arm's tool frame and the relative Jacobian
    (eq. 2-4)."""

    @property
    def position(self) -> FloatArray:
        """(3,) ``P_R``: the other tool's origin in the master's tool frame (m)."""
    @property
    def rotation(self) -> FloatArray:
        """(3, 3) ``R_R``: the other tool's axes in the master's tool frame."""
    @property
    def jacobian(self) -> FloatArray:
        """(6, dof) ``J_R`` over the rig's stacked joints, rows ``[v; w]`` in the master's tool
        frame; zero columns for arms not involved."""
    @property
    def transform(self) -> FloatArray:
        """(4, 4) homogeneous transform ``master_tool_from_tool`` (m)."""

class Rig:
    """Arms placed in one world frame; the rig's joint vector stacks theirs in order."""

    def __init__(
        self,
        models: Sequence[Model],
        bases: Optional[Sequence[PoseLike]] = None,
        names: Optional[Sequence[str]] = None,
    ) -> None: ...
    @property
    def dof(self) -> int:
        """The total number of joints."""
    @property
    def names(self) -> List[str]:
        """The arms' names (default ``"a"``, ``"b"``, ...)."""
    @property
    def arm_dofs(self) -> List[int]:
        """Each arm's number of joints."""
    @property
    def offsets(self) -> List[int]:
        """Where each arm's joints start in the stacked joint vector."""
    def joint_index(self, arm: ArmRef, joint: int) -> int:
        """The stacked index of joint ``joint`` (from 0) of ``arm``."""
    def base(self, arm: ArmRef) -> FloatArray:
        """(4, 4) ``world_from_base`` of ``arm`` (m)."""
    def world_from_tool(self, q: ArrayLike, arm: ArmRef) -> FloatArray:
        """(4, 4) pose of ``arm``'s tool in the world at the stacked ``q`` (dof,)."""
    def relative(
        self, q: ArrayLike, arm: Optional[ArmRef] = None, master: Optional[ArmRef] = None
    ) -> Relative:
        """Pose of ``arm``'s tool (default 1) in ``master``'s tool frame (default 0) and ``J_R``
        at the stacked joint positions ``q`` (dof,)."""

class Task:
    """One task of a stack: a relative pose, a tool pose or a posture, with its rows, gains and
    target. Build it with the static methods."""

    @staticmethod
    def relative_pose(
        name: str,
        arm: ArmRef,
        reference: ArmRef,
        components: ComponentsLike = None,
        gain: Union[None, float, ArrayLike] = None,
        target: Optional[TargetLike] = None,
    ) -> "Task":
        """``arm``'s tool pose in ``reference``'s tool frame (eq. 2-4, 8); gain 10/s by default."""
    @staticmethod
    def tool_pose(
        name: str,
        arm: ArmRef,
        components: ComponentsLike = None,
        gain: Union[None, float, ArrayLike] = None,
        target: Optional[TargetLike] = None,
    ) -> "Task":
        """``arm``'s tool pose in the world frame; gain 10/s by default."""
    @staticmethod
    def posture(
        name: str,
        joints: Sequence[JointRef],
        gain: Union[None, float, ArrayLike] = None,
        target: Optional[TargetLike] = None,
    ) -> "Task":
        """The positions of ``joints`` (rad or m); gain 1/s by default."""
    @property
    def name(self) -> str:
        """The task's name, unique in its stack."""
    @property
    def kind(self) -> str:
        """``"relative_pose"``, ``"tool_pose"`` or ``"posture"``."""
    @property
    def components(self) -> List[str]:
        """The rows controlled (pose tasks)."""
    @property
    def gain(self) -> List[float]:
        """K (1/s) per row."""

class JointLimit:
    """The limits of one joint (rad or m) and the repulsion gain h (1/s) of eq. (13)-(15)."""

    def __init__(
        self,
        lower: float,
        upper: float,
        band: Optional[float] = None,
        gain: float = 20.0,
        *,
        lower_threshold: Optional[float] = None,
        upper_threshold: Optional[float] = None,
    ) -> None: ...
    @property
    def lower(self) -> float:
        """q_Lmin."""
    @property
    def upper(self) -> float:
        """q_Lmax."""
    @property
    def lower_threshold(self) -> float:
        """q_Tmin."""
    @property
    def upper_threshold(self) -> float:
        """q_Tmax."""
    @property
    def gain(self) -> float:
        """h (1/s)."""

class JointLimits:
    """The joint-limit repulsion of a stack: which joints, the activation, the promotion."""

    def __init__(
        self,
        limits: Mapping[JointRef, JointLimit],
        activation: str = "smooth",
        priority: Union[None, str, Sequence[ArmRef]] = None,
        promote_to: int = 1,
        own_task_rows: Optional[Mapping[ArmRef, ComponentsLike]] = None,
        target: str = "threshold",
    ) -> None: ...

class JointBound:
    """The hard bounds of one joint, in its variable (rad or m, per second): positions
    ``[lower, upper]`` (``-inf``/``inf`` for none), the speed bound ``max_velocity`` (finite, > 0)
    and the acceleration bound ``max_acceleration`` (> 0; None or ``inf`` for none). Checked when
    put in a :class:`JointBounds` (ConfigError naming the joint and the field)."""

    def __init__(
        self,
        lower: float,
        upper: float,
        max_velocity: float,
        max_acceleration: Optional[float] = None,
    ) -> None: ...
    @property
    def lower(self) -> float:
        """q_min (rad or m)."""
    @property
    def upper(self) -> float:
        """q_max (rad or m)."""
    @property
    def max_velocity(self) -> float:
        """v (rad/s or m/s)."""
    @property
    def max_acceleration(self) -> float:
        """a (rad/s^2 or m/s^2; inf for none)."""

class JointBounds:
    """Hard joint bounds of a stack, kept by saturation in the null space: every joint keeps its
    model's range and the speed bound ``max_velocity`` unless ``joints`` gives it a
    :class:`JointBound` (whose positions narrow the model's range and whose speed replaces
    ``max_velocity``); a model's speed limit (:attr:`Model.max_velocities`) holds in both cases
    (the smaller speed wins); ``period_s`` is the control period Δt (s) the commands are sent at
    (the box keeps ``q + qdot*period_s`` inside); ``latency_periods`` the periods between sending
    a command and the joints moving by it (the position bounds are then kept where the command
    starts to act); ``max_scale_rise_per_s`` how fast a level's scale may rise, per second (None
    or inf: at once), so that a level that was scaled down comes back to its full velocity
    gradually."""

    def __init__(
        self,
        joints: Mapping[JointRef, JointBound],
        period_s: float,
        max_velocity: float = 10.0,
        latency_periods: int = 0,
        max_scale_rise_per_s: Optional[float] = None,
    ) -> None: ...
    @property
    def latency_periods(self) -> int:
        """The periods between sending a command and the joints moving by it."""
    @property
    def max_scale_rise_per_s(self) -> float:
        """How fast a level's scale may rise, per second (inf: at once)."""
    @property
    def period_s(self) -> float:
        """Δt (s)."""
    @property
    def max_velocity(self) -> float:
        """The speed bound of the joints not named (rad/s or m/s)."""

class BoundsStatus:
    """What the hard joint bounds did in one step (read-only)."""

    @property
    def enabled(self) -> bool:
        """Whether the stack has hard bounds."""
    @property
    def active(self) -> bool:
        """Whether saturation in the null space ran (the unbounded command left the box)."""
    @property
    def feasible(self) -> bool:
        """Whether every joint's box was non-empty."""
    @property
    def infeasible_joints(self) -> int:
        """The joints whose box was empty."""
    @property
    def outside_joints(self) -> int:
        """The joints outside their position bounds at this step."""
    @property
    def at_edge(self) -> int:
        """The joints at an edge of their box in the command sent."""
    @property
    def min_scale(self) -> float:
        """The smallest scale over the levels and the term below them (1: all fit)."""
    def as_dict(self) -> Dict[str, Any]:
        """The same as a plain dict."""

class LevelStatus:
    """What one level did in a step."""

    @property
    def rows(self) -> int:
        """The level's task dimension."""
    @property
    def rank(self) -> int:
        """The numerical rank of its Jacobian."""
    @property
    def smallest_singular_value(self) -> float:
        """sigma_min of its Jacobian."""
    @property
    def damping(self) -> float:
        """The damping applied."""
    @property
    def residual(self) -> float:
        """|J qdot - v| for the command written."""
    @property
    def met(self) -> bool:
        """Whether the command meets the level."""
    @property
    def scale(self) -> float:
        """The factor in [0, 1] hard bounds scaled the level's contribution by (1: it fits)."""
    @property
    def saturated(self) -> int:
        """The joints the level holds at an edge of the box (hard bounds)."""
    @property
    def limiting_joint(self) -> Optional[int]:
        """The joint (stacked index) whose edge stopped the level's scale below 1 where no
        saturation could make room for it, or None (hard bounds)."""
    def as_dict(self) -> Dict[str, Any]:
        """The same as a plain dict."""

class StepStatus:
    """What happened in one step (read-only)."""

    @property
    def outcome(self) -> str:
        """``"ok"``, ``"non_finite_input"``, ``"missing_target"``, ``"non_finite_output"`` or
        ``"internal"``."""
    @property
    def ok(self) -> bool:
        """Whether a command was computed."""
    @property
    def levels(self) -> Tuple[LevelStatus, ...]:
        """One per level, highest first."""
    @property
    def all_met(self) -> bool:
        """A command was computed and every level is met."""
    @property
    def critical_joints(self) -> int:
        """Limited joints past a threshold."""
    @property
    def limit_violated(self) -> bool:
        """Whether a limited joint is beyond a limit."""
    @property
    def promoted(self) -> List[str]:
        """The arms whose joint-limit repulsion is promoted."""
    @property
    def velocity_scale(self) -> float:
        """The factor (<= 1) applied for the speed bound."""
    @property
    def missing_target(self) -> Optional[str]:
        """The task without a valid target that stopped the step."""
    @property
    def bounds(self) -> BoundsStatus:
        """What the hard joint bounds did."""
    def as_dict(self) -> Dict[str, Any]:
        """The status as a plain dict (levels and bounds as dicts)."""

class Controller:
    """A strict hierarchy of tasks over a rig; ``step`` maps joint positions to joint velocities."""

    def __init__(
        self,
        rig: Rig,
        levels: Sequence[Union[Task, Sequence[Task]]],
        joint_limits: Optional[JointLimits] = None,
        form: str = "paper",
        inverse: Union[None, str, Mapping[str, Any]] = None,
        max_joint_speed: float = 10.0,
        bounds: Optional[JointBounds] = None,
        orientation_error: str = "log",
    ) -> None: ...
    def step(
        self,
        q: ArrayLike,
        references: Optional[Mapping[str, TargetLike]] = None,
        out: Optional[FloatArray] = None,
    ) -> Tuple[FloatArray, StepStatus]:
        """Joint velocities (dof,) for the stacked positions ``q`` (dof,), after setting the
        targets in ``references``; written into ``out`` when given."""
    def set_target(self, task: str, target: TargetLike) -> None:
        """Sets the target of the task named ``task``."""
    def task_error(self, task: str) -> FloatArray:
        """The error of the task named ``task`` at the last step."""
    def set_previous_command(self, qdot: ArrayLike) -> None:
        """Sets the command (dof,) (rad/s or m/s) the acceleration bound of the next step starts
        from (zero at construction); no effect without hard bounds."""
    def saturated_joints(self, level: int) -> List[int]:
        """The joints (stacked indices) level ``level`` (from 0) held at an edge of the velocity
        box in the last step, in the order it saturated them; raises InputError for no such
        level."""
    @property
    def velocity_box(self) -> Optional[Tuple[FloatArray, FloatArray]]:
        """The box ``(lower, upper)`` (dof,) of admissible joint velocities of the last step
        (rad/s or m/s), or None without hard bounds."""
    @property
    def hard_bounds(self) -> Optional[Dict[str, Any]]:
        """The hard bounds kept, or None: ``period_s``, ``latency_periods``,
        ``max_scale_rise_per_s`` (inf for none) and (dof,) arrays ``lower``, ``upper``,
        ``max_velocity``, ``max_acceleration``."""
    @property
    def dof(self) -> int:
        """The rig's number of joints."""
    @property
    def task_names(self) -> List[str]:
        """The task names, levels in order."""
    @property
    def level_count(self) -> int:
        """The number of levels."""
    @property
    def promoted(self) -> List[str]:
        """The arms whose joint-limit repulsion is promoted."""
    @property
    def promotion_name(self) -> str:
        """``P_AB``, ``P_IB``, ``P_IA`` or ``I`` for two arms."""
    @property
    def activation_weights(self) -> FloatArray:
        """w per joint at the last step (dof,)."""
    @property
    def repulsive_velocity(self) -> FloatArray:
        """qdot+ per joint at the last step (dof,), rad/s."""

class Scenario:
    """A scenario file loaded and validated, for a control loop written in Python."""

    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def path(self) -> str:
        """The scenario file."""
    @property
    def period_s(self) -> float:
        """The control period (s)."""
    @property
    def steps(self) -> int:
        """The number of control periods."""
    @property
    def duration_s(self) -> float:
        """steps * period_s (s)."""
    @property
    def log_every_steps(self) -> int:
        """One log row every this many steps."""
    @property
    def robot(self) -> str:
        """``"ideal"`` or ``"hardware"``."""
    @property
    def initial_q(self) -> FloatArray:
        """(dof,) initial joint positions."""
    @property
    def rig(self) -> Rig:
        """The scenario's rig, arms in the alphabetical order of their names (a new object)."""
    @property
    def master(self) -> str:
        """The master arm's name."""
    @property
    def master_task(self) -> str:
        """The master's tool-pose task, whose target follows ``reference(t)``."""
    @property
    def relative_targets(self) -> Dict[str, FloatArray]:
        """The held arms' relative-pose tasks and their (4, 4) targets, held."""
    @property
    def notes(self) -> List[str]:
        """What the file asks that loads but may not do what was meant, each naming the file, the
        key and its line (``dualarm run``'s ``note:`` lines; warned of as UserWarning on load)."""
    def describe(self) -> str:
        """The scenario in words, as ``dualarm check`` prints it (arms in stacked order, the stack
        level by level, joint limits, hard bounds, claims)."""
    def controller(self) -> Controller:
        """A new controller with the scenario's stack (and hard bounds, if it has them), its
        relative target set."""
    def reference(self, t: float) -> Tuple[FloatArray, FloatArray]:
        """The master's (pose (4, 4), twist (6,)) at time ``t`` (s)."""

def load_scenario(path: Union[str, "os.PathLike[str]"]) -> Scenario:
    """Loads and validates a scenario file without running it; its notes (``Scenario.notes``)
    are warned of as UserWarning."""

def load_model(
    path: Union[str, "os.PathLike[str]"],
    base_link: Optional[str] = None,
    tip_link: Optional[str] = None,
) -> Model:
    """Loads an arm from a DH table (``.toml``) or a URDF (``.urdf``); raises ModelError naming
    the file and key."""

def run_scenario(
    path: Union[str, "os.PathLike[str]"],
    out: Union[None, str, "os.PathLike[str]"] = None,
    force: bool = False,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, Any]:
    """Runs a scenario file to the end, the GIL released; returns the summary (the keys of
    ``summary.json``); with ``out``, writes ``log.csv`` and ``summary.json`` beside it and puts
    them in its place when complete (as ``dualarm run --out``: the directory is replaced as a
    whole, never left mixed). ``progress(done, total)`` is called every 1000 steps and at the
    end; an exception it raises, or KeyboardInterrupt (Ctrl-C, looked for at the same times),
    stops the run and is raised, with ``out`` left as it was. The scenario's notes are warned of
    (UserWarning), as ``load_scenario`` does."""

"""dualarm: cooperative control of robot arms that hold one object, from Python.

The Rust library dualarm behind a thin layer, numpy float64 arrays in and out:

* ``load_model(path, base_link=None, tip_link=None)`` -> :class:`Model`: an arm from a DH table
  (``.toml``) or a URDF; ``model.kinematics(q)`` -> :class:`Kinematics` with ``position`` (3,),
  ``rotation`` (3, 3) and ``jacobian`` (6, n) in the arm's base frame.
* :class:`Rig` ``(models, bases=None, names=None)``: arms placed in one world frame, one stacked
  joint vector; ``rig.relative(q, arm=1, master=0)`` -> :class:`Relative`, the pose of one arm's
  tool in the master's tool frame and the relative Jacobian (eq. 2-4 of the paper).
* A stack of tasks: :class:`Task` (``relative_pose``, ``tool_pose``, ``posture``) in priority
  levels, :class:`JointLimits` of :class:`JointLimit` (eq. 13-18), hard :class:`JointBounds` of
  :class:`JointBound` (position, speed, acceleration; saturation in the null space), a
  :class:`Controller`;
  ``controller.step(q, references=None, out=None)`` -> ``(qdot, status)``, with ``status`` a
  :class:`StepStatus` (``status.as_dict()`` for a plain dict).
* ``run_scenario(path, out=None, force=False)`` -> the summary of a scenario run as a dict (the keys
  of ``summary.json``), the GIL released while it runs; ``load_scenario(path)`` -> :class:`Scenario`
  (its rig, stack, start and references) for a loop written in Python.

Conventions: SI units (m, rad, s); twists and Jacobian rows ordered ``[vx, vy, vz, wx, wy, wz]``
(linear, then angular); a pose ``parent_from_child`` maps coordinates in the child frame to the
parent frame, ``p_parent = rotation @ p_child + position``.

Errors: every exception the package raises for bad input is a :class:`dualarm.Error` (a
``ValueError``): :class:`ModelError`, :class:`ScenarioError`, :class:`ConfigError`,
:class:`InputError`, :class:`OutputError`, whose message names the file and the key path (attributes
``path`` and ``key``) or the task and field; an argument of the wrong type or dtype is a
``TypeError``. Numerical outcomes of a step (a non-finite position, a task without a target) are in
its status, with a zero command, not exceptions.
"""

from ._dualarm import (
    BoundsStatus,
    ConfigError,
    Controller,
    Error,
    InputError,
    JointBound,
    JointBounds,
    JointLimit,
    JointLimits,
    Kinematics,
    LevelStatus,
    Model,
    ModelError,
    OutputError,
    Relative,
    Rig,
    Scenario,
    ScenarioError,
    StepStatus,
    Task,
    load_model,
    load_scenario,
    run_scenario,
    __version__,
)

__all__ = [
    "BoundsStatus",
    "ConfigError",
    "Controller",
    "Error",
    "InputError",
    "JointBound",
    "JointBounds",
    "JointLimit",
    "JointLimits",
    "Kinematics",
    "LevelStatus",
    "Model",
    "ModelError",
    "OutputError",
    "Relative",
    "Rig",
    "Scenario",
    "ScenarioError",
    "StepStatus",
    "Task",
    "load_model",
    "load_scenario",
    "run_scenario",
    "__version__",
]

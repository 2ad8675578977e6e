"""The stack of tasks from Python: the simulator's run reproduced bit for bit by a Python loop, the
paper's stack built by hand equal to the scenario's, the status, `out`, references and errors."""

import math

import numpy as np
import pytest

import dualarm
from conftest import MODELS, SCENARIOS

CASE_B = SCENARIOS / "paper" / "caseB_ideal.toml"
LWR_BASE = [1.48, 0.0, 0.0, 0.0, 0.0, math.pi]


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


def run_log(path, out):
    dualarm.run_scenario(path, out=out)
    with open(out / "log.csv") as f:
        header = f.readline().strip().split(",")
    # The log writes the shortest text that reads back to the same float64: exact.
    return header, np.loadtxt(out / "log.csv", delimiter=",", skiprows=1)


@pytest.fixture(scope="module")
def case_b_log(tmp_path_factory):
    return run_log(CASE_B, tmp_path_factory.mktemp("caseB"))


# Scenarios with ideal robots: the paper's Case B, and stacks of three arms and of an arm's own task.
LOOPED = [
    CASE_B,
    SCENARIOS / "stack" / "three_planar_line.toml",
    SCENARIOS / "stack" / "three_lwr_circle.toml",
    SCENARIOS / "stack" / "two_lwr_b_orientation.toml",
    # Hard joint bounds (saturation in the null space runs in most of their steps).
    SCENARIOS / "paper" / "case3_pib_exact_hard.toml",
    SCENARIOS / "paper" / "caseB_ideal_hard.toml",
]


@pytest.mark.parametrize("path", LOOPED, ids=lambda p: p.stem)
def test_a_python_loop_reproduces_the_simulator_bit_for_bit(path, tmp_path):
    """The scenario's controller, its reference at each step, `q += qdot·Δt`, all from Python:
    every logged joint position and command equals the simulator's."""
    header, log = run_log(path, tmp_path)
    scenario = dualarm.load_scenario(path)
    assert scenario.robot == "ideal"
    controller = scenario.controller()
    rig = scenario.rig
    q_columns = [
        header.index(f"q{name}{j + 1}")
        for name, n in zip(rig.names, rig.arm_dofs)
        for j in range(n)
    ]
    dq_columns = [header.index("d" + header[c]) for c in q_columns]
    logged = {int(round(t / scenario.period_s)): row for t, row in zip(log[:, 0], log)}
    assert len(logged) == scenario.steps // scenario.log_every_steps + 1

    q = scenario.initial_q.copy()
    qdot = np.empty(rig.dof)
    dt = scenario.period_s
    compared = 0
    for k in range(scenario.steps + 1):
        reference = {scenario.master_task: scenario.reference(k * dt)}
        _, status = controller.step(q, reference, out=qdot)
        assert status.ok
        row = logged.get(k)
        if row is not None:
            assert bits(row[q_columns]) == bits(q), f"q at step {k}"
            assert bits(row[dq_columns]) == bits(qdot), f"qdot at step {k}"
            compared += 1
        q += qdot * dt
    assert compared == len(logged)


def paper_stack(rig, relative_target, **options):
    """The paper's eq. (16) for Case B built by hand: the relative pose of B in A's tool frame,
    then A's tool in the world, q_A3's limit of Table 4 promoted to level 2 (P_IB)."""
    levels = [
        [dualarm.Task.relative_pose("relative_b", "b", "a", gain=10.0, target=relative_target)],
        [dualarm.Task.tool_pose("tool_a", "a", gain=10.0)],
    ]
    limits = dualarm.JointLimits(
        {("a", 2): dualarm.JointLimit(0.1, 0.59, band=0.05, gain=20.0)}, priority=["a"]
    )
    return dualarm.Controller(rig, levels, joint_limits=limits, **options)


def test_the_paper_stack_built_by_hand_is_the_scenarios(case_b_log):
    scenario = dualarm.load_scenario(CASE_B)
    jaco = dualarm.load_model(MODELS / "jaco2_j2n6s300.toml")
    lwr = dualarm.load_model(MODELS / "lwr4plus.toml")
    rig = dualarm.Rig([jaco, lwr], bases=[None, LWR_BASE])
    by_hand = paper_stack(rig, scenario.relative_targets["relative_b"])
    from_file = scenario.controller()
    assert by_hand.task_names == from_file.task_names == ["relative_b", "tool_a"]
    assert by_hand.promotion_name == from_file.promotion_name == "P_IB"
    assert by_hand.promoted == ["a"]
    _, log = case_b_log
    rng = np.random.default_rng(1)
    for k in (0, 10, 5000, 40000, 99990):
        reference = {"tool_a": scenario.reference(k * scenario.period_s)}
        q = scenario.initial_q + rng.normal(scale=0.05, size=13)
        a, status_a = by_hand.step(q, reference)
        b, status_b = from_file.step(q, reference)
        assert bits(a) == bits(b)
        assert status_a.as_dict() == status_b.as_dict()


@pytest.fixture()
def pair():
    jaco = dualarm.load_model(MODELS / "jaco2_j2n6s300.toml")
    lwr = dualarm.load_model(MODELS / "lwr4plus.toml")
    rig = dualarm.Rig([jaco, lwr], bases=[None, LWR_BASE])
    scenario = dualarm.load_scenario(CASE_B)
    controller = paper_stack(rig, scenario.relative_targets["relative_b"])
    q = scenario.initial_q
    return rig, controller, q, scenario.reference(0.0)


def test_status_reports_the_levels(pair):
    rig, controller, q, reference = pair
    qdot, status = controller.step(q, {"tool_a": reference})
    assert qdot.shape == (13,) and qdot.dtype == np.float64
    assert status.ok and status.outcome == "ok"
    assert len(status.levels) == 2 == controller.level_count
    first, second = status.levels
    assert first.rows == 6 and first.rank == 6 and first.met
    assert second.rows == 6 and second.smallest_singular_value > 0
    assert status.promoted == ["a"]
    assert 0 < status.velocity_scale <= 1
    d = status.as_dict()
    assert d["outcome"] == "ok" and d["levels"][0]["met"] is True
    assert set(d) == {
        "outcome", "ok", "levels", "all_met", "critical_joints", "limit_violated",
        "promoted", "velocity_scale", "missing_target", "bounds",
    }
    assert set(d["levels"][0]) == {
        "rows", "rank", "smallest_singular_value", "damping", "residual", "met", "scale",
        "saturated", "limiting_joint",
    }
    # Without hard bounds: nothing scaled or held, the bounds' status at its defaults.
    assert first.scale == second.scale == 1.0 and first.saturated == second.saturated == 0
    assert first.limiting_joint is None and d["levels"][0]["limiting_joint"] is None
    assert controller.saturated_joints(0) == controller.saturated_joints(1) == []
    assert d["bounds"] == {
        "enabled": False, "active": False, "feasible": True, "infeasible_joints": 0,
        "outside_joints": 0, "at_edge": 0, "min_scale": 1.0,
    }
    assert controller.velocity_box is None and controller.hard_bounds is None
    assert "StepStatus" in repr(status) and "LevelStatus" in repr(first)
    # The relative task is met: J_R qdot equals its desired velocity K e (the error is ~0 at the
    # start, so J_R qdot ~ 0), checked against the rig's own relative Jacobian.
    j_r = rig.relative(q).jacobian
    assert np.allclose(j_r @ qdot, 10.0 * controller.task_error("relative_b"), atol=1e-9)


def test_out_is_written_in_place_and_returned(pair):
    _, controller, q, reference = pair
    out = np.full(13, np.nan)
    returned, _ = controller.step(q, {"tool_a": reference}, out=out)
    assert returned is out
    fresh, _ = controller.step(q, {"tool_a": reference})
    assert bits(out) == bits(fresh)
    # q itself may be the output buffer: q is read before the command is written.
    q_copy = np.array(q)
    controller.step(q_copy, out=q_copy)
    assert bits(q_copy) == bits(fresh)


@pytest.mark.parametrize(
    "out,error",
    [
        (np.zeros(12), dualarm.InputError),
        (np.zeros((13, 1)), TypeError),
        (np.zeros(13, dtype=np.float32), TypeError),
        (np.zeros(26)[::2], TypeError),
        ([0.0] * 13, TypeError),
    ],
    ids=["short", "2-D", "float32", "strided", "list"],
)
def test_bad_out_arrays_are_refused(pair, out, error):
    _, controller, q, reference = pair
    with pytest.raises(error, match="^out: "):
        controller.step(q, {"tool_a": reference}, out=out)


def test_read_only_out_is_refused(pair):
    _, controller, q, reference = pair
    out = np.zeros(13)
    out.flags.writeable = False
    with pytest.raises(TypeError, match="^out: "):
        controller.step(q, {"tool_a": reference}, out=out)


def test_non_finite_positions_give_a_zero_command_and_say_so(pair):
    _, controller, q, reference = pair
    bad = np.array(q)
    bad[4] = np.nan
    qdot, status = controller.step(bad, {"tool_a": reference})
    assert status.outcome == "non_finite_input" and not status.ok
    assert np.all(qdot == 0.0)


def test_missing_and_refused_targets(pair):
    rig, _, q, reference = pair
    controller = dualarm.Controller(
        rig, [dualarm.Task.relative_pose("hold", "b", "a"), dualarm.Task.tool_pose("path", "a")]
    )
    qdot, status = controller.step(q)
    assert status.outcome == "missing_target" and status.missing_target == "hold"
    assert np.all(qdot == 0.0)
    controller.set_target("hold", rig.relative(q).transform)
    _, status = controller.step(q, {"path": reference})
    assert status.ok
    sheared = np.eye(4)
    sheared[0, 1] = 0.5
    with pytest.raises(dualarm.InputError, match=r"references\['path'\]: the rotation is not"):
        controller.step(q, {"path": sheared})
    # The refused target leaves the task without one.
    _, status = controller.step(q)
    assert status.outcome == "missing_target" and status.missing_target == "path"
    with pytest.raises(dualarm.InputError, match="no task named 'nowhere'; the tasks are: hold, path"):
        controller.step(q, {"nowhere": reference})
    with pytest.raises(dualarm.InputError, match=r"references\['path'\]: expected shape \(4, 4\)"):
        controller.step(q, {"path": np.zeros(6)})
    with pytest.raises(TypeError, match="references: expected a dict"):
        controller.step(q, [reference])


def test_posture_tasks_and_the_exact_form_on_three_arms():
    """The library's three-arm example: B and C held in A's tool frame, A's tool position, then a
    posture of C's first joint; in the exact form the first two levels are met."""
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    rig = dualarm.Rig(
        [planar, planar, planar],
        bases=[None, [2.6, 0, 0, 0, 0, math.pi], [1.3, 2.2, 0, 0, 0, -math.pi / 2]],
    )
    q = np.array([0.3, 0.9, 0.4, -0.3, -0.9, -0.4, 0.2, 0.8, 0.5])
    held = [
        dualarm.Task.relative_pose(f"hold_{a}", a, "a", components="x y rz",
                                   target=rig.relative(q, arm=a).transform)
        for a in ("b", "c")
    ]
    path = dualarm.Task.tool_pose("path", "a", components=["x", "y"],
                                  target=(rig.world_from_tool(q, "a"), [0.01, 0, 0, 0, 0, 0]))
    posture = dualarm.Task.posture("c1", [("c", 0)], gain=2.0, target=[0.0])
    controller = dualarm.Controller(rig, [held, path, posture], form="exact", inverse="exact")
    qdot, status = controller.step(q)
    assert status.ok
    assert [l.rows for l in status.levels] == [6, 2, 1]
    assert status.levels[0].met and status.levels[1].met
    # Level 2: A's tool moves at the feed-forward velocity along x (its error is zero at start).
    h = 1e-7
    moved = rig.world_from_tool(q + h * qdot, "a")[:2, 3]
    here = rig.world_from_tool(q, "a")[:2, 3]
    assert np.allclose((moved - here) / h, [0.01, 0.0], atol=1e-6)
    assert np.allclose(controller.task_error("c1"), [-0.2])


def test_stack_errors_name_the_task_or_field():
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    rig = dualarm.Rig([planar, planar])
    t = dualarm.Task
    with pytest.raises(dualarm.ConfigError, match="two tasks are named 'x'"):
        dualarm.Controller(rig, [t.tool_pose("x", 0), t.tool_pose("x", 1)])
    with pytest.raises(dualarm.ConfigError, match="at least one level"):
        dualarm.Controller(rig, [])
    with pytest.raises(dualarm.ConfigError, match="task 'p': gain\\[1\\] must be finite and >= 0"):
        dualarm.Controller(rig, [t.tool_pose("p", 0, gain=[1, -1, 1, 1, 1, 1])])
    with pytest.raises(dualarm.ConfigError, match="its own tool frame"):
        dualarm.Controller(rig, [t.relative_pose("r", 1, 1)])
    with pytest.raises(dualarm.InputError, match="task 'p': arm: no arm named 'z'"):
        dualarm.Controller(rig, [t.tool_pose("p", "z")])
    with pytest.raises(dualarm.InputError, match=r"task 'q': joints\[0\]: arm 'b' has 3 joints"):
        dualarm.Controller(rig, [t.posture("q", [("b", 3)])])
    with pytest.raises(dualarm.InputError, match="unknown component 'w'"):
        t.tool_pose("p", 0, components="x w")
    with pytest.raises(dualarm.InputError, match="form: 'fast'"):
        dualarm.Controller(rig, [t.tool_pose("p", 0)], form="fast")
    with pytest.raises(dualarm.InputError, match="unknown key 'damping'"):
        dualarm.Controller(rig, [t.tool_pose("p", 0)], inverse={"method": "damped", "damping": 1})
    with pytest.raises(dualarm.ConfigError, match="inverse: threshold"):
        dualarm.Controller(rig, [t.tool_pose("p", 0)], inverse={"method": "damped", "threshold": -1.0})
    with pytest.raises(dualarm.ConfigError, match="max_joint_speed"):
        dualarm.Controller(rig, [t.tool_pose("p", 0)], max_joint_speed=math.inf)
    with pytest.raises(dualarm.ConfigError, match="lower_threshold"):
        dualarm.JointLimit(0.0, 1.0, band=0.6)
    with pytest.raises(dualarm.InputError, match="either band or both"):
        dualarm.JointLimit(0.0, 1.0)
    with pytest.raises(dualarm.ConfigError, match="promote_to = 3"):
        dualarm.Controller(rig, [t.tool_pose("p", 0)],
                           joint_limits=dualarm.JointLimits({0: dualarm.JointLimit(-1, 1, 0.1)},
                                                            promote_to=3))
    with pytest.raises(dualarm.InputError, match="given twice"):
        dualarm.Controller(rig, [t.tool_pose("p", 0)],
                           joint_limits=dualarm.JointLimits({0: dualarm.JointLimit(-1, 1, 0.1),
                                                             ("a", 0): dualarm.JointLimit(-1, 1, 0.1)}))
    with pytest.raises(TypeError, match="levels\\[0\\]"):
        dualarm.Controller(rig, [42])
    with pytest.raises(TypeError):
        dualarm.Controller("rig", [t.tool_pose("p", 0)])


def test_the_comparison_formulas_are_choices(pair):
    """The C++/Eigen comparison's formulas (never the defaults): the cubic activation, the repulsion
    towards the range's centre and the first-order orientation error sin θ·axis."""
    rig, paper, q, reference = pair
    levels = [
        [dualarm.Task.relative_pose("relative_b", "b", "a", gain=10.0,
                                    target=dualarm.load_scenario(CASE_B).relative_targets["relative_b"])],
        [dualarm.Task.tool_pose("tool_a", "a", gain=10.0)],
    ]
    limits = dualarm.JointLimits(
        {("a", 2): dualarm.JointLimit(0.1, 0.59, band=0.05, gain=20.0)}, priority=["a"],
        activation="cubic", target="centre",
    )
    cpp = dualarm.Controller(rig, levels, joint_limits=limits, orientation_error="cross")
    q = np.array(q, dtype=np.float64)
    q[2] = 0.12  # α = 0.02 inside the band β = 0.05: t = 0.6, w = t²(3 − 2t) = 0.648
    tilted = {"tool_a": reference}
    paper.step(q, tilted)
    cpp.step(q, tilted)
    assert cpp.activation_weights[2] == pytest.approx(0.648, abs=1e-12)
    assert cpp.repulsive_velocity[2] == pytest.approx(20.0 * 0.648 * (0.345 - 0.12), abs=1e-12)
    assert paper.repulsive_velocity[2] == pytest.approx(
        20.0 * paper.activation_weights[2] * (0.15 - 0.12), abs=1e-12)
    for task in ("relative_b", "tool_a"):
        log, cross = paper.task_error(task)[3:], cpp.task_error(task)[3:]
        angle = np.linalg.norm(log)
        assert angle > 1e-6
        assert np.allclose(cross, math.sin(angle) * log / angle, atol=1e-12)
    with pytest.raises(dualarm.InputError, match="the choices are 'smooth', 'binary' and 'cubic'"):
        dualarm.JointLimits({0: dualarm.JointLimit(-1, 1, 0.1)}, activation="tanh")
    with pytest.raises(dualarm.InputError, match="joint_limits.target: 'middle'"):
        dualarm.JointLimits({0: dualarm.JointLimit(-1, 1, 0.1)}, target="middle")
    with pytest.raises(dualarm.InputError, match="orientation_error: 'quat'"):
        dualarm.Controller(rig, levels, orientation_error="quat")

"""Hard joint bounds from Python: Case III's stack built by hand with `dualarm.JointBounds` equals the
scenario's bit for bit over the whole run; the soft repulsion alone crosses a limit, the bounds
never let a position or speed bound be crossed; the status (BoundsStatus, LevelStatus.scale and
saturated) against the simulator's summary and the box; acceleration bounds and the previous
command; a joint outside its bounds; bad bounds named by arm, joint and field."""

import math

import numpy as np
import pytest

import dualarm
from conftest import MODELS, SCENARIOS

SOFT = SCENARIOS / "paper" / "case3_pib_exact.toml"
HARD = SCENARIOS / "paper" / "case3_pib_exact_hard.toml"
# Stacked indices of the limited joints: q_A2 and q_B1 (Table 1).
Q_A2, Q_B1 = 1, 3


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


def case3_stack(scenario, bounds=None):
    """Case III with P_IB in the exact form, built by hand as the scenario builds it (eq. 16-18):
    B held in A's tool frame on x, y, rz, then A's tool on x, y, rz, Table 1's limits with A's
    repulsion promoted to level 2, B's projector on x, y."""
    levels = [
        [dualarm.Task.relative_pose("relative_b", "b", "a", components="x y rz", gain=10.0,
                                    target=scenario.relative_targets["relative_b"])],
        [dualarm.Task.tool_pose("tool_a", "a", components="x y rz", gain=10.0)],
    ]
    limits = dualarm.JointLimits(
        {
            ("a", 1): dualarm.JointLimit(-1.7, 3.14, band=0.2, gain=20.0),
            ("b", 0): dualarm.JointLimit(-0.7, 3.14, band=0.2, gain=20.0),
        },
        priority=["a"],
        own_task_rows={"a": "x y rz", "b": "x y"},
    )
    return dualarm.Controller(
        scenario.rig, levels, joint_limits=limits, form="exact",
        inverse={"method": "damped", "threshold": 0.04, "max_damping": 0.04}, bounds=bounds,
    )


def table1_bounds(period_s, **acceleration):
    """The scenario's hard bounds: Table 1's limits as position bounds, 10 rad/s everywhere."""
    return dualarm.JointBounds(
        {
            ("a", 1): dualarm.JointBound(-1.7, 3.14, 10.0, **acceleration),
            ("b", 0): dualarm.JointBound(lower=-0.7, upper=3.14, max_velocity=10.0, **acceleration),
        },
        period_s=period_s,
    )


def run(scenario, controller, twin=None, steps=None):
    """The ideal robot in Python, `q += qdot·Δt`: positions, commands, boxes and statuses per step.
    With `twin`, a second controller stepped on the same states must give the same command and
    status bit for bit."""
    dt = scenario.period_s
    steps = scenario.steps if steps is None else steps
    n = scenario.rig.dof
    qs = np.empty((steps + 1, n))
    qdots = np.empty((steps + 1, n))
    lower = np.empty((steps + 1, n))
    upper = np.empty((steps + 1, n))
    statuses = []
    q = scenario.initial_q.copy()
    qdot = np.empty(n)
    for k in range(steps + 1):
        reference = {scenario.master_task: scenario.reference(k * dt)}
        _, status = controller.step(q, reference, out=qdot)
        assert status.ok, f"step {k}: {status.outcome}"
        if twin is not None:
            other, other_status = twin.step(q, reference)
            assert bits(other) == bits(qdot), f"qdot at step {k}"
            assert other_status.as_dict() == status.as_dict(), f"status at step {k}"
        box = controller.velocity_box
        if box is not None:
            lower[k], upper[k] = box
        qs[k] = q
        qdots[k] = qdot
        statuses.append(status)
        q += qdot * dt
    return qs, qdots, (lower, upper), statuses


@pytest.fixture(scope="module")
def hard_run():
    """The shipped hard scenario's controller driving the loop, the stack built by hand with
    `dualarm.JointBounds` stepped beside it (equal bit for bit at every step)."""
    scenario = dualarm.load_scenario(HARD)
    from_file = scenario.controller()
    by_hand = case3_stack(scenario, table1_bounds(scenario.period_s))
    assert by_hand.task_names == from_file.task_names
    assert by_hand.promotion_name == from_file.promotion_name == "P_IB"
    kept = from_file.hard_bounds
    for key, value in by_hand.hard_bounds.items():
        assert bits(value) == bits(kept[key]), key
    return scenario, from_file, run(scenario, from_file, twin=by_hand)


def test_the_soft_repulsion_alone_crosses_a_limit_and_the_bounds_cross_none(hard_run):
    scenario, controller, (qs, qdots, (lower, upper), statuses) = hard_run
    # Without bounds (the paper's Case III, P_IB, exact form): q_B1 goes beyond -0.7 rad.
    soft_scenario = dualarm.load_scenario(SOFT)
    soft = case3_stack(soft_scenario)
    assert soft.hard_bounds is None and soft.velocity_box is None
    soft_qs, soft_qdots, _, soft_statuses = run(soft_scenario, soft)
    assert soft_qs[:, Q_B1].min() < -0.7 - 0.1
    assert any(s.limit_violated for s in soft_statuses)
    assert all(not s.bounds.enabled and s.bounds.min_scale == 1.0 for s in soft_statuses)
    # With them: every position, including the one after the last command, and every speed kept.
    bounds = controller.hard_bounds
    final = qs[-1] + qdots[-1] * scenario.period_s
    for q in (qs, final[None, :]):
        assert np.all(q >= bounds["lower"]) and np.all(q <= bounds["upper"])
    assert np.all(np.abs(qdots) <= bounds["max_velocity"])
    assert qs[:, Q_B1].min() >= -0.7 and qs[:, Q_A2].min() >= -1.7
    # The bound is reached: without it the joint would cross, with it it rests on it.
    assert qs[:, Q_B1].min() < -0.7 + 1e-3
    assert not any(s.limit_violated for s in statuses)
    # Every command lies in its step's box.
    assert np.all(qdots >= lower) and np.all(qdots <= upper)


def test_the_status_matches_the_simulators_summary_and_the_box(hard_run):
    scenario, _, (qs, qdots, (lower, upper), statuses) = hard_run
    summary = dualarm.run_scenario(HARD)
    assert summary["hard_bounds"] is True
    levels = [[s.levels[i] for s in statuses] for i in range(2)]
    for i, level in enumerate(summary["levels"]):
        scales = [l.scale for l in levels[i]]
        assert min(scales) == level["min_scale"]
        assert sum(s < 1.0 for s in scales) == level["steps_scaled"]
    assert summary["levels"][1]["steps_scaled"] > 1000  # the bounds did scale the path task
    active = sum(s.bounds.active for s in statuses)
    assert active * scenario.period_s == summary["time_saturated_s"]
    assert np.abs(qdots).max() == summary["max_joint_velocity_rad_s"]
    for k, s in enumerate(statuses):
        b = s.bounds
        assert b.enabled and b.feasible and b.infeasible_joints == 0 and b.outside_joints == 0
        assert s.velocity_scale == 1.0
        scales = [l.scale for l in s.levels]
        assert all(0.0 <= x <= 1.0 for x in scales)
        assert b.min_scale <= min(scales)
        if not b.active:
            # The unbounded command fits: sent as it is, nothing scaled or held.
            assert b.min_scale == 1.0 and scales == [1.0, 1.0]
            assert all(l.saturated == 0 for l in s.levels)
        if min(scales) < 1.0:
            assert b.active
        # at_edge: the joints of the command on an edge of the box, counted here from the box.
        at_edge = int(np.count_nonzero((qdots[k] <= lower[k]) | (qdots[k] >= upper[k])))
        assert b.at_edge == at_edge, k
        d = s.as_dict()
        assert d["bounds"] == b.as_dict()
        assert [l["scale"] for l in d["levels"]] == scales
        assert [l["saturated"] for l in d["levels"]] == [l.saturated for l in s.levels]
    # When the path task is scaled, q_B1 rests on its bound: its command is the box's lower end
    # (up to rounding: the library counts `at_edge` and `saturated` by exact comparison, and here
    # the command stays ~6e-13 rad/s inside, so both are 0 in this run).
    scaled = np.array([s.levels[1].scale < 1.0 for s in statuses])
    assert np.all(np.abs(qdots[scaled, Q_B1] - lower[scaled, Q_B1]) < 1e-11)
    after = qs[scaled, Q_B1] + qdots[scaled, Q_B1] * scenario.period_s
    assert np.all(np.abs(after + 0.7) < 1e-12)
    assert "BoundsStatus(enabled=True" in repr(statuses[-1].bounds)


def test_saturation_in_the_null_space_beats_uniform_scaling():
    """An LWR's tool position (3 rows, 7 joints) toward a far target under a 0.3 rad/s speed bound:
    SNS holds joints at the speed bound and moves the tool along the desired velocity further
    than scaling the whole unbounded command would (the level's scale, checked on J·q̇ = s·v)."""
    lwr = dualarm.load_model(MODELS / "lwr4plus.toml")
    rig = dualarm.Rig([lwr])
    q = np.array([0.3, 0.5, -0.2, -1.2, 0.4, 0.6, 0.1])
    target = rig.world_from_tool(q, 0).copy()
    target[:3, 3] += [0.3, -0.2, 0.1]
    jacobian = lwr.kinematics(q).jacobian[:3]  # the base is the world frame
    for form in ("paper", "exact"):
        def controller(**bounds):
            task = dualarm.Task.tool_pose("tool", 0, components="x y z", target=target)
            return dualarm.Controller(rig, [task], form=form, **bounds)

        free, _ = controller().step(q)
        desired = jacobian @ free  # v = K·e, met by the unbounded command
        bounded = controller(bounds=dualarm.JointBounds({}, 0.001, max_velocity=0.3))
        qdot, status = bounded.step(q)
        level, b = status.levels[0], status.bounds
        uniform = 0.3 / np.abs(free).max()
        assert b.active and not level.met and level.saturated >= 1
        assert b.min_scale == level.scale and uniform < level.scale < 1.0
        assert np.abs(qdot).max() <= 0.3
        assert np.allclose(jacobian @ qdot, level.scale * desired, atol=1e-9)
        lo, hi = bounded.velocity_box
        near_edge = np.count_nonzero(np.minimum(qdot - lo, hi - qdot) < 1e-12)
        assert near_edge >= level.saturated
        assert b.at_edge == np.count_nonzero((qdot <= lo) | (qdot >= hi))
        # Which joints it holds: as many, each at its speed bound in the command.
        held = bounded.saturated_joints(0)
        assert len(held) == level.saturated == len(set(held))
        assert all(abs(abs(qdot[j]) - 0.3) < 1e-9 for j in held)
        assert level.as_dict()["limiting_joint"] == level.limiting_joint
        for level in (1, -1):
            with pytest.raises(dualarm.InputError, match=f"level {level}: the stack has 1 level "):
                bounded.saturated_joints(level)
        assert controller().saturated_joints(0) == []


def test_acceleration_bounds_and_the_previous_command():
    """With a ≤ 2 rad/s² on the limited joints no command changes by more than a·Δt from the one
    before, from rest at the start (or from the command given to `set_previous_command`), a failed
    step's braking included."""
    scenario = dualarm.load_scenario(HARD)
    dt = scenario.period_s
    a = 2.0
    controller = case3_stack(scenario, table1_bounds(dt, max_acceleration=a))
    assert list(controller.hard_bounds["max_acceleration"]) == [
        math.inf, a, math.inf, a, math.inf, math.inf
    ]
    qs, qdots, (lower, upper), statuses = run(scenario, controller, steps=30000)
    changes = np.abs(np.diff(np.vstack([np.zeros(6), qdots]), axis=0))
    step = a * dt
    assert changes[:, [Q_A2, Q_B1]].max() <= step * (1 + 1e-12)
    assert np.all(qdots >= lower) and np.all(qdots <= upper)
    assert np.all(qs[:, Q_B1] >= -0.7) and all(s.bounds.feasible for s in statuses)
    # The limit on the change bites: the unbounded first command of q_A2 or q_B1 moves faster.
    free = case3_stack(scenario, table1_bounds(dt))
    first, _ = free.step(scenario.initial_q, {"tool_a": scenario.reference(0.0)})
    assert np.abs(first[[Q_A2, Q_B1]]).max() > step

    # The previous command sets the acceleration box of the next step.
    previous = np.array([0.0, 0.05, 0.0, -0.05, 0.0, 0.0])
    controller.set_previous_command(previous)
    qdot, status = controller.step(qs[100], {"tool_a": scenario.reference(0.1)})
    assert status.ok
    lo, hi = controller.velocity_box
    for j in (Q_A2, Q_B1):
        assert lo[j] >= previous[j] - step - 1e-15 and hi[j] <= previous[j] + step + 1e-15
        assert abs(qdot[j] - previous[j]) <= step * (1 + 1e-12)
    # A failed step brakes: the joints with an acceleration bound move towards zero by a·Δt, the
    # others stop; the next step starts from that command.
    before = qdot.copy()
    braking, status = controller.step(np.full(6, np.nan))
    assert status.outcome == "non_finite_input"
    expected = np.zeros(6)
    for j in (Q_A2, Q_B1):
        expected[j] = before[j] - np.clip(before[j], -step, step)
    assert bits(braking) == bits(expected)
    qdot, _ = controller.step(qs[100], {"tool_a": scenario.reference(0.1)})
    assert np.abs(qdot[[Q_A2, Q_B1]] - braking[[Q_A2, Q_B1]]).max() <= step * (1 + 1e-12)


def test_a_joint_outside_its_bounds_is_brought_back_and_the_status_says_so():
    scenario = dualarm.load_scenario(HARD)
    dt = scenario.period_s
    q = scenario.initial_q.copy()
    q[Q_B1] = -0.75  # 0.05 rad below q_B1's bound
    reference = {"tool_a": scenario.reference(0.0)}
    controller = case3_stack(scenario, table1_bounds(dt))
    qdot, status = controller.step(q, reference)
    b = status.bounds
    assert status.ok and b.outside_joints == 1 and b.feasible and b.active
    # Back at no more than the speed bound, and never further out.
    lo, hi = controller.velocity_box
    assert lo[Q_B1] == min((-0.7 - q[Q_B1]) / dt, 10.0) == hi[Q_B1] == 10.0
    assert qdot[Q_B1] == 10.0
    # With an acceleration bound from rest it cannot return at once: the box is empty, the joint
    # gets the nearest admissible velocity (a·Δt back) and the status says so.
    accel = case3_stack(scenario, table1_bounds(dt, max_acceleration=5.0))
    qdot, status = accel.step(q, reference)
    b = status.bounds
    assert status.ok and not b.feasible and b.infeasible_joints == 1 and b.outside_joints == 1
    assert qdot[Q_B1] == pytest.approx(5.0 * dt, rel=1e-12)


def test_the_models_ranges_are_bounds_and_entries_narrow_them():
    lwr = dualarm.load_model(MODELS / "lwr4plus.toml")
    rig = dualarm.Rig([lwr, lwr], bases=[None, [1.5, 0, 0, 0, 0, math.pi]])
    ranges = np.vstack([lwr.joint_ranges, lwr.joint_ranges])
    task = dualarm.Task.posture("rest", list(range(14)), target=np.zeros(14))
    bounds = dualarm.JointBounds({("b", 1): dualarm.JointBound(-1.0, math.inf, 2.0, 30.0)}, 0.004,
                                 max_velocity=1.5)
    assert (bounds.period_s, bounds.max_velocity) == (0.004, 1.5)
    kept = dualarm.Controller(rig, [task], bounds=bounds, max_joint_speed=1.8).hard_bounds
    assert kept["period_s"] == 0.004
    expected_lower = ranges[:, 0].copy()
    expected_lower[8] = -1.0
    assert bits(kept["lower"]) == bits(expected_lower)
    assert bits(kept["upper"]) == bits(ranges[:, 1])
    # The entry's 2.0 rad/s replaces 1.5 but not the model's speed limit: A2 of the LWR 4+ turns at
    # most 110 deg/s = 1.92 rad/s (Model.max_velocities); every other limit lies above 1.5.
    assert lwr.max_velocities[1] == pytest.approx(math.radians(110), rel=1e-15)
    assert np.all(lwr.max_velocities > 1.5)
    assert list(kept["max_velocity"]) == [1.5] * 8 + [lwr.max_velocities[1]] + [1.5] * 5
    assert list(kept["max_acceleration"]) == [math.inf] * 8 + [30.0] + [math.inf] * 5
    # The stack's max_joint_speed caps every speed bound in the box.
    controller = dualarm.Controller(rig, [task], bounds=bounds, max_joint_speed=1.8)
    q = np.full(14, 0.5)
    controller.step(q)
    lo, hi = controller.velocity_box
    # Joint 8 from rest: a·Δt; joint 0: its own speed bound (below the cap).
    assert (lo[8], hi[8]) == (-30.0 * 0.004, 30.0 * 0.004)
    assert (lo[0], hi[0]) == (-1.5, 1.5)


def test_bad_bounds_name_the_arm_joint_and_field():
    planar = dualarm.load_model(SCENARIOS / "paper" / "models" / "planar3r_short.toml")
    lwr = dualarm.load_model(MODELS / "lwr4plus.toml")
    rig = dualarm.Rig([planar, planar])
    levels = [dualarm.Task.posture("p", [0], target=[0.0])]
    B, JB = dualarm.JointBound, dualarm.JointBounds
    cases = [
        ({("b", 1): B(-1.0, 1.0, -2.0)}, 0.001, r"bounds\[\('b', 1\)\]: max_velocity must be finite and > 0, got -2"),
        ({("b", 1): B(-1.0, 1.0, math.inf)}, 0.001, r"bounds\[\('b', 1\)\]: max_velocity must be finite"),
        ({("a", 0): B(1.0, -1.0, 1.0)}, 0.001, r"bounds\[\('a', 0\)\]: upper must be at least lower, got -1"),
        ({4: B(math.nan, 1.0, 1.0)}, 0.001, r"bounds\[4\]: lower must be a number or -inf, got NaN"),
        ({4: B(-1.0, -math.inf, 1.0)}, 0.001, r"bounds\[4\]: upper must be a number or \+inf"),
        ({4: B(-1.0, 1.0, 1.0, 0.0)}, 0.001, r"bounds\[4\]: max_acceleration must be > 0 \(inf for none\), got 0"),
        ({}, 0.0, r"^bounds: period_s must be finite and > 0, got 0"),
        ({}, math.nan, r"^bounds: period_s must be finite and > 0, got NaN"),
    ]
    for joints, period, message in cases:
        with pytest.raises(dualarm.ConfigError, match=message):
            JB(joints, period)
    with pytest.raises(dualarm.ConfigError, match=r"^bounds: max_velocity must be finite and > 0"):
        JB({}, 0.001, max_velocity=0.0)
    with pytest.raises(dualarm.ConfigError, match=r"^bounds: latency_periods must be at most 100, got 101"):
        JB({}, 0.001, latency_periods=101)
    with pytest.raises(OverflowError):
        JB({}, 0.001, latency_periods=-1)
    for rise in (0.0, -1.0, math.nan):
        with pytest.raises(dualarm.ConfigError, match=r"^bounds: max_scale_rise_per_s must be > 0"):
            JB({}, 0.001, max_scale_rise_per_s=rise)
    with pytest.raises(TypeError, match=r"bounds\[\('a', 0\)\]: expected a dualarm.JointBound, got tuple"):
        JB({("a", 0): (-1.0, 1.0, 1.0)}, 0.001)
    # Joints are resolved against the rig when the controller is built.
    with pytest.raises(dualarm.InputError, match=r"bounds\[\('c', 0\)\]: no arm named 'c'"):
        dualarm.Controller(rig, levels, bounds=JB({("c", 0): B(-1, 1, 1)}, 0.001))
    with pytest.raises(dualarm.InputError, match=r"bounds\[\('b', 3\)\]: arm 'b' has 3 joints"):
        dualarm.Controller(rig, levels, bounds=JB({("b", 3): B(-1, 1, 1)}, 0.001))
    with pytest.raises(dualarm.InputError, match=r"arm 'b' joint 1 \(stacked joint 4\) is given twice"):
        dualarm.Controller(rig, levels, bounds=JB({("b", 1): B(-1, 1, 1), 4: B(-1, 1, 1)}, 0.001))
    # A position bound that does not meet the model's range: the arm, joint and range named.
    lwr_rig = dualarm.Rig([lwr, lwr])
    with pytest.raises(dualarm.ConfigError, match=(
        r"^bounds: arm 'b' joint 2 \(stacked joint 9\): \[3\.5, 4\] does not meet the model's "
        r"range \[-2\.96\d*, 2\.96\d*\] of this joint"
    )):
        dualarm.Controller(lwr_rig, levels, bounds=JB({("b", 2): B(3.5, 4.0, 1.0)}, 0.001))
    with pytest.raises(TypeError):
        dualarm.Controller(rig, levels, bounds={("a", 0): B(-1, 1, 1)})


def test_set_previous_command_checks_its_argument():
    planar = dualarm.load_model(SCENARIOS / "paper" / "models" / "planar3r_short.toml")
    rig = dualarm.Rig([planar, planar])
    levels = [dualarm.Task.posture("p", [0], target=[0.0])]
    bounded = dualarm.Controller(rig, levels, bounds=dualarm.JointBounds({}, 0.001))
    free = dualarm.Controller(rig, levels)
    for controller in (bounded, free):
        with pytest.raises(dualarm.InputError, match=r"^qdot: expected shape \(6,\), got shape \(5,\)"):
            controller.set_previous_command(np.zeros(5))
        with pytest.raises(dualarm.InputError, match=r"^qdot\[2\] is not finite"):
            controller.set_previous_command([0, 0, math.inf, 0, 0, 0])
        with pytest.raises(TypeError):
            controller.set_previous_command("fast")
        controller.set_previous_command(np.zeros(6))
    # Before any step the box is zero; without bounds there is none.
    assert [list(v) for v in bounded.velocity_box] == [[0.0] * 6, [0.0] * 6]
    assert free.velocity_box is None and free.hard_bounds is None
    # Unbounded continuous joints (the planar models have no range): only the speed bound.
    kept = bounded.hard_bounds
    assert np.all(kept["lower"] == -math.inf) and np.all(kept["upper"] == math.inf)
    assert np.all(kept["max_velocity"] == 10.0) and np.all(kept["max_acceleration"] == math.inf)


def test_with_its_latency_a_delayed_joint_stops_at_its_bound():
    """A robot that moves by each command two periods after it is sent, its joint q_A2 driven into
    its bound: at the measured position the bound is crossed, with `latency_periods=2` it is not."""
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    rig = dualarm.Rig([planar, planar], bases=[None, [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    q0 = np.array([0.3, 1.2, -0.6, 0.3, 1.2, -0.6])
    beyond = {}
    for latency in (0, 2):
        bounds = dualarm.JointBounds(
            {("a", 1): dualarm.JointBound(-3.0, 1.3, 1.0)}, period_s=0.01, latency_periods=latency
        )
        assert bounds.latency_periods == latency
        assert f"latency_periods={latency}" in repr(bounds)
        task = dualarm.Task.posture("posture_a", [0, 1, 2], target=[0.3, 1.6, -0.6], gain=10.0)
        controller = dualarm.Controller(rig, [task], bounds=bounds)
        q = q0.copy()
        in_flight = [np.zeros(6), np.zeros(6)]
        worst = -math.inf
        for k in range(300):
            qdot, status = controller.step(q)
            assert status.ok, f"step {k}: {status.outcome}"
            in_flight.append(qdot.copy())
            q = q + in_flight.pop(0) * 0.01
            worst = max(worst, q[1] - 1.3)
        beyond[latency] = worst
    assert beyond[0] > 1e-3, beyond
    assert -1e-3 < beyond[2] <= 1e-12, beyond


def test_a_scaled_level_comes_back_no_faster_than_its_rise_limit():
    """A joint held at its bound scales the posture level down; once the target moves back inside
    the level returns to full scale within a few periods without a rise limit (by a third in one
    period), and by at most r*dt a period with `max_scale_rise_per_s=r`, the command inside the box
    all the way."""
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    rig = dualarm.Rig([planar, planar], bases=[None, [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    q0 = np.array([0.3, 1.2, -0.6, 0.3, 1.2, -0.6])
    dt, rise = 0.01, 2.0
    largest_rise = {}
    for limit in (math.inf, rise):
        bounds = dualarm.JointBounds(
            {("a", 1): dualarm.JointBound(-3.0, 1.3, 1.0)}, period_s=dt, max_scale_rise_per_s=limit
        )
        assert bounds.max_scale_rise_per_s == limit
        assert f"max_scale_rise_per_s={limit:g}" in repr(bounds)
        # Both of arm a's first joints at once: past the bound of q_a1 (scaled), then back inside.
        far = dualarm.Task.posture("far", [0, 1], target=[0.6, 1.6], gain=10.0)
        controller = dualarm.Controller(rig, [far], bounds=bounds)
        kept = controller.hard_bounds
        assert kept["max_scale_rise_per_s"] == limit and kept["latency_periods"] == 0
        q = q0.copy()
        previous, worst, scaled = 1.0, 0.0, False
        for k in range(200):
            if k == 100:
                controller.set_target("far", [0.6, 1.0])
            qdot, status = controller.step(q)
            assert status.ok, f"step {k}: {status.outcome}"
            lower, upper = controller.velocity_box
            assert np.all(qdot >= lower) and np.all(qdot <= upper), f"step {k}"
            scale = status.levels[0].scale
            scaled = scaled or scale < 0.5
            worst = max(worst, scale - previous)
            previous = scale
            q = q + qdot * dt
        assert scaled and previous == 1.0, (limit, previous)
        largest_rise[limit] = worst
    assert largest_rise[math.inf] > 10 * rise * dt, largest_rise
    assert largest_rise[rise] <= rise * dt + 1e-12, largest_rise

"""The example examples/case_b.py: its circle is the scenario's reference, and its loop gives
Case B's results (the simulator's, and the paper's claims: relative pose kept, q_A3 kept)."""

import importlib.util
import math

import numpy as np
import pytest

import dualarm
from conftest import REPO, SCENARIOS

CASE_B = SCENARIOS / "paper" / "caseB_ideal.toml"


@pytest.fixture(scope="module")
def case_b():
    spec = importlib.util.spec_from_file_location(
        "case_b", REPO / "crates" / "dualarm-py" / "examples" / "case_b.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_examples_circle_is_the_scenarios_reference(case_b):
    rig, _, q0 = case_b.build()
    scenario = dualarm.load_scenario(CASE_B)
    start = rig.world_from_tool(q0, "a")
    for t in np.linspace(0.0, 100.0, 401):
        pose, twist = case_b.circle(start, t)
        expected_pose, expected_twist = scenario.reference(t)
        assert np.allclose(pose, expected_pose, rtol=0, atol=1e-15), t
        assert np.allclose(twist, expected_twist, rtol=0, atol=1e-15), t
    assert np.allclose(rig.relative(q0).transform, scenario.relative_targets["relative_b"], atol=1e-12)


def test_the_examples_loop_gives_case_b(case_b):
    times, relative_error, q_a3, _ = case_b.run(100.0)
    assert len(times) == 100_001 and math.isclose(times[-1], 100.0)
    summary = dualarm.run_scenario(CASE_B)
    # The paper's claims for Case B: the relative pose is kept, q_A3 stays below its limit.
    assert relative_error.max() < 1e-6
    assert q_a3.max() < case_b.Q_A3_LIMITS[1]
    # And the simulator's figures (the example holds the start's relative pose, which differs from
    # the scenario's desired one by 1e-16 m).
    assert relative_error.max() == pytest.approx(summary["max_relative_position_error_m"], rel=1e-6)
    (limit,) = summary["joint_limits"]
    assert q_a3.max() == pytest.approx(limit["max_q_rad"], abs=1e-12)

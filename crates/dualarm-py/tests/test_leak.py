"""A 1 kHz control loop of 10 000 steps from Python leaks nothing: the process's resident memory and
the memory Python traces (objects and numpy buffers) are the same before and after, and the input
arrays' reference counts do not grow."""

import gc
import os
import sys
import tracemalloc

import numpy as np

import dualarm
from conftest import MODELS, SCENARIOS

STEPS = 10_000


def resident_bytes():
    """The resident set size (Linux: /proc/self/statm); None elsewhere."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
    except OSError:
        return None
    return pages * os.sysconf("SC_PAGE_SIZE")


def control_loop(scenario, controller, rig, lwr, q, steps):
    """Case B's loop as a user writes it: the reference, a step written into a preallocated
    array, the status read, the kinematics of one arm and the relative kinematics, then the ideal
    robot's `q += qdot·Δt`."""
    qdot = np.empty_like(q)
    dt = scenario.period_s
    total = 0.0
    for k in range(steps):
        reference = {scenario.master_task: scenario.reference(k * dt)}
        _, status = controller.step(q, reference, out=qdot)
        total += status.levels[0].residual + status.as_dict()["velocity_scale"]
        total += lwr.kinematics(q[6:]).jacobian[0, 0] + rig.relative(q).jacobian[0, 0]
        q += qdot * dt
    return total


def test_ten_thousand_steps_at_1_khz_leak_nothing():
    scenario = dualarm.load_scenario(SCENARIOS / "paper" / "caseB_ideal.toml")
    controller = scenario.controller()
    rig = scenario.rig
    lwr = dualarm.load_model(MODELS / "lwr4plus.toml")
    q = scenario.initial_q.copy()
    control_loop(scenario, controller, rig, lwr, q, 1000)  # warm-up: caches, allocator pools
    refs = sys.getrefcount(q)

    # Resident memory first (tracemalloc's own bookkeeping would move it), then traced memory.
    gc.collect()
    rss_before = resident_bytes()
    control_loop(scenario, controller, rig, lwr, q, STEPS)
    gc.collect()
    rss_after = resident_bytes()

    tracemalloc.start()
    traced_before, _ = tracemalloc.get_traced_memory()
    control_loop(scenario, controller, rig, lwr, q, STEPS)
    gc.collect()
    traced_after, _ = tracemalloc.get_traced_memory()
    tracemalloc.stop()

    assert np.all(np.isfinite(q))
    assert sys.getrefcount(q) == refs
    # Leaking one result per step (a status, a few arrays: ~1 KiB) would be ~10 MB.
    assert traced_after - traced_before < 64 * 1024, (traced_before, traced_after)
    if rss_before is not None:
        assert rss_after - rss_before < 2 * 1024 * 1024, (rss_before, rss_after)

"""Per-call cost of the dualarm bindings from Python (a benchmark, not a test).

    python crates/dualarm-py/bench/bench_calls.py [--number N] [--repeat R]

Each figure is the median over R batches of N calls of the time per call (time.perf_counter), the
call included: argument conversion, the Rust work, the result arrays and status. For scale, the
same for an empty Python function call and for numpy's `a @ b` on (6, 7) x (7,) arrays. The
controller is the paper's stack for the Jaco + LWR 4+ of Case B (relative pose, then the Jaco's
tool pose, q_A3's limit promoted, damped inverse), stepped at Case B's start; `references` sets the
Jaco's tool target (a (4, 4) pose and a (6,) twist) in the same call.
"""

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np

import dualarm

REPO = Path(__file__).resolve().parents[3]
MODELS = REPO / "models"
CASE_B = REPO / "scenarios" / "paper" / "caseB_ideal.toml"


def per_call_us(fn, number, repeat):
    """Median and spread (min, max) over `repeat` batches of `number` calls, microseconds."""
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - start) / number * 1e6)
    return statistics.median(times), min(times), max(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=20_000, help="calls per batch")
    parser.add_argument("--repeat", type=int, default=15, help="batches")
    args = parser.parse_args()

    lwr = dualarm.load_model(MODELS / "lwr4plus.toml")
    jaco = dualarm.load_model(MODELS / "jaco2_j2n6s300.toml")
    rig = dualarm.Rig([jaco, lwr], bases=[None, [1.48, 0, 0, 0, 0, math.pi]])
    q_lwr = np.array([0.1, -0.5, 0.3, 1.2, -0.4, 0.7, 0.2])
    q_lwr_list = q_lwr.tolist()
    q_jaco = np.array([-2.8633, 3.4293, 0.4192, 1.4803, 1.8250, -2.0283])
    q_rig = np.concatenate([q_jaco, q_lwr])
    j = np.ones((6, 7))

    # The paper's stack for the Jaco + LWR 4+ (Case B: relative pose, then the Jaco's tool, q_A3's
    # limit promoted, damped inverse, the paper's form), at the start of Case B.
    scenario = dualarm.load_scenario(CASE_B)
    controller = scenario.controller()
    q = scenario.initial_q
    reference = scenario.reference(1.0)
    references = {scenario.master_task: reference}
    controller.set_target(scenario.master_task, reference)
    qdot = np.empty(scenario.rig.dof)
    _, status = controller.step(q, out=qdot)
    assert status.ok

    def empty():
        pass

    cases = [
        ("empty Python function call", empty),
        ("numpy (6, 7) @ (7,)", lambda: j @ q_lwr),
        ("LWR 4+ kinematics(q), q a float64 array", lambda: lwr.kinematics(q_lwr)),
        ("LWR 4+ kinematics(q), q a list", lambda: lwr.kinematics(q_lwr_list)),
        ("JACO2 kinematics(q)", lambda: jaco.kinematics(q_jaco)),
        ("Jaco + LWR 4+ rig.relative(q)", lambda: rig.relative(q_rig)),
        ("step(q, out=qdot), Jaco + LWR 4+ paper stack", lambda: controller.step(q, out=qdot)),
        ("step(q, references, out=qdot), same", lambda: controller.step(q, references, out=qdot)),
        ("step(q), same, a new qdot array", lambda: controller.step(q)),
        ("status.as_dict()", status.as_dict),
    ]
    print(f"{args.repeat} batches of {args.number} calls; median (min-max) per call")
    for name, fn in cases:
        median, low, high = per_call_us(fn, args.number, args.repeat)
        print(f"{name:<45} {median:7.3f} µs  ({low:.3f}-{high:.3f})")


if __name__ == "__main__":
    main()

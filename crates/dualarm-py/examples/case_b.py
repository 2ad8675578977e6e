"""The paper's Case B in a Python control loop.

The Jaco (arm A, the master, 6 joints) and the KUKA LWR 4+ (arm B, 7 joints) face each other 1.48 m
apart and hold one object. The Jaco's tool follows a horizontal circle (radius 4 cm, 40 s a turn,
two turns, then 20 s of hold) while the LWR keeps its tool at a fixed pose in the Jaco's tool frame.
Along the circle the Jaco's joint q_A3 runs into its limit of Table 4 (0.59 rad); the repulsion of
eq. (13)-(15) is promoted to the Jaco's task level (P_IB), since the Jaco has no spare redundancy.

The stack is built here from tasks; the robots are ideal (`q += qdot * dt`) at 1 kHz. The start
configuration is the one of scenarios/paper/caseB_ideal.toml (the LWR's solved by inverse
kinematics from the Jaco's and the relative pose). With matplotlib installed, `--plot FILE` draws
the relative position error and q_A3 over time.

    python crates/dualarm-py/examples/case_b.py [--seconds 100] [--plot case_b.png]
"""

import argparse
import math
import time
from pathlib import Path

import numpy as np

import dualarm

REPO = Path(__file__).resolve().parents[3]
PERIOD_S = 0.001
RADIUS_M = 0.04
TURN_S = 40.0
TURNS = 2
Q_A3 = 2  # stacked index of the Jaco's third joint
Q_A3_LIMITS = (0.1, 0.59)  # Table 4, band 0.05 rad, gain 20 /s


def build():
    """The rig, the stack and the start configuration."""
    jaco = dualarm.load_model(REPO / "models" / "jaco2_j2n6s300.toml")
    lwr = dualarm.load_model(REPO / "models" / "lwr4plus.toml")
    rig = dualarm.Rig([jaco, lwr], bases=[None, [1.48, 0, 0, 0, 0, math.pi]], names=["a", "b"])
    q0 = dualarm.load_scenario(REPO / "scenarios" / "paper" / "caseB_ideal.toml").initial_q

    levels = [
        # Level 1: hold the LWR's tool where it is in the Jaco's tool frame.
        [dualarm.Task.relative_pose("relative_b", "b", "a", gain=10.0,
                                    target=rig.relative(q0).transform)],
        # Level 2: the Jaco's tool pose in the world (its target is set every step).
        [dualarm.Task.tool_pose("tool_a", "a", gain=10.0)],
    ]
    limits = dualarm.JointLimits(
        {Q_A3: dualarm.JointLimit(*Q_A3_LIMITS, band=0.05, gain=20.0)},
        priority=["a"],  # P_IB: the Jaco's repulsion joins its own task level
    )
    controller = dualarm.Controller(rig, levels, joint_limits=limits, inverse="damped")
    return rig, controller, q0


def circle(start_pose, t):
    """The Jaco's tool reference at time t: (world_from_tool (4, 4), twist [v; w] (6,)). The
    circle's centre is 4 cm from the start towards the LWR (+x), counter-clockwise seen from
    above; the orientation is held."""
    pose = start_pose.copy()
    twist = np.zeros(6)
    centre = start_pose[:3, 3] + [RADIUS_M, 0.0, 0.0]
    u, v = np.array([-1.0, 0.0, 0.0]), np.array([0.0, -1.0, 0.0])  # v = z × u
    rate = 2 * math.pi / TURN_S
    theta = rate * min(t, TURNS * TURN_S)
    pose[:3, 3] = centre + RADIUS_M * (math.cos(theta) * u + math.sin(theta) * v)
    if t < TURNS * TURN_S:
        twist[:3] = RADIUS_M * rate * (-math.sin(theta) * u + math.cos(theta) * v)
    return pose, twist


def run(seconds=100.0):
    """Runs the loop; returns the times (s), the relative position errors (m), q_A3 (rad) and the
    mean time per loop iteration (s)."""
    rig, controller, q = build()
    q = q.copy()
    start = rig.world_from_tool(q, "a")
    steps = int(round(seconds / PERIOD_S))
    qdot = np.empty(rig.dof)
    times = np.arange(steps + 1) * PERIOD_S
    relative_error = np.empty(steps + 1)
    q_a3 = np.empty(steps + 1)
    began = time.perf_counter()
    for k, t in enumerate(times):
        _, status = controller.step(q, {"tool_a": circle(start, t)}, out=qdot)
        if not status.ok:
            raise RuntimeError(f"step {k}: {status.outcome}")
        relative_error[k] = np.linalg.norm(controller.task_error("relative_b")[:3])
        q_a3[k] = q[Q_A3]
        q += qdot * PERIOD_S
    elapsed = (time.perf_counter() - began) / (steps + 1)
    return times, relative_error, q_a3, elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=100.0, help="simulated time (s)")
    parser.add_argument("--plot", type=Path, help="write a figure here (needs matplotlib)")
    args = parser.parse_args()
    times, relative_error, q_a3, per_step = run(args.seconds)
    print(f"{len(times)} steps, {per_step * 1e6:.1f} µs per loop iteration (step, reference, log)")
    print(f"largest relative position error: {relative_error.max():.3e} m")
    print(f"q_A3: largest {q_a3.max():.4f} rad (limit {Q_A3_LIMITS[1]} rad)")
    if args.plot:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed: no figure (pip install matplotlib)")
            return
        fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        top.semilogy(times, np.maximum(relative_error, 1e-18))
        top.set_ylabel("relative position error (m)")
        bottom.plot(times, q_a3, label="q_A3")
        bottom.axhline(Q_A3_LIMITS[1], color="red", linestyle="--", label="limit")
        bottom.axhline(Q_A3_LIMITS[1] - 0.05, color="orange", linestyle=":", label="threshold")
        bottom.set_ylim(top=Q_A3_LIMITS[1] + 0.02)
        bottom.set_ylabel("q_A3 (rad)")
        bottom.set_xlabel("time (s)")
        bottom.legend()
        fig.suptitle("Case B from Python: Jaco + LWR 4+, q_A3 limited (P_IB)")
        fig.tight_layout()
        fig.savefig(args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()

"""`Rig.relative`: the relative pose and relative Jacobian as `dualarm relative` computes them, bit
for bit; the frames of eq. 2-4; rigs of more than two arms."""

import math

import numpy as np
import pytest

import dualarm
from conftest import MODELS, number_list

# The README's pair: the Jaco at the world origin, the LWR 4+ 1.48 m away, turned by pi.
LWR_BASE = [1.48, 0.0, 0.0, 0.0, 0.0, math.pi]


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


@pytest.fixture(scope="module")
def jaco():
    return dualarm.load_model(MODELS / "jaco2_j2n6s300.toml")


@pytest.fixture(scope="module")
def lwr():
    return dualarm.load_model(MODELS / "lwr4plus.urdf")


@pytest.mark.parametrize(
    "base_a,base_b",
    [(None, LWR_BASE), ([0.1, -0.2, 0.3, 0.4, -0.5, 0.6], [1.2, 0.3, -0.1, -0.3, 0.2, 2.9])],
)
def test_relative_equals_the_cli_bit_for_bit(cli, jaco, lwr, base_a, base_b):
    rig = dualarm.Rig([jaco, lwr], bases=[base_a, base_b])
    rng = np.random.default_rng(3)
    configurations = [
        np.array([-2.8633, 3.4293, 0.4192, 1.4803, 1.8250, -2.0283,
                  0.49, -0.9738, -0.5587, 1.1097, -0.1147, 0.4614, 0.5572]),
        rng.uniform(-1.5, 1.5, rig.dof),
        rng.uniform(-1.5, 1.5, rig.dof),
    ]
    bases = []
    if base_a is not None:
        bases += ["--base-a", number_list(base_a)]
    bases += ["--base-b", number_list(base_b)]
    for q in configurations:
        r = rig.relative(q)
        reference = cli(
            "relative",
            "--model-a", str(MODELS / "jaco2_j2n6s300.toml"),
            "--model-b", str(MODELS / "lwr4plus.urdf"),
            *bases,
            "--qa", number_list(q[:6]),
            "--qb", number_list(q[6:]),
        )
        assert bits(r.position) == bits(reference["position"])
        assert bits(r.rotation) == bits(reference["rotation"])
        assert bits(r.jacobian) == bits(reference["relative_jacobian"])


def test_relative_pose_is_the_tools_composed_in_the_world(jaco, lwr):
    """P_R, R_R from each arm's own kinematics and its base: (W<-A_e)^-1 (W<-B_e)."""
    rig = dualarm.Rig([jaco, lwr], bases=[None, LWR_BASE])
    q = np.random.default_rng(5).uniform(-1, 1, rig.dof)
    world_from_a = rig.base(0) @ jaco.kinematics(q[:6]).transform
    world_from_b = rig.base(1) @ lwr.kinematics(q[6:]).transform
    expected = np.linalg.inv(world_from_a) @ world_from_b
    assert np.allclose(rig.relative(q).transform, expected, atol=1e-12)


def test_relative_jacobian_is_the_rate_of_the_relative_pose(jaco, lwr):
    """Central differences along a random joint velocity: rows 0-2 are dP_R/dt in A's tool frame,
    rows 3-5 the angular velocity w with dR_R/dt = [w]x R_R."""
    rig = dualarm.Rig([jaco, lwr], bases=[None, LWR_BASE])
    rng = np.random.default_rng(11)
    q = rng.uniform(-1, 1, rig.dof)
    dq = rng.normal(size=rig.dof)
    h = 1e-6
    plus, minus, here = rig.relative(q + h * dq), rig.relative(q - h * dq), rig.relative(q)
    v = (plus.position - minus.position) / (2 * h)
    w_skew = (plus.rotation - minus.rotation) / (2 * h) @ here.rotation.T
    w = np.array([w_skew[2, 1], w_skew[0, 2], w_skew[1, 0]])
    twist = here.jacobian @ dq
    assert np.allclose(twist[:3], v, atol=1e-8)
    assert np.allclose(twist[3:], w, atol=1e-8)


def test_base_as_a_homogeneous_transform_gives_the_same_bits(jaco, lwr):
    by_rpy = dualarm.Rig([jaco, lwr], bases=[None, LWR_BASE])
    by_matrix = dualarm.Rig([jaco, lwr], bases=[np.eye(4), by_rpy.base(1)])
    q = np.linspace(-1, 1, 13)
    assert bits(by_rpy.relative(q).jacobian) == bits(by_matrix.relative(q).jacobian)
    assert bits(by_rpy.relative(q).position) == bits(by_matrix.relative(q).position)
    # The base follows R = Rz(yaw) Ry(pitch) Rx(roll): a yaw of pi turns x into -x.
    assert np.allclose(by_rpy.base(1)[:3, 0], [-1, 0, 0], atol=1e-15)
    assert np.array_equal(by_rpy.base(1)[:3, 3], [1.48, 0, 0])


def test_three_arms_master_and_other_chosen_by_index_or_name():
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    rig = dualarm.Rig(
        [planar, planar, planar],
        bases=[None, [3, 0, 0, 0, 0, math.pi], [1.5, 2.5, 0, 0, 0, -math.pi / 2]],
        names=["left", "right", "top"],
    )
    assert rig.dof == 9 and rig.offsets == [0, 3, 6] and rig.arm_dofs == [3, 3, 3]
    assert rig.names == ["left", "right", "top"]
    q = np.random.default_rng(2).uniform(-1, 1, 9)
    by_name = rig.relative(q, arm="top", master="right")
    by_index = rig.relative(q, arm=2, master=1)
    by_negative = rig.relative(q, arm=-1, master=-2)
    for other in (by_index, by_negative):
        assert bits(other.jacobian) == bits(by_name.jacobian)
    # The columns of the arm not involved are zero; the others are the pair's own J_R.
    assert np.all(by_name.jacobian[:, 0:3] == 0.0)
    pair = dualarm.Rig([planar, planar], bases=[rig.base(1), rig.base(2)])
    pair_r = pair.relative(q[3:])
    assert bits(by_name.jacobian[:, 3:]) == bits(pair_r.jacobian)
    assert bits(by_name.position) == bits(pair_r.position)
    # Swapping master and arm inverts the relative pose.
    swapped = rig.relative(q, arm="right", master="top")
    assert np.allclose(swapped.transform, np.linalg.inv(by_name.transform), atol=1e-12)


def test_default_names_and_repr(jaco, lwr):
    rig = dualarm.Rig([jaco, lwr])
    assert rig.names == ["a", "b"]
    assert "jaco2_j2n6s300" in repr(rig) and "lwr4plus" in repr(rig)
    assert "Relative" in repr(rig.relative(np.zeros(13)))

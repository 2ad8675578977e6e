"""`load_model` and `Model.kinematics`: the same numbers as `dualarm kinematics`, bit for bit, on
every shipped model; shapes, dtypes and frames; every accepted input form gives the same result."""

import math

import numpy as np
import pytest

import dualarm
from conftest import MODELS, number_list

# Every shipped model file, with a URDF sub-chain chosen by its links.
MODEL_CASES = [
    ("planar3r.toml", None, None),
    ("planar3r.urdf", None, None),
    ("lwr4plus.toml", None, None),
    ("lwr4plus_modified.toml", None, None),
    ("lwr4plus.urdf", None, None),
    ("lwr4plus.urdf", "lwr_link_2", "lwr_link_6"),
    ("jaco2_j2n6s300.toml", None, None),
    ("jaco2_j2n6s300.urdf", None, None),
    ("jaco2_j2n6s300.urdf", "j2n6s300_link_base", "j2n6s300_link_6"),
]


def test_every_shipped_model_file_is_covered():
    shipped = {p.name for p in MODELS.iterdir() if p.suffix in (".toml", ".urdf")}
    assert shipped == {name for name, _, _ in MODEL_CASES}


def random_configurations(model, count, seed):
    """`count` joint vectors inside the ranges (continuous joints in [-pi, pi])."""
    rng = np.random.default_rng(seed)
    ranges = np.clip(model.joint_ranges, -math.pi, math.pi)
    return [rng.uniform(ranges[:, 0], ranges[:, 1]) for _ in range(count)]


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


@pytest.mark.parametrize("name,base_link,tip_link", MODEL_CASES)
def test_kinematics_equals_the_cli_bit_for_bit(cli, name, base_link, tip_link):
    path = MODELS / name
    model = dualarm.load_model(path, base_link=base_link, tip_link=tip_link)
    links = []
    if base_link:
        links += ["--base-link", base_link]
    if tip_link:
        links += ["--tip-link", tip_link]
    for q in random_configurations(model, 3, seed=len(name)) + [np.zeros(model.dof)]:
        k = model.kinematics(q)
        reference = cli("kinematics", "--model", str(path), *links, "--q", number_list(q))
        assert bits(k.position) == bits(reference["position"])
        assert bits(k.rotation) == bits(reference["rotation"])
        assert bits(k.jacobian) == bits(reference["jacobian"])


@pytest.mark.parametrize("name,base_link,tip_link", MODEL_CASES)
def test_results_have_the_documented_shapes_and_dtypes(name, base_link, tip_link):
    model = dualarm.load_model(MODELS / name, base_link=base_link, tip_link=tip_link)
    n = model.dof
    assert len(model.joint_names) == len(model.joint_kinds) == n
    assert model.joint_ranges.shape == (n, 2)
    assert np.all(model.joint_ranges[:, 0] <= model.joint_ranges[:, 1])
    k = model.kinematics(np.zeros(n))
    for array, shape in [(k.position, (3,)), (k.rotation, (3, 3)), (k.jacobian, (6, n))]:
        assert array.shape == shape
        assert array.dtype == np.float64
        assert array.flags["C_CONTIGUOUS"]
    r = k.rotation
    assert np.allclose(r.T @ r, np.eye(3), atol=1e-14)
    assert np.isclose(np.linalg.det(r), 1.0)
    t = k.transform
    assert np.array_equal(t[:3, :3], r) and np.array_equal(t[:3, 3], k.position)
    assert np.array_equal(t[3], [0, 0, 0, 1])


def test_model_properties_of_the_lwr():
    model = dualarm.load_model(MODELS / "lwr4plus.toml")
    assert model.name == "lwr4plus"
    assert model.dof == 7
    assert model.joint_names == ["a1", "a2", "a3", "a4", "a5", "a6", "a7"]
    assert model.joint_kinds == ["revolute"] * 7
    # KUKA's datasheet: A1, A3, A5, A7 within +-170 deg, A2, A4, A6 within +-120 deg.
    limits = np.radians([170, 120, 170, 120, 170, 120, 170])
    assert np.allclose(model.joint_ranges, np.stack([-limits, limits], axis=1), atol=1e-12)
    assert model.path.endswith("lwr4plus.toml")
    assert "lwr4plus" in repr(model)
    # KUKA's specification: 110, 110, 128, 128, 204, 184, 184 deg/s; the URDF says the same.
    speeds = np.radians([110, 110, 128, 128, 204, 184, 184])
    assert model.max_velocities.shape == (7,) and model.max_velocities.dtype == np.float64
    assert np.allclose(model.max_velocities, speeds, rtol=1e-15)
    urdf = dualarm.load_model(MODELS / "lwr4plus.urdf")
    assert np.array_equal(urdf.max_velocities, model.max_velocities)


def test_speed_limits_of_the_jaco_and_none_for_the_planar_arm():
    jaco = dualarm.load_model(MODELS / "jaco2_j2n6s300.urdf")
    assert np.allclose(jaco.max_velocities, np.radians([36, 36, 36, 48, 48, 48]), rtol=1e-15)
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    assert np.all(np.isinf(planar.max_velocities)) and planar.max_velocities.shape == (3,)


def test_planar_arm_is_the_closed_form():
    # models/planar3r.toml: links 1, 1 and 0.5 m, joints about z.
    model = dualarm.load_model(MODELS / "planar3r.toml")
    q = np.array([0.3, -0.7, 1.1])
    k = model.kinematics(q)
    a = np.cumsum(q)
    x = np.cos(a) @ [1.0, 1.0, 0.5]
    y = np.sin(a) @ [1.0, 1.0, 0.5]
    assert np.allclose(k.position, [x, y, 0.0], atol=1e-15)
    assert np.allclose(k.rotation[:2, 0], [math.cos(a[-1]), math.sin(a[-1])], atol=1e-15)
    # Column 1: z × (p − 0) = [-y, x, 0]; angular rows [0, 0, 1].
    assert np.allclose(k.jacobian[:, 0], [-y, x, 0, 0, 0, 1], atol=1e-15)


def test_jacobian_rows_are_linear_then_angular_velocity_in_the_base_frame():
    """Central differences of the tool pose along a random direction: rows 0-2 are dp/dt, rows 3-5
    the angular velocity w with dR/dt = [w]x R."""
    model = dualarm.load_model(MODELS / "jaco2_j2n6s300.urdf")
    rng = np.random.default_rng(7)
    q = rng.uniform(-1, 1, model.dof)
    dq = rng.normal(size=model.dof)
    h = 1e-6
    plus, minus = model.kinematics(q + h * dq), model.kinematics(q - h * dq)
    v = (plus.position - minus.position) / (2 * h)
    dr = (plus.rotation - minus.rotation) / (2 * h)
    w_skew = dr @ model.kinematics(q).rotation.T
    w = np.array([w_skew[2, 1], w_skew[0, 2], w_skew[1, 0]])
    twist = model.kinematics(q).jacobian @ dq
    assert np.allclose(twist[:3], v, atol=1e-8)
    assert np.allclose(twist[3:], w, atol=1e-8)


def test_every_accepted_input_form_gives_the_same_bits():
    model = dualarm.load_model(MODELS / "lwr4plus.toml")
    q = np.array([0.1, -0.5, 0.3, 1.2, -0.4, 0.7, 0.2])
    reference = model.kinematics(q)
    strided = np.zeros(14)
    strided[::2] = q
    read_only = q.copy()
    read_only.flags.writeable = False
    forms = [
        list(q),
        tuple(q),
        strided[::2],
        read_only,
        q.astype(">f8"),  # big-endian
        q[::-1][::-1],
        np.asarray(q, order="F"),
    ]
    for form in forms:
        k = model.kinematics(form)
        assert bits(k.jacobian) == bits(reference.jacobian), form
        assert bits(k.position) == bits(reference.position), form
    # Integers and float32 are converted to float64 first.
    ints = np.array([0, 1, 0, -1, 0, 1, 0])
    assert bits(model.kinematics(ints).jacobian) == bits(
        model.kinematics(ints.astype(np.float64)).jacobian
    )
    f32 = q.astype(np.float32)
    assert bits(model.kinematics(f32).position) == bits(
        model.kinematics(f32.astype(np.float64)).position
    )


def test_results_are_fresh_arrays_the_caller_owns():
    model = dualarm.load_model(MODELS / "planar3r.toml")
    first = model.kinematics([0.1, 0.2, 0.3])
    kept = first.jacobian.copy()
    first.jacobian[:] = 0.0
    second = model.kinematics([0.1, 0.2, 0.3])
    assert np.array_equal(second.jacobian, kept)
    assert second.jacobian is not first.jacobian
    # The input is not modified.
    q = np.array([0.1, 0.2, 0.3])
    model.kinematics(q)
    assert np.array_equal(q, [0.1, 0.2, 0.3])


def test_module_documents_itself():
    assert "DH table" in dualarm.load_model.__doc__
    assert "base frame" in dualarm.Model.kinematics.__doc__
    assert "[vx, vy, vz, ωx, ωy, ωz]" in dualarm.Model.kinematics.__doc__
    assert dualarm.load_model.__text_signature__ == "(path, base_link=None, tip_link=None)"
    assert dualarm.__version__.count(".") == 2

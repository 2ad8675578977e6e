"""Bad input: a `dualarm.Error` (a ValueError) naming the file and the key, or a TypeError for a
wrong type or dtype; never a crash, never a result."""

import math

import numpy as np
import pytest

import dualarm
from conftest import MODELS


def test_the_hierarchy_derives_from_value_error():
    for cls in (dualarm.ModelError, dualarm.ScenarioError, dualarm.InputError, dualarm.OutputError):
        assert issubclass(cls, dualarm.Error)
        assert cls.__module__ == "dualarm"
    assert issubclass(dualarm.Error, ValueError)


def test_model_file_errors_name_the_file_and_the_key(tmp_path):
    with pytest.raises(dualarm.ModelError, match="cannot read model file") as e:
        dualarm.load_model(tmp_path / "missing.toml")
    assert e.value.path == str(tmp_path / "missing.toml")

    other = tmp_path / "arm.yaml"
    other.write_text("x: 1\n")
    with pytest.raises(dualarm.ModelError, match="unknown extension"):
        dualarm.load_model(other)

    text = (MODELS / "planar3r.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("alpha = 0.0", "alpha = 'zero'", 1))
    with pytest.raises(dualarm.ModelError) as e:
        dualarm.load_model(bad)
    assert e.value.key == "joints[0].alpha"
    assert str(bad) in str(e.value) and "joints[0].alpha" in str(e.value)

    misspelled = tmp_path / "misspelled.toml"
    misspelled.write_text(text.replace("alpha = 0.0", "alpah = 0.0", 1))
    with pytest.raises(dualarm.ModelError, match="alpah"):
        dualarm.load_model(misspelled)

    with pytest.raises(dualarm.ModelError, match="for URDF files"):
        dualarm.load_model(MODELS / "planar3r.toml", base_link="base")


def test_urdf_link_errors_list_the_links():
    with pytest.raises(dualarm.ModelError, match="unknown link 'nowhere'") as e:
        dualarm.load_model(MODELS / "lwr4plus.urdf", tip_link="nowhere")
    assert "lwr_flange" in str(e.value)
    assert e.value.path.endswith("lwr4plus.urdf")


def test_load_model_argument_types():
    with pytest.raises(TypeError):
        dualarm.load_model(42)
    with pytest.raises(TypeError):
        dualarm.load_model(MODELS / "lwr4plus.urdf", base_link=3)


LWR = dualarm.load_model(MODELS / "lwr4plus.toml")

BAD_SHAPES = [
    [0.0] * 6,
    [0.0] * 8,
    np.zeros((7, 1)),
    np.zeros((1, 7)),
    np.float64(0.5),
    [],
    [[0.0] * 7, [0.0] * 6],  # ragged
]
BAD_TYPES = [
    None,
    "0,0,0,0,0,0,0",
    np.zeros(7, dtype=complex),
    np.zeros(7, dtype=bool),
    np.array(["a"] * 7),
    np.array([1.0] * 6 + [None], dtype=object),
    [1.0] * 6 + ["x"],
    {"q": 1},
    object(),
]


@pytest.mark.parametrize("q", BAD_SHAPES, ids=repr)
def test_bad_shapes_are_input_errors_naming_the_argument(q):
    with pytest.raises(dualarm.InputError, match=r"^q: ") as e:
        LWR.kinematics(q)
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize("q", BAD_TYPES, ids=lambda q: type(q).__name__)
def test_bad_types_and_dtypes_are_type_errors_naming_the_argument(q):
    with pytest.raises(TypeError, match=r"^q: "):
        LWR.kinematics(q)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_joint_values_are_input_errors(value):
    q = np.zeros(7)
    q[3] = value
    with pytest.raises(dualarm.InputError, match=r"q\[3\] \(joint 4\) is not finite"):
        LWR.kinematics(q)
    # The model still works afterwards.
    assert LWR.kinematics(np.zeros(7)).jacobian.shape == (6, 7)


def test_rig_argument_errors():
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    with pytest.raises(dualarm.InputError, match="at least one arm"):
        dualarm.Rig([])
    with pytest.raises(dualarm.InputError, match="one-arm rig has no relative pose"):
        dualarm.Rig([planar]).relative([0.0, 0.0, 0.0])
    with pytest.raises(dualarm.InputError, match="empty name"):
        dualarm.Rig([planar, planar], names=["a", ""])
    with pytest.raises(TypeError):
        dualarm.Rig([planar, "planar"])
    with pytest.raises(dualarm.InputError, match="one base per arm"):
        dualarm.Rig([planar, planar], bases=[None])
    with pytest.raises(dualarm.InputError, match="one name per arm"):
        dualarm.Rig([planar, planar], names=["a"])
    with pytest.raises(dualarm.InputError, match="names two arms"):
        dualarm.Rig([planar, planar], names=["x", "x"])
    with pytest.raises(dualarm.InputError, match=r"bases\[1\]: expected \[x, y, z, roll, pitch, yaw\]"):
        dualarm.Rig([planar, planar], bases=[None, [1, 2, 3]])
    with pytest.raises(dualarm.InputError, match=r"bases\[1\]: value 2 is not finite"):
        dualarm.Rig([planar, planar], bases=[None, [1, 2, math.nan, 0, 0, 0]])
    with pytest.raises(TypeError, match=r"bases\[0\]"):
        dualarm.Rig([planar, planar], bases=["here", None])
    shear = np.eye(4)
    shear[0, 1] = 0.1
    with pytest.raises(dualarm.InputError, match="not a rotation"):
        dualarm.Rig([planar, planar], bases=[shear, None])
    mirror = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(dualarm.InputError, match="not a rotation"):
        dualarm.Rig([planar, planar], bases=[mirror, None])
    projective = np.eye(4)
    projective[3, 0] = 1.0
    with pytest.raises(dualarm.InputError, match="last row"):
        dualarm.Rig([planar, planar], bases=[projective, None])
    nan = np.eye(4)
    nan[1, 3] = math.nan
    with pytest.raises(dualarm.InputError, match=r"element \[1, 3\] is not finite"):
        dualarm.Rig([planar, planar], bases=[nan, None])


def test_relative_argument_errors():
    planar = dualarm.load_model(MODELS / "planar3r.toml")
    rig = dualarm.Rig([planar, planar], names=["left", "right"])
    q = np.zeros(6)
    with pytest.raises(dualarm.InputError, match=r"q: expected shape \(6,\), got shape \(3,\)"):
        rig.relative(np.zeros(3))
    bad = q.copy()
    bad[4] = math.nan
    with pytest.raises(dualarm.InputError, match=r"q\[4\] \(arm 'right', joint 2\) is not finite"):
        rig.relative(bad)
    with pytest.raises(dualarm.InputError, match="same arm"):
        rig.relative(q, arm=0)
    with pytest.raises(dualarm.InputError, match="no arm named 'up'; the arms are: left, right"):
        rig.relative(q, arm="up")
    with pytest.raises(dualarm.InputError, match="out of range"):
        rig.relative(q, master=2)
    with pytest.raises(TypeError, match="arm index"):
        rig.relative(q, arm=1.5)
    assert rig.relative(q).jacobian.shape == (6, 6)

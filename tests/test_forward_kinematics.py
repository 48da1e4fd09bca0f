"""Forward kinematics: rest pose, hand-computed cases, a slow reference, invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import PAIRS, SKELETONS, asf_text, reference_fk

import ikviewer as ik
from ikviewer import InputError


@pytest.mark.parametrize("asf", SKELETONS)
def test_rest_pose_is_directions_times_lengths(data_file, asf):
    sk = ik.load_skeleton(data_file(asf))
    fk = ik.forward_kinematics(sk, sk.rest_pose())
    assert np.allclose(fk.ends - fk.starts, sk.directions * sk.lengths[:, None], atol=1e-12)
    assert np.allclose(fk.rotations[1:], sk.frames[1:], atol=1e-12)


def _one_bone(axis: str, dof: str, root: str | None = None) -> ik.Skeleton:
    bones = f"begin\nname b\ndirection 0 0 1\nlength 2\naxis {axis}\ndof {dof}\nend"
    return ik.parse_asf(asf_text(bones, "root b", root=root))


def test_single_rotation_about_x_turns_the_bone_by_hand():
    sk = _one_bone("0 0 0 XYZ", "rx")
    pose = sk.pose_from_dict({"b": [90.0]})
    end = ik.forward_kinematics(sk, pose).ends[1]
    # Rx(90) maps +Z to -Y
    assert np.allclose(end, [0, -2, 0], atol=1e-12)


def test_rotation_happens_about_the_bone_axis_frame():
    # axis frame rotated 90 deg about Y: local x is world -z... the rotation about the
    # local x axis is a rotation about world (0, 0, -1)
    sk = ik.parse_asf(
        asf_text("begin\nname b\ndirection 1 0 0\nlength 1\naxis 0 90 0 XYZ\ndof rx\nend", "root b")
    )
    pose = sk.pose_from_dict({"b": [90.0]})
    end = ik.forward_kinematics(sk, pose).ends[1]
    # a rotation of +90 about world -Z maps +X to -Y
    assert np.allclose(end, [0, -1, 0], atol=1e-12)


@pytest.mark.parametrize(
    "dof,values,expected",
    [
        # first listed acts first: M = R2 @ R1
        ("rx ry", (90, 90), "ry(90) @ rx(90)"),
        ("ry rx", (90, 90), "rx(90) @ ry(90)"),
        ("rz rx", (30, 60), "rx(60) @ rz(30)"),
        ("rx ry rz", (10, 20, 30), "rz(30) @ ry(20) @ rx(10)"),
    ],
)
def test_every_rotation_order_applies_the_first_listed_first(dof, values, expected):
    sk = _one_bone("0 0 0 XYZ", dof)
    pose = sk.pose_from_dict({"b": list(values)})
    r = {
        "rx": lambda a: ik.core.rotations.axis_rotation(0, math.radians(a)),
        "ry": lambda a: ik.core.rotations.axis_rotation(1, math.radians(a)),
        "rz": lambda a: ik.core.rotations.axis_rotation(2, math.radians(a)),
    }
    m = np.eye(3)
    for term in expected.split(" @ "):
        name, ang = term[:2], float(term[3:-1])
        m = m @ r[name](ang)
    end = ik.forward_kinematics(sk, pose).ends[1]
    assert np.allclose(end, m @ [0, 0, 2], atol=1e-12)


@pytest.mark.parametrize("order", ["XYZ", "ZYX", "YZX"])
def test_axis_order_token_names_the_order_of_the_axis_angles(order):
    sk = _one_bone(f"10 20 30 {order}", "rx")
    by = {"X": 10, "Y": 20, "Z": 30}
    c = np.eye(3)
    for ax in order:
        c = ik.core.rotations.axis_rotation("XYZ".index(ax), math.radians(by[ax])) @ c
    assert np.allclose(sk.frames[1], c)


def test_root_order_axis_and_presets():
    root = "order RZ TX RX TY TZ RY\naxis ZYX\nposition 1 2 3\norientation 0 0 90"
    sk = _one_bone("0 0 0 XYZ", "rx", root=root)
    assert sk.dofs[0] == ("rz", "tx", "rx", "ty", "tz", "ry")
    amc = ":DEGREES\n1\nroot 90 10 0 20 30 0\nb 0\n"
    pose = ik.parse_amc(amc, sk).values[0]
    fk = ik.forward_kinematics(sk, pose)
    # root start = position + translation; G_root = Rz(90) @ O with O = Rz(90)
    assert np.allclose(fk.starts[0], [11, 22, 33])
    g = ik.core.rotations.axis_rotation(2, math.pi)
    assert np.allclose(fk.rotations[0], g, atol=1e-12)
    assert np.allclose(fk.ends[1], [11, 22, 33] + g @ [0, 0, 2], atol=1e-12)


def test_translation_and_length_dofs_move_the_bone():
    sk = _one_bone("0 0 0 XYZ", "tx l")
    pose = sk.pose_from_dict({"b": [0.5, 1.0]})
    fk = ik.forward_kinematics(sk, pose)
    assert np.allclose(fk.starts[1], [0.5, 0, 0]) and np.allclose(fk.ends[1], [0.5, 0, 3])


@pytest.mark.parametrize("asf,amc", PAIRS)
def test_fk_matches_an_independent_slow_reference(data_file, asf, amc):
    sk = ik.load_skeleton(data_file(asf))
    mo = ik.load_motion(data_file(amc), sk)
    frames = np.unique(np.linspace(0, mo.n_frames - 1, 7).astype(int))
    fk = ik.forward_kinematics(sk, mo.values[frames])
    for k, f in enumerate(frames):
        ref = reference_fk(sk, mo.values[f])
        for i, name in enumerate(sk.names):
            assert np.allclose(fk.starts[k, i], ref[name][0], atol=1e-9), (f, name)
            assert np.allclose(fk.ends[k, i], ref[name][1], atol=1e-9), (f, name)


@pytest.mark.parametrize("asf,amc", PAIRS)
def test_bone_lengths_are_preserved_in_every_frame(data_file, asf, amc):
    sk = ik.load_skeleton(data_file(asf))
    mo = ik.load_motion(data_file(amc), sk)
    fk = ik.forward_kinematics(sk, mo.values)
    lengths = np.linalg.norm(fk.ends - fk.starts, axis=-1)
    assert np.allclose(lengths, sk.lengths[None, :], atol=1e-9)
    # children start where their parent ends
    assert np.allclose(fk.starts[:, 1:], fk.ends[:, sk.parents[1:]], atol=1e-12)
    rot = fk.rotations
    assert np.allclose(rot @ np.swapaxes(rot, -1, -2), np.eye(3), atol=1e-9)


def test_batched_fk_equals_one_frame_at_a_time(data_file):
    sk = ik.load_skeleton(data_file("11.asf"))
    mo = ik.load_motion(data_file("11_01.amc"), sk)
    batch = ik.forward_kinematics(sk, mo.values[:20])
    for f in range(20):
        one = ik.forward_kinematics(sk, mo.values[f])
        assert np.array_equal(batch.ends[f], one.ends)


def test_fk_rejects_wrong_shapes_and_nan_with_the_shape_in_the_message(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    with pytest.raises(InputError, match=r"\(61,\)"):
        ik.forward_kinematics(sk, np.zeros(61))
    with pytest.raises(InputError, match="NaN"):
        ik.forward_kinematics(sk, np.full(62, np.nan))

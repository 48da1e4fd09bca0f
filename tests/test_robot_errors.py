"""Bad robot descriptions: one error type, naming the file, the line and the element."""

from __future__ import annotations

import numpy as np
import pytest

from ikviewer.core.mjcf import load_mjcf
from ikviewer.core.urdf import load_urdf
from ikviewer.errors import RobotError

BODY = '<body name="b"><joint name="j" {attr}/></body>'
MJCF_CASES = [
    (
        "<mujoco><worldbody>" + BODY.format(attr='type="ball"') + "</worldbody></mujoco>",
        "<joint name='j'>",
        "ball",
    ),
    (
        "<mujoco><worldbody>" + BODY.format(attr='class="nope"') + "</worldbody></mujoco>",
        "<joint name='j'>",
        "unknown default class",
    ),
    (
        "<mujoco><worldbody>" + BODY.format(attr='axis="0 0 x"') + "</worldbody></mujoco>",
        "<joint name='j'>",
        "axis",
    ),
    (
        "<mujoco><worldbody>" + BODY.format(attr='axis="0 0 0"') + "</worldbody></mujoco>",
        "<joint name='j'>",
        "zero",
    ),
    (
        "<mujoco><worldbody>" + BODY.format(attr='range="2 1"') + "</worldbody></mujoco>",
        "<joint name='j'>",
        "range",
    ),
    (
        '<mujoco><worldbody><body name="b" quat="0 0 0 0"/></worldbody></mujoco>',
        "<body name='b'>",
        "quat",
    ),
    (
        '<mujoco><worldbody><body name="b" pos="1 2"/></worldbody></mujoco>',
        "<body name='b'>",
        "3 numbers",
    ),
    (
        '<mujoco><worldbody><body name="b"><geom type="mesh" mesh="m"/></body></worldbody>'
        "</mujoco>",
        "<geom>",
        "not declared",
    ),
    ('<mujoco><compiler angle="grad"/><worldbody/></mujoco>', "<compiler>", "angle"),
    ("<mujoco><worldbody><body name='b'></worldbody></mujoco>", "", "not well-formed"),
    ("<robot/>", "<robot>", "expected a <mujoco>"),
    ('<mujoco><include file="missing.xml"/></mujoco>', "", "cannot read"),
]


@pytest.mark.parametrize(("text", "element", "words"), MJCF_CASES)
def test_a_bad_mjcf_raises_one_error_naming_file_line_and_element(tmp_path, text, element, words):
    path = tmp_path / "bad.xml"
    path.write_text("\n" + text)
    with pytest.raises(RobotError) as info:
        load_mjcf(path)
    msg = str(info.value)
    assert words in msg and element in msg
    if "missing" not in text:
        assert msg.startswith(f"{path}:")


LINK = '<link name="a"/><link name="b"/>'
URDF_CASES = [
    (
        '<robot name="r">' + LINK + '<joint name="j" type="revolute"><parent link="a"/>'
        '<child link="b"/></joint></robot>',
        "<joint name='j'>",
        "limit",
    ),
    (
        '<robot name="r">' + LINK + '<joint name="j" type="planar"><parent link="a"/>'
        '<child link="b"/></joint></robot>',
        "<joint name='j'>",
        "planar",
    ),
    (
        '<robot name="r">' + LINK + '<joint name="j" type="fixed"><parent link="a"/>'
        '<child link="c"/></joint></robot>',
        "<joint name='j'>",
        "child link",
    ),
    ('<robot name="r">' + LINK + "</robot>", "<robot name='r'>", "one root link"),
    (
        '<robot name="r">' + LINK + '<joint name="j" type="fixed"><parent link="a"/>'
        '<child link="b"/><origin xyz="1 nan 0"/></joint></robot>',
        "<origin>",
        "finite",
    ),
    (
        '<robot name="r"><link name="a"><visual><geometry><torus/></geometry></visual></link>'
        "</robot>",
        "<torus>",
        "not supported",
    ),
    ("<mujoco/>", "<mujoco>", "expected a <robot>"),
]


@pytest.mark.parametrize(("text", "element", "words"), URDF_CASES)
def test_a_bad_urdf_raises_one_error_naming_file_line_and_element(tmp_path, text, element, words):
    path = tmp_path / "bad.urdf"
    path.write_text("\n" + text)
    with pytest.raises(RobotError) as info:
        load_urdf(path)
    msg = str(info.value)
    assert words in msg and element in msg and msg.startswith(f"{path}:2")


def test_truncated_or_corrupted_g1_files_raise_only_robot_errors(g1_dir, tmp_path):
    rng = np.random.default_rng(2)
    for name, load in (
        ("g1_mocap_29dof.xml", load_mjcf),
        ("g1_custom_collision_29dof.urdf", load_urdf),
    ):
        data = (g1_dir / name).read_bytes()
        for _ in range(15):
            cut = bytearray(data[: rng.integers(0, len(data))])
            if cut and rng.random() < 0.5:
                cut[rng.integers(0, len(cut))] = rng.integers(0, 256)
            path = tmp_path / name
            path.write_bytes(bytes(cut))
            try:
                load(path)
            except RobotError as e:
                assert str(path) in str(e)

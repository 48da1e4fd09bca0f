"""Robots are drawn with the meshes their description names (STL, binary or ASCII), or
with capsules where a mesh is missing, by ``ikviewer render`` and the viewer's renderer."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from ikviewer.cli import main
from ikviewer.core.robot_io import load_robot, save_robot_motion
from ikviewer.core.skeleton import Motion
from ikviewer.core.stl import load_stl
from ikviewer.errors import RobotError

G1 = "g1_mocap_29dof.xml"
MESH = "left_shoulder_pitch_link.STL"  # a small binary mesh (3,534 triangles)


def png(path):
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB")).astype(np.int16)


def test_ascii_and_binary_stl_read_the_same_triangles(g1_dir, tmp_path):
    tri = load_stl(g1_dir / "meshes" / MESH)
    assert tri.shape == (3534, 3, 3)
    lines = ["solid part"]
    for t in tri:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += [f"      vertex {x:.9g} {y:.9g} {z:.9g}" for x, y, z in t]
        lines += ["    endloop", "  endfacet"]
    path = tmp_path / "part.stl"
    path.write_text("\n".join(lines + ["endsolid part"]) + "\n")
    assert np.array_equal(load_stl(path), tri)


@pytest.mark.parametrize("cut", [83, 84 + 50 * 3 + 7])
def test_a_truncated_stl_is_one_error_naming_the_file(g1_dir, tmp_path, cut):
    path = tmp_path / "cut.stl"
    path.write_bytes((g1_dir / "meshes" / MESH).read_bytes()[:cut])
    with pytest.raises(RobotError, match="cut.stl"):
        load_stl(path)


def robot_pixels(px):
    """Pixels of the robot's light grey or dark grey parts (the backdrop is blue-grey)."""
    spread = px.max(axis=2) - px.min(axis=2)
    return (spread < 12) & ((px.mean(axis=2) > 150) | (px.mean(axis=2) < 40))


def test_render_draws_the_g1_with_its_meshes(g1_dir, tmp_path):
    out = tmp_path / "g1.png"
    assert main(["render", str(g1_dir / G1), "--size", "320x240", "--out", str(out)]) == 0
    assert robot_pixels(png(out)).sum() > 2000


def test_missing_meshes_are_drawn_as_capsules(g1_dir, tmp_path):
    text = (g1_dir / G1).read_text().replace('meshdir="meshes"', f'meshdir="{tmp_path}/none"')
    xml = tmp_path / "g1_no_meshes.xml"
    xml.write_text(text)
    with_meshes, without = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["render", str(g1_dir / G1), "--size", "320x240", "--out", str(with_meshes)]) == 0
    assert main(["render", str(xml), "--size", "320x240", "--out", str(without)]) == 0
    a, b = png(with_meshes), png(without)
    assert robot_pixels(b).sum() > 300  # the capsules are drawn, lit
    assert np.abs(a - b).max(axis=2).astype(bool).sum() > 1000  # and differ from meshes


def test_render_shows_a_robot_motion_frame_from_npz(g1_dir, tmp_path):
    robot = load_robot(g1_dir / G1)
    pose = np.zeros((2, robot.skeleton.n_dofs))
    pose[1, robot.joint_dof[robot.joint_names.index("left_shoulder_roll_joint")]] = 1.5
    npz = tmp_path / "raise.npz"
    save_robot_motion(robot, Motion(robot.skeleton, pose, frame_rate=30.0), npz)
    frames = []
    for f in (0, 1):
        out = tmp_path / f"f{f}.png"
        args = ["render", str(g1_dir / G1), str(npz), "--frame", str(f), "--size", "320x240"]
        assert main([*args, "--out", str(out)]) == 0
        frames.append(png(out))
    assert np.abs(frames[0] - frames[1]).max(axis=2).astype(bool).sum() > 200

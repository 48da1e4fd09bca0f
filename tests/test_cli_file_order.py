"""The command line with its files in the wrong order or a skeleton missing, and the line
saying how far a motion leaves its skeleton's joint limits (``info``)."""

from __future__ import annotations

import pytest

from ikviewer.cli import main


def run(capsys, *args) -> tuple[int, str, str]:
    status = main([str(a) for a in args])
    got = capsys.readouterr()
    return status, got.out, got.err


@pytest.mark.parametrize("command", ["info", "fk"])
def test_a_motion_given_before_its_skeleton_is_taken_in_the_right_order(command, data_file, capsys):
    asf, amc = data_file("01.asf"), data_file("01_01.amc")
    extra = ["--frames", "0"] if command == "fk" else []
    right = run(capsys, command, asf, amc, *extra)
    wrong = run(capsys, command, amc, asf, *extra)
    assert right[0] == wrong[0] == 0
    assert wrong[1] == right[1]


@pytest.mark.parametrize("command", ["info", "fk", "edit", "view"])
def test_a_motion_alone_says_it_needs_its_skeleton_first(command, data_file, capsys, tmp_path):
    amc = data_file("01_01.amc")
    extra = ["--out", tmp_path / "out.amc"] if command == "edit" else []
    status, _, err = run(capsys, command, amc, *extra)
    assert status == 2
    assert err.strip() == f"ikviewer: {amc} is a motion; give its skeleton (.asf) first"


def test_edit_takes_a_motion_given_first_in_the_right_order(data_file, tmp_path, capsys):
    out = tmp_path / "edited.amc"
    status, _, err = run(
        capsys,
        "edit",
        data_file("walk.amc"),
        data_file("skeleton.asf"),
        "--cleanup-feet",
        "--out",
        out,
    )
    assert status == 0, err
    assert out.is_file()


def test_info_says_how_far_a_take_leaves_its_limits(data_file, capsys):
    status, out, _ = run(capsys, "info", data_file("01.asf"), data_file("01_01.amc"))
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("limits:"))
    assert status == 0
    assert "2750 of 2751 frames outside the skeleton's joint limits (12 dofs)" in line
    assert "largest excess 39.0 deg (rwrist.ry, frame 1302)" in line


def test_info_of_a_motion_on_the_wrong_skeleton_shows_it_at_once(data_file, capsys):
    """skeleton.asf's walk read onto CMU subject 01's skeleton: 01.asf has the same bone
    names, so it loads; the limits line is what gives it away."""
    status, out, _ = run(capsys, "info", data_file("01.asf"), data_file("walk.amc"))
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("limits:"))
    assert status == 0 and "outside" in line


def test_info_of_a_pose_within_its_limits_says_so(default_asf, capsys):
    pose = default_asf.parent / "default_pose.amc"
    _, out, _ = run(capsys, "info", default_asf, pose)
    assert "limits: the frame within the skeleton's joint limits" in out

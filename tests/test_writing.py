"""Writing ASF/AMC: round trips for every real file, atomic saves."""

from __future__ import annotations

import os

import numpy as np
import pytest
from helpers import PAIRS, SKELETONS

import ikviewer as ik
from ikviewer import IkViewerError


@pytest.mark.parametrize("asf", SKELETONS)
def test_skeleton_round_trips(data_file, tmp_path, asf):
    sk = ik.load_skeleton(data_file(asf))
    ik.save_skeleton(sk, tmp_path / "out.asf")
    back = ik.load_skeleton(tmp_path / "out.asf")
    assert back.names == sk.names and back.dofs == sk.dofs
    assert np.array_equal(back.parents, sk.parents)
    for attr in ("directions", "lengths", "axis_angles", "limits", "root_position"):
        assert np.allclose(getattr(back, attr), getattr(sk, attr), rtol=1e-9, atol=1e-12), attr
    rest_a = ik.forward_kinematics(sk, sk.rest_pose()).ends
    rest_b = ik.forward_kinematics(back, back.rest_pose()).ends
    assert np.allclose(rest_a, rest_b, atol=1e-9)


@pytest.mark.parametrize("asf,amc", PAIRS)
def test_motion_round_trips_to_the_printed_precision(data_file, tmp_path, asf, amc):
    sk = ik.load_skeleton(data_file(asf))
    mo = ik.load_motion(data_file(amc), sk)
    ik.save_motion(mo, tmp_path / "out.amc")
    back = ik.load_motion(tmp_path / "out.amc", sk)
    assert back.n_frames == mo.n_frames
    assert np.array_equal(back.frame_numbers, mo.frame_numbers)
    assert np.allclose(back.values, mo.values, rtol=1e-9, atol=1e-12)
    # a second round trip is byte-identical
    ik.save_motion(back, tmp_path / "again.amc")
    assert (tmp_path / "again.amc").read_bytes() == (tmp_path / "out.amc").read_bytes()


def test_motion_written_in_radians_reads_back_equal(data_file, tmp_path):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    mo = ik.load_motion(data_file("walk.amc"), sk)
    ik.save_motion(mo, tmp_path / "rad.amc", angle_unit="rad")
    assert ":RADIANS" in (tmp_path / "rad.amc").read_text()
    assert np.allclose(ik.load_motion(tmp_path / "rad.amc", sk).values, mo.values, rtol=1e-9)


def test_failed_save_keeps_the_old_file(data_file, tmp_path, monkeypatch):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    mo = ik.load_motion(data_file("IK.amc"), sk)
    target = tmp_path / "keep.amc"
    target.write_text("old contents\n")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(IkViewerError, match="No space left"):
        ik.save_motion(mo, target)
    assert target.read_text() == "old contents\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.amc"]


def test_save_into_missing_folder_is_a_package_error(data_file, tmp_path):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    with pytest.raises(IkViewerError, match="cannot write"):
        ik.save_skeleton(sk, tmp_path / "no" / "such" / "dir.asf")

"""Every command that takes an ASF + AMC pair takes a BVH in its place: edit, render."""

from __future__ import annotations

import pytest
from helpers import run_ikviewer

import ikviewer


@pytest.fixture()
def walk_bvh(default_asf, tmp_path):
    """The bundled wave motion as a BVH (CMU bone names, so the feet are found)."""
    sk = ikviewer.load_skeleton(default_asf)
    mo = ikviewer.load_motion(default_asf.parent / "wave.amc", sk)
    path = tmp_path / "wave.bvh"
    ikviewer.save_bvh(sk, mo, path)
    return path


def test_edit_cleans_the_feet_of_a_bvh_and_writes_a_bvh(walk_bvh, tmp_path):
    out = tmp_path / "clean.bvh"
    res = run_ikviewer("edit", walk_bvh, "--cleanup-feet", "--out", out, cwd=tmp_path, check=False)
    assert res.returncode == 0, res.stderr
    sk, mo = ikviewer.load_bvh(out)
    _, source = ikviewer.load_bvh(walk_bvh)
    assert mo.n_frames == source.n_frames and sk.names == source.skeleton.names


def test_edit_on_a_skeleton_alone_says_the_motion_is_missing(default_asf, tmp_path):
    res = run_ikviewer(
        "edit", default_asf, "--cleanup-feet", "--out", "x.amc", cwd=tmp_path, check=False
    )
    assert res.returncode == 2
    assert res.stderr.strip().endswith("has no frames: give its motion (AMC or BVH)")


def test_render_draws_a_bvh_frame(walk_bvh, tmp_path):
    shot = tmp_path / "frame.png"
    res = run_ikviewer("render", walk_bvh, "--frame", 5, "--out", shot, cwd=tmp_path, check=False)
    assert res.returncode == 0, res.stderr
    assert shot.stat().st_size > 0

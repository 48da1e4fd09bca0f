"""The viewer opens BVH files (Open, drop, command line) and saves motions as BVH."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import ikviewer
from ikviewer.app import document
from ikviewer.app.document import state_from_files
from ikviewer.app.settings import Settings


@pytest.fixture()
def wave_bvh(default_asf, tmp_path):
    """The bundled wave motion written as BVH (its skeleton in the header)."""
    sk = ikviewer.load_skeleton(default_asf)
    mo = ikviewer.load_motion(default_asf.parent / "wave.amc", sk)
    path = tmp_path / "wave.BVH"  # upper case: suffixes are matched without case
    ikviewer.save_bvh(sk, mo, path)
    return path, mo


@pytest.fixture()
def state(default_asf):
    return state_from_files(default_asf, default_asf.parent / "default_pose.amc")


def test_opening_a_bvh_shows_its_skeleton_and_motion(state, wave_bvh):
    path, source = wave_bvh
    assert document.open_path(state, path) is True
    assert state.error is None
    assert state.motion is not None and state.motion.n_frames == source.n_frames
    assert state.skeleton_path == str(path)


def test_a_bvh_motion_saved_from_the_viewer_reads_back_with_the_same_pose(state, tmp_path):
    out = tmp_path / "pose.bvh"
    assert document.save_pose(state, out) is True
    sk, mo = ikviewer.load_bvh(out)
    fk_saved = ikviewer.forward_kinematics(sk, mo.values[0]).ends
    fk_shown = ikviewer.forward_kinematics(state.skeleton, state.pose).ends
    height = state.skeleton.height()
    # the BVH has no joints for dof-less ASF bones; compare the end points both name
    for i, name in enumerate(sk.names):
        if name in state.skeleton.names:
            j = state.skeleton.names.index(name)
            assert np.linalg.norm(fk_saved[i] - fk_shown[j]) < 1e-6 * height


def test_the_motion_with_ik_saves_as_bvh(wave_bvh, default_asf, tmp_path):
    st = state_from_files(default_asf, default_asf.parent / "wave.amc")
    out = tmp_path / "baked.bvh"
    assert document.save_baked_motion(st, out) is True
    _, mo = ikviewer.load_bvh(out)
    assert mo.n_frames == st.motion.n_frames


def test_a_bad_bvh_keeps_the_scene_and_says_where(state, tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT hips\n{\n  OFFSET 0 0\n}\n")
    names = state.skeleton.names
    assert document.open_path(state, bad) is False
    assert "bad.bvh:5: OFFSET: expected a finite number" in state.error
    assert state.skeleton.names == names


def test_the_open_dialog_lists_bvh_files():
    from ikviewer.app.dialogs import DIALOGS

    suffixes = {s for _, kinds in DIALOGS["open"].kinds for s in kinds}
    assert ".bvh" in suffixes
    saves = {s for _, kinds in DIALOGS["save_motion"].kinds for s in kinds}
    assert {".amc", ".bvh"} <= saves


def test_a_bvh_dropped_on_the_window_loads_and_plays(default_asf, wave_bvh):
    pytest.importorskip("imgui_bundle")
    from ikviewer.app.viewer import ViewerApp

    path, source = wave_bvh
    st = state_from_files(default_asf, default_asf.parent / "default_pose.amc")
    app = ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False)

    def test(app, ctx, out):
        ctx.yield_(2)
        app.on_glfw_drop(app.window, [str(path)])
        ctx.yield_(3)
        out["frames"] = app.state.motion.n_frames if app.state.motion else 0
        out["error"] = app.state.error

    out = {}
    app.run_test(lambda a, ctx: test(a, ctx, out))
    assert out["error"] is None
    assert out["frames"] == source.n_frames


def test_view_takes_a_bvh_on_the_command_line(wave_bvh, tmp_path):
    path, _ = wave_bvh
    shot = tmp_path / "shot.png"
    res = subprocess.run(
        [sys.executable, "-m", "ikviewer", "view", str(path), "--quit-after-frames", "3"]
        + ["--screenshot", str(shot)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "IKVIEWER_CONFIG_DIR": str(tmp_path / "cfg")},
    )
    assert res.returncode == 0, res.stderr
    assert shot.stat().st_size > 0

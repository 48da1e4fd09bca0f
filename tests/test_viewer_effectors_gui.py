"""Posing with several effectors in a real window (pytest-xvfb's X server, Mesa GL),
driven by the ImGui Test Engine as a user would: clicking bones, the panel's presets
and combo, dragging a ball, turning the gizmo, Delete and Ctrl+Z, playback with a
planted foot (the clock injected: one motion frame per window frame), and
``ikviewer view ... --save-pose``."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402
from imgui_bundle import imgui  # noqa: E402

from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402
from ikviewer.core.amc import load_motion  # noqa: E402
from ikviewer.core.fk import forward_kinematics  # noqa: E402

SIZE = (1280, 720)


pytestmark = pytest.mark.usefixtures("config_dir")


def make_app(assets_dir, motion="default_pose.amc", **kw):
    st = state_from_files(assets_dir / "default.asf", assets_dir / motion)
    return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False, **kw)


def wait_for(ctx, cond, frames=300):
    for _ in range(frames):
        if cond():
            return True
        ctx.yield_()
    return cond()


def bone_middle(app, name):
    st = app.state
    b = st.skeleton.bone_index(name)
    return app.screen_position(0.5 * (st.fk.starts[b] + st.fk.ends[b]))


def names(st):
    return [st.skeleton.names[e.bone] for e in st.effectors.items]


def test_clicking_bones_adds_effectors(assets_dir):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        ctx.mouse_move_to_pos(bone_middle(app, "rtibia"))
        ctx.key_press(imgui.Key.e)  # add-effector mode: a click adds
        ctx.mouse_click(0)
        ctx.yield_()
        out["mode"] = st.pick_mode
        ctx.key_press(imgui.Key.e)  # mode off: Shift+click still adds
        ctx.mouse_move_to_pos(bone_middle(app, "lhumerus"))
        ctx.key_down(imgui.Key.mod_shift)
        ctx.mouse_click(0)
        ctx.key_up(imgui.Key.mod_shift)
        ctx.yield_(2)
        out["names"] = names(st)
        out["selected"] = st.effectors.selected
        # a click on the first effector's ball selects it
        ctx.mouse_move_to_pos(app.screen_position(st.effectors.items[0].position))
        ctx.mouse_click(0)
        ctx.yield_()
        out["selected_after_click"] = st.effectors.selected

    out = run(make_app(assets_dir), test)
    assert out["mode"] == "effector"
    assert out["names"] == ["rtibia", "lhumerus"]
    assert out["selected"] == 1
    assert out["selected_after_click"] == 0


def test_pinned_feet_hold_while_a_hand_ball_is_dragged_then_remove_and_undo(assets_dir):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        sk = st.skeleton
        feet = [sk.bone_index("lfoot"), sk.bone_index("rfoot")]
        ctx.set_ref("IK")
        ctx.item_click("pin both feet")
        ctx.yield_()
        st.effectors.set_root("free")
        ctx.item_click("##add effector")  # the panel's filterable bone combo
        ctx.yield_()
        ctx.item_click("//$FOCUSED/rhand")
        ctx.yield_(2)
        out["names"] = names(st)
        before = st.fk.ends[feet].copy()
        x, y = app.screen_position(st.target)
        ctx.mouse_move_to_pos((x, y))
        ctx.yield_()
        out["hover"] = st.effectors.hovered
        ctx.mouse_down(0)
        drift = 0.0
        for k in range(1, 11):  # drag up and to the left, re-solving every frame
            ctx.mouse_move_to_pos((x - 4 * k, y - 4 * k))
            ctx.yield_()
            drift = max(drift, float(np.abs(st.fk.ends[feet] - before).max()))
        ctx.mouse_up(0)
        wait_for(ctx, lambda: st.status == "converged")
        drift = max(drift, float(np.abs(st.fk.ends[feet] - before).max()))
        out["drift"] = drift / sk.height()
        out["status"] = st.status
        hand = sk.bone_index("rhand")
        out["hand_error"] = float(np.linalg.norm(st.fk.ends[hand] - st.target))
        out["moved"] = float(np.linalg.norm(st.target - before.mean(axis=0)))
        # remove the selected effector (the hand) with Delete; Ctrl+Z brings it back
        ctx.mouse_move_to_pos((200, 400))
        ctx.key_press(imgui.Key.delete)
        ctx.yield_()
        out["after_delete"] = names(st)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_()
        out["after_undo"] = names(st)

    out = run(make_app(assets_dir), test)
    assert out["names"] == ["lfoot", "rfoot", "rhand"]
    assert out["hover"] == 2
    assert out["status"] == "converged"
    assert out["drift"] <= 1e-9
    assert out["hand_error"] < 1e-3
    assert out["after_delete"] == ["lfoot", "rfoot"]
    assert out["after_undo"] == ["lfoot", "rfoot", "rhand"]


def test_the_rotate_gizmo_turns_the_hand_to_its_orientation_goal(assets_dir):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        ctx.set_ref("IK")
        ctx.item_click("pin both feet")
        ctx.item_click("##add effector")
        ctx.yield_()
        ctx.item_click("//$FOCUSED/rhand")
        ctx.yield_()
        out["r0"] = st.fk.rotations[st.skeleton.bone_index("rhand")].copy()
        ctx.mouse_move_to_pos((200, 400))
        ctx.key_press(imgui.Key.t)  # the gizmo rotates the selected effector
        ctx.yield_(2)
        c = np.array(app.screen_position(st.target))
        found = None
        for k in range(6, 200, 3):  # walk up from the ball until a ring has the mouse
            ctx.mouse_move_to_pos(tuple(c + [0.0, -k]))
            ctx.yield_()
            if app.gizmo.active and st.effectors.hovered is None:
                found = c + [0.0, -k]
                break
        out["found"] = found is not None
        if found is None:
            return
        ctx.mouse_down(0)
        ctx.mouse_move_to_pos(tuple(found + [30, 10]))
        ctx.yield_(2)
        ctx.mouse_up(0)
        ctx.yield_()
        e = st.effectors.current
        out["orient_on"] = e.use_orientation
        wait_for(ctx, lambda: st.status == "converged")
        res = st.effectors.results
        out["status"] = st.status
        out["error"] = res[2].orientation_error if res else None
        turn = st.effectors.items[2].goal()[1] @ out["r0"].T
        out["goal_turn"] = float(np.arccos(np.clip((np.trace(turn) - 1) / 2, -1, 1)))

    out = run(make_app(assets_dir), test)
    assert out["found"], "no gizmo ring found above the ball"
    assert out["orient_on"]
    assert out["status"] == "converged"
    assert out["goal_turn"] > 0.05  # the drag turned the goal
    assert out["error"] is not None and out["error"] < 1e-3


def test_playback_keeps_a_planted_foot_still_for_100_frames(assets_dir):
    holder = {}
    rate = 120.0

    def clock():  # one motion frame per window frame, whatever the wall clock
        app = holder.get("app")
        return 0.0 if app is None else app.frame / rate

    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        sk = st.skeleton
        foot = sk.bone_index("lfoot")
        ctx.mouse_move_to_pos(bone_middle(app, "lfoot"))
        ctx.yield_()
        ctx.key_press(imgui.Key.p)  # pin the bone under the mouse
        ctx.yield_()
        st.effectors.set_root("free")
        planted = st.fk.ends[foot].copy()
        ctx.mouse_move_to_pos((200, 600))
        ctx.key_press(imgui.Key.space)
        frames, drift = set(), 0.0
        for _ in range(100):
            ctx.yield_()
            frames.add(st.shown_frame)
            drift = max(drift, float(np.abs(st.fk.ends[foot] - planted).max()))
        out["names"] = names(st)
        out["frames"] = len(frames)
        out["drift"] = drift / sk.height()

    app = make_app(assets_dir, "wave.amc", clock=clock)
    holder["app"] = app
    out = run(app, test)
    assert out["names"] == ["lfoot"]
    assert out["frames"] >= 100
    assert out["drift"] <= 1e-9


def test_save_pose_writes_the_pose_the_solver_reached(assets_dir, tmp_path, config_dir):
    asf, amc = assets_dir / "default.asf", assets_dir / "default_pose.amc"
    st = state_from_files(asf, amc)
    sk = st.skeleton
    fk0 = st.fk
    goal = fk0.ends[sk.bone_index("rhand")] + [1.0, 2.0, 1.0]
    out = tmp_path / "pose.amc"
    env = dict(os.environ, IKVIEWER_CONFIG_DIR=str(config_dir))
    cmd = [sys.executable, "-m", "ikviewer", "view", str(asf), str(amc), "--pin", "lfoot"]
    cmd += ["--pin", "rfoot", "--effector", "rhand", *map(str, goal), "--root", "free"]
    cmd += ["--quit-after-frames", "30", "--save-pose", str(out), "--size", "640x480"]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    pose = load_motion(out, sk).pose(0)
    fk = forward_kinematics(sk, pose)
    h = sk.height()
    for name in ("lfoot", "rfoot"):
        b = sk.bone_index(name)
        assert np.abs(fk.ends[b] - fk0.ends[b]).max() < 1e-6 * h  # AMC keeps 6 decimals
    assert np.linalg.norm(fk.ends[sk.bone_index("rhand")] - goal) < 1e-2
    # a bad bone is one line and exit 2, before any window opens
    r = subprocess.run(
        [sys.executable, "-m", "ikviewer", "view", str(asf), "--pin", "nosuchbone"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "nosuchbone" in r.stderr

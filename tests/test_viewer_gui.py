"""The viewer in a real window (pytest-xvfb's X server, Mesa GL): the ImGui Test Engine
moves the mouse, presses keys and sets widgets, as a user would, through
``ViewerApp.run_test``; ``ViewerApp.run(frames, script)`` runs plain frames.

Every window test runs the real runner, the real moderngl renderer and the real solver.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402
from imgui_bundle import imgui  # noqa: E402

from ikviewer.app import imgui_internals, solver_settings  # noqa: E402
from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.scene_view import bone_radius, framing_points  # noqa: E402
from ikviewer.app.screen_pick import MIN_PICK_PX  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402

SIZE = (1280, 720)


pytestmark = pytest.mark.usefixtures("config_dir")


@pytest.fixture()
def app(default_asf):
    st = state_from_files(default_asf, default_asf.parent / "default_pose.amc")
    return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)


def wait_for(ctx, cond, frames=300):
    for _ in range(frames):
        if cond():
            return True
        ctx.yield_()
    return cond()


def motion_end(st):
    """Where the motion itself puts the end effector in the frame shown."""
    from ikviewer import forward_kinematics

    return forward_kinematics(st.skeleton, st.motion.pose(st.clock.frame)).ends[st.end_bone]


# --------------------------------------------------------------------------- ball
def test_gizmo_arrow_moves_the_target_along_one_world_axis(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        t0 = st.target.copy()
        c = np.array(app.screen_position(t0))
        tip = np.array(app.screen_position(t0 + [0.05 * app.state.skeleton.height(), 0, 0]))
        d = (tip - c) / np.linalg.norm(tip - c)  # the world x axis on screen
        found = None
        for k in range(10, 160, 3):  # walk out along the red arrow until the gizmo has it
            ctx.mouse_move_to_pos(tuple(c + k * d))
            ctx.yield_()
            if app.gizmo.active and not app.view.hover_ball:
                found = c + k * d
                break
        out["found"] = found is not None
        if found is None:
            return
        ctx.mouse_down(0)
        ctx.mouse_move_to_pos(tuple(found + 50 * d + [0, 25]))  # the sideways part is ignored
        ctx.yield_(2)
        ctx.mouse_up(0)
        ctx.yield_()
        out["t0"], out["t1"] = t0, st.target.copy()
        out["undo"] = st.undo()
        out["t_undo"] = st.target.copy()

    out = run(app, test)
    assert out["found"], "no gizmo arrow found along the screen direction of world x"
    t0, t1 = out["t0"], out["t1"]
    assert t1[0] > t0[0] + 1e-3
    assert np.allclose(t1[1:], t0[1:], atol=1e-4)
    assert out["undo"] and np.allclose(out["t_undo"], t0)


def drag_ball(app, ctx, dx, dy, key=None):
    """Press on the ball, move by (dx, dy) pixels (holding ``key``), release."""
    x, y = app.screen_position(app.state.target)
    ctx.mouse_move_to_pos((x, y))
    ctx.yield_()
    if key is not None:
        ctx.key_down(key)
    ctx.mouse_down(0)
    ctx.mouse_move_to_pos((x + dx, y + dy))
    ctx.yield_(2)
    ctx.mouse_up(0)
    if key is not None:
        ctx.key_up(key)
    return x + dx, y + dy


def test_dragging_the_ball_keeps_it_under_the_cursor_in_the_camera_plane(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st, cam = app.state, app.view.camera
        depth0 = float((st.target - cam.eye) @ cam.basis()[2])
        out["want"] = drag_ball(app, ctx, -110, -70)
        out["got"] = app.screen_position(st.target)
        out["depth"] = (depth0, float((st.target - cam.eye) @ cam.basis()[2]))

    out = run(app, test)
    assert np.allclose(out["got"], out["want"], atol=1.5)
    assert out["depth"][1] == pytest.approx(out["depth"][0], rel=1e-6, abs=1e-6)


def test_the_hand_follows_the_dragged_ball(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        drag_ball(app, ctx, -110, -70)
        out["status"] = wait_for(ctx, lambda: st.status == "converged") and st.status
        out["gap"] = float(np.linalg.norm(st.end_position - st.target))

    out = run(app, test)
    assert out["status"] == "converged" and out["gap"] < 0.01


def test_shift_drag_moves_the_ball_along_the_line_of_sight(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        t0 = st.target.copy()
        xy0 = app.screen_position(t0)
        drag_ball(app, ctx, 0, -60, imgui.Key.mod_shift)
        out["moved"] = float(np.linalg.norm(st.target - t0))
        out["xy"] = (xy0, app.screen_position(st.target))

    out = run(app, test)
    assert out["moved"] > 0.5
    assert np.allclose(out["xy"][1], out["xy"][0], atol=1.5)


def test_holding_x_drags_the_ball_along_world_x_only(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        t0 = st.target.copy()
        drag_ball(app, ctx, 80, 10, imgui.Key.x)
        out["d"] = st.target - t0

    out = run(app, test)
    d = out["d"]
    assert abs(d[0]) > 0.3 and abs(d[1]) < 1e-9 and abs(d[2]) < 1e-9


def test_undo_redo_keys(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        out["t0"] = st.target.copy()
        x, y = app.screen_position(st.target)
        ctx.mouse_move_to_pos((x, y))
        ctx.mouse_down(0)
        ctx.mouse_move_to_pos((x + 60, y + 40))
        ctx.yield_()
        ctx.mouse_up(0)
        wait_for(ctx, lambda: st.status != "iterating")
        out["t1"] = st.target.copy()
        ctx.mouse_move_to_pos((30, 300))  # over the 3D view, away from the panel
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(2)
        out["undone"] = st.target.copy()
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.z)
        ctx.yield_(2)
        out["redone"] = st.target.copy()

    out = run(app, test)
    assert not np.allclose(out["t0"], out["t1"])
    assert np.allclose(out["undone"], out["t0"])
    assert np.allclose(out["redone"], out["t1"])


# ---------------------------------------------------------------------- panels
def test_solver_sliders_set_the_options(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.item_input_value("step", 0.5)
        ctx.item_input_value(r"iterations\/frame", 42)
        out["step"] = app.state.options.step
        out["per_frame"] = app.state.iterations_per_frame

    out = run(app, test)
    assert out["step"] == pytest.approx(0.5) and out["per_frame"] == 42


def test_method_combo_sets_damped_least_squares(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.combo_click("method/damped least squares")
        out["method"] = app.state.options.method

    out = run(app, test)
    assert out["method"] == "dls"


def test_joint_limits_checkbox_turns_limits_off(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.item_click("IK/joint limits")
        out["limits"] = app.state.options.use_limits

    out = run(app, test)
    assert out["limits"] is False


def test_end_bone_combo_sets_the_end(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.combo_click("end bone/lhand")
        ctx.yield_()
        out["end"] = app.state.skeleton.names[app.state.end_bone]

    out = run(app, test)
    assert out["end"] == "lhand"


def test_the_bone_combo_filters_while_typing(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.item_click("start bone")
        ctx.key_chars("thor")
        ctx.yield_()
        out["thorax_shown"] = ctx.item_exists("//$FOCUSED/thorax")
        out["head_shown"] = ctx.item_exists("//$FOCUSED/head")
        ctx.item_click("//$FOCUSED/thorax")
        ctx.yield_()
        out["start"] = app.state.skeleton.names[app.state.start_bone]

    out = run(app, test)
    assert out["thorax_shown"] and not out["head_shown"]
    assert out["start"] == "thorax"


def click_bone(app, ctx, name, mod):
    """Click the middle of bone ``name`` in the view with modifier key ``mod`` held."""
    st = app.state
    fk = st.fk
    b = st.skeleton.bone_index(name)
    ctx.mouse_move_to_pos(app.screen_position(0.5 * (fk.starts[b] + fk.ends[b])))
    ctx.key_down(mod)
    ctx.mouse_click(0)
    ctx.key_up(mod)
    ctx.yield_()


def test_ctrl_click_on_a_bone_sets_the_start(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        # the pose stays where it is drawn
        solver_settings.set_ik_enabled(app.state, False)
        ctx.yield_()
        click_bone(app, ctx, "rtibia", imgui.Key.mod_ctrl)
        out["start"] = app.state.skeleton.names[app.state.start_bone]

    out = run(app, test)
    assert out["start"] == "rtibia"


def test_alt_click_on_a_bone_sets_the_end(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        solver_settings.set_ik_enabled(app.state, False)
        ctx.yield_()
        click_bone(app, ctx, "ltibia", imgui.Key.mod_alt)
        out["end"] = app.state.skeleton.names[app.state.end_bone]

    out = run(app, test)
    assert out["end"] == "ltibia"


def test_ik_on_checkbox_turns_the_solve_off(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.item_click("IK/IK on")
        ctx.yield_()
        out["on"] = app.state.ik_enabled
        out["status"] = app.state.status

    out = run(app, test)
    assert out["on"] is False and out["status"] == "off"


def test_left_drag_on_empty_space_orbits(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        cam = app.view.camera
        y0 = cam.yaw
        ctx.mouse_move_to_pos((120, 200))  # empty space
        ctx.mouse_down(0)
        ctx.mouse_move_to_pos((220, 230))
        ctx.yield_()
        ctx.mouse_up(0)
        out["turned"] = cam.yaw - y0

    out = run(app, test)
    assert abs(out["turned"]) > 0.1


def test_right_drag_pans(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        cam = app.view.camera
        piv0 = cam.pivot.copy()
        ctx.mouse_move_to_pos((120, 200))
        ctx.mouse_down(1)
        ctx.mouse_move_to_pos((160, 260))
        ctx.yield_()
        ctx.mouse_up(1)
        out["moved"] = float(np.linalg.norm(cam.pivot - piv0))

    out = run(app, test)
    assert out["moved"] > 0.1


def test_the_wheel_zooms_over_the_view(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        cam = app.view.camera
        d0 = cam.distance
        ctx.mouse_move_to_pos((300, 300))
        ctx.mouse_wheel_y(2.0)
        ctx.yield_(2)
        out["zoom"] = cam.distance / d0

    out = run(app, test)
    assert out["zoom"] < 0.9


def test_the_wheel_over_the_panel_does_not_zoom(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        cam = app.view.camera
        d0 = cam.distance
        ctx.mouse_move_to_pos(ctx.item_info("IK/step").rect_full.get_center())
        ctx.mouse_wheel_y(3.0)
        ctx.yield_(2)
        out["zoom"] = cam.distance / d0

    out = run(app, test)
    assert out["zoom"] == pytest.approx(1.0)


def test_home_resets_the_view(app):
    from ikviewer.core.camera import DEFAULT_YAW

    def test(app, ctx, out):
        ctx.yield_(3)
        cam = app.view.camera
        cam.orbit(200, 40)
        cam.zoom(3.0)
        ctx.mouse_move_to_pos((300, 300))
        ctx.key_press(imgui.Key.home)
        ctx.yield_()
        out["reset"] = (cam.yaw, cam.distance / cam.home_distance)

    out = run(app, test)
    assert out["reset"][0] == pytest.approx(DEFAULT_YAW) and out["reset"][1] == 1.0


def test_drop_files_load_in_background_and_play(app, data_file, tmp_path):
    asf = data_file("01.asf")
    # a long take (01_01 twenty times over, 55,020 frames): loading it takes long enough
    # for the progress window to be seen, even with the fast reader
    text = data_file("01_01.amc").read_text(encoding="latin-1")
    cut = text.index("\n1\r\n") + 1 if "\n1\r\n" in text else text.index("\n1\n") + 1
    amc = tmp_path / "long_take.amc"
    amc.write_text(text[:cut] + text[cut:] * 20, encoding="latin-1")

    def test(app, ctx, out):
        ctx.yield_(2)
        st = app.state
        app.on_glfw_drop(app.window, [str(asf)])  # what glfw calls on a drop
        ctx.yield_(2)
        out["skeleton"] = st.skeleton_path
        out["n_bones"] = st.skeleton.n_bones
        app.on_glfw_drop(app.window, [str(amc)])
        ctx.yield_()
        out["busy"] = st.busy is not None
        out["progress_shown"] = ctx.item_exists("//##progress")
        frames = app.frame
        wait_for(ctx, lambda: st.motion is not None and st.busy is None, 600)
        out["frames_while_loading"] = app.frame - frames
        out["n_frames"] = st.motion.n_frames
        out["timeline"] = ctx.item_exists("//Playback/##frame")
        st.set_target(motion_end(st) + [0.0, 1.0, 1.0])  # reachable from the motion's pose
        ctx.mouse_move_to_pos((300, 400))
        ctx.key_press(imgui.Key.space)
        out["playing"] = st.clock.playing
        seen, errors = set(), []
        for _ in range(600):  # bounded by frames drawn, not by the wall clock
            ctx.yield_()
            seen.add(st.clock.frame)
            errors.append(st.result.error)
            if len(seen) > 10:
                break
        out["frames_seen"] = len(seen)
        out["first_errors"] = errors[:10]
        ctx.key_press(imgui.Key.space)
        f = st.clock.frame
        ctx.key_press(imgui.Key.right_arrow)
        ctx.yield_()
        out["stepped"] = st.clock.frame - f
        st.set_target(motion_end(st) + [0.0, 1.0, 1.0])
        target = st.target.copy()
        wait_for(ctx, lambda: st.status == "converged", 200)
        out["error"] = float(np.linalg.norm(st.end_position - target))
        out["target_kept"] = np.allclose(st.target, target)
        lf = st.skeleton.dof_slice("lfemur")
        out["motion_followed"] = np.allclose(st.pose[lf], st.motion.values[st.clock.frame, lf])
        out["recent"] = list(app.settings.recent_files)

    out = run(app, test)
    assert out["skeleton"] == str(asf) and out["n_bones"] == 31
    assert out["busy"] and out["progress_shown"]
    assert out["n_frames"] == 20 * 2751 and out["timeline"]
    assert out["playing"] and out["frames_seen"] > 10
    assert out["stepped"] == 1
    assert max(out["first_errors"]) < 0.5  # the chain keeps reaching while playing
    assert out["target_kept"] and out["error"] < 0.05
    assert out["motion_followed"]
    assert out["recent"][:2] == [str(amc.resolve()), str(asf.resolve())]


def test_a_motion_dropped_before_its_skeleton_loads_onto_that_skeleton(app, data_file):
    """File managers send a drop in alphabetical order (``01_01.amc`` before ``01.asf``
    here, as ``jump.amc`` before ``nycu_skeleton.asf``): the skeleton opens first."""
    asf, amc = data_file("01.asf"), data_file("01_01.amc")

    def test(app, ctx, out):
        ctx.yield_(2)
        st = app.state
        app.on_glfw_drop(app.window, [str(amc), str(asf)])
        wait_for(ctx, lambda: st.motion_path == str(amc) or (st.error and st.busy is None), 900)
        out["files"] = (st.skeleton_path, st.motion_path)
        out["frames"] = st.motion.n_frames
        out["error"] = st.error

    out = run(app, test)
    assert out["error"] is None
    assert out["files"] == (str(asf), str(amc)) and out["frames"] == 2751


def test_bad_file_shows_the_error_and_the_app_keeps_running(app, tmp_path):
    bad = tmp_path / "broken.asf"
    bad.write_text(":version 1.10\n:units\n  length many\n")
    bad_amc = tmp_path / "broken.amc"
    bad_amc.write_text(":DEGREES\n1\nroot 1 2\n")

    def test(app, ctx, out):
        ctx.yield_(2)
        st = app.state
        sk, pose = st.skeleton, st.pose.copy()
        app.dialog_result("open", str(bad))  # what the Open dialog does with a choice
        ctx.yield_(2)
        out["error"] = st.error
        out["banner"] = ctx.item_exists("//##error/Dismiss")
        out["kept"] = st.skeleton is sk and np.allclose(st.pose, pose)
        f = app.frame
        ctx.yield_(10)
        out["running"] = app.frame - f
        ctx.item_click("//##error/Dismiss")
        ctx.yield_()
        out["dismissed"] = st.error is None
        app.on_glfw_drop(app.window, [str(bad_amc)])
        wait_for(ctx, lambda: st.error is not None and st.busy is None)
        out["amc_error"] = st.error
        out["kept2"] = st.skeleton is sk and st.motion.n_frames == 1

    out = run(app, test)
    assert out["error"].startswith(f"{bad}:3: ")
    assert out["banner"] and out["kept"] and out["running"] >= 10
    assert out["dismissed"]
    assert out["amc_error"].startswith(f"{bad_amc}:")
    assert out["kept2"]


def test_a_panel_failing_half_way_is_reported_and_the_window_keeps_running(app, monkeypatch):
    """A bug that raises inside a panel, with its ImGui window still open, shows its
    error in the window; ImGui's stacks are recovered and the next frames run."""
    real = imgui.slider_float
    calls = {"n": 0}

    def flaky(*a, **k):
        calls["n"] += 1
        if calls["n"] == 40:
            raise RuntimeError("a slider broke")
        return real(*a, **k)

    monkeypatch.setattr(imgui, "slider_float", flaky)
    seen = {}

    def script(app, frame):
        if frame == 30:
            seen["error"] = app.state.error

    app.run(frames=40, script=script)
    assert app.frame == 40  # every frame ran, none died on ImGui's "Missing End()"
    assert "a slider broke" in (seen["error"] or "")


def test_save_pose_and_screenshot_through_the_dialog_path(app, tmp_path):
    def test(app, ctx, out):
        ctx.yield_(3)
        app.dialog_result("save_pose", str(tmp_path / "pose"))
        app.dialog_result("screenshot", str(tmp_path / "view.png"))
        ctx.yield_(2)
        out["error"] = app.state.error

    out = run(app, test)
    assert out["error"] is None
    from PIL import Image

    import ikviewer

    mo = ikviewer.load_motion(tmp_path / "pose.amc", app.state.skeleton)
    assert mo.n_frames == 1
    with Image.open(tmp_path / "view.png") as im:
        assert im.size == SIZE
        px = np.asarray(im.convert("RGB"))
    assert px.std() > 5  # a scene, not a blank image


def test_open_through_the_system_file_dialog(app, data_file, tmp_path, monkeypatch):
    """File > Open runs the system's dialog program (here a stand-in zenity on PATH that
    answers with a file once the test lets it, and logs how it was called); the window
    keeps drawing while the dialog is open, and the file chosen loads."""
    log, go = tmp_path / "zenity.log", tmp_path / "answer-now"
    fake = tmp_path / "bin" / "zenity"
    fake.parent.mkdir()
    # the stand-in waits for the test's go-ahead (at most 60 s), so the frames drawn while
    # it is open are counted by the test, not by a clock
    fake.write_text(
        f'#!/bin/sh\necho "$@" >> "{log}"\n'
        f'i=0; while [ ! -e "{go}" ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i+1)); done\n'
        f'echo "{data_file("01.asf")}"\n'
    )
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake.parent}{os.pathsep}{os.environ['PATH']}")
    from ikviewer.app.dialogs import native_dialogs_available

    assert native_dialogs_available()
    app.dialogs.native = True

    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.o)
        f = app.frame
        ctx.yield_(10)  # the dialog is open: these frames are drawn only if it does not block
        out["frames_while_open"] = app.frame - f
        out["loaded_before_answer"] = app.state.skeleton_path == str(data_file("01.asf"))
        go.touch()
        out["loaded"] = wait_for(
            ctx, lambda: app.state.skeleton_path == str(data_file("01.asf")), 3000
        )

    out = run(app, test)
    assert out["frames_while_open"] >= 10 and not out["loaded_before_answer"]
    assert out["loaded"]
    assert "--file-selection" in log.read_text()


class FrameClock:
    """A clock the script sets: each frame lasts ``period`` seconds."""

    def __init__(self, period: float) -> None:
        self.period, self.now = period, 0.0

    def __call__(self) -> float:
        return self.now


def put_pointer(app, x, y):
    """The mouse at (x, y) (sent each frame: the X pointer's own position may come in
    later, when the window first sees it)."""
    imgui.get_io().add_mouse_pos_event(x, y)


def throttled_app(default_asf, clock):
    st = state_from_files(default_asf, default_asf.parent / "default_pose.amc")
    return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False, clock=clock)


def test_panels_redraw_at_30_hz_while_the_mouse_is_away(default_asf):
    """Frames of 10 ms (an injected clock): the panels are redrawn every 4th frame (30 Hz
    allows one each 33.3 ms), the 3D view every frame."""
    clock = FrameClock(0.01)
    app = throttled_app(default_asf, clock)
    live = []

    def script(app, frame):
        clock.now = frame * clock.period
        if frame >= 2:
            put_pointer(app, 60.0, 300.0)  # over the 3D view
        if 20 <= frame < 120:
            live.append(app.presenter.panels_live)  # the last frame's decision

    app.run(frames=121, script=script)
    if not app.presenter.screen_keeps_content:
        pytest.skip("this window does not keep its back buffer: panels drawn every frame")
    assert sum(live) == 25


def test_panels_keep_their_pixels_between_redraws(default_asf):
    clock = FrameClock(0.01)
    app = throttled_app(default_asf, clock)
    w, h = SIZE
    same, last = [], {}

    def panel_pixels(ctx):
        x0 = int(w - app.panel_width)
        data = ctx.screen.read(viewport=(x0, 0, w - x0, h - 30), components=3, alignment=1)
        return np.frombuffer(data, dtype=np.uint8)

    def script(app, frame):
        clock.now = frame * clock.period
        if frame >= 2:
            put_pointer(app, 60.0, 300.0)
        if 20 <= frame < 60:
            if app.presenter.panels_live:
                last["px"] = panel_pixels(app.ctx)
            elif "px" in last:
                same.append(np.array_equal(panel_pixels(app.ctx), last["px"]))

    app.run(frames=61, script=script)
    if not app.presenter.screen_keeps_content:
        pytest.skip("this window does not keep its back buffer: panels drawn every frame")
    assert same and all(same)


def test_panels_redraw_every_frame_with_the_mouse_over_them(default_asf):
    clock = FrameClock(0.01)
    app = throttled_app(default_asf, clock)
    live = []

    def script(app, frame):
        clock.now = frame * clock.period
        if frame >= 2:
            put_pointer(app, SIZE[0] - 120.0, 300.0)  # over the panel
        if 10 <= frame < 30:
            live.append(app.presenter.panels_live)

    app.run(frames=31, script=script)
    assert all(live)


# ---------------------------------------------------------------- plain frames
def test_drag_puts_only_the_changed_part_on_screen_and_the_screen_stays_right(app):
    """While the ball is dragged (and again while a motion plays behind the playback
    bar), each frame puts only the changed rectangles on screen; the window's back
    buffer then holds exactly what putting the whole cached image there gives, outside
    the GUI's windows."""
    import math

    w, h = SIZE
    checks, presented = [], []
    state = {}

    def screen_rows(ctx, fbo=None):
        vis = int(w - app.panel_width)
        src = fbo if fbo is not None else ctx.screen
        data = src.read(viewport=(0, 0, vis, h - 30), components=3, alignment=1)
        return np.frombuffer(data, dtype=np.uint8).reshape(h - 30, vis, 3)

    def script(app, frame):
        io = imgui.get_io()
        st = app.state
        cache = app.presenter.cache
        if frame == 4:
            state["xy"] = app.screen_position(st.target)
            io.add_mouse_pos_event(*state["xy"])
        elif frame == 6:
            io.add_mouse_button_event(0, True)
        elif 8 <= frame < 60:
            x, y = state["xy"]
            a = 2 * math.pi * (frame - 8) / 50
            io.add_mouse_pos_event(x - 60 + 60 * math.cos(a), y + 60 * math.sin(a))
            if frame > 10:
                presented.append(cache.presented_pixels)
            if frame in (20, 33, 47):
                # the back buffer now: the last frame's picture under the GUI
                ctx = app.ctx
                got = screen_rows(ctx)
                ref = ctx.framebuffer(color_attachments=[ctx.renderbuffer((w, h), 4)])
                cache.present(ref, (w, h))
                want = screen_rows(ctx, ref)
                ref.release()
                ctx.screen.use()
                checks.append(float(np.abs(got.astype(int) - want).max()))
        elif frame == 60:
            io.add_mouse_button_event(0, False)

    app.run(frames=66, script=script)
    renderer = app.ctx.info["GL_RENDERER"] if app.ctx is not None else ""
    if "llvmpipe" in renderer:
        assert app.presenter.screen_keeps_content is True
    if not app.presenter.screen_keeps_content:
        pytest.skip(f"this window does not keep its back buffer ({renderer})")
    vis_area = (w - app.panel_width) * h
    assert np.median(presented) < 0.3 * vis_area  # the arm and ball, not the whole view
    assert checks == [0.0, 0.0, 0.0]


def test_scripted_frames_settings_and_frame_time(app, config_dir, tmp_path):
    app.save_settings = True
    seen = []

    def script(app, frame):
        seen.append(frame)

    app.run(frames=150, script=script)
    assert seen == list(range(150))
    stats = app.stats.summary(120)
    print(f"\nidle frame time: median {stats['median_ms']:.2f} ms, p99 {stats['p99_ms']:.2f} ms")
    assert stats["median_ms"] < 60  # generous: CI machines share their cores
    data = json.loads((config_dir / "settings.json").read_text())
    assert data["window_width"] == SIZE[0] and data["window_height"] == SIZE[1]
    assert (config_dir / "imgui.ini").is_file()
    assert not list(tmp_path.glob("*.ini"))


def test_view_command_screenshot(config_dir, tmp_path, default_asf):
    out = tmp_path / "shot.png"
    env = dict(os.environ, IKVIEWER_CONFIG_DIR=str(config_dir))
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "ikviewer",
            "view",
            str(default_asf),
            "--start",
            "thorax",
            "--end",
            "lhand",
            "--quit-after-frames",
            "8",
            "--screenshot",
            str(out),
            "--size",
            "960x540",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    from PIL import Image

    with Image.open(out) as im:
        assert im.size == (960, 540)
    assert not list(tmp_path.glob("*.ini"))
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "ikviewer",
            "view",
            str(default_asf),
            "--end",
            "nope",
            "--quit-after-frames",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=tmp_path,
    )
    assert r.returncode == 2 and "nope" in r.stderr


@pytest.mark.parametrize("which", ["asf", "amc"])
def test_view_command_with_a_bad_file_opens_the_window_and_shows_the_error(
    config_dir, tmp_path, default_asf, which
):
    """Like MuJoCo's viewer: a file that fails to load does not stop the window; it opens
    on what did load (the skeleton without its bad motion, else the built-in one) with the
    error in the red banner, and the exit status says that a file failed."""
    bad_asf = tmp_path / "broken.asf"
    bad_asf.write_text(":version 1.10\n:units\n  length many\n")
    bad_amc = tmp_path / "broken.amc"
    bad_amc.write_text(":DEGREES\n1\nroot 1 2\n")
    files = [str(bad_asf)] if which == "asf" else [str(default_asf), str(bad_amc)]
    out = tmp_path / "shot.png"
    env = dict(os.environ, IKVIEWER_CONFIG_DIR=str(config_dir))
    r = subprocess.run(
        [sys.executable, "-m", "ikviewer", "view", *files, "--quit-after-frames", "10"]
        + ["--screenshot", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=tmp_path,
    )
    assert r.returncode == 2
    bad = bad_asf if which == "asf" else bad_amc
    assert f"{bad}:" in r.stderr and "Traceback" not in r.stderr
    from PIL import Image

    with Image.open(out) as im:
        px = np.asarray(im.convert("RGB")).astype(int)
    band = px[35:70, 20:800]  # the banner across the top of the 3D view
    red = (band[..., 0] > 110) & (band[..., 1] < 60) & (band[..., 2] < 60)
    assert red.mean() > 0.5
    assert px[200:600, 300:800].std() > 5  # and a scene below it


# ------------------------------------------------------ bugs of the first minutes
@pytest.fixture()
def wave_app(default_asf):
    st = state_from_files(default_asf, default_asf.parent / "wave.amc")
    return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)


def press_and_nudge(ctx, ref, dxs):
    """Press the mouse on the centre of ``ref`` and move it right by each of ``dxs``
    pixels in turn (held), yielding the value getter's readings to the caller."""
    ctx.mouse_move(ref)
    x0 = imgui.get_io().mouse_pos.x
    y0 = imgui.get_io().mouse_pos.y
    ctx.mouse_down(0)
    for dx in dxs:
        ctx.mouse_move_to_pos((x0 + dx, y0))
        ctx.yield_(2)
        yield dx
    ctx.mouse_up(0)
    ctx.yield_()


def slider_controls(st):
    """(ref, value now, lo, hi, log scale) of every slider of the panel and the bar."""
    lo, hi = st.bounds
    o = lambda: st.options  # noqa: E731
    out = [
        (f"IK/target {a}", (lambda k=k: st.target[k]), lo[k], hi[k], False)
        for k, a in enumerate("xyz")
    ]
    out += [
        ("IK/step", lambda: o().step, 0.01, 1.0, False),
        ("IK/epsilon", lambda: o().epsilon, 1e-6, max(1.0, 0.1 * st.size), True),
        (r"IK/iterations\/frame", lambda: st.iterations_per_frame, 1, 200, False),
        (r"IK/iterations\/solve", lambda: o().max_iterations, 1, 1000, False),
        ("IK/cutoff", lambda: o().cutoff, 1e-8, 0.5, True),
        ("IK/max angle", lambda: o().max_angle, math.radians(0.5), math.pi, False),
        ("IK/damping", lambda: o().damping, 1e-4, 10.0, True),
        ("Playback/speed", lambda: st.clock.speed, 0.05, 4.0, True),
        ("Playback/##frame", lambda: st.clock.frame, 0, st.clock.n_frames - 1, False),
    ]
    return out


def test_every_slider_moves_a_little_with_a_small_drag_and_stays_in_range(wave_app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        # the target sliders show what is set, not a solve
        solver_settings.set_ik_enabled(st, False)
        for ref, get, lo, hi, log in slider_controls(st):
            if ref == "IK/damping":
                st.set_options(method="dls")  # damping is for damped least squares
                ctx.yield_()
            scale = np.log10 if log else (lambda v: v)
            a, b = scale(lo), scale(hi)
            seen = []
            for _ in press_and_nudge(ctx, ref, (0, 6, 12)):
                seen.append(float(get()))
            out[ref] = (seen, [(scale(v) - a) / (b - a) for v in seen], lo, hi)

    out = run(wave_app, test)
    assert len(out) == len(slider_controls(wave_app.state))
    for ref, (seen, frac, lo, hi) in out.items():
        assert all(lo <= v <= hi for v in seen), (ref, seen)
        steps = np.diff(frac)
        assert np.all(steps > 0), (ref, seen)  # moving right raises the value ...
        assert np.all(steps < 0.1), (ref, seen)  # ... by a little: 6 px of a wide track


def stretch(st):
    st.set_target(st.end_position + [3 * st.size, 0.0, 0.0])


def test_max_angle_is_typed_in_degrees_as_on_the_command_line(app):
    """``solve --max-angle 30`` is 30 degrees: so is 30 typed into the panel's slider."""

    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.item_input_value("IK/max angle", 30.0)
        ctx.yield_()
        out["max_angle"] = app.state.options.max_angle

    out = run(app, test)
    assert out["max_angle"] == pytest.approx(math.radians(30.0), rel=1e-6)


def test_reset_pose_button_gets_out_of_a_stretched_pose(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        stretch(st)
        wait_for(ctx, lambda: st.status != "iterating")
        ctx.item_click("IK/Reset pose")
        ctx.yield_(5)  # IK runs on: it must not pull the arm back out
        out["pose_is_motion"] = np.allclose(st.pose, st.motion.pose(st.clock.frame))
        out["ball_at_hand"] = np.allclose(st.target, st.end_position)

    out = run(app, test)
    assert out["pose_is_motion"] and out["ball_at_hand"]


def test_reset_target_button_puts_the_ball_at_the_hand(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        stretch(st)
        wait_for(ctx, lambda: st.status != "iterating")
        hand = st.end_position
        ctx.item_click("IK/Reset target")
        ctx.yield_(2)
        out["ball_at_hand"] = np.allclose(st.target, hand, atol=1e-9)
        out["status"] = st.status

    out = run(app, test)
    assert out["ball_at_hand"] and out["status"] == "converged"


def test_a_start_bone_off_the_end_path_keeps_the_end(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.combo_click("start bone/lhand")
        ctx.yield_()
        sk = app.state.skeleton
        out["chain"] = (sk.names[app.state.start_bone], sk.names[app.state.end_bone])

    out = run(app, test)
    assert out["chain"] == ("lhand", "rhand")


def test_choosing_the_end_bone_as_start_says_the_end_changed(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.combo_click("start bone/rhand")
        ctx.yield_()
        out["notice"] = app.state.notice

    out = run(app, test)
    assert out["notice"].startswith("end bone changed to ")


def test_a_new_end_bone_puts_the_ball_at_its_end_effector(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.combo_click("end bone/ltoes")
        ctx.yield_(2)
        st = app.state
        out["gap"] = float(np.linalg.norm(st.target - st.end_position))

    out = run(app, test)
    assert out["gap"] < 1e-6


def test_view_command_takes_a_chain_across_the_body(config_dir, tmp_path, default_asf):
    env = dict(os.environ, IKVIEWER_CONFIG_DIR=str(config_dir))
    r = subprocess.run(
        [sys.executable, "-m", "ikviewer", "view", str(default_asf)]
        + ["--start", "lhand", "--end", "rhand", "--quit-after-frames", "2"],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr


def inside(app, points) -> bool:
    x0, y0, x1, y1 = app.free_rect()
    w, h = app.view_size
    px, depth = app.view.camera.project(points, w, h)
    return bool(
        np.all(depth > 0)
        and np.all((px[:, 0] >= x0) & (px[:, 0] <= x1) & (px[:, 1] >= y0) & (px[:, 1] <= y1))
    )


def test_opening_a_skeleton_and_motion_frames_them_and_the_ball_is_in_reach(app, data_file):
    def test(app, ctx, out):
        ctx.yield_(2)
        app.view.camera.pan(2000, 0, 720)  # look away first
        app.dialog_result("open", str(data_file("01.asf")))
        ctx.yield_(3)
        app.dialog_result("open", str(data_file("01_01.amc")))
        st = app.state
        wait_for(ctx, lambda: st.motion is not None and st.motion.n_frames > 1 and not st.jobs)
        ctx.yield_(3)
        out["framed"] = inside(app, framing_points(st))
        reach = st.solver.reach
        out["reach"] = float(np.linalg.norm(st.target - st.fk.ends[0])) / reach
        out["converged"] = wait_for(ctx, lambda: st.status == "converged")

    out = run(app, test)
    assert out["framed"] and out["converged"]


def test_f_frames_into_the_part_not_covered_by_the_panel(wave_app):
    def test(app, ctx, out):
        ctx.yield_(3)
        app.view.camera.pan(1500, 300, 720)
        ctx.mouse_move_to_pos((200, 300))
        ctx.key_press(imgui.Key.f)
        ctx.yield_()
        out["framed"] = inside(app, framing_points(app.state))

    out = run(wave_app, test)
    assert out["framed"]


def test_a_folder_chosen_to_open_opens_the_dialog_there(app, tmp_path):
    def test(app, ctx, out):
        ctx.yield_(2)
        app.dialogs.native = False
        app.dialog_result("open", str(tmp_path))
        ctx.yield_(3)
        out["error"] = app.state.error
        out["open"] = app.dialogs.showing_at("open") == str(tmp_path)

    out = run(app, test)
    assert out["error"] is None and out["open"]


def test_the_method_combo_offers_adaptive_damping(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.combo_click("method/adaptive damped least squares")
        out["method"] = app.state.options.method

    out = run(app, test)
    assert out["method"] == "dls-adaptive"


def test_the_preset_combo_sets_a_named_preset(app):
    from ikviewer.core.options import PRESETS

    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.combo_click("preset/natural")
        out["options"] = app.state.options

    out = run(app, test)
    assert out["options"] == PRESETS["natural"]


def test_hovering_a_bone_shows_its_name_and_dofs(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        b = st.skeleton.bone_index("ltibia")
        fk = st.fk
        ctx.mouse_move_to_pos(app.screen_position(0.5 * (fk.starts[b] + fk.ends[b])))
        ctx.yield_(2)
        out["hover"] = app.view.hover_bone == b
        out["tip"] = app.ui.tooltip

    out = run(app, test)
    assert out["hover"] and out["tip"].startswith("ltibia") and "rx" in out["tip"]


def test_help_controls_opens_away_from_the_ball(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.menu_click("##MainMenuBar/Help/Controls")
        ctx.yield_(2)
        win = ctx.window_info("//Controls").window
        x, y = app.screen_position(app.state.target)
        x0, y0 = win.pos.x, win.pos.y
        out["over_ball"] = x0 <= x <= x0 + win.size.x and y0 <= y <= y0 + win.size.y

    out = run(app, test)
    assert out["over_ball"] is False


def test_escape_closes_an_open_menu(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        io = imgui.get_io()  # as in the app: ImGui's keyboard navigation does not do it
        io.config_flags &= ~imgui.ConfigFlags_.nav_enable_keyboard
        ctx.menu_click("##MainMenuBar/File")
        ctx.yield_()
        out["open"] = imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id)
        ctx.key_press(imgui.Key.escape)
        ctx.yield_(2)
        out["closed"] = not imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id)
        out["error"] = app.state.error

    out = run(app, test)
    assert out["open"] and out["closed"] and out["error"] is None


def test_cancel_in_the_progress_window_stops_a_save(wave_app, tmp_path, monkeypatch):
    """A bake that runs until cancelled (it reports progress as the real one does)."""
    import threading

    from ikviewer.app import document

    out_file = tmp_path / "baked.amc"
    stop = threading.Event()

    def endless_bake(inputs, progress):
        while not stop.wait(0.001):
            progress(0.5)  # raises once the job is cancelled
        raise AssertionError("not cancelled")

    monkeypatch.setattr(document, "bake_motion", endless_bake)

    def test(app, ctx, out):
        ctx.yield_(2)
        st = app.state
        app.dialog_result("save_motion", str(out_file))
        wait_for(ctx, lambda: st.busy is not None)
        ctx.item_click("//##progress/Cancel")
        out["stopped"] = wait_for(ctx, lambda: st.busy is None, 600)
        stop.set()
        out["error"] = st.error

    out = run(wave_app, test)
    assert out["stopped"] and out["error"] is None and not out_file.exists()


PANEL_CONTROLS = (
    "IK/target x",
    "IK/drag moves",
    "IK/Reset target",
    "IK/Reset pose",
    "IK/start bone",
    "IK/end bone",
    "IK/include root",
    "IK/stiff trunk",
    "IK/preset",
    "IK/IK on",
    "IK/method",
    "IK/step",
    "IK/epsilon",
    r"IK/iterations\/frame",
    r"IK/iterations\/solve",
    "IK/cutoff",
    "IK/max angle",
    "IK/joint limits",
    "Playback/Play",
    "Playback/##frame",
    "Playback/speed",
    "Playback/loop",
    "Playback/fps",
)


def tooltip_shown() -> bool:
    return any(name.startswith("##Tooltip") for name, _, _ in imgui_internals.last_frame_windows())


def test_every_control_has_a_tooltip(wave_app):
    def test(app, ctx, out):
        ctx.yield_(3)
        for ref in PANEL_CONTROLS:
            ctx.mouse_move(ref)
            out[ref] = wait_for(ctx, tooltip_shown, 120)

    out = run(wave_app, test)
    assert [ref for ref, shown in out.items() if not shown] == []


def test_at_800x600_the_panel_is_narrow_and_the_time_fits(default_asf):
    st = state_from_files(default_asf, default_asf.parent / "wave.amc")
    app = ViewerApp(st, size=(800, 600), settings=Settings(), save_settings=False)

    def test(app, ctx, out):
        ctx.yield_(3)
        bar = ctx.window_info("//Playback").window
        slider = ctx.item_info("//Playback/##frame").rect_full
        text = imgui.calc_text_size(f"{st.clock.time:.3f} / {st.clock.duration:.3f} s").x
        out["room"] = bar.pos.x + bar.size.x - slider.max.x - text
        out["panel"] = app.panel_width

    out = run(app, test)
    assert out["panel"] <= 320
    assert out["room"] >= 0


def test_enter_in_the_bone_filter_takes_the_only_match(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.item_click("end bone")
        ctx.key_chars("rhan")
        ctx.key_press(imgui.Key.enter)
        ctx.yield_(2)
        out["end"] = app.state.skeleton.names[app.state.end_bone]
        out["open"] = ctx.item_exists("//$FOCUSED/##filter")

    out = run(app, test)
    assert out["end"] == "rhand" and not out["open"]


def test_one_escape_closes_the_bone_combo_while_typing_in_its_filter(app):
    def test(app, ctx, out):
        ctx.yield_(2)
        ctx.set_ref("IK")
        ctx.item_click("start bone")
        ctx.key_chars("thor")
        ctx.yield_()
        out["open"] = ctx.item_exists("//$FOCUSED/thorax")
        ctx.key_press(imgui.Key.escape)
        ctx.yield_(2)
        out["closed"] = not ctx.item_exists("//$FOCUSED/thorax")

    out = run(app, test)
    assert out["open"] and out["closed"]


def _segment_distance(q, a, e):
    """Screen distance (px) from point q to the segment a-e; all shape (2,)."""
    d = e - a
    t = np.clip(np.dot(q - a, d) / max(np.dot(d, d), 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(q - (a + t * d)))


def test_a_small_bone_is_picked_by_a_click_a_few_pixels_off_it(data_file):
    """On a skeleton framed ~190 px tall, lhand (away from the target ball on the right
    hand) is a few pixels long and drawn ~5 px thick: a click beside it, outside its
    drawn width but within MIN_PICK_PX, where every other bone is clearly further (by
    segment, not by midpoint), takes it, and the hover shows it before the click."""
    st = state_from_files(data_file("01.asf"), data_file("01_01.amc"))
    app = ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)

    def test(app, ctx, out):
        ctx.yield_(40)  # framed
        app.view.show_gizmo = False  # the ball and its gizmo sit on the right hand
        st = app.state
        fk, b = st.fk, st.skeleton.bone_index("lhand")
        px = lambda p: np.array(app.screen_position(p))  # noqa: E731
        tall = lambda: float(np.ptp([px(p)[1] for p in fk.ends]))  # noqa: E731
        for _ in range(3):  # the framing's height scales ~ 1 / distance
            app.view.camera.distance *= tall() / 190.0
            ctx.yield_(2)
        out["height"] = tall()
        segs = [(px(fk.starts[i]), px(fk.ends[i])) for i in range(st.skeleton.n_bones)]
        a, e = segs[b]
        n = np.array([-(e - a)[1], (e - a)[0]]) / max(np.linalg.norm(e - a), 1e-9)
        mid = 0.5 * (fk.starts[b] + fk.ends[b])  # the bone's drawn radius on screen, px
        right = app.view.camera.basis()[0] * bone_radius(st)
        drawn = float(np.linalg.norm(px(mid + right) - px(mid)))

        def margin(q):  # how much further the nearest other bone is than lhand
            other = min(_segment_distance(q, *s) for i, s in enumerate(segs) if i != b)
            return other - _segment_distance(q, a, e)

        # points outside the drawn width, inside the pick radius, along the bone's length:
        # the one clearest of the other bones
        offs = np.linspace(drawn + 0.5, MIN_PICK_PX - 0.5, 3)
        beside = [a + t * (e - a) + k * n for t in (0.25, 0.5, 0.75) for k in (*offs, *-offs)]
        q = max(beside, key=margin)
        out["margin"], out["off"], out["drawn"] = margin(q), _segment_distance(q, a, e), drawn
        ctx.mouse_move_to_pos(tuple(q))
        ctx.yield_(2)
        out["hover"] = app.view.hover_bone
        hw = imgui.get_current_context().hovered_window
        out["dbg"] = (q, hw.name if hw else None)
        ctx.key_down(imgui.Key.mod_alt)
        ctx.mouse_click(0)
        ctx.key_up(imgui.Key.mod_alt)
        ctx.yield_()
        out["end"] = st.skeleton.names[st.end_bone]
        out["lhand"] = b

    out = run(app, test)
    assert 150 < out["height"] < 230
    assert out["drawn"] < out["off"] < MIN_PICK_PX  # beside the drawn bone, not on it
    assert out["margin"] > 0.25, "the test's click point is not clearly nearest lhand"
    assert out["hover"] == out["lhand"] and out["end"] == "lhand", out["dbg"]


def test_the_panel_controls_stay_put_when_status_lines_come_and_go(app, tmp_path):
    """A notice ("saved ...") or the frame-time line appearing pushed the panel down
    15-19 px, so a click meant for one control landed on another."""

    def test(app, ctx, out):
        ctx.yield_()
        ys = [ctx.item_info("IK/Reset target").rect_full.min.y]
        ctx.yield_(40)  # the frame-time line has figures now
        ys.append(ctx.item_info("IK/Reset target").rect_full.min.y)
        app.dialog_result("save_pose", str(tmp_path / "a_pose_with_a_long_name_to_save.amc"))
        ctx.yield_(3)
        out["notice"] = app.state.notice
        ys.append(ctx.item_info("IK/Reset target").rect_full.min.y)
        out["ys"] = ys

    out = run(app, test)
    assert out["notice"].startswith("saved the pose")
    assert max(out["ys"]) - min(out["ys"]) < 0.5, out["ys"]


def test_with_four_converged_effectors_the_window_idles(app):
    """Nothing moving (four effectors converged, no playback, no drag): the window
    idles at about one frame a second, waking on input, instead of redrawing."""
    from ikviewer.app.effector_edits import apply_preset
    from ikviewer.app.runner import IDLE_FPS

    app.tiers.idle_sleep = True  # as 'ikviewer view' runs it

    def test(app, ctx, out):
        ctx.yield_(3)
        apply_preset(app.state, "feet pinned, hands reach")
        out["n"] = len(app.state.effectors.items)
        wait_for(ctx, lambda: app.state.status == "converged")
        ctx.mouse_move_to_pos((300, 300))
        seen = []
        for _ in range(10):
            ctx.yield_()
            seen.append(app.runner_params.fps_idling.enable_idling)
        out["idling"] = seen
        out["fps_idle"] = app.runner_params.fps_idling.fps_idle

    out = run(app, test)
    assert out["n"] == 4 and all(out["idling"])
    assert out["fps_idle"] == IDLE_FPS <= 1.0

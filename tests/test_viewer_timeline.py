"""The clip timeline in a real window (pytest-xvfb, Mesa GL, the ImGui Test Engine): the
Clean up feet button, the ghost of the source, dragging a constraint, bake + save with
Cancel. Frames are counted, never timed."""

from __future__ import annotations

import threading

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402

from ikviewer import forward_kinematics, load_motion  # noqa: E402
from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.panels.timeline import LABEL_WIDTH, ROW_HEIGHT, rows_of  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.timeline_geometry import FrameAxis  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402
from ikviewer.core.clip import constraints_path, contact_slide, load_constraints  # noqa: E402

SIZE = (1280, 720)


pytestmark = pytest.mark.usefixtures("config_dir")


@pytest.fixture()
def app(data_file):
    st = state_from_files(data_file("skeleton.asf"), data_file("walk.amc"))
    return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)


def wait_for(ctx, cond, frames=600):
    for _ in range(frames):
        if cond():
            return True
        ctx.yield_()
    return cond()


def idle(app):
    return lambda: app.state.busy is None


def ghost_pixels(path) -> int:
    """Pixels of a PNG in the ghost's hue (violet: blue and red well above green)."""
    from PIL import Image

    with Image.open(path) as im:
        a = np.asarray(im.convert("RGB")).astype(int)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    return int(((b - g > 45) & (r - g > 20)).sum())


def test_clean_up_feet_button_pins_the_contacts(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.item_click("Playback/Clean up feet")
        ctx.yield_()
        out["done"] = wait_for(ctx, lambda: idle(app)() and app.clip.edited is not None)
        out["edited"] = app.state.motion.values.copy()
        out["contacts"] = list(app.clip.contacts)

    out = run(app, test)
    assert out["done"] and out["contacts"]
    st = app.state
    ends = forward_kinematics(st.skeleton, out["edited"]).ends
    slide = contact_slide(ends, st.skeleton, out["contacts"])
    assert max(slide) <= 1e-3 * st.skeleton.height()


def test_the_ghost_of_the_source_shows_where_the_edit_moved_the_bones(app, tmp_path):
    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        ctx.item_click("Playback/Add")  # a pin on the chain's end from frame 0
        st.set_target(st.target + [0.0, 0.25 * st.skeleton.height(), 0.0], clamp=False)
        ctx.item_click("Playback/Key")
        ctx.item_click("Playback/Solve")
        out["solved"] = wait_for(ctx, lambda: idle(app)() and app.clip.edited is not None)
        st.show_frame(10)
        app.dialog_result("screenshot", str(tmp_path / "ghost.png"))
        ctx.yield_(3)
        ctx.item_click("Playback/ghost")
        app.dialog_result("screenshot", str(tmp_path / "no_ghost.png"))
        ctx.yield_(3)
        out["error"] = st.error

    out = run(app, test)
    assert out["solved"] and out["error"] is None
    assert ghost_pixels(tmp_path / "ghost.png") > 200
    assert ghost_pixels(tmp_path / "no_ghost.png") == 0


def test_dragging_a_constraint_on_the_timeline_moves_and_resizes_it(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        clip = app.clip
        ctx.item_click("Playback/Add")
        ctx.yield_(2)
        c = clip.constraints[0]
        out["before"] = (c.start, c.end)
        rect = ctx.item_info("Playback/##timeline").rect_full
        axis = FrameAxis(rect.min.x + LABEL_WIDTH, rect.max.x, clip.n_frames)
        row = [r for r, (kind, _) in enumerate(rows_of(clip)) if kind == "constraint"][0]
        y = rect.min.y + (row + 0.5) * ROW_HEIGHT
        for name, frames in (("moved", 20), ("resized", 8)):
            left, right = axis.bar(clip.constraints[0].start, clip.constraints[0].end)
            x = 0.5 * (left + right) if name == "moved" else right  # the middle, the end
            ctx.mouse_move_to_pos((x, y))
            ctx.mouse_down(0)
            ctx.mouse_move_to_pos((x + frames * axis.pixels_per_frame, y))
            ctx.yield_(2)
            ctx.mouse_up(0)
            ctx.yield_()
            out[name] = (clip.constraints[0].start, clip.constraints[0].end)

    out = run(app, test)
    s, e = out["before"]
    assert out["moved"] == (s + 20, e + 20)
    assert out["resized"] == (s + 20, e + 28)


def test_cancel_stops_a_bake_and_writes_nothing(app, tmp_path):
    gate = threading.Event()
    path = tmp_path / "edited.amc"

    def test(app, ctx, out):
        ctx.yield_(3)
        real = app.clip.solve_fn

        def held(*args, **kw):  # the bake waits for the test to press Cancel
            gate.wait(60)
            return real(*args, **kw)

        app.clip.solve_fn = held
        ctx.item_click("Playback/Add")
        app.dialog_result("save_clip", str(path))
        out["busy"] = wait_for(ctx, lambda: app.state.busy is not None, 10)
        ctx.item_click("//##progress/Cancel")
        gate.set()
        out["stopped"] = wait_for(ctx, idle(app))
        ctx.yield_(3)
        out["error"] = app.state.error

    out = run(app, test)
    assert out["busy"] and out["stopped"] and out["error"] is None
    assert not path.exists() and not constraints_path(path).exists()


def test_save_writes_the_edited_amc_and_its_constraints_beside_it(app, tmp_path):
    path = tmp_path / "edited.amc"

    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.item_click("Playback/Add")
        app.dialog_result("save_clip", str(path))
        ctx.yield_(2)
        out["done"] = wait_for(ctx, idle(app))
        out["error"] = app.state.error
        out["values"] = app.state.motion.values.copy()
        out["constraints"] = list(app.clip.constraints)

    out = run(app, test)
    assert out["done"] and out["error"] is None
    sk = app.state.skeleton
    saved = load_motion(path, sk)
    assert np.allclose(saved.values, out["values"], atol=1e-5)
    cons = load_constraints(constraints_path(path), sk)
    assert [(c.bone, c.start, c.end) for c in cons] == [
        (c.bone, c.start, c.end) for c in out["constraints"]
    ]


def test_the_k_key_keyframes_the_selected_constraint_at_the_ball(app):
    from imgui_bundle import imgui

    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.item_click("Playback/Add")
        ctx.mouse_move_to_pos((300, 200))  # over the 3D view
        ctx.key_press(imgui.Key.k)
        ctx.yield_()
        out["keys"] = [(k.frame, k.position.copy()) for k in app.clip.constraints[0].keys]
        out["target"] = app.state.target.copy()

    out = run(app, test)
    assert len(out["keys"]) == 1 and np.allclose(out["keys"][0][1], out["target"])


def test_shift_delete_deletes_the_selected_constraint(app):
    from imgui_bundle import imgui

    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.item_click("Playback/Add")
        out["added"] = len(app.clip.constraints)
        ctx.mouse_move_to_pos((300, 200))
        ctx.key_press(imgui.Key.mod_shift | imgui.Key.delete)
        ctx.yield_()
        out["left"] = len(app.clip.constraints)

    out = run(app, test)
    assert out["added"] == 1 and out["left"] == 0


def test_the_clip_menu_adds_a_constraint(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.menu_click("##MainMenuBar/Clip/Add constraint")
        ctx.yield_()
        out["n"] = len(app.clip.constraints)

    out = run(app, test)
    assert out["n"] == 1


def test_a_keyframe_dragged_on_the_timeline_moves_to_another_frame(app):
    def test(app, ctx, out):
        ctx.yield_(3)
        clip = app.clip
        ctx.item_click("Playback/Add")
        app.state.show_frame(10)
        ctx.item_click("Playback/Key")
        ctx.yield_()
        rect = ctx.item_info("Playback/##timeline").rect_full
        axis = FrameAxis(rect.min.x + LABEL_WIDTH, rect.max.x, clip.n_frames)
        row = [r for r, (kind, _) in enumerate(rows_of(clip)) if kind == "constraint"][0]
        y = rect.min.y + (row + 0.5) * ROW_HEIGHT
        x = axis.x_of(10.5)
        ctx.mouse_move_to_pos((x, y))
        ctx.mouse_down(0)
        ctx.mouse_move_to_pos((x + 15 * axis.pixels_per_frame, y))
        ctx.yield_(2)
        ctx.mouse_up(0)
        ctx.yield_()
        c = clip.constraints[0]
        out["keys"] = [k.frame for k in c.keys]
        out["range"] = (c.start, c.end)

    out = run(app, test)
    assert out["keys"] == [25] and out["range"] == (0, 60)


def test_a_keyframed_bar_moved_on_the_timeline_keeps_its_keys_and_undoes_in_one_step(app):
    from imgui_bundle import imgui

    def test(app, ctx, out):
        ctx.yield_(3)
        clip, st = app.clip, app.state
        st.show_frame(10)
        ctx.item_click("Playback/Add")  # frames 10-70
        for f in (20, 50):
            st.show_frame(f)
            ctx.item_click("Playback/Key")
        ctx.yield_()
        c = clip.constraints[0]
        out["before"] = (c.start, c.end, [k.frame for k in c.keys])
        rect = ctx.item_info("Playback/##timeline").rect_full
        axis = FrameAxis(rect.min.x + LABEL_WIDTH, rect.max.x, clip.n_frames)
        row = [r for r, (kind, _) in enumerate(rows_of(clip)) if kind == "constraint"][0]
        y = rect.min.y + (row + 0.5) * ROW_HEIGHT
        x = axis.x_of(35.5)  # the bar's body, away from both keys
        ctx.mouse_move_to_pos((x, y))
        ctx.mouse_down(0)
        for k in (1, 2, 3):  # a drag over several frames
            ctx.mouse_move_to_pos((x + k * 10 * axis.pixels_per_frame, y))
            ctx.yield_()
        ctx.mouse_up(0)
        ctx.yield_()
        c = clip.constraints[0]
        out["moved"] = (c.start, c.end, [k.frame for k in c.keys])
        ctx.mouse_move_to_pos((300, 200))
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_()
        c = clip.constraints[0]
        out["undone"] = (c.start, c.end, [k.frame for k in c.keys])
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)  # the second key
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)  # the first key
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)  # Add
        ctx.yield_()
        out["all_undone"] = len(clip.constraints)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.y)
        ctx.yield_()
        out["redone"] = len(clip.constraints)

    out = run(app, test)
    assert out["before"] == (10, 70, [20, 50])
    assert out["moved"] == (40, 100, [50, 80])
    assert out["undone"] == out["before"]
    assert out["all_undone"] == 0 and out["redone"] == 1


def test_showing_a_solved_edit_turns_live_ik_off_and_says_so(app):
    """Live chain IK pulled the hand to the ball on every frame of the edited clip and so
    hid the edit: showing an edit turns it off, with a line saying so."""

    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        out["ik_before"] = st.ik_enabled
        ctx.item_click("Playback/Add")
        st.set_target(st.target + [0.0, 0.2 * st.skeleton.height(), 0.0], clamp=False)
        ctx.item_click("Playback/Key")
        ctx.item_click("Playback/Solve")
        wait_for(ctx, lambda: idle(app)() and app.clip.edited is not None)
        st.show_frame(20)
        ctx.yield_(3)
        out["ik_after"] = st.ik_enabled
        out["notice"] = st.notice
        out["shows_edit"] = np.allclose(st.pose, app.clip.edited[20])

    out = run(app, test)
    assert out["ik_before"] and not out["ik_after"]
    assert "live IK turned off" in out["notice"]
    assert out["shows_edit"]


def test_the_timeline_tooltip_fits_in_a_small_window(data_file):
    st = state_from_files(data_file("skeleton.asf"), data_file("walk.amc"))
    app = ViewerApp(st, size=(800, 600), settings=Settings(), save_settings=False)

    def test(app, ctx, out):
        ctx.yield_(3)
        ctx.item_click("Playback/Add")
        ctx.yield_(2)
        rect = ctx.item_info("Playback/##timeline").rect_full
        # over the new constraint's row (the rows edited come first)
        row = [r for r, (kind, _) in enumerate(rows_of(app.clip)) if kind == "constraint"][0]
        ctx.mouse_move_to_pos((rect.min.x + 140, rect.min.y + (row + 0.5) * ROW_HEIGHT))
        from imgui_bundle import imgui

        def tips():
            windows = imgui.get_current_context().windows
            return [w for w in windows if w.name.startswith("##Tooltip") and w.active]

        # the tooltip shows once the mouse has rested (ImGui's delay, counted in frames)
        wait_for(ctx, lambda: bool(tips()), 120)
        out["widths"] = [w.size.x for w in tips()]

    out = run(app, test)
    assert out["widths"] and max(out["widths"]) < 800 - 20

"""The window's decisions as pure functions, tested without a window: the key map (and
the docs written from it), layout rectangles and framing, the convergence plot's axes,
the dialog filters, the panels' redraw plan and the covered rectangles."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from ikviewer.app import keymap  # noqa: E402
from ikviewer.app.dialogs import imgui_filter, native_filters, with_suffix  # noqa: E402
from ikviewer.app.layout import (  # noqa: E402
    frame_in_rect,
    free_rect,
    home_in_rect,
    panel_width_limits,
)
from ikviewer.app.presenter import UiFacts, covered_rects, panels_due  # noqa: E402
from ikviewer.app.widgets import plot_axes, tick_labels  # noqa: E402
from ikviewer.core.camera import OrbitCamera  # noqa: E402


# ------------------------------------------------------------------------- key map
def test_docs_show_the_key_map_tables(repo_root):
    doc = (repo_root / "docs" / "controls.md").read_text()
    assert keymap.key_table() in doc
    assert keymap.mouse_table() in doc


def test_every_chord_triggers_exactly_its_action():
    for b in keymap.KEYMAP:
        for chord in b.chords:
            mods, key = keymap.parse_chord(chord)
            assert [x.action for x in keymap.actions_for(key, mods)] == [b.action]


def test_a_chord_needs_its_exact_modifiers():
    assert [b.action for b in keymap.actions_for("Z", frozenset({"Ctrl"}))] == ["undo"]
    assert [b.action for b in keymap.actions_for("Z", frozenset({"Ctrl", "Shift"}))] == ["redo"]
    assert keymap.actions_for("Z", frozenset()) == []


def test_plain_keys_are_ignored_while_a_widget_has_the_keyboard():
    assert keymap.actions_for("F", frozenset(), typing=True) == []
    assert [b.action for b in keymap.actions_for("O", frozenset({"Ctrl"}), typing=True)] == ["open"]


def test_menu_shortcuts_come_from_the_key_map():
    assert keymap.shortcut("redo") == "Ctrl+Shift+Z"
    assert keymap.shortcut("reset_view") == "Home"
    assert keymap.shortcut("reset_pose") == ""


def test_every_key_map_action_exists_in_the_viewer():
    from ikviewer.app.settings import Settings
    from ikviewer.app.viewer import ViewerApp

    app = ViewerApp(settings=Settings(), save_settings=False)  # no window yet
    assert {b.action for b in keymap.KEYMAP} <= set(app.actions)


# --------------------------------------------------------------------------- layout
def test_the_free_rect_leaves_out_the_panel_and_the_playback_bar():
    x0, y0, x1, y1 = free_rect((1280, 720), 370, 60)
    assert x0 == 0 and x1 == 910
    assert y0 > 0 and y1 < 720 - 60


def test_at_800x600_the_panel_takes_at_most_two_fifths():
    lo, hi = panel_width_limits(800)
    assert lo <= hi <= 320


def test_framing_puts_every_point_inside_the_free_rect():
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(50, 3)) * [10, 30, 5] + [100, 0, -40]
    cam = OrbitCamera()
    rect = free_rect((1280, 720), 370, 60)
    frame_in_rect(cam, pts, (1280, 720), rect)
    px, depth = cam.project(pts, 1280, 720)
    assert np.all(depth > 0)
    assert np.all(px[:, 0] >= rect[0]) and np.all(px[:, 0] <= rect[2])
    assert np.all(px[:, 1] >= rect[1]) and np.all(px[:, 1] <= rect[3])


def test_home_centres_the_framed_points_in_the_free_rect():
    pts = np.array([[0.0, 0, 0], [10, 20, 5]])
    cam = OrbitCamera()
    rect = free_rect((1280, 720), 370, 60)
    centre = frame_in_rect(cam, pts, (1280, 720), rect)
    cam.yaw += 1.0
    home_in_rect(cam, centre, (1280, 720), rect)
    px, _ = cam.project(centre, 1280, 720)
    assert px[0] == pytest.approx([(rect[0] + rect[2]) / 2, (rect[1] + rect[3]) / 2], abs=1e-6)


# ----------------------------------------------------------------------- the plot
def test_the_plot_of_an_empty_history_has_finite_sane_axes():
    (x0, x1), (y0, y1), ticks = plot_axes([])
    assert (x0, x1) == (0.0, 1.0)
    assert 0 < y0 < y1 and y1 / y0 == pytest.approx(10.0)


def test_the_plot_of_a_zero_iteration_solve_has_sane_axes():
    (x0, x1), (y0, y1), _ = plot_axes([0.0])
    assert x1 > x0 and y0 >= 1e-12 and y1 / y0 >= 10


def test_an_error_of_zero_is_labelled_0_not_1e_12():
    _, (y0, y1), ticks = plot_axes([0.0, 0.0])
    assert tick_labels(ticks) == ["0"] and y0 <= ticks[0] <= y1


def test_an_error_within_one_decade_still_gets_tick_labels():
    _, (y0, y1), ticks = plot_axes([0.5, 0.4, 0.31])
    inside = [t for t in ticks if y0 <= t <= y1]
    assert len(inside) >= 3


def test_the_plot_range_covers_the_history():
    h = [12.0, 3.0, 0.02, 1e-5]
    _, (y0, y1), _ = plot_axes(h)
    assert y0 <= min(h) and y1 >= max(h)


# -------------------------------------------------------------------------- dialogs
def test_the_open_dialog_shows_upper_case_suffixes():
    f = imgui_filter("open")
    for s in (".asf", ".ASF", ".amc", ".AMC"):
        assert s in f
    assert "*.ASF" in " ".join(native_filters("open"))


def test_a_save_path_gets_its_suffix_once():
    assert with_suffix("save_pose", "/x/pose") == "/x/pose.amc"
    assert with_suffix("save_pose", "/x/POSE.AMC") == "/x/POSE.AMC"
    assert with_suffix("open", "/x/a") == "/x/a"


def test_a_save_name_of_any_kind_the_dialog_offers_is_kept():
    """``NAME.bvh`` typed, or a bare name with the BVH filter chosen (ImFileDialog adds
    the filter's suffix), is saved as BVH, never as ``NAME.bvh.amc``; in every save
    dialog of a motion (pose, motion with IK, edited clip)."""
    for action in ("save_pose", "save_motion", "save_clip"):
        assert with_suffix(action, "/x/walk.bvh") == "/x/walk.bvh"
        assert with_suffix(action, "/x/WALK.BVH") == "/x/WALK.BVH"
        assert with_suffix(action, "/x/walk") == "/x/walk.amc"
        assert "*.bvh *.BVH" in native_filters(action)


def test_the_imgui_filter_shows_each_kind_once_without_its_braces():
    """ImFileDialog shows what follows the last ``}`` as one more filter: the string
    ends with every file, so no kind is shown twice with "{.bvh,.BVH}" in its name."""
    for action in ("save_pose", "save_motion", "save_clip", "screenshot", "open"):
        assert imgui_filter(action).endswith("},.*")


# --------------------------------------------------------------------- panel plan
def due(facts, now=1.0, last=0.99, **kw):
    args = dict(size=(1280, 720), panel_width=370, playback_height=60)
    args.update(kw)
    return panels_due(facts, now=now, last_draw=last, **args)


def test_panels_are_not_redrawn_before_their_period_with_the_mouse_away():
    assert not due(UiFacts(mouse=(100, 300)))


def test_panels_are_redrawn_once_their_period_passed():
    assert due(UiFacts(mouse=(100, 300)), now=1.0, last=1.0 - 0.034)


def test_panels_are_redrawn_with_the_mouse_over_them():
    assert due(UiFacts(mouse=(1200, 300)))
    assert due(UiFacts(mouse=(100, 700)))  # over the playback bar


def test_panels_are_redrawn_while_a_widget_or_popup_is_in_use():
    assert due(UiFacts(mouse=(100, 300), typing_or_active=True))
    assert due(UiFacts(mouse=(100, 300), popup_open=True))
    assert due(UiFacts(mouse=(100, 300), other_windows=True))


def test_covered_rects_skip_the_panel_and_opaque_windows():
    wins = [("IK", (910, 20), (370, 700)), ("Playback", (8, 650), (800, 60))]
    assert covered_rects(wins, 720, (1, 1), 370) == []


def test_covered_rects_flip_a_window_to_framebuffer_rows():
    r = covered_rects([("Controls", (10, 30), (100, 50))], 720, (1, 1), 370)
    assert r == [(8, 720 - 80 - 2, 112, 720 - 30 + 2)]


def test_a_window_placed_beside_a_point_never_covers_it():
    from ikviewer.app.layout import beside

    rect = (0.0, 20.0, 910.0, 620.0)
    for point in ((550.0, 324.0), (100.0, 100.0), (900.0, 600.0), (455.0, 320.0)):
        (x, y), (w, h) = beside(point, rect, (600.0, 540.0))
        assert w > 0 and h > 0
        assert not (x - 40 <= point[0] <= x + w + 40 and y - 40 <= point[1] <= y + h + 40)
        assert rect[0] <= x and x + w <= rect[2] and rect[1] <= y and y + h <= rect[3]


def test_the_window_may_idle_only_while_nothing_moves(default_asf):
    from ikviewer.app.document import state_from_files
    from ikviewer.app.presenter import nothing_moves
    from ikviewer.app.view import Drag, ViewState

    st = state_from_files(default_asf)
    view = ViewState()
    st.solve_until_done(50)
    assert nothing_moves(st, view)
    st.set_target(st.target + 1.0)
    assert not nothing_moves(st, view)  # IK has work to do
    st.solve_until_done(50)
    view.drag = Drag("orbit", 0, (0.0, 0.0))
    assert not nothing_moves(st, view)

"""The viewer's layout in a real window (ImGui Test Engine): the panels keep their size
and place through window resizes and as the clip's rows come and go."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402

from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402

SIZE = (1280, 720)
pytestmark = pytest.mark.usefixtures("config_dir")


@pytest.fixture()
def app(default_asf):
    st = state_from_files(default_asf, default_asf.parent / "default_pose.amc")
    return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)


def set_window_size(app, ctx, size) -> None:
    import glfw

    glfw.set_window_size(app.window, *size)
    for _ in range(60):  # the X server and GLFW take a few frames
        ctx.yield_()
        if app.view_size == tuple(map(float, size)):
            break
    ctx.yield_(3)


def test_the_panel_gets_its_width_back_after_the_window_shrinks_and_grows(app):
    """A smaller window clamps the panel to two fifths of it; growing the window again
    used to leave it clamped, clipping its controls."""

    def test(app, ctx, out):
        ctx.yield_(3)
        out["before"] = app.panel_width
        set_window_size(app, ctx, (700, 500))
        out["small"] = app.panel_width
        set_window_size(app, ctx, SIZE)
        out["after"] = app.panel_width
        redo = ctx.item_info("IK/Redo").rect_full
        out["redo_right"], out["edge"] = redo.max.x, SIZE[0]

    out = run(app, test)
    assert out["small"] <= 0.4 * 700 < out["before"]
    assert out["after"] == pytest.approx(out["before"])
    assert out["redo_right"] <= out["edge"] - 8


@pytest.fixture()
def walk_app(data_file):
    st = state_from_files(data_file("skeleton.asf"), data_file("walk.amc"))
    return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)


def test_the_playback_buttons_stay_put_when_clean_up_adds_rows(walk_app):
    """Clean up feet adds a constraint row per foot: the playback window grew with them
    (toward the feet), so a click meant for Play landed on the speed slider."""

    def test(app, ctx, out):
        ctx.yield_(3)
        out["before"] = ctx.item_info("Playback/Play").rect_full.min.y, app.playback_height
        ctx.item_click("Playback/Clean up feet")
        for _ in range(900):
            ctx.yield_()
            if app.state.busy is None and app.clip.edited is not None:
                break
        ctx.yield_(3)
        out["rows"] = len(app.clip.feet) + len({c.bone for c in app.clip.constraints})
        out["after"] = ctx.item_info("Playback/Play").rect_full.min.y, app.playback_height

    out = run(walk_app, test)
    assert out["rows"] > 4  # more rows than the timeline shows at once
    assert out["after"] == pytest.approx(out["before"])


def window_pixels(app) -> np.ndarray:
    """The window's back buffer as (H, W, 3) int, row 0 at the top (read before a frame
    draws: it holds the last frame where the window keeps its back buffer)."""
    w, h = map(int, app.view_size)
    data = app.ctx.screen.read(viewport=(0, 0, w, h), components=3, alignment=1)
    return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1].astype(int)


def test_blend_in_ramps_at_frame_0_stay_off_the_row_labels(data_file):
    """A pin from frame 0 has its blend-in ramp before the first frame: it was drawn
    over the row labels."""
    from ikviewer.app.panels.timeline import LABEL_WIDTH, ROW_HEIGHT, rows_of

    def make():
        st = state_from_files(data_file("skeleton.asf"), data_file("walk.amc"))
        return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)

    where = {}

    def find(app, ctx):
        ctx.yield_(3)
        where["rect"] = ctx.item_info("Playback/##timeline").rect_full

    make().run_test(lambda a, ctx: find(a, ctx))
    seen = {}

    def script(app, frame):
        if frame == 3:
            app.state.show_frame(0)
            app.do("add_constraint")  # a pin from frame 0, its blend-in before it
        if frame == 30:
            rect = where["rect"]
            row = [r for r, (k, _) in enumerate(rows_of(app.clip)) if k == "constraint"][0]
            y = int(rect.min.y + (row + 0.5) * ROW_HEIGHT)
            x0 = int(rect.min.x + LABEL_WIDTH)
            img = window_pixels(app)
            labels, bar = img[y - 5 : y + 5, x0 - 60 : x0 - 1], img[y - 5 : y + 5, x0 + 4 : x0 + 14]
            seen["blend_in"] = app.clip.constraints[0].blend_in
            seen["keeps"] = app.presenter.screen_keeps_content
            seen["labels"] = int(((labels[..., 2] - labels[..., 0]) > 60).sum())
            seen["bar"] = int(((bar[..., 2] - bar[..., 0]) > 60).sum())

    make().run(frames=31, script=script)
    if not seen["keeps"]:
        pytest.skip("this window does not keep its back buffer between frames")
    assert seen["blend_in"] > 0
    assert seen["bar"] > 0  # the pin is drawn where its frames are
    assert seen["labels"] == 0


def test_a_notice_wider_than_the_panel_is_cut_with_dots_on_one_line():
    """The status notice ("live IK turned off: ...") ran off the panel's edge."""
    from ikviewer.app.widgets import fit_line

    def measure(t):
        return 7.0 * len(t)  # a font 7 px per character

    long = "live IK turned off: the clip's edit is shown; turn it on in the IK panel"
    cut = fit_line(long, 200.0, measure)
    assert cut.endswith("...") and measure(cut) <= 200.0
    assert long.startswith(cut[:-3])
    assert fit_line("saved", 200.0, measure) == "saved"
    assert fit_line("two\nlines", 200.0, measure) == "two..."


def test_the_imgui_file_dialog_opens_in_its_icon_view_without_folder_sizes(app, tmp_path):
    """ImFileDialog's details view gives every folder the size 18014398509481984.000
    KiB (from its C++: no way to hide that column); its icon view shows no sizes."""
    from imgui_bundle import im_file_dialog as ifd

    from ikviewer.app.dialogs import FileDialogs

    def test(app, ctx, out):
        ctx.yield_(2)
        dialogs = FileDialogs(native=False)
        dialogs.show("open", str(tmp_path))
        ctx.yield_(5)
        out["zoom"] = ifd.FileDialog.instance().get_zoom()
        out["showing"] = dialogs.showing_at("open")
        dialogs.close_all()
        ifd.FileDialog.instance().close()

    out = run(app, test)
    assert out["showing"] == str(tmp_path)
    assert out["zoom"] > 1.0

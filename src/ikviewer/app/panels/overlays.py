"""Windows over the 3D view: the error banner, the progress of a background job (with
Cancel), Help > Controls, the tooltip of the bone under the mouse."""

from __future__ import annotations

from pathlib import Path

from imgui_bundle import imgui

from ..keymap import MOUSE, key_rows
from ..layout import away_from

_FIXED = (
    imgui.WindowFlags_.no_title_bar
    | imgui.WindowFlags_.no_resize
    | imgui.WindowFlags_.no_saved_settings
)
CONTROLS_SIZE = (560.0, 520.0)


def banner(app) -> None:
    st = app.state
    if not st.error:
        return
    x0, y0, x1, _ = app.free_rect()
    width = min(x1 - x0 - 24, 900)
    imgui.set_next_window_pos((x0 + (x1 - x0 - width) / 2, y0 + 14))
    imgui.set_next_window_size((width, 0))
    imgui.push_style_color(imgui.Col_.window_bg, (0.55, 0.08, 0.08, 0.95))
    imgui.push_style_color(imgui.Col_.border, (1.0, 0.4, 0.4, 1.0))
    imgui.begin(
        "##error", None, _FIXED | imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_collapse
    )
    imgui.push_text_wrap_pos(width - 90)
    imgui.text_wrapped(st.error)
    imgui.pop_text_wrap_pos()
    imgui.same_line(width - 80)
    if imgui.button("Dismiss"):
        st.clear_error()
    imgui.end()
    imgui.pop_style_color(2)


def progress(app) -> None:
    job = app.state.busy
    if job is None:
        return
    w, h = app.view_size
    imgui.set_next_window_pos((w / 2, h / 2), 0, (0.5, 0.5))
    imgui.set_next_window_size((420, 0))
    imgui.begin("##progress", None, _FIXED)
    verb = "Loading" if job.label == "load" else "Saving"
    imgui.text(f"{verb} {Path(job.path).name if job.path else ''} ...")
    imgui.progress_bar(job.progress, (-80, 0), f"{100 * job.progress:.0f} %")
    imgui.same_line()
    imgui.begin_disabled(job.cancelled)
    if imgui.button("Cancel"):
        job.cancel()
    imgui.end_disabled()
    imgui.set_item_tooltip("stop this job; nothing is loaded or written")
    imgui.end()


def controls_window(app) -> None:
    if not app.ui.show_controls:
        return
    rect = app.free_rect()
    ball = app.screen_position(app.state.target)
    if imgui.is_window_appearing() or app.ui.controls_placed is None:
        app.ui.controls_placed = away_from(ball, rect, CONTROLS_SIZE)
    imgui.set_next_window_pos(app.ui.controls_placed, imgui.Cond_.appearing)
    imgui.set_next_window_size(CONTROLS_SIZE, imgui.Cond_.appearing)
    _, app.ui.show_controls = imgui.begin("Controls", True)
    for rows in (MOUSE, key_rows()):
        for k, v in rows:
            imgui.text(k)
            imgui.same_line(250)
            imgui.text_disabled(v)
        imgui.separator()
    imgui.end()
    if not app.ui.show_controls:
        app.ui.controls_placed = None


def bone_tooltip(app) -> None:
    """The name and dofs of the bone under the mouse."""
    b = app.view.hover_bone
    app.ui.tooltip = None
    if b is None or app.view.drag is not None:
        return
    sk = app.state.skeleton
    dofs = " ".join(sk.dofs[b]) if sk.dofs[b] else "none"
    app.ui.tooltip = f"{sk.names[b]}  (dofs: {dofs})"
    imgui.set_tooltip(app.ui.tooltip)

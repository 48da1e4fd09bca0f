"""Windows over the 3D view: the error banner, the progress of a background job (with
Cancel), Help > Controls, the tooltip of the bone under the mouse."""

from __future__ import annotations

from pathlib import Path

from imgui_bundle import imgui

from ..keymap import MOUSE, key_rows
from ..layout import beside

#: what the progress window says a job is doing, by its label (others: "Saving")
VERBS = {
    "load": "Loading",
    "cleanup": "Cleaning up the feet",
    "solve": "Solving the clip's constraints",
    "bake": "Baking and saving",
    "retarget": "Retargeting onto",
}
_FIXED = (
    imgui.WindowFlags_.no_title_bar
    | imgui.WindowFlags_.no_resize
    | imgui.WindowFlags_.no_saved_settings
)
CONTROLS_SIZE = (600.0, 540.0)


#: the banner's (background, border) colours: an error, a warning (the motion's limits)
ERROR_COLOURS = ((0.55, 0.08, 0.08, 0.95), (1.0, 0.4, 0.4, 1.0))
WARNING_COLOURS = ((0.45, 0.32, 0.04, 0.95), (0.95, 0.75, 0.3, 1.0))


def banner(app) -> None:
    """The error (red), else the warning (amber: how far the motion leaves its limits),
    over the top of the view, with Dismiss."""
    st = app.state
    text = st.error or st.warning
    if not text:
        return
    x0, y0, x1, _ = app.free_rect()
    # right of the Retarget window (0 when closed), which would hide it
    x0 = max(x0, min(app.retarget.window_right, x1 - 320.0))
    width = min(x1 - x0 - 24, 900)
    imgui.set_next_window_pos((x0 + (x1 - x0 - width) / 2, y0 + 14))
    imgui.set_next_window_size((width, 0))
    bg, border = ERROR_COLOURS if st.error else WARNING_COLOURS
    imgui.push_style_color(imgui.Col_.window_bg, bg)
    imgui.push_style_color(imgui.Col_.border, border)
    name = "##error" if st.error else "##warning"
    imgui.begin(name, None, _FIXED | imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_collapse)
    imgui.push_text_wrap_pos(width - 90)
    imgui.text_wrapped(text)
    imgui.pop_text_wrap_pos()
    imgui.same_line(width - 80)
    if imgui.button("Dismiss"):
        dismiss_banner(st)
    imgui.end()
    imgui.pop_style_color(2)


def dismiss_banner(state) -> None:
    """The banner's Dismiss (and Esc): the error, else the warning (limits), goes."""
    if state.error is None:
        state.warning = None
    state.error = None


def progress(app) -> None:
    job = app.state.busy
    if job is None:
        return
    w, h = app.view_size
    imgui.set_next_window_pos((w / 2, h / 2), 0, (0.5, 0.5))
    imgui.set_next_window_size((420, 0))
    imgui.begin("##progress", None, _FIXED)
    verb = VERBS.get(job.label, "Saving")
    imgui.text(f"{verb} {Path(job.path).name if job.path else ''} ...")
    imgui.progress_bar(job.progress, (-80, 0), f"{100 * job.progress:.0f} %")
    imgui.same_line()
    imgui.begin_disabled(job.cancelled)
    if imgui.button("Cancel"):
        job.cancel()
    imgui.end_disabled()
    imgui.set_item_tooltip("stop this job; nothing is loaded or written")
    imgui.text_disabled(job.step or " ")  # always a line: the window keeps its height
    imgui.end()


def controls_window(app) -> None:
    """Help > Controls, from the key map, placed beside the ball (never over it)."""
    ui = app.ui
    if not ui.show_controls:
        return
    if ui.controls_placed is None:
        ball = app.screen_position(app.state.target)
        ui.controls_placed = beside(ball, app.free_rect(), CONTROLS_SIZE)
    pos, size = ui.controls_placed
    imgui.set_next_window_pos(pos, imgui.Cond_.appearing)
    imgui.set_next_window_size(size, imgui.Cond_.appearing)
    _, ui.show_controls = imgui.begin("Controls", True)
    if imgui.begin_table("##controls", 2, imgui.TableFlags_.sizing_stretch_prop):
        for k, v in (*MOUSE, ("", ""), *key_rows()):
            imgui.table_next_row()
            imgui.table_next_column()
            imgui.text_wrapped(k)
            imgui.table_next_column()
            imgui.text_wrapped(v)
        imgui.end_table()
    imgui.end()
    if not ui.show_controls:
        ui.controls_placed = None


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

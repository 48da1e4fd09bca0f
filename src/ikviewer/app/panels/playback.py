"""The playback bar along the bottom of the 3D view: play/pause, frame step, timeline,
speed, loop, frame rate and the time."""

from __future__ import annotations

from imgui_bundle import imgui

from ...core.defaults import DEFAULT_FRAME_RATE
from ..layout import GAP
from ..widgets import log_slider, tip
from .timeline import timeline


def playback_bar(app, x: float, right: float) -> float:
    """Draw the bar from ``x`` to ``right`` at the window's bottom; returns its height
    (0 when there is no motion to play)."""
    st = app.state
    mo = st.motion
    if mo is None or mo.n_frames <= 1:
        return 0.0
    _, h = app.view_size
    imgui.set_next_window_pos((x, h - GAP), imgui.Cond_.always, (0.0, 1.0))
    imgui.set_next_window_size((max(right - GAP - x, 300), 0), imgui.Cond_.always)
    # opaque, title bar included (the theme's are translucent)
    imgui.set_next_window_bg_alpha(1.0)
    style = imgui.get_style()
    cols = (imgui.Col_.title_bg, imgui.Col_.title_bg_active, imgui.Col_.title_bg_collapsed)
    for col in cols:
        v = style.color_(col)
        imgui.push_style_color(col, (v.x, v.y, v.z, 1.0))
    expanded, _ = imgui.begin("Playback", None, imgui.WindowFlags_.no_move)
    height = imgui.get_window_height()
    if expanded:
        _controls(app)
        timeline(app)
    imgui.end()
    imgui.pop_style_color(len(cols))
    return height


def _controls(app) -> None:
    c = app.state.clock
    n = c.n_frames
    if imgui.button("Pause" if c.playing else "Play", (60, 0)):
        app.do("play")
    tip("play / pause (Space)")
    imgui.same_line()
    if imgui.arrow_button("##prev", imgui.Dir.left):
        app.do("prev_frame")
    tip("previous frame (Left)")
    imgui.same_line()
    if imgui.arrow_button("##next", imgui.Dir.right):
        app.do("next_frame")
    tip("next frame (Right)")
    imgui.same_line()
    time_text = f"{c.time:.3f} / {c.duration:.3f} s"
    room = imgui.calc_text_size(time_text).x + imgui.get_style().item_spacing.x
    imgui.push_item_width(-room)
    changed, f = imgui.slider_int("##frame", c.frame, 0, n - 1, f"frame %d / {n - 1}")
    imgui.pop_item_width()
    tip("the frame shown (0-based)")
    if changed:
        app.state.show_frame(f)
    imgui.same_line()
    imgui.text(time_text)
    tip("time of the frame shown / time of the last frame, seconds")
    imgui.push_item_width(110)
    changed, v = log_slider("speed", c.speed, 0.05, 4.0, f"{c.speed:.2f}x")
    tip("playback speed, times real time (log scale)")
    if changed:
        c.speed = v
    imgui.same_line()
    _, c.loop = imgui.checkbox("loop", c.loop)
    tip("start again after the last frame")
    imgui.same_line()
    changed, v = imgui.input_float("fps", c.frame_rate, 0, 0, "%.1f")
    tip(f"the motion's frame rate, frames per second (AMC stores none: {DEFAULT_FRAME_RATE:g})")
    if changed:
        c.set_frame_rate(v)
    imgui.pop_item_width()

"""The clip timeline under the playback controls: the clip-edit buttons, then one row per
constrained bone with its constraints and one row per foot with its detected contacts
(bar over the range, ramps over the blends, keyframes as diamonds) and the playhead.
Press on a bar to select it, drag its middle to move it, an end to resize it, a keyframe
to move the key; a press elsewhere shows that frame. The decisions are ``timeline_geometry``'s."""

from __future__ import annotations

from imgui_bundle import imgui

from ..timeline_geometry import (
    Drag,
    FrameAxis,
    dragged_key,
    dragged_range,
    hit_bar,
    hit_key,
    ramp_polygon,
    row_at,
    shown_rows,
)
from ..widgets import tip

#: height of one timeline row and width of the row labels, pixels
ROW_HEIGHT = 18.0
LABEL_WIDTH = 96.0
#: rows the timeline shows at once (the wheel scrolls through more): the playback window
#: keeps its height as constraints come and go, so its buttons stay where they were
VISIBLE_ROWS = 4
#: colours (r, g, b, a) in [0, 1]
CONTACT = (0.35, 0.78, 0.45, 0.85)
PIN = (0.30, 0.56, 0.98, 0.85)
GOAL = (0.98, 0.62, 0.25, 0.85)
KEY = (1.0, 0.92, 0.35, 1.0)
PLAYHEAD = (1.0, 0.35, 0.30, 1.0)
ROW_BG = (1.0, 1.0, 1.0, 0.05)


def _col(rgba, alpha: float = 1.0) -> int:
    r, g, b, a = rgba
    return imgui.get_color_u32(imgui.ImVec4(r, g, b, a * alpha))


def rows_of(clip) -> list[tuple[str, str]]:
    """(kind, bone) of every row: ``("constraint", bone)`` then ``("contact", foot)``
    (the rows edited come first: they show without scrolling)."""
    bones = list(dict.fromkeys(c.bone for c in clip.constraints))
    return [("constraint", b) for b in bones] + [("contact", f) for f in clip.feet]


def timeline(app) -> None:
    """The clip-edit buttons and the timeline (inside the playback window)."""
    clip = app.clip
    if clip.n_frames < 2:
        return
    _buttons(app)
    rows = rows_of(clip)
    if not rows:
        p = imgui.get_cursor_pos()
        imgui.text_disabled("no feet found and no constraints: Add makes one")
        imgui.set_cursor_pos(p)
        imgui.dummy((1, ROW_HEIGHT * VISIBLE_ROWS))  # the height rows will take
        return
    shown = shown_rows(len(rows), app.ui.timeline_first_row, VISIBLE_ROWS)
    app.ui.timeline_first_row = shown.start
    _canvas(app, [rows[r] for r in shown], len(rows))


def _buttons(app) -> None:
    clip = app.clip
    for label, action, help_text in (
        ("Clean up feet", "cleanup_feet", "pin every detected foot contact and solve the clip"),
        (
            "Add",
            "add_constraint",
            "add a pin on the end bone from this frame (0.5 s, 0.1 s blends)",
        ),
        ("Key", "set_key", "keyframe the selected constraint at this frame at the ball (K)"),
        ("Delete", "delete_constraint", "delete the selected constraint (Delete)"),
        ("Solve", "solve_clip", "solve the constraints over the clip and preview the edit"),
        ("Save edited...", "save_clip", "bake the edit, save it as AMC or BVH + constraints JSON"),
    ):
        imgui.begin_disabled(not app.action_enabled(action))
        if imgui.button(label):
            app.do(action)
        imgui.end_disabled()
        tip(help_text)
        imgui.same_line()
    _, clip.show_ghost = imgui.checkbox("ghost", clip.show_ghost)
    tip("draw the source motion's pose (the ghost) beside the edited one")
    imgui.same_line()
    if clip.edited is None:
        state = "source"
    else:
        state = "edited (out of date: Solve)" if clip.stale else "edited"
    n = len(clip.constraints)
    imgui.text_disabled(f"{n} constraint{'' if n == 1 else 's'}, showing {state}")
    tip("how many constraints the clip has; which motion the window plays")


def _canvas(app, rows, n_rows: int) -> None:
    """The rows shown (``rows``, of ``n_rows`` in all) and the playhead."""
    clip = app.clip
    p = imgui.get_cursor_screen_pos()
    width = max(imgui.get_content_region_avail().x, LABEL_WIDTH + 50)
    height = ROW_HEIGHT * len(rows)
    imgui.invisible_button("##timeline", (width, ROW_HEIGHT * VISIBLE_ROWS))
    axis = FrameAxis(p.x + LABEL_WIDTH, p.x + width, clip.n_frames)
    if imgui.is_item_hovered() and n_rows > len(rows):  # the wheel scrolls the rows
        app.ui.timeline_first_row -= int(imgui.get_io().mouse_wheel)
    if imgui.is_item_hovered():
        _wrapped_tip(_hover_text(clip, rows, axis, p.y), app.view_size[0])
    _interact(app, rows, axis, p.y)
    if app.presenter is not None and not app.presenter.playback_live:
        return  # built out of sight this frame: its last pixels stay on screen
    dl = imgui.get_window_draw_list()
    row_of = {}
    for r, (kind, bone) in enumerate(rows):
        row_of[kind, bone] = r
        y0 = p.y + r * ROW_HEIGHT
        dl.add_rect_filled((axis.x0, y0), (axis.x1, y0 + ROW_HEIGHT - 2), _col(ROW_BG))
        label_col = imgui.Col_.text_disabled if kind == "contact" else imgui.Col_.text
        dl.add_text((p.x, y0 + 1), imgui.get_color_u32(label_col), bone)
    green = _col(CONTACT)
    for c in clip.contacts:
        if ("contact", c.bone) not in row_of:
            continue  # scrolled out of the rows shown
        y0 = p.y + row_of["contact", c.bone] * ROW_HEIGHT
        left, right = axis.bar(c.start, c.end)
        dl.add_rect_filled((left, y0 + 3), (right, y0 + ROW_HEIGHT - 5), green)
    colours = {k: (_col(v, 0.45), _col(v)) for k, v in (("pin", PIN), ("goal", GOAL))}
    dl.push_clip_rect((axis.x0, p.y), (axis.x1, p.y + height), True)  # ramps off the labels
    for i, c in enumerate(clip.constraints):
        if ("constraint", c.bone) not in row_of:
            continue
        y0 = p.y + row_of["constraint", c.bone] * ROW_HEIGHT
        _constraint_bar(dl, c, i == clip.selected, axis, y0, colours[c.kind])
    dl.pop_clip_rect()
    x = axis.x_of(app.state.clock.frame + 0.5)
    dl.add_line((x, p.y), (x, p.y + height), _col(PLAYHEAD), 2.0)


def _constraint_bar(dl, c, selected: bool, axis, y0: float, colours) -> None:
    """One constraint in its row (top ``y0``): ramps, bar, outline if selected, keys."""
    y1 = y0 + ROW_HEIGHT - 2
    poly = ramp_polygon(axis, c.start, c.end, c.blend_in, c.blend_out, y0 + 2, y1)
    dl.add_convex_poly_filled([imgui.ImVec2(*q) for q in poly], colours[0])
    left, right = axis.bar(c.start, c.end)
    dl.add_rect_filled((left, y0 + 2), (right, y1), colours[1])
    if selected:
        dl.add_rect((left, y0 + 1), (right, y1 + 1), _col((1, 1, 1, 1)), 0.0, 2.0)
    ym, d = 0.5 * (y0 + y1), 0.3 * ROW_HEIGHT
    for k in c.keys:
        xk = axis.x_of(k.frame + 0.5)
        pts = [(xk, ym - d), (xk + d, ym), (xk, ym + d), (xk - d, ym)]
        dl.add_convex_poly_filled([imgui.ImVec2(*q) for q in pts], _col(KEY))


def _hit(clip, rows, axis, top, x, y):
    """(constraint index, part, key index or None) under the mouse, or None: keyframes
    first, then bars (the topmost drawn wins)."""
    r = row_at(y, top, ROW_HEIGHT, len(rows))
    if r is None or rows[r][0] != "constraint":
        return None
    mine = [
        i for i in reversed(range(len(clip.constraints))) if clip.constraints[i].bone == rows[r][1]
    ]
    for i in mine:
        k = hit_key(axis, [k.frame for k in clip.constraints[i].keys], x)
        if k is not None:
            return i, "key", k
    for i in mine:
        c = clip.constraints[i]
        part = hit_bar(axis, c.start, c.end, x)
        if part is not None:
            return i, part, None
    return None


def _interact(app, rows, axis, top) -> None:
    clip = app.clip
    mouse = imgui.get_mouse_pos()
    hovered = imgui.is_item_hovered()
    hit = _hit(clip, rows, axis, top, mouse.x, mouse.y) if hovered else None
    if (hit and hit[1] in ("start", "end")) or (clip.drag and clip.drag.part in ("start", "end")):
        imgui.set_mouse_cursor(imgui.MouseCursor_.resize_ew)
    if imgui.is_item_activated():
        if hit is not None:
            i, part, key = hit
            c = clip.constraints[i]
            clip.selected = i
            kf = c.keys[key].frame if key is not None else 0
            before = app.state.snapshot()
            clip.drag = Drag(i, part, mouse.x, c.start, c.end, key, kf, c, before)
        else:
            clip.selected, clip.drag = None, None
            app.state.show_frame(axis.frame_at(mouse.x))
    d = clip.drag
    if d is not None:
        if d.index < len(clip.constraints):
            frames = axis.frames_moved(mouse.x - d.x0)
            if d.part == "key":
                c = clip.constraints[d.index]
                kf = [k.frame for k in c.keys]
                f = dragged_key(kf, d.key, d.key_frame + frames, c.start, c.end)
                clip.set_key_frame(d.index, d.key, f)
            else:
                s, e = dragged_range(d.start, d.end, d.part, frames, clip.n_frames)
                clip.set_range(d.index, s, e, base=d.base)
        if not imgui.is_item_active():
            clip.drag = None
            if d.index < len(clip.constraints) and clip.constraints[d.index] is not d.base:
                app.state.checkpoint(d.before)  # the whole drag is one undo step


#: the widest and the narrowest the timeline's tooltip gets, pixels (the window's width
#: less a margin in between)
TIP_WIDTH, TIP_MIN_WIDTH = 520.0, 100.0


def _wrapped_tip(text: str, window_width: float) -> None:
    """A tooltip wrapped to :data:`TIP_WIDTH` or the window's width less a margin: its
    text never runs off the window."""
    if imgui.begin_item_tooltip():
        imgui.push_text_wrap_pos(min(TIP_WIDTH, max(window_width - 40.0, TIP_MIN_WIDTH)))
        imgui.text_unformatted(text)
        imgui.pop_text_wrap_pos()
        imgui.end_tooltip()


def _hover_text(clip, rows, axis, top) -> str:
    """The timeline's tooltip: what is under the mouse (frames 0-based), then how to use it."""
    m = imgui.get_mouse_pos()
    how = (
        "rows: constraints per bone (blue pin, orange goal; ramps: blend-in/out, diamonds: "
        "keyframes), then detected foot contacts (grey labels, green bars), over the clip's "
        "frames. Drag a bar's middle to move it, an end to resize it, a diamond to move "
        "that key; click elsewhere to show that frame; the wheel scrolls the rows when "
        f"there are more than {VISIBLE_ROWS}"
    )
    r = row_at(m.y, top, ROW_HEIGHT, len(rows))
    if r is None:
        return how
    f = axis.frame_at(m.x)
    kind, bone = rows[r]
    if kind == "contact":
        hits = [c for c in clip.contacts if c.bone == bone and c.start <= f <= c.end]
        what = [f"{bone} on the ground, frames {c.start}-{c.end}" for c in hits]
    else:
        hit = _hit(clip, rows, axis, top, m.x, m.y)
        what = [_describe(clip.constraints[hit[0]])] if hit else []
    return "\n".join([f"frame {f}"] + what + [how])


def _describe(c) -> str:
    n = len(c.keys)
    keys = f", {n} keyframe{'' if n == 1 else 's'}" if c.keys else ""
    return (
        f"{c.kind} on {c.bone}, frames {c.start}-{c.end}, blends {c.blend_in} in / "
        f"{c.blend_out} out (frames), holds {c.hold}{keys}"
    )

"""The Effectors section of the IK panel: adding effectors (a bone combo, the add mode,
presets), the list (bone, kind, position/orientation on/off, errors, status; select,
delete), the selected one's weights and playback behaviour, root mode and posture, the
gizmo's mode, the convergence plot of the whole solve with the selected effector's error,
and the set's file beside the motion."""

from __future__ import annotations

import math

import numpy as np
from imgui_bundle import imgui, implot

from ...core.body import ROOT_MODES
from .. import effector_edits as E
from ..effector_scene import ball_state
from ..effectors import POSTURE_LABELS, POSTURES
from ..widgets import fit_line, plot_axes, tip

STATE_TEXT = {
    "pinned": (0.45, 0.65, 1.0, 1.0),
    "reached": (0.35, 0.9, 0.45, 1.0),
    "unreachable": (1.0, 0.45, 0.35, 1.0),
    "iterating": (1.0, 0.85, 0.3, 1.0),
    "misses": (1.0, 0.45, 0.35, 1.0),
}
ROOT_HELP = "the root holds still, may rotate, or may rotate and translate (as solve --root)"


def effectors_section(app) -> None:
    """The whole section (a collapsing header, open at first)."""
    if not imgui.collapsing_header("Effectors", imgui.TreeNodeFlags_.default_open):
        return
    add_row(app)
    presets_row(app)
    effector_table(app)
    selected_details(app)
    solve_row(app)
    if app.state.effectors:
        effector_plot(app)
    file_row(app)


def add_row(app) -> None:
    st = app.state
    changed, on = imgui.checkbox("click adds (E)", st.pick_mode == "effector")
    tip(
        "add-effector mode: a click on a bone in the view adds an effector there\n"
        "(Shift+click always does)"
    )
    if changed:
        st.pick_mode = "effector" if on else "none"
    imgui.same_line()
    bone = add_combo(app)
    if bone is not None:
        E.add_bone(st, bone)


def add_combo(app) -> int | None:
    """A filterable combo of bone names; the bone chosen or None."""
    names = app.state.skeleton.names
    chosen = None
    imgui.set_next_item_width(-1)
    if imgui.begin_combo("##add effector", "add on bone...", imgui.ComboFlags_.height_large):
        if imgui.is_window_appearing():
            app.ui.filters["effector"] = ""
            imgui.set_keyboard_focus_here()
        _, text = imgui.input_text_with_hint(
            "##filter", "type to filter", app.ui.filters.get("effector", "")
        )
        app.ui.filters["effector"] = text
        f = text.strip().lower()
        for i, n in enumerate(names):
            if (not f or f in n.lower()) and imgui.selectable(n, False)[0]:
                chosen = i
        imgui.end_combo()
    tip("add an effector on this bone, its goal where the bone is now")
    return chosen


def presets_row(app) -> None:
    for k, name in enumerate(E.PRESETS):
        if k:
            imgui.same_line()
        if imgui.small_button(name):
            E.apply_preset(app.state, name)
    tip("pin both feet / feet pinned and goals on both hands / remove every effector")


def effector_table(app) -> None:
    st = app.state
    es = st.effectors
    if not es.items:
        imgui.text_disabled("no effectors: the chain above is solved")
        return
    flags = imgui.TableFlags_.borders_inner_h | imgui.TableFlags_.sizing_fixed_fit
    if not imgui.begin_table("##effectors", 7, flags):
        return
    for label in ("bone", "pin", "pos", "rot", "error", "status", ""):
        imgui.table_setup_column(label)
    imgui.table_headers_row()
    res = es.results if es.results is not None and len(es.results) == len(es.items) else None
    for i, e in enumerate(es.items):
        imgui.push_id(i)
        imgui.table_next_row()
        imgui.table_next_column()
        if imgui.selectable(st.skeleton.names[e.bone], i == es.selected)[0]:
            E.select(st, i)
        imgui.table_next_column()
        if imgui.checkbox("##pin", e.kind == "pin")[0]:
            E.toggle_pin(st, e.bone)
        tip("pin: held exactly where it is (position and orientation)")
        _goal_boxes(st, i, e)
        imgui.table_next_column()
        imgui.text(_error_text(res[i]) if res else "-")
        tip("position error (file units) / orientation error (degrees)")
        imgui.table_next_column()
        look = ball_state(st, i)
        imgui.text_colored(STATE_TEXT[look], look)
        tip(
            "pinned / reached: within the solver's epsilon of its goal (by FK); misses: a\n"
            "pin that does not hold, by the error beside it; iterating: still on the way"
        )
        imgui.table_next_column()
        if imgui.small_button("x"):
            E.remove(st, i)
        tip("remove this effector (Delete removes the selected one)")
        imgui.pop_id()
    imgui.end_table()
    _notice_line(es.notices if res else ())


def _notice_line(notices) -> None:
    """The solve's notices (pins that miss; with the root fixed, to free it): the last
    one on a line that is always there (nothing below moves), all of them as its tooltip."""
    room = imgui.get_content_region_avail().x
    imgui.text_colored(STATE_TEXT["misses"], fit_line(notices[-1], room) if notices else " ")
    if notices:
        tip("\n".join(notices))


def _goal_boxes(st, i: int, e) -> None:
    pin = e.kind == "pin"
    for key, label, what in (
        ("use_position", "##pos", "position goal on/off"),
        (
            "use_orientation",
            "##rot",
            "orientation goal on/off (the gizmo's rotate mode, T, turns it)",
        ),
    ):
        imgui.table_next_column()
        imgui.begin_disabled(pin)
        changed, on = imgui.checkbox(label, pin or getattr(e, key))
        imgui.end_disabled()
        tip(what + ("; a pin holds both" if pin else ""))
        other = e.use_orientation if key == "use_position" else e.use_position
        if changed and (on or other):
            E.edit(st, i, **{key: on})


def _error_text(r) -> str:
    """``"0.0012"``, with the orientation: ``"0.0012 / 1.5 deg"`` (never "0 0deg")."""
    if r.orientation_error is None:
        return f"{r.error:.2g}"
    return f"{r.error:.2g} / {math.degrees(r.orientation_error):.2g} deg"


def selected_details(app) -> None:
    st = app.state
    es = st.effectors
    e = es.current
    if e is None:
        return
    i = es.selected
    imgui.text(f"selected: {st.skeleton.names[e.bone]}")
    for key, label in (("position_weight", "pos weight"), ("orientation_weight", "rot weight")):
        changed, v = imgui.slider_float(label, getattr(e, key), 0.01, 10.0, "%.2f")
        tip("how much this error counts against the other goals' (no unit)")
        if imgui.is_item_activated():
            st.checkpoint()
        if changed and v > 0:
            es.edit(i, **{key: float(v)})
            st.touch()
    changed, on = imgui.checkbox("follow the motion", e.follow)
    tip(
        "on: the goal moves with the bone in the played frame (plus its offset)\n"
        "off: it stays where it is in the world (a planted foot)"
    )
    if changed:
        E.set_follow(st, i, on)
    imgui.same_line()
    changed, on = imgui.checkbox("hide", e.hidden)
    tip("do not draw its ball (it still takes part in the solve)")
    if changed:
        E.edit(st, i, hidden=on)
    if e.follow:
        imgui.text_disabled("offset: " + " ".join(f"{v:.2f}" for v in e.offset))


def solve_row(app) -> None:
    st = app.state
    es = st.effectors
    changed, k = imgui.combo("root", ROOT_MODES.index(es.root), list(ROOT_MODES))
    tip(ROOT_HELP)
    if changed:
        E.set_root(st, ROOT_MODES[k])
    changed, k = imgui.combo(
        "posture", POSTURES.index(es.posture), [POSTURE_LABELS[p] for p in POSTURES]
    )
    tip("what the dofs the effectors leave free are pulled toward (lowest priority)")
    if changed:
        st.checkpoint()
        es.set_posture(POSTURES[k])
        st.touch()
    imgui.begin_disabled(es.posture == "off")
    changed, v = imgui.slider_float("posture weight", es.posture_weight, 0.0, 1.0, "%.2f")
    imgui.end_disabled()
    tip("share of the way toward the posture the free dofs are pulled per frame (0..1)")
    if changed:
        es.set_posture(es.posture, v)
        st.touch()
    for key, label, what in (
        (
            "gizmo_rotate",
            "gizmo rotates (T)",
            "the gizmo turns the selected effector's orientation goal",
        ),
        ("gizmo_local", "local axes (L)", "rotate about the bone's own axes, else the world's"),
    ):
        changed, on = imgui.checkbox(label, getattr(es, key))
        tip(what)
        if changed:
            setattr(es, key, on)
        imgui.same_line()
    imgui.new_line()


def effector_plot(app) -> None:
    """The whole solve's error per iteration, with the selected effector's error at the
    end of each frame's share (orange)."""
    st = app.state
    es = st.effectors
    hist = st.history
    sel = es.selected
    pts = [(it, errs[sel]) for it, errs in es.trace if sel is not None and sel < len(errs)]
    both = list(hist) + [max(v, 1e-12) for _, v in pts if v > 0]
    (x0, x1), (y0, y1), ticks = plot_axes(both)
    if not implot.begin_plot("##effector convergence", (-1, 110), implot.Flags_.no_legend):
        return
    implot.setup_axes("iteration", "error")
    implot.setup_axis_scale(implot.ImAxis_.y1, implot.Scale_.log10)
    implot.setup_axes_limits(x0, max(x1, pts[-1][0] if pts else 1), y0, y1, implot.Cond_.always)
    if hist:
        ys = np.maximum(np.asarray(hist, dtype=np.float64), y0)
        implot.plot_line("whole solve", np.arange(ys.size, dtype=np.float64), ys)
    if pts:
        xs = np.asarray([p[0] for p in pts], dtype=np.float64)
        ys = np.maximum(np.asarray([p[1] for p in pts], dtype=np.float64), y0)
        spec = implot.Spec()
        spec.line_color = imgui.ImVec4(1.0, 0.6, 0.2, 1.0)
        spec.line_weight = 2.5
        spec.marker = implot.Marker_.circle
        implot.plot_line("selected", xs, ys, spec)
    implot.end_plot()
    tip(
        "weighted error of all effectors per iteration (blue) and the selected effector's\n"
        "position error (orange), file units, log scale"
    )


def file_row(app) -> None:
    st = app.state
    if imgui.small_button("save set"):
        E.save_set(st)
    tip("save the effectors beside the motion (MOTION.effectors.json); opened again with it")
    imgui.same_line()
    if imgui.small_button("load set"):
        E.load_set(st)
    tip("load the effectors saved beside the motion")

"""The IK panel, docked to the window's right edge: status and convergence plot, target,
chain, solver. One function per section, each a function of the app's state and view."""

from __future__ import annotations

import math

from imgui_bundle import imgui, implot

from ...core.options import METHODS, PRESETS
from .. import solver_settings
from ..layout import MENU_HEIGHT, initial_panel_width, panel_width_limits
from ..view import CONSTRAINT_LABELS, CONSTRAINTS
from ..widgets import fit_line, log_slider, plot_axes, tick_labels, tip
from .effectors_panel import effectors_section

STATUS_COLORS = {
    "converged": (0.35, 0.9, 0.45, 1.0),
    "unreachable": (1.0, 0.45, 0.35, 1.0),
    "iterating": (1.0, 0.85, 0.3, 1.0),
    "off": (0.7, 0.7, 0.7, 1.0),
}
METHOD_LABELS = {
    "pinv": "pseudo-inverse",
    "dls": "damped least squares",
    "dls-adaptive": "adaptive damped least squares",
}
NOTICE_COLOR = (1.0, 0.85, 0.45, 1.0)


def ik_panel(app, x: float) -> float:
    """Draw the panel with its right edge at ``x``; returns its width (0: collapsed)."""
    w, h = app.view_size
    lo, hi = panel_width_limits(w)
    imgui.set_next_window_pos((x, MENU_HEIGHT), imgui.Cond_.always, (1.0, 0.0))
    imgui.set_next_window_size(
        (initial_panel_width(w), h - MENU_HEIGHT), imgui.Cond_.first_use_ever
    )
    imgui.set_next_window_size_constraints((lo, h - MENU_HEIGHT), (hi, h - MENU_HEIGHT))
    ui = app.ui
    resized = ui.panel_for_window is not None and ui.panel_for_window != w
    if resized and ui.panel_width is not None:  # the width chosen, as far as it fits now
        want = min(max(ui.panel_width, lo), hi)
        imgui.set_next_window_size((want, h - MENU_HEIGHT), imgui.Cond_.always)
    # it draws no background where the presenter clears its area to the panel colour
    imgui.set_next_window_bg_alpha(0.0 if app.presenter.clears_panel else 1.0)
    expanded, _ = imgui.begin("IK", None, imgui.WindowFlags_.no_move)
    width = imgui.get_window_width() if expanded else 0.0
    if expanded and not resized and (ui.panel_width is None or width != app.panel_width):
        ui.panel_width = width  # at first, and as the user drags the panel's edge
    ui.panel_for_window = w
    if expanded:
        imgui.push_item_width(-110)
        status_section(app)
        target_section(app)
        chain_section(app)
        solver_section(app)
        effectors_section(app)
        imgui.pop_item_width()
    imgui.end()
    return width


def status_section(app) -> None:
    st = app.state
    imgui.separator_text("Status")
    imgui.text("status:")
    imgui.same_line()
    imgui.text_colored(STATUS_COLORS.get(st.status, (1, 1, 1, 1)), st.status)
    tip(
        "converged: error below epsilon; unreachable: no step improves any more (the\n"
        "closest pose found); iterating: still improving; off: IK is switched off"
    )
    res = st.result
    if res is not None:
        imgui.same_line()
        imgui.text(f"  {max(len(st.history) - 1, 0)} iterations ({res.iterations} last frame)")
        imgui.text(f"error: {res.error:.3e}   epsilon: {st.options.epsilon:.1e}")
        tip("distance from the end effector to the target, file length units")
    else:  # the same lines whatever is known, so that nothing below moves
        imgui.text(f"error: -   epsilon: {st.options.epsilon:.1e}")
    ee = st.end_position
    imgui.text(f"end effector: {ee[0]:.2f} {ee[1]:.2f} {ee[2]:.2f}")
    tip("where the end bone's tip is, file length units")
    convergence_plot(st.history)
    ft = app.stats.summary()
    if ft:
        imgui.text_disabled(
            f"frame {ft['median_ms']:.1f} ms median, {ft['p99_ms']:.1f} ms p99, {ft['fps']:.0f} fps"
        )
    else:
        imgui.text_disabled("frame time: measuring")
    # one line, always there (a notice coming or going never moves the controls below,
    # where a click meant for one would land on another); the whole text as its tooltip
    room = imgui.get_content_region_avail().x
    imgui.text_colored(NOTICE_COLOR, fit_line(st.notice, room) if st.notice else " ")
    if st.notice:
        tip(st.notice)


def convergence_plot(history) -> None:
    """Error per iteration since the last change, log scale, with sane axes always."""
    (x0, x1), (y0, y1), ticks = plot_axes(history)
    if not implot.begin_plot("##convergence", (-1, 120), implot.Flags_.no_legend):
        return
    implot.setup_axes("iteration", "error")
    implot.setup_axis_scale(implot.ImAxis_.y1, implot.Scale_.log10)
    implot.setup_axes_limits(x0, x1, y0, y1, implot.Cond_.always)
    implot.setup_axis_ticks(implot.ImAxis_.y1, ticks, tick_labels(ticks), False)
    if len(history):
        import numpy as np

        ys = np.maximum(np.asarray(history, dtype=np.float64), y0)
        implot.plot_line("error", np.arange(ys.size, dtype=np.float64), ys)
    implot.end_plot()
    tip("error (file length units, log scale) per iteration since the last change")


def target_section(app) -> None:
    st, view = app.state, app.view
    imgui.separator_text("Target")
    lo, hi = st.bounds
    for k, axis in enumerate("xyz"):
        changed, v = imgui.slider_float(
            f"target {axis}", float(st.target[k]), float(lo[k]), float(hi[k]), "%.2f"
        )
        tip(f"the ball's world {axis.upper()} coordinate, file length units")
        if imgui.is_item_activated():
            st.checkpoint()
        if changed:
            t = st.target.copy()
            t[k] = v
            st.set_target(t)
    idx = CONSTRAINTS.index(view.constraint)
    changed, idx = imgui.combo("drag moves", idx, [CONSTRAINT_LABELS[c] for c in CONSTRAINTS])
    tip("what a drag of the ball moves it along (Shift: view axis, hold X/Y/Z: that axis)")
    if changed:
        view.constraint = CONSTRAINTS[idx]
    for i, (label, action, help_) in enumerate(
        (
            ("Reset target", "reset_target", "put the ball at the end effector as it is now"),
            ("Reset pose", "reset_pose", "back to the rest (or motion) pose, ball at its hand"),
            ("Undo", "undo", "undo the last target move or pose edit"),
            ("Redo", "redo", "redo what was undone"),
        )
    ):
        if i:
            imgui.same_line()
        enabled = app.action_enabled(action)
        imgui.begin_disabled(not enabled)
        if imgui.button(label):
            app.do(action)
        imgui.end_disabled()
        tip(help_)


def bone_combo(app, label: str, key: str, current: int) -> int | None:
    """A combo of bone names with a filter field (opaque); the chosen index or None."""
    names = app.state.skeleton.names
    chosen = None
    bg = imgui.get_style().color_(imgui.Col_.popup_bg)
    imgui.push_style_color(imgui.Col_.popup_bg, (bg.x, bg.y, bg.z, 1.0))
    opened = imgui.begin_combo(label, names[current], imgui.ComboFlags_.height_large)
    imgui.pop_style_color()
    if opened:
        if imgui.is_key_pressed(imgui.Key.escape, False):
            imgui.close_current_popup()  # one Esc, also while typing in the filter
        if imgui.is_window_appearing():
            app.ui.filters[key] = ""
            imgui.set_keyboard_focus_here()
        entered, app.ui.filters[key] = imgui.input_text_with_hint(
            "##filter",
            "type to filter",
            app.ui.filters[key],
            imgui.InputTextFlags_.enter_returns_true,
        )
        f = app.ui.filters[key].strip().lower()
        shown = [i for i, n in enumerate(names) if not f or f in n.lower()]
        exact = [i for i in shown if names[i].lower() == f]
        if entered and (len(shown) == 1 or exact):  # Enter takes the only (or exact) match
            chosen = (exact or shown)[0]
            imgui.close_current_popup()
        for i in shown:
            if imgui.selectable(names[i], i == current)[0]:
                chosen = i
        imgui.end_combo()
    return chosen


def chain_section(app) -> None:
    st = app.state
    imgui.separator_text("Chain")
    s = bone_combo(app, "start bone", "start", st.start_bone)
    tip("the bone the chain starts at (any bone but the end)")
    if s is not None:
        st.set_start(s)
    e = bone_combo(app, "end bone", "end", st.end_bone)
    tip("the end effector: its tip reaches for the ball")
    if e is not None:
        st.set_end(e)
    changed, inc = imgui.checkbox("include root", st.include_root)
    tip("let the root's rotation take part in the solve")
    if changed:
        st.set_chain(st.start_bone, st.end_bone, include_root=inc)
    imgui.same_line()
    changed, stiff = imgui.checkbox("stiff trunk", st.options.weights == "natural")
    tip(
        "natural joint weights: trunk, neck and clavicles move 10x less readily\n"
        "off: uniform weights (the plain method)"
    )
    if changed:
        st.set_options(weights="natural" if stiff else "uniform")
    imgui.text("click a bone sets:")
    for mode, label in (("none", "nothing"), ("start", "start"), ("end", "end")):
        imgui.same_line()
        if imgui.radio_button(label, st.pick_mode == mode):
            st.pick_mode = mode
        what = "nothing" if mode == "none" else f"the {mode} bone"
        tip(f"a click on a bone in the view sets {what}")
    imgui.text_disabled(f"{len(st.chain)} bones; Ctrl+click: start, Alt+click: end")


def solver_section(app) -> None:
    st = app.state
    o = st.options
    imgui.separator_text("Solver")
    names = list(PRESETS) + (["custom"] if solver_settings.preset_name(st) == "custom" else [])
    changed, i = imgui.combo("preset", names.index(solver_settings.preset_name(st)), names)
    tip("named solver options, the same as 'ikviewer solve --preset NAME'")
    if changed and names[i] in PRESETS:
        solver_settings.apply_preset(st, names[i])
    changed, on = imgui.checkbox("IK on", st.ik_enabled)
    tip("solve every frame toward the ball")
    if changed:
        solver_settings.set_ik_enabled(st, on)
    changed, i = imgui.combo("method", METHODS.index(o.method), [METHOD_LABELS[m] for m in METHODS])
    tip("pseudo-inverse (SVD), damped least squares, or damping only near singular poses")
    if changed:
        st.set_options(method=METHODS[i])
    solver_numbers(app)
    changed, v = imgui.checkbox("joint limits", o.use_limits)
    tip("keep the moving dofs within their ASF limits")
    if changed:
        st.set_options(use_limits=v)


def solver_numbers(app) -> None:
    st = app.state
    o = st.options
    changed, v = imgui.slider_float("step", o.step, 0.01, 1.0, "%.2f")
    tip("fraction of each Gauss-Newton step taken (no unit, 1 = full step)")
    if changed:
        st.set_options(step=v)
    eps_hi = max(1.0, 0.1 * st.size)
    changed, v = log_slider("epsilon", o.epsilon, 1e-6, eps_hi, f"{o.epsilon:.2e}")
    tip("converged when the error is below this, file length units (log scale)")
    if changed:
        st.set_options(epsilon=v)
    changed, v = imgui.slider_int("iterations/frame", st.iterations_per_frame, 1, 200)
    tip("iterations the solve may spend per drawn frame (viewer only)")
    if changed:
        solver_settings.set_iterations_per_frame(st, v)
    changed, v = imgui.slider_int("iterations/solve", o.max_iterations, 1, 1000)
    tip("iteration budget of one solve: each frame of a baked motion (Save motion with IK)")
    if changed:
        st.set_options(max_iterations=v)
    imgui.begin_disabled(o.method == "pinv")
    changed, v = log_slider("damping", o.damping, 1e-4, 10.0, f"{o.damping:.4f}")
    tip("damped least squares: damping as a fraction of the chain's reach (log scale)")
    if changed:
        st.set_options(damping=v)
    imgui.end_disabled()
    imgui.begin_disabled(o.method != "pinv")
    changed, v = log_slider("cutoff", o.cutoff, 1e-8, 0.5, f"{o.cutoff:.1e}")
    tip("pseudo-inverse: singular values below this x the largest are ignored (no unit)")
    if changed:
        st.set_options(cutoff=v)
    imgui.end_disabled()
    # degrees at the UI's edge, as 'ikviewer solve --max-angle' takes them; radians inside
    shown = math.degrees(min(o.max_angle, math.pi))
    changed, v = imgui.slider_float("max angle", shown, 0.5, 180.0, "%.1f deg")
    tip("trust region: the most a dof turns per iteration, degrees (solve --max-angle)")
    if changed:
        st.set_options(max_angle=math.radians(v))

"""Mouse and keys in the 3D view: orbit, pan, zoom, the ball drag (with its axis
constraints), bone hover and pick; keys through the key map."""

from __future__ import annotations

import math
import re

import numpy as np
from imgui_bundle import imgui

from ..core.camera import screen_to_ndc
from ..core.picking import closest_point_on_axis, drag_plane_point, ray_sphere
from . import effector_input
from .keymap import KEYMAP, actions_for, parse_chord
from .scene_view import ball_radius, bone_radius
from .screen_pick import pick_on_screen
from .view import Drag

_AXES = {
    "x": np.array([1.0, 0.0, 0.0]),
    "y": np.array([0.0, 1.0, 0.0]),
    "z": np.array([0.0, 0.0, 1.0]),
}
#: the ball's pick radius, in ball radii (bones: screen_pick.py)
BALL_PICK = 1.35


def _imgui_key(name: str):
    return getattr(imgui.Key, re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower())


#: every key the key map names, with its ImGui key
KEYS = {k: _imgui_key(k) for b in KEYMAP for c in b.chords for k in [parse_chord(c)[1]]}


_MOD_KEYS = (
    ("Ctrl", imgui.Key.mod_ctrl),
    ("Shift", imgui.Key.mod_shift),
    ("Alt", imgui.Key.mod_alt),
)


def chord_mods() -> frozenset[str]:
    """The modifiers of this frame's key presses: those held, and those let go in this
    frame. ImGui's input queue trickles only repeats of one key into later frames, so a
    quick tap (Ctrl+Z let go within ~12 ms: Z down and Ctrl up in one frame's events)
    would otherwise read as a bare Z."""
    return frozenset(
        m for m, key in _MOD_KEYS if imgui.is_key_down(key) or imgui.is_key_released(key)
    )


def handle_keys(app) -> None:
    """Run the key map's actions for the keys pressed this frame."""
    io = imgui.get_io()
    if io.want_text_input:
        return
    typing = io.want_capture_keyboard and imgui.is_any_item_active()
    mods = chord_mods()
    repeat = {b.action: b.repeat for b in KEYMAP}
    for name, key in KEYS.items():
        if not imgui.is_key_pressed(key, True):  # (with repeats: a superset) most frames
            continue
        for b in actions_for(name, mods, typing):
            if imgui.is_key_pressed(key, repeat[b.action]) and app.action_enabled(b.action):
                app.do(b.action)


def drag_mode(constraint: str) -> str:
    io = imgui.get_io()
    if io.key_shift:
        return "view"
    for name in "xyz":
        if imgui.is_key_down(getattr(imgui.Key, name)) and not io.key_ctrl:
            return name
    return constraint


class ViewInput:
    """The mouse in the 3D view of ``app`` (its view, state and camera)."""

    def __init__(self, app) -> None:
        self.app = app

    def ray(self, mx: float, my: float):
        w, h = self.app.view_size
        nx, ny = screen_to_ndc(mx, my, w, h)
        return self.app.view.camera.ray(nx, ny, aspect=w / h)

    def hit_ball(self, o, r) -> float | None:
        st = self.app.state
        if st.effectors:  # a ball per effector
            return effector_input.hit_ball(self.app, o, r)
        return ray_sphere(o, r, st.target, BALL_PICK * ball_radius(st))

    def hit_bone(self, mx: float, my: float) -> int | None:
        """The bone a click at (mx, my) takes: the nearest on screen (screen_pick.py)."""
        st = self.app.state
        fk = st.fk
        cam = self.app.view.camera
        return pick_on_screen(
            cam, self.app.view_size, (mx, my), fk.starts, fk.ends, bone_radius(st)
        )

    def anchor(self, d: Drag, mouse: tuple[float, float], mode: str) -> None:
        """(Re)start the ball drag's reference at the current target and mouse."""
        d.mode = mode
        d.anchor_target = self.app.state.target.copy()
        d.anchor_mouse = mouse
        d.normal = self.app.view.camera.basis()[2]
        o, r = self.ray(*mouse)
        if mode == "free":
            p = drag_plane_point(o, r, d.anchor_target, d.normal)
            d.ref = (p - d.anchor_target) if p is not None else np.zeros(3)
        elif mode in _AXES:
            d.ref = closest_point_on_axis(o, r, d.anchor_target, _AXES[mode])
        else:
            d.ref = None

    def drag_ball(self, d: Drag, mouse: tuple[float, float]) -> None:
        mode = drag_mode(self.app.view.constraint)
        if mode != d.mode:
            self.anchor(d, mouse, mode)
            return
        o, r = self.ray(*mouse)
        cam = self.app.view.camera
        if mode == "free":
            p = drag_plane_point(o, r, d.anchor_target, d.normal)
            if p is None:
                return
            new = p - d.ref
        elif mode in _AXES:
            q = closest_point_on_axis(o, r, d.anchor_target, _AXES[mode])
            new = d.anchor_target + (q - d.ref)
        else:  # along the line of sight through the ball: mouse up pushes it away
            to_ball = d.anchor_target - cam.eye
            dist = float(np.linalg.norm(to_ball))
            upp = 2.0 * max(dist, 1e-9) * math.tan(cam.fov_y / 2) / self.app.view_size[1]
            step = -(mouse[1] - d.anchor_mouse[1]) * upp * 2.0
            new = d.anchor_target + to_ball / max(dist, 1e-12) * step
        self.app.state.set_target(new)

    def update(self) -> None:
        """This frame's mouse: continue a drag, or hover, zoom and start one."""
        io = imgui.get_io()
        mx, my = float(io.mouse_pos.x), float(io.mouse_pos.y)
        valid = math.isfinite(mx) and math.isfinite(my) and abs(mx) < 1e8 and abs(my) < 1e8
        w, h = self.app.view_size
        if w <= 0 or h <= 0:
            return
        view = self.app.view
        if view.drag is not None:
            self._continue(view.drag, mx, my, valid)
            return
        view.hover_ball, view.hover_bone = False, None
        self.app.state.effectors.hovered = None
        # a window under the mouse (or a widget being dragged) keeps it; io's
        # want_capture_mouse alone would also count ImGuizmo's claim on it
        panel = imgui.is_window_hovered(imgui.HoveredFlags_.any_window) or (
            imgui.is_any_item_active()
        )
        if (io.want_capture_mouse and panel) or not valid:
            return
        o, r = self.ray(mx, my)
        t_ball = self.hit_ball(o, r)
        if self.app.gizmo.active and t_ball is None:
            return  # over a gizmo arrow or square: the gizmo has the mouse
        bone = self.hit_bone(mx, my)
        view.hover_ball = t_ball is not None
        view.hover_bone = None if view.hover_ball else bone
        if io.mouse_wheel:
            view.camera.zoom(float(io.mouse_wheel), screen_to_ndc(mx, my, w, h), aspect=w / h)
        self._press(mx, my, t_ball is not None, bone)

    def _continue(self, d: Drag, mx: float, my: float, valid: bool) -> None:
        view = self.app.view
        if not imgui.is_mouse_down(d.button):
            view.drag = None
            return
        if not valid:
            return
        dx, dy = mx - d.last[0], my - d.last[1]
        if d.kind == "ball":
            if dx or dy or drag_mode(view.constraint) != d.mode:
                self.drag_ball(d, (mx, my))
        elif d.kind == "orbit":
            view.camera.orbit(dx, dy)
        elif d.kind == "pan":
            view.camera.pan(dx, dy, self.app.view_size[1])
        d.last = (mx, my)

    def _press(self, mx: float, my: float, on_ball: bool, bone: int | None) -> None:
        io = imgui.get_io()
        st, view = self.app.state, self.app.view
        if imgui.is_mouse_clicked(0) and self.app.retarget.click(self.app, mx, my, bone):
            pass  # a pick of the retarget's bone map (retarget_session.py)
        elif imgui.is_mouse_clicked(0):
            role = "start" if io.key_ctrl else "end" if io.key_alt else st.pick_mode
            role = "effector" if io.key_shift and not on_ball else role
            if on_ball and not (io.key_ctrl or io.key_alt):
                effector_input.grab(self.app)
                st.checkpoint()
                view.drag = Drag("ball", 0, (mx, my))
                self.anchor(view.drag, (mx, my), drag_mode(view.constraint))
            elif bone is not None and role in ("start", "end", "effector"):
                st.pick(bone, role)
            else:
                view.drag = Drag("orbit", 0, (mx, my))
        elif imgui.is_mouse_clicked(1):
            view.drag = Drag("pan", 1, (mx, my))
        elif imgui.is_mouse_clicked(2):
            view.drag = Drag("pan", 2, (mx, my))

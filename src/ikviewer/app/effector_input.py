"""The mouse, keys and gizmo on the effectors: which ball is under the mouse, grabbing a
ball (it becomes the selected effector, whose goal the viewer's ball drag and gizmo
then move), the named actions of the key map (add mode, pin, remove, gizmo rotate and
local/world), and the gizmo's rotate mode on the selected effector's orientation goal."""

from __future__ import annotations

import numpy as np

from ..core.picking import ray_sphere
from . import effector_edits
from .effector_scene import ball_centres, ball_radius
from .scene_view import bone_radius

#: pick radius, in ball radii (as the chain's ball)
BALL_PICK = 1.35


def hit_ball(app, o, r) -> float | None:
    """Ray parameter of the nearest effector ball the ray (origin ``o``, direction
    ``r``) hits, or None; records that effector as hovered."""
    st = app.state
    es = st.effectors
    best = None
    br = bone_radius(st)
    for i, c in enumerate(ball_centres(st)):
        if es.items[i].hidden:
            continue
        t = ray_sphere(o, r, c, BALL_PICK * ball_radius(st, i, br))
        if t is not None and (best is None or t < best[0]):
            best = (t, i)
    es.hovered = best[1] if best else None
    return best[0] if best else None


def grab(app) -> None:
    """A press on a ball: its effector becomes the selected one (the drag then moves the
    state's target, which is the selected effector's goal)."""
    st = app.state
    es = st.effectors
    if es.hovered is not None and es.hovered != es.selected:
        effector_edits.select(st, es.hovered)


# ----------------------------------------------------------------- actions
def _toggle_mode(app) -> None:
    st = app.state
    st.pick_mode = "none" if st.pick_mode == "effector" else "effector"


def _pin(app) -> None:
    """Pin the hovered bone, else toggle the selected effector between pin and goal."""
    st = app.state
    bone = app.view.hover_bone
    if bone is None and st.effectors.hovered is not None:
        bone = st.effectors.items[st.effectors.hovered].bone
    effector_edits.toggle_pin(st, bone)


def _flag(app, name: str) -> None:
    es = app.state.effectors
    setattr(es, name, not getattr(es, name))


def effector_actions(app) -> dict:
    """The effector actions of ``ViewerApp.actions``: name -> (do it, possible now)."""
    st = lambda: app.state  # noqa: E731 - the state may be replaced
    always = lambda: True  # noqa: E731
    return {
        "effector_mode": (lambda: _toggle_mode(app), always),
        "pin": (lambda: _pin(app), always),
        "remove_effector": (
            lambda: effector_edits.remove(st()),
            lambda: st().effectors.selected is not None,
        ),
        "gizmo_rotate": (lambda: _flag(app, "gizmo_rotate"), always),
        "gizmo_local": (lambda: _flag(app, "gizmo_local"), always),
    }


# ------------------------------------------------------------------- gizmo
def gizmo_rotation(app) -> np.ndarray | None:
    """(3, 3) the rotation the gizmo turns this frame (rotate mode, an effector
    selected), else None: the gizmo translates the target."""
    es = app.state.effectors
    if not es.gizmo_rotate or es.current is None:
        return None
    return effector_edits.selected_rotation(app.state)


def gizmo_turned(app, model: np.ndarray) -> None:
    """The gizmo turned its (4, 4) matrix ``model``: the new orientation goal."""
    effector_edits.turn_selected(app.state, model[:3, :3])

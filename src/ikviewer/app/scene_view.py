"""The one mapping from a state and its view to the GL-free scene description
(``render.scene.Scene``), used by the window, by picking and by ``ikviewer render``."""

from __future__ import annotations

import numpy as np

from ..render.robot_pose import robot_meshes
from ..render.scene import BONE_RADIUS_FRACTION, JOINT_SCALE, TARGET_SCALE, Scene
from . import effector_scene
from .state import AppState
from .view import ViewState

#: radius of the contact shadow, as a fraction of the skeleton's size
SHADOW_RADIUS = 0.18
#: the ball while hovered or dragged (sRGB)
BALL_ACTIVE = (1.0, 0.72, 0.35)


def bone_radius(state: AppState) -> float:
    """The bones' radius, file units (also what picking uses)."""
    return BONE_RADIUS_FRACTION * state.size


def ball_radius(state: AppState) -> float:
    """The target ball's radius, file units."""
    return TARGET_SCALE * bone_radius(state)


def scene_style(state: AppState) -> dict:
    """Keywords for ``Scene`` that fix the look for this skeleton and motion: bone radius,
    ground grid (height under the lowest joint of the whole motion, centre, size) and the
    contact shadow under the root. With them fixed, a pose change alters the picture only
    around the bones that moved, and the grid stays put under a walk."""
    lo, hi = state.extent
    size = state.size
    root = state.fk.starts[0]
    return {
        "bone_radius": bone_radius(state),
        "ground_y": float(lo[1]) - JOINT_SCALE * bone_radius(state),
        "grid_center": (float(0.5 * (lo[0] + hi[0])), float(0.5 * (lo[2] + hi[2]))),
        "grid_size": float(size),
        "shadow": (float(root[0]), float(root[2]), SHADOW_RADIUS * size),
    }


def framing_points(state: AppState, view: ViewState | None = None) -> np.ndarray:
    """(N, 3) points to frame the camera on: the pose's joints, the ball, the corners
    of the space the motion covers (and the view's second character)."""
    fk = state.fk
    lo, hi = state.extent
    pts = [fk.starts, fk.ends, state.target[None], lo[None], hi[None]]
    if view is not None and view.partner is not None:
        pts.append(view.partner.points())
    return np.concatenate(pts)


def scene_for(state: AppState, view: ViewState | None = None) -> Scene:
    """The scene of ``state`` as ``view`` shows it (None: a plain view, ball and chain)."""
    view = view if view is not None else ViewState()
    fk = state.fk
    colors = {"target": BALL_ACTIVE} if (view.hover_ball or view.ball_dragged) else {}
    chain = view.show_chain and not state.effectors  # effectors: their balls instead
    ball = view.show_target and not state.effectors
    return Scene.from_positions(
        fk.starts,
        fk.ends,
        chain=state.chain if chain else None,
        end_effector=state.end_bone if ball else None,
        target=state.target if ball else None,
        hovered=view.hover_bone,
        show_grid=view.show_grid,
        colors=colors,
        markers=effector_scene.markers(state, bone_radius(state)) if state.effectors else None,
        ghost=view.ghost,
        meshes=robot_meshes(state.skeleton, fk),
        partner=view.partner,
        **scene_style(state),
    )


def layout_key(state: AppState) -> tuple:
    """What of the look changes the whole picture for a state (the skeleton and motion)."""
    lo, hi = state.extent
    return (state.generation, float(state.size), tuple(np.round(lo, 9)), tuple(np.round(hi, 9)))


def view_key(state: AppState, view: ViewState) -> tuple:
    """What changes the whole picture (the camera, the grid, the look); the rest of
    :func:`scene_key` only moves content."""
    c = view.camera
    return (c.pivot.tobytes(), c.distance, c.yaw, c.pitch, c.fov_y, view.show_grid) + (
        layout_key(state),
    )


def scene_key(state: AppState, view: ViewState, size: tuple[int, int]) -> tuple:
    """Everything the picture of ``state`` in ``view`` at ``size`` depends on."""
    return (
        size,
        view_key(state, view),
        state.pose.tobytes(),
        state.target.tobytes(),
        state.chain,
        state.end_bone,
        view.hover_bone,
        view.hover_ball,
        view.drag is not None and view.drag.kind,
        effector_scene.scene_key(state),
        None if view.ghost is None else view.ghost[1].tobytes(),
        None if view.partner is None else partner_key(view.partner),
    )


def partner_key(partner: Scene) -> tuple:
    """What the picture of a second character depends on (its bones and highlight)."""
    return (partner.starts.tobytes(), partner.ends.tobytes(), partner.hovered,
            partner.chain_mask.tobytes())  # fmt: skip

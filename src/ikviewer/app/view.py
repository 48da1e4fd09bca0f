"""What the window shows of a state, apart from the state itself: the camera, the drag
constraint, the toggles, what the mouse hovers, the drag in progress (no GL, no ImGui)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.camera import OrbitCamera

CONSTRAINTS = ("free", "view", "x", "y", "z")
CONSTRAINT_LABELS = {
    "free": "camera plane",
    "view": "view axis (depth)",
    "x": "world X",
    "y": "world Y",
    "z": "world Z",
}


@dataclass
class Drag:
    """A mouse drag in the 3D view."""

    kind: str  # "ball" | "orbit" | "pan"
    button: int
    last: tuple[float, float]
    mode: str = ""
    anchor_target: np.ndarray | None = None
    anchor_mouse: tuple[float, float] = (0.0, 0.0)
    ref: np.ndarray | None = None  # free: grab offset; axis: foot point at the anchor
    normal: np.ndarray | None = None


@dataclass
class ViewState:
    """The view of one state: ``camera``; ``constraint`` of a ball drag (one of
    :data:`CONSTRAINTS`); toggles; ``hover_bone``/``hover_ball`` under the mouse; the
    current ``drag``; ``show_target``/``show_chain``: draw the ball and the chain."""

    camera: OrbitCamera = field(default_factory=OrbitCamera)
    constraint: str = "free"
    show_grid: bool = True
    show_gizmo: bool = True
    hover_bone: int | None = None
    hover_ball: bool = False
    drag: Drag | None = None
    show_target: bool = True
    show_chain: bool = True
    #: (starts, ends) (B, 3) of a second, ghost skeleton (the clip edit's source), or None
    ghost: tuple | None = None
    #: the second character (a ``render.scene.Scene``: a retarget's target beside the
    #: source, app/retarget_state.py), or None
    partner: object | None = None

    @property
    def ball_dragged(self) -> bool:
        return self.drag is not None and self.drag.kind == "ball"


@dataclass
class UiState:
    """What the panels remember between frames: the bone combos' filter texts, whether
    Help > Controls is open (and where it was put), the bone tooltip shown."""

    filters: dict = field(default_factory=lambda: {"start": "", "end": ""})
    show_controls: bool = False
    show_about: bool = False
    controls_placed: tuple | None = None
    tooltip: str | None = None
    #: the IK panel's width as last set (its first width, or the user's drag), pixels,
    #: and the window width it was last laid out for: the width a smaller window clamps
    #: comes back when the window grows again
    panel_width: float | None = None
    panel_for_window: float | None = None
    #: the clip timeline's top row shown (it scrolls when there are more rows)
    timeline_first_row: int = 0

"""What the renderer draws: bone segments plus IK state, in file units."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

#: Default palette, sRGB in [0, 1]. Keys accepted by ``Scene.colors``.
DEFAULT_COLORS: dict[str, tuple[float, float, float]] = {
    "bone": (0.70, 0.73, 0.78),
    "joint": (0.80, 0.82, 0.86),
    "chain": (0.22, 0.62, 0.98),
    "chain_joint": (0.45, 0.76, 1.00),
    "hovered": (1.00, 0.93, 0.70),
    "target": (1.00, 0.42, 0.08),
    "effector": (0.25, 0.95, 0.55),
    "link": (1.00, 0.62, 0.30),
    "background_top": (0.245, 0.275, 0.330),
    "background_bottom": (0.085, 0.095, 0.115),
    "grid": (0.60, 0.64, 0.70),
    "ghost": (0.66, 0.46, 0.95),
}


def _points(value, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InputError(f"{name} must have shape (B, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} holds NaN or infinite values")
    return arr


@dataclass
class Scene:
    """One frame to draw.

    - ``starts``, ``ends``: (B, 3) float64 bone start / end points, file units
    - ``chain_mask``: (B,) bool, bones of the IK chain (drawn in the chain colour)
    - ``end_effector``: bone index whose *end* point gets the effector ring, or None
    - ``target``: (3,) IK target position (the ball), or None
    - ``hovered``: bone index to highlight, or None
    - ``bone_radius``: capsule radius in file units; None derives 2.2 % of the size
    - ``ground_y``: height of the ground grid; None puts it under the lowest joint
    - ``grid_center``: (x, z) centre of the ground grid's fade; None follows the skeleton
    - ``grid_size``: the size the grid's spacing and extent follow, file units; None: the
      skeleton's. A viewer fixes both (from the whole motion), so that the grid stays put
      while the skeleton moves over it
    - ``shadow``: (x, z, radius) of the contact shadow on the ground, file units; None
      puts it under the skeleton's bounding box, sized after its footprint
    - ``colors``: overrides of :data:`DEFAULT_COLORS` entries (sRGB triples)
    - ``show_grid``: draw the ground grid
    - ``markers``: (M, 12) extra shapes drawn like the bones (effector balls, dashes,
      axis triads): segment start (3), end (3), radii at start and end (2), sRGB colour
      (3), emissive (1), file units; None: none
    - ``ghost``: (starts, ends) (B', 3) of a second skeleton drawn thin in the ghost
      colour (a clip edit's source pose), or None
    - ``meshes``: a robot's bodies to draw with their meshes (a
      :class:`~ikviewer.render.robot_pose.RobotPose`), or None; the bones are then drawn
      thin inside them
    - ``partner``: a second character drawn in the same pass (a :class:`Scene` of its
      own: its bones, joints, meshes and colours; its grid, shadow and ground fields are
      not used), e.g. the target of a retarget beside the source; None: none
    """

    starts: np.ndarray
    ends: np.ndarray
    chain_mask: np.ndarray | None = None
    end_effector: int | None = None
    target: np.ndarray | None = None
    hovered: int | None = None
    bone_radius: float | None = None
    ground_y: float | None = None
    grid_center: tuple[float, float] | None = None
    grid_size: float | None = None
    shadow: tuple[float, float, float] | None = None
    colors: Mapping[str, tuple[float, float, float]] | None = None
    show_grid: bool = True
    markers: np.ndarray | None = None
    ghost: tuple | None = None
    meshes: object | None = None
    partner: Scene | None = None
    _palette: dict = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.starts = _points(self.starts, "starts")
        self.ends = _points(self.ends, "ends")
        b = self.starts.shape[0]
        if self.ends.shape != self.starts.shape:
            raise InputError(f"ends shape {self.ends.shape} != starts shape {self.starts.shape}")
        if self.chain_mask is None:
            self.chain_mask = np.zeros(b, dtype=bool)
        self.chain_mask = np.asarray(self.chain_mask, dtype=bool)
        if self.chain_mask.shape != (b,):
            raise InputError(f"chain_mask must have shape ({b},), got {self.chain_mask.shape}")
        for name in ("end_effector", "hovered"):
            v = getattr(self, name)
            if v is not None:
                if not (0 <= int(v) < b):
                    raise InputError(f"{name} {v} out of range for {b} bones")
                setattr(self, name, int(v))
        if self.target is not None:
            t = np.asarray(self.target, dtype=np.float64)
            if t.shape != (3,) or not np.all(np.isfinite(t)):
                raise InputError(f"target must be 3 finite numbers, got {self.target!r}")
            self.target = t
        if self.markers is not None:
            m = np.asarray(self.markers, dtype=np.float64)
            if m.ndim != 2 or m.shape[1] != 12 or not np.all(np.isfinite(m)):
                raise InputError(f"markers must be finite rows of shape (M, 12), got {m.shape}")
            self.markers = m
        if self.bone_radius is not None and not (self.bone_radius > 0):
            raise InputError(f"bone_radius must be positive, got {self.bone_radius!r}")
        if self.ghost is not None:
            gs, ge = _points(self.ghost[0], "ghost starts"), _points(self.ghost[1], "ghost ends")
            if gs.shape != ge.shape:
                raise InputError(f"ghost ends shape {ge.shape} != starts shape {gs.shape}")
            self.ghost = (gs, ge)
        if self.partner is not None and not isinstance(self.partner, Scene):
            raise InputError(f"partner must be a Scene, got {type(self.partner).__name__}")
        pal = dict(DEFAULT_COLORS)
        for k, v in (self.colors or {}).items():
            if k not in DEFAULT_COLORS:
                raise InputError(f"unknown colour key {k!r}; known: {sorted(DEFAULT_COLORS)}")
            c = tuple(float(x) for x in v)
            if len(c) != 3:
                raise InputError(f"colour {k!r} must be an RGB triple, got {v!r}")
            pal[k] = c
        self._palette = pal

    @classmethod
    def from_positions(
        cls,
        starts,
        ends,
        chain: Iterable[int] | np.ndarray | None = None,
        **kwargs,
    ) -> Scene:
        """Build a scene from array-likes: ``starts``/``ends`` (B, 3); ``chain`` is either
        a (B,) bool mask or an iterable of bone indices; other keywords as the fields."""
        s = _points(starts, "starts")
        mask = np.zeros(s.shape[0], dtype=bool)
        if chain is not None:
            c = np.asarray(list(chain) if not isinstance(chain, np.ndarray) else chain)
            if c.dtype == bool:
                mask = c
            elif c.size:
                c = c.astype(int)
                if c.min() < 0 or c.max() >= s.shape[0]:
                    raise InputError(f"chain bone index out of range for {s.shape[0]} bones")
                mask[c] = True
        return cls(s, ends, chain_mask=mask, **kwargs)

    # ------------------------------------------------------------- derived
    @property
    def palette(self) -> dict[str, tuple[float, float, float]]:
        """The colours in use: :data:`DEFAULT_COLORS` updated by ``colors``."""
        return self._palette

    def points(self) -> np.ndarray:
        """(2B (+1) (+ the partner's), 3) all bone end points (and the target, and the
        partner's points), e.g. for framing."""
        pts = [self.starts, self.ends]
        if self.target is not None:
            pts.append(self.target[None])
        if self.partner is not None:
            pts.append(self.partner.points())
        return np.concatenate(pts, axis=0)

    def size(self) -> float:
        """Largest extent of the skeleton's bounding box, file units (1.0 if empty or
        degenerate)."""
        if self.starts.shape[0] == 0:
            return 1.0
        p = np.concatenate([self.starts, self.ends])
        ext = float((p.max(axis=0) - p.min(axis=0)).max())
        return ext if ext > 0 else 1.0

    def radius(self) -> float:
        """The bone radius in use, file units (also the right radius for picking)."""
        if self.bone_radius is not None:
            return float(self.bone_radius)
        return BONE_RADIUS_FRACTION * self.size()

    def ground_height(self) -> float:
        """Y of the ground grid: ``ground_y`` or the bottom of the lowest joint sphere."""
        if self.ground_y is not None:
            return float(self.ground_y)
        if self.starts.shape[0] == 0:
            return 0.0
        low = min(float(self.starts[:, 1].min()), float(self.ends[:, 1].min()))
        return low - JOINT_SCALE * self.radius()


#: Bone radius as a fraction of the skeleton's size (when ``Scene.bone_radius`` is None).
BONE_RADIUS_FRACTION = 0.022
#: Joint spheres are this many bone radii; bones taper from 1.0 to ``TAPER``.
JOINT_SCALE = 1.25
TAPER = 0.62
#: Target ball and effector ring radii in bone radii.
TARGET_SCALE = 2.1
EFFECTOR_SCALE = 2.6

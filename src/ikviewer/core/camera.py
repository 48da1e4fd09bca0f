"""Orbit camera maths (pure numpy): view/projection matrices, orbit/pan/zoom, rays.

Conventions: world Y up, right-handed, column vectors (``clip = P @ V @ world``),
OpenGL clip space (NDC x, y, z in [-1, 1], camera looks down its -Z). Angles in radians,
lengths in the file's length units. Pixel coordinates have their origin at the top-left
corner of the viewport, x to the right, y down; NDC has y up.

The eye sits at ``pivot + distance * back`` with
``back = (cos(pitch) sin(yaw), sin(pitch), cos(pitch) cos(yaw))``: yaw 0, pitch 0 looks
from +Z toward -Z (at the front of a CMU skeleton, which faces +Z); positive pitch looks
from above.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

#: Default yaw/pitch of :meth:`OrbitCamera.reset`: a 3/4 front view from slightly above.
DEFAULT_YAW = math.radians(32.0)
DEFAULT_PITCH = math.radians(14.0)
#: Pitch stays this far (radians) from the poles, so the view never flips.
PITCH_LIMIT = math.pi / 2 - math.radians(1.0)
_WORLD_UP = np.array([0.0, 1.0, 0.0])


def _vec3(value, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be 3 finite numbers, got {value!r}")
    return arr


def screen_to_ndc(x: float, y: float, width: float, height: float) -> tuple[float, float]:
    """Pixel position (origin top-left, y down) in a ``width`` x ``height`` viewport to
    NDC ``(x, y)`` in [-1, 1] (y up). Pixel (0, 0) is the top-left corner, (width, height)
    the bottom-right corner, so the centre of pixel (i, j) is at (i + 0.5, j + 0.5)."""
    if width <= 0 or height <= 0:
        raise InputError(f"viewport size must be positive, got {width} x {height}")
    return 2.0 * x / width - 1.0, 1.0 - 2.0 * y / height


class OrbitCamera:
    """A camera orbiting a pivot point.

    Fields (all public, plain floats / (3,) float64 arrays):

    - ``pivot`` (3,): the point looked at and orbited around, file units
    - ``distance``: eye-to-pivot distance, file units (> 0)
    - ``yaw``, ``pitch``: orbit angles, radians (pitch clamped to +-``PITCH_LIMIT``)
    - ``fov_y``: vertical field of view, radians
    - ``aspect``: viewport width / height, used when a method is not given one
    - ``scene_radius``: radius of the framed scene (set by :meth:`frame`), file units;
      near/far planes and the zoom limits scale with it and with ``distance``
    - ``orbit_speed``: radians per pixel of :meth:`orbit`
    - ``zoom_step``: distance factor per wheel step of :meth:`zoom` (< 1)
    """

    def __init__(
        self,
        pivot=(0.0, 0.0, 0.0),
        distance: float = 5.0,
        yaw: float = DEFAULT_YAW,
        pitch: float = DEFAULT_PITCH,
        fov_y: float = math.radians(40.0),
        aspect: float = 16.0 / 9.0,
        scene_radius: float = 1.0,
    ) -> None:
        self.pivot = _vec3(pivot, "pivot")
        if not (distance > 0 and math.isfinite(distance)):
            raise InputError(f"distance must be a positive number, got {distance!r}")
        if not (0 < fov_y < math.pi):
            raise InputError(f"fov_y must be in (0, pi) radians, got {fov_y!r}")
        if not (aspect > 0 and math.isfinite(aspect)):
            raise InputError(f"aspect must be a positive number, got {aspect!r}")
        if not (scene_radius > 0 and math.isfinite(scene_radius)):
            raise InputError(f"scene_radius must be a positive number, got {scene_radius!r}")
        self.distance = float(distance)
        self.yaw = float(yaw)
        self.pitch = float(np.clip(pitch, -PITCH_LIMIT, PITCH_LIMIT))
        self.fov_y = float(fov_y)
        self.aspect = float(aspect)
        self.scene_radius = float(scene_radius)
        self.orbit_speed = 0.006
        self.zoom_step = 0.85
        # framing remembered by frame(), restored by reset()
        self.home_pivot = self.pivot.copy()
        self.home_distance = self.distance

    # ------------------------------------------------------------------ basis
    def _aspect(self, aspect: float | None) -> float:
        a = self.aspect if aspect is None else float(aspect)
        if not (a > 0 and math.isfinite(a)):
            raise InputError(f"aspect must be a positive number, got {aspect!r}")
        return a

    @property
    def back(self) -> np.ndarray:
        """(3,) unit vector from the pivot toward the eye."""
        cp = math.cos(self.pitch)
        return np.array([cp * math.sin(self.yaw), math.sin(self.pitch), cp * math.cos(self.yaw)])

    @property
    def eye(self) -> np.ndarray:
        """(3,) eye position, file units."""
        return self.pivot + self.distance * self.back

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The camera frame in world space: ``(right, up, forward)``, each (3,) unit;
        ``forward`` points from the eye toward the pivot."""
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        # back b = (cp sy, sp, cp cy); right = normalize(cross(forward, world_up)) with
        # forward = -b; up = cross(b, right), written out (np.cross costs ~25 us a call)
        right = np.array([cy, 0.0, -sy])
        up = np.array([-sp * sy, cp, -sp * cy])
        return right, up, np.array([-cp * sy, -sp, -cp * cy])

    @property
    def near(self) -> float:
        """Near clip distance: a small fraction of the distance (file units)."""
        return max(self.distance * 0.02, self.scene_radius * 1e-5)

    @property
    def far(self) -> float:
        """Far clip distance: beyond the pivot by a multiple of the scene radius, so the
        whole scene and the ground grid around it stay inside."""
        return self.distance + 16.0 * self.scene_radius

    # --------------------------------------------------------------- matrices
    def view_matrix(self) -> np.ndarray:
        """(4, 4) float64 world-to-camera matrix (column-vector convention)."""
        right, up, fwd = self.basis()
        eye = self.eye
        m = np.eye(4)
        m[0, :3], m[1, :3], m[2, :3] = right, up, -fwd
        m[0, 3], m[1, 3], m[2, 3] = -right @ eye, -up @ eye, fwd @ eye
        return m

    def projection_matrix(self, aspect: float | None = None) -> np.ndarray:
        """(4, 4) float64 perspective matrix (OpenGL clip conventions, z in [-1, 1]) for a
        viewport of ``aspect`` = width / height (default: ``self.aspect``)."""
        a = self._aspect(aspect)
        n, f = self.near, self.far
        t = 1.0 / math.tan(self.fov_y / 2.0)
        m = np.zeros((4, 4))
        m[0, 0] = t / a
        m[1, 1] = t
        m[2, 2] = (f + n) / (n - f)
        m[2, 3] = 2.0 * f * n / (n - f)
        m[3, 2] = -1.0
        return m

    def view_projection(self, aspect: float | None = None) -> np.ndarray:
        """(4, 4) ``projection_matrix(aspect) @ view_matrix()``."""
        return self.projection_matrix(aspect) @ self.view_matrix()

    # ---------------------------------------------------------- interaction
    def orbit(self, dx_pixels: float, dy_pixels: float) -> None:
        """Turn around the pivot: dragging right turns the scene to the right (yaw
        decreases), dragging down looks more from above (pitch increases). The distance
        and the pivot are unchanged; pitch is clamped short of the poles."""
        self.yaw = float(math.remainder(self.yaw - dx_pixels * self.orbit_speed, 2 * math.pi))
        self.pitch = float(
            np.clip(self.pitch + dy_pixels * self.orbit_speed, -PITCH_LIMIT, PITCH_LIMIT)
        )

    def units_per_pixel(self, viewport_height: float) -> float:
        """World length (file units) of one pixel at the pivot's depth."""
        if viewport_height <= 0:
            raise InputError(f"viewport_height must be positive, got {viewport_height}")
        return 2.0 * self.distance * math.tan(self.fov_y / 2.0) / viewport_height

    def pan(self, dx_pixels: float, dy_pixels: float, viewport_height: float) -> None:
        """Move the pivot in the view plane so that a point at the pivot's depth which
        was under the cursor stays under it after the cursor moved by (dx, dy) pixels
        (y down)."""
        s = self.units_per_pixel(viewport_height)
        right, up, _ = self.basis()
        self.pivot = self.pivot - right * (dx_pixels * s) + up * (dy_pixels * s)

    def zoom(
        self,
        wheel_steps: float,
        cursor_ndc: tuple[float, float] = (0.0, 0.0),
        aspect: float | None = None,
    ) -> None:
        """Dolly toward (``wheel_steps`` > 0) or away from the point under the cursor.

        The eye and the pivot are scaled about the point at the pivot's depth under
        ``cursor_ndc`` (NDC x, y), so that point stays exactly under the cursor. The
        distance is kept within [1e-3, 1e3] x ``scene_radius``.
        """
        if not math.isfinite(wheel_steps):
            raise InputError(f"wheel_steps must be finite, got {wheel_steps!r}")
        a = self._aspect(aspect)
        lo, hi = 1e-3 * self.scene_radius, 1e3 * self.scene_radius
        log_d = math.log(self.distance) + wheel_steps * math.log(self.zoom_step)
        new_d = float(np.clip(math.exp(np.clip(log_d, -700.0, 700.0)), lo, hi))
        f = new_d / self.distance
        right, up, _ = self.basis()
        th = math.tan(self.fov_y / 2.0) * self.distance
        p = self.pivot + right * (cursor_ndc[0] * th * a) + up * (cursor_ndc[1] * th)
        self.pivot = p + (self.pivot - p) * f
        self.distance = new_d

    def frame(self, points, aspect: float | None = None, margin: float = 1.15) -> None:
        """Frame a point cloud ``points`` (N, 3): its bounding sphere (bounding-box centre,
        farthest point) fits the narrower field of view with ``margin`` (> 1) to spare;
        yaw and pitch are kept. The framing is remembered for :meth:`reset` and sets
        ``scene_radius``."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3) if np.size(points) else None
        if pts is None or pts.shape[0] == 0:
            raise InputError("frame() needs at least one point")
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if pts.shape[0] == 0:
            raise InputError("frame() got no finite point")
        a = self._aspect(aspect)
        center = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        radius = float(np.sqrt(((pts - center) ** 2).sum(axis=1).max()))
        if radius <= 0.0:  # a single point: no size to go by
            radius = max(1e-3 * float(np.abs(center).max()), 1.0)
        half_y = self.fov_y / 2.0
        half_x = math.atan(math.tan(half_y) * a)
        half = min(half_x, half_y)
        self.scene_radius = radius
        self.pivot = center
        self.distance = margin * radius / math.sin(half)
        self.home_pivot = self.pivot.copy()
        self.home_distance = self.distance

    def reset(self) -> None:
        """Back to the framing of the last :meth:`frame` with the default 3/4 front view
        (``DEFAULT_YAW``, ``DEFAULT_PITCH``)."""
        self.pivot = self.home_pivot.copy()
        self.distance = self.home_distance
        self.yaw = DEFAULT_YAW
        self.pitch = DEFAULT_PITCH

    # ------------------------------------------------------- rays, projection
    def ray(
        self, ndc_x: float, ndc_y: float, aspect: float | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The world ray through NDC (x, y): ``(origin (3,), direction (3,) unit)``; the
        origin is the eye."""
        a = self._aspect(aspect)
        right, up, fwd = self.basis()
        th = math.tan(self.fov_y / 2.0)
        d = fwd + right * (ndc_x * th * a) + up * (ndc_y * th)
        return self.eye, d / np.linalg.norm(d)

    def project(self, points, width: float, height: float) -> tuple[np.ndarray, np.ndarray]:
        """Project world points (N, 3) (or one (3,)) into a ``width`` x ``height`` viewport.

        Returns ``(pixels (N, 2), depth (N,))``: pixel coordinates with the origin at the
        top-left corner (y down), and the depth along the view direction in file units
        (positive in front of the eye; pixels are meaningless where depth <= 0).
        """
        if width <= 0 or height <= 0:
            raise InputError(f"viewport size must be positive, got {width} x {height}")
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        right, up, fwd = self.basis()
        rel = pts - self.eye
        depth = rel @ fwd
        th = math.tan(self.fov_y / 2.0)
        a = width / height
        with np.errstate(divide="ignore", invalid="ignore"):
            nx = (rel @ right) / (depth * th * a)
            ny = (rel @ up) / (depth * th)
        px = np.stack([(nx + 1.0) * 0.5 * width, (1.0 - ny) * 0.5 * height], axis=1)
        return px, depth

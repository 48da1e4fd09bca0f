"""Where things go in the window: pure functions of sizes (ImGui pixels, origin top-left,
y down), tested without a window."""

from __future__ import annotations

import math

import numpy as np

from ..core.camera import OrbitCamera

#: the IK panel's width at start, and its limits
PANEL_WIDTH = 370.0
PANEL_MIN_WIDTH = 250.0
#: the panel never takes more than this share of the window's width
PANEL_MAX_SHARE = 0.4
#: the main menu bar's height
MENU_HEIGHT = 20.0
#: gap between the windows and the window's edges
GAP = 8.0

Rect = tuple[float, float, float, float]  # (x0, y0, x1, y1)


def panel_width_limits(window_width: float) -> tuple[float, float]:
    """(min, max) width of the IK panel in a window ``window_width`` wide."""
    hi = max(PANEL_MIN_WIDTH, PANEL_MAX_SHARE * window_width)
    return min(PANEL_MIN_WIDTH, hi), hi


def initial_panel_width(window_width: float) -> float:
    lo, hi = panel_width_limits(window_width)
    return float(min(max(PANEL_WIDTH, lo), hi))


def free_rect(size: tuple[float, float], panel_width: float, playback_height: float) -> Rect:
    """The part of the window the 3D view shows unobstructed: below the menu bar, left of
    the panel and above the playback bar."""
    w, h = size
    x1 = max(1.0, w - max(0.0, panel_width))
    y1 = h - (playback_height + 2 * GAP if playback_height > 0 else 0.0)
    return (0.0, MENU_HEIGHT, x1, max(MENU_HEIGHT + 1.0, y1))


def frame_in_rect(
    camera: OrbitCamera, points, size: tuple[float, float], rect: Rect, margin: float = 1.15
) -> np.ndarray:
    """Frame ``points`` (N, 3) so that they fit into ``rect`` of a window of ``size``:
    the distance fits the rectangle's narrower field of view, and the pivot is moved
    sideways so that the points' centre appears at the rectangle's centre. Returns that
    centre (3,) (for :func:`home_in_rect`)."""
    w, h = size
    x0, y0, x1, y1 = rect
    camera.frame(points, aspect=w / h, margin=margin)
    centre = camera.pivot.copy()
    t = math.tan(camera.fov_y / 2.0)
    half = min(math.atan(t * (x1 - x0) / h), math.atan(t * (y1 - y0) / h))
    camera.distance = camera.home_distance = margin * camera.scene_radius / math.sin(half)
    _centre_in_rect(camera, centre, size, rect)
    return centre


def home_in_rect(camera: OrbitCamera, centre, size: tuple[float, float], rect: Rect) -> None:
    """The default 3/4 view at the last framing's distance, ``centre`` (3,) at the
    centre of ``rect``."""
    camera.reset()
    _centre_in_rect(camera, np.asarray(centre, dtype=np.float64), size, rect)


def _centre_in_rect(camera: OrbitCamera, centre, size, rect: Rect) -> None:
    w, h = size
    upp = camera.units_per_pixel(h)
    dx = 0.5 * (rect[0] + rect[2]) - 0.5 * w
    dy = 0.5 * (rect[1] + rect[3]) - 0.5 * h
    right, up, _ = camera.basis()
    camera.pivot = centre - right * (dx * upp) + up * (dy * upp)
    camera.home_pivot = camera.pivot.copy()


def beside(
    point: tuple[float, float], rect: Rect, want: tuple[float, float], clearance: float = 48.0
) -> tuple[tuple[float, float], tuple[float, float]]:
    """(top-left, size) of a window that shows as much as it can of ``want`` (w, h)
    inside ``rect`` without covering ``point`` (e.g. the ball on screen, ``clearance``
    pixels around it): the largest of the four bands left, right, above and below the
    point. A point outside ``rect`` leaves the whole of it."""
    x0, y0, x1, y1 = rect
    px, py = point
    if not (math.isfinite(px) and math.isfinite(py)) or not (x0 <= px <= x1 and y0 <= py <= y1):
        bands = [rect]
    else:
        bands = [
            (x0, y0, px - clearance, y1),
            (px + clearance, y0, x1, y1),
            (x0, y0, x1, py - clearance),
            (x0, py + clearance, x1, y1),
        ]

    def fit(b):
        w = min(want[0], max(0.0, b[2] - b[0] - 2 * GAP))
        h = min(want[1], max(0.0, b[3] - b[1] - 2 * GAP))
        return w * h, w, h, b

    _, w, h, b = max((fit(b) for b in bands), key=lambda t: t[0])
    # next to the point within its band
    bx = b[2] - GAP - w if b[2] < px else b[0] + GAP
    by = b[3] - GAP - h if b[3] < py else b[1] + GAP
    return (bx, by), (w, h)

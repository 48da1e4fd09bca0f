"""Which bone a click takes, by distance on screen: the bone whose drawn segment passes
nearest the mouse, within its drawn radius or :data:`MIN_PICK_PX`, whichever is larger, so
that a hand 190 px tall skeletons draw a few pixels wide is still reached by a click on
it (a ray against the thin 3D capsules took the thumb or the wrist instead). Pure numpy;
the window's hover highlight and tooltip show the same bone before the click."""

from __future__ import annotations

import math

import numpy as np

#: the least pick radius on screen, pixels
MIN_PICK_PX = 7.0


def segment_distances(mouse, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance (B,), parameter t (B,) in [0, 1]) from pixel ``mouse`` (2,) to the
    segments ``a[i] -> b[i]`` ((B, 2) pixels each); a zero-length one is its point."""
    m = np.asarray(mouse, dtype=np.float64).reshape(2)
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    safe = np.where(length2 > 0, length2, 1.0)
    t = np.clip(np.einsum("ij,ij->i", m - a, ab) / safe, 0.0, 1.0)
    t = np.where(length2 > 0, t, 0.0)
    p = a + t[:, None] * ab
    return np.linalg.norm(m - p, axis=1), t


def pick_on_screen(camera, size, mouse, starts, ends, radius: float) -> int | None:
    """The bone (index) a click at pixel ``mouse`` takes, or None: ``starts``/``ends``
    (B, 3) world positions, ``radius`` the bones' drawn radius (file units), ``size``
    (width, height) of the view in pixels. Bones behind the eye never count."""
    w, h = size
    pa, da = camera.project(starts, w, h)
    pb, db = camera.project(ends, w, h)
    in_front = (da > 0) & (db > 0)
    if not in_front.any():
        return None
    pa = np.where(in_front[:, None], pa, 0.0)
    pb = np.where(in_front[:, None], pb, 0.0)
    dist, t = segment_distances(mouse, pa, pb)
    depth = np.where(in_front, da + t * (db - da), 1.0)
    focal = 0.5 * h / math.tan(camera.fov_y / 2.0)  # pixels per file unit at depth 1
    reach = np.maximum(radius * focal / np.maximum(depth, 1e-12), MIN_PICK_PX)
    ok = in_front & (dist <= reach)
    if not ok.any():
        return None
    return int(np.argmin(np.where(ok, dist, np.inf)))

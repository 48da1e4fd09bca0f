"""Proxy meshes for instanced drawing (pure numpy, built once per renderer)."""

from __future__ import annotations

import numpy as np


def unit_cube() -> tuple[np.ndarray, np.ndarray]:
    """Cube with corners at +-1: ``(vertices (8, 3) float32, indices (36,) uint32)``,
    triangles counter-clockwise seen from outside (so back-face culling keeps the
    faces toward the eye)."""
    v = np.array(
        [[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float32
    )  # index = 4 * (x > 0) + 2 * (y > 0) + (z > 0)
    quads = [
        (0, 1, 3, 2),  # -x
        (4, 6, 7, 5),  # +x
        (0, 4, 5, 1),  # -y
        (2, 3, 7, 6),  # +y
        (0, 2, 6, 4),  # -z
        (1, 5, 7, 3),  # +z
    ]
    idx = []
    for a, b, c, d in quads:
        idx += [a, b, c, a, c, d]
    return v, np.asarray(idx, dtype=np.uint32)


def unit_quad() -> np.ndarray:
    """Triangle-strip quad over [-1, 1]^2: (4, 2) float32."""
    return np.array([[-1, -1], [1, -1], [-1, 1], [1, 1]], dtype=np.float32)


def grid_lines(
    center_xz: tuple[float, float],
    radius: float,
    minor: float,
    major_every: int = 5,
    minor_radius: float | None = None,
) -> np.ndarray:
    """Ground grid line segments in the plane y = 0, clipped to the disc of ``radius``
    around ``center_xz`` (file units): (2N, 4) float32 rows ``x, 0, z, kind`` (pairs of
    rows are GL_LINES), kind 0 minor line, 1 major line (every ``major_every``-th), 2 the
    world X axis (z = 0), 3 the world Z axis (x = 0). Lines lie on multiples of
    ``minor``; minor lines are clipped to the smaller disc of ``minor_radius`` (default
    ``radius``) since they fade out sooner (on software GL, line pixels cost)."""
    r_minor = radius if minor_radius is None else min(minor_radius, radius)
    rows = []
    cx, cz = center_xz
    for axis in (0, 1):  # 0: lines of constant x (parallel to Z); 1: constant z
        c_along, c_across = (cx, cz) if axis == 0 else (cz, cx)
        k0 = int(np.ceil((c_along - radius) / minor))
        k1 = int(np.floor((c_along + radius) / minor))
        k = np.arange(k0, k1 + 1)
        pos = k * minor
        is_major = k % major_every == 0
        r = np.where(is_major, radius, r_minor)
        half = np.sqrt(np.maximum(r**2 - (pos - c_along) ** 2, 0.0))
        keep = half > 0
        k, pos, half, is_major = k[keep], pos[keep], half[keep], is_major[keep]
        kind = np.where(is_major, 1.0, 0.0)
        kind = np.where(k == 0, 3.0 if axis == 0 else 2.0, kind)
        seg = np.zeros((k.size, 2, 4))
        if axis == 0:
            seg[:, 0, 0] = seg[:, 1, 0] = pos
            seg[:, 0, 2] = c_across - half
            seg[:, 1, 2] = c_across + half
        else:
            seg[:, 0, 2] = seg[:, 1, 2] = pos
            seg[:, 0, 0] = c_across - half
            seg[:, 1, 0] = c_across + half
        seg[:, :, 3] = kind[:, None]
        rows.append(seg.reshape(-1, 4))
    return np.concatenate(rows).astype(np.float32)

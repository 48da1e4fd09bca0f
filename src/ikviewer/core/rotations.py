"""Rotation matrices for the Acclaim convention (column vectors, right-handed).

A sequence listed ``A1 A2 A3`` is applied about fixed axes in the listed order, so its
matrix is ``R_A3 @ R_A2 @ R_A1``. All angles are radians.
"""

from __future__ import annotations

import numpy as np

AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


def axis_rotation(axis: int, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about axis 0 (x), 1 (y) or 2 (z)."""
    c, s = np.cos(angle), np.sin(angle)
    r = np.eye(3)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r[i, i] = c
    r[j, j] = c
    r[i, j] = -s
    r[j, i] = s
    return r


def euler_matrix(axes: str | list[int] | tuple[int, ...], angles) -> np.ndarray:
    """(3, 3) matrix of rotations about ``axes`` (e.g. "xyz" or [0, 1, 2]) by ``angles``
    (radians, one per axis), the first listed applied first: ``R_last @ ... @ R_first``."""
    idx = [AXIS_INDEX[a.lower()] for a in axes] if isinstance(axes, str) else list(axes)
    m = np.eye(3)
    for a, ang in zip(idx, angles, strict=True):
        m = axis_rotation(a, float(ang)) @ m
    return m


def axis_frame(order: str, angles_xyz) -> np.ndarray:
    """The (3, 3) frame of an ASF ``axis ax ay az ORDER`` line: angles are always given as
    x, y, z (radians); ``order`` (e.g. "XYZ") names the order they are applied in."""
    by_axis = {"x": angles_xyz[0], "y": angles_xyz[1], "z": angles_xyz[2]}
    seq = order.lower()
    return euler_matrix(seq, [by_axis[a] for a in seq])

"""The orientation task: a bone's world rotation toward a goal rotation (see
``tasks/__init__.py``).

Shapes: ``tr`` (E, 3, 3) goal rotations, ``G`` (B, 3, 3) world rotations, ``rw`` (M,)
row weights, ``e`` (M,) weighted errors, ``J`` (M, K) the Jacobian, ``t3`` (3, 3) and
``v3`` (3,) scratch; radians.
"""

from __future__ import annotations

import math

import numba as nb

from .._rotations_kernel import log_into


@nb.njit(cache=True)
def orientation_error(tr, k, G, b, rw, r, e, t3, v3):
    """Rows r..r+2 of e <- rw log(tr[k] G[b]^T) (the rotation vector that turns the bone
    onto its goal, world frame); returns its angle, radians."""
    for i in range(3):
        for j in range(3):
            t3[i, j] = tr[k, i, 0] * G[b, j, 0] + tr[k, i, 1] * G[b, j, 1]
            t3[i, j] += tr[k, i, 2] * G[b, j, 2]
    log_into(t3, v3)
    e[r] = rw[r] * v3[0]
    e[r + 1] = rw[r + 1] * v3[1]
    e[r + 2] = rw[r + 2] * v3[2]
    return math.sqrt(v3[0] * v3[0] + v3[1] * v3[1] + v3[2] * v3[2])


@nb.njit(cache=True)
def orientation_rows(J, r, col, s, ax0, ax1, ax2, rw):
    """Rows r..r+2 of column col: a rotation about the world axis (ax0, ax1, ax2) turns
    every bone below it about that axis, one radian per radian."""
    J[r, col] = rw[r] * s * ax0
    J[r + 1, col] = rw[r + 1] * s * ax1
    J[r + 2, col] = rw[r + 2] * s * ax2

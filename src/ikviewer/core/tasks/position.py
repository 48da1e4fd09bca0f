"""The position task: a bone's end point toward a goal point (see ``tasks/__init__.py``).

Shapes: ``tp`` (E, 3) goal points, ``E``/``S`` (B, 3) bone ends and starts, ``rw`` (M,)
row weights, ``e`` (M,) the weighted errors, ``J`` (M, K) the Jacobian; file length units.
"""

from __future__ import annotations

import math

import numba as nb


@nb.njit(cache=True)
def position_error(tp, k, E, b, rw, r, e):
    """Rows r..r+2 of e <- rw (tp[k] - E[b]); returns the distance |tp[k] - E[b]|."""
    d0 = tp[k, 0] - E[b, 0]
    d1 = tp[k, 1] - E[b, 1]
    d2 = tp[k, 2] - E[b, 2]
    e[r] = rw[r] * d0
    e[r + 1] = rw[r + 1] * d1
    e[r + 2] = rw[r + 2] * d2
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@nb.njit(cache=True)
def position_rows(J, r, col, s, ax0, ax1, ax2, E, b, S, j, rw):
    """Rows r..r+2 of column col: a rotation about the world axis (ax0, ax1, ax2) at
    joint j (bone j's start) moves bone b's end by a x (E[b] - S[j]) per radian."""
    r0 = E[b, 0] - S[j, 0]
    r1 = E[b, 1] - S[j, 1]
    r2 = E[b, 2] - S[j, 2]
    J[r, col] = rw[r] * s * (ax1 * r2 - ax2 * r1)
    J[r + 1, col] = rw[r + 1] * s * (ax2 * r0 - ax0 * r2)
    J[r + 2, col] = rw[r + 2] * s * (ax0 * r1 - ax1 * r0)


@nb.njit(cache=True)
def translation_row(J, r, axis, col, s, rw):
    """The root's translation along world axis ``axis`` (0, 1, 2) moves every end point
    along it one for one: row r + axis of column col."""
    J[r + axis, col] = rw[r + axis] * s

"""Compiled rotation helpers for the numba kernels (the maths of ``rotations.py``).

``log_into`` / ``exp_into`` are the package's only rotation log and exp: the kernels call
them directly, ``rotations.log_rotation`` / ``exp_rotation`` through ``log_many`` /
``exp_many``. Conventions as in ``rotations.py`` (column vectors, radians).
"""

from __future__ import annotations

import math

import numba as nb

from .rotations import GIMBAL_COS


@nb.njit(cache=True, inline="always")
def rotate_left_cs(axis, c, s, m):
    """m <- R_axis @ m for a rotation of cosine ``c`` and sine ``s``, in place."""
    if axis == 0:
        i, j = 1, 2
    elif axis == 1:
        i, j = 2, 0
    else:
        i, j = 0, 1
    for col in range(3):
        a = m[i, col]
        b = m[j, col]
        m[i, col] = c * a - s * b
        m[j, col] = s * a + c * b


@nb.njit(cache=True, inline="always")
def rotate_right_cs(axis, c, s, m):
    """m <- m @ R_axis for a rotation of cosine ``c`` and sine ``s``, in place."""
    if axis == 0:
        i, j = 1, 2
    elif axis == 1:
        i, j = 2, 0
    else:
        i, j = 0, 1
    for row in range(3):
        a = m[row, i]
        b = m[row, j]
        m[row, i] = c * a + s * b
        m[row, j] = -s * a + c * b


@nb.njit(cache=True, inline="always")
def _log9(r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """The rotation vector (3 floats) of the rotation with entries r00..r22."""
    v0 = 0.5 * (r21 - r12)
    v1 = 0.5 * (r02 - r20)
    v2 = 0.5 * (r10 - r01)
    s = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)  # sin(angle)
    c = 0.5 * (r00 + r11 + r22 - 1.0)  # cos(angle)
    ang = math.atan2(s, c)
    if c > -0.99:
        f = ang / s if s > 1e-300 else 1.0
        return v0 * f, v1 * f, v2 * f
    # near a half turn the skew part vanishes: the axis comes from the symmetric part
    # (R + R^T) / 2 - c I = (1 - c) k k^T, its column of the largest diagonal; the sign
    # from the skew part (sin(angle) k)
    if r00 >= r11 and r00 >= r22:
        a0, a1, a2 = r00 - c, 0.5 * (r10 + r01), 0.5 * (r20 + r02)
    elif r11 >= r22:
        a0, a1, a2 = 0.5 * (r01 + r10), r11 - c, 0.5 * (r21 + r12)
    else:
        a0, a1, a2 = 0.5 * (r02 + r20), 0.5 * (r12 + r21), r22 - c
    n = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    if a0 * v0 + a1 * v1 + a2 * v2 < 0.0:
        n = -n
    return a0 / n * ang, a1 / n * ang, a2 / n * ang


@nb.njit(cache=True)
def log_into(r, out):
    """out (3,) <- the rotation vector (axis x angle, angle in [0, pi] radians) of the
    rotation r (3, 3). Exact at the identity (0) and at a half turn (length pi)."""
    out[0], out[1], out[2] = _log9(
        r[0, 0], r[0, 1], r[0, 2], r[1, 0], r[1, 1], r[1, 2], r[2, 0], r[2, 1], r[2, 2]
    )


@nb.njit(cache=True, inline="always")
def _dot_rows(a, b, i, j):
    return a[i, 0] * b[j, 0] + a[i, 1] * b[j, 1] + a[i, 2] * b[j, 2]


@nb.njit(cache=True)
def log_relative(a, b):
    """The rotation vector (3 floats, radians) of ``a @ b^T`` for rotations a, b (3, 3):
    the turn, in world axes, that takes b to a. Allocates nothing."""
    return _log9(
        _dot_rows(a, b, 0, 0), _dot_rows(a, b, 0, 1), _dot_rows(a, b, 0, 2),
        _dot_rows(a, b, 1, 0), _dot_rows(a, b, 1, 1), _dot_rows(a, b, 1, 2),
        _dot_rows(a, b, 2, 0), _dot_rows(a, b, 2, 1), _dot_rows(a, b, 2, 2),
    )  # fmt: skip


@nb.njit(cache=True)
def exp_into(v, r):
    """r (3, 3) <- the rotation of the rotation vector v (3,) (Rodrigues). Exact at 0."""
    ang = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    for i in range(3):
        for j in range(3):
            r[i, j] = 1.0 if i == j else 0.0
    if ang == 0.0:
        return
    x, y, z = v[0] / ang, v[1] / ang, v[2] / ang
    s = math.sin(ang)
    h = math.sin(0.5 * ang)
    c1 = 2.0 * h * h  # 1 - cos(angle), without the cancellation at small angles
    r[0, 0] -= c1 * (y * y + z * z)
    r[1, 1] -= c1 * (x * x + z * z)
    r[2, 2] -= c1 * (x * x + y * y)
    r[0, 1] += -s * z + c1 * x * y
    r[1, 0] += s * z + c1 * x * y
    r[0, 2] += s * y + c1 * x * z
    r[2, 0] += -s * y + c1 * x * z
    r[1, 2] += -s * x + c1 * y * z
    r[2, 1] += s * x + c1 * y * z


@nb.njit(cache=True)
def log_many(rs, out):
    """out (N, 3) <- log_into of each of rs (N, 3, 3)."""
    for n in range(rs.shape[0]):
        log_into(rs[n], out[n])


@nb.njit(cache=True)
def exp_many(vs, out):
    """out (N, 3, 3) <- exp_into of each of vs (N, 3)."""
    for n in range(vs.shape[0]):
        exp_into(vs[n], out[n])


@nb.njit(cache=True)
def euler_into(m, i, j, k, scratch, out):
    """out (3,) <- (first, middle, last) radians about the distinct axes i, j, k (0 x,
    1 y, 2 z) with ``m = R_k(last) @ R_j(middle) @ R_i(first)``: the steps of
    ``rotations.matrix_to_euler`` (exact rebuild; at gimbal lock the whole turn in the
    last angle). ``scratch``: a (3, 3) buffer."""
    s = 1.0 if (j - i) % 3 == 1 else -1.0  # +1 for an even permutation of (x, y, z)
    if math.hypot(m[i, i], m[j, i]) < GIMBAL_COS:
        last = math.atan2(-s * m[i, j], m[j, j])
    else:
        last = math.atan2(s * m[j, i], m[i, i])
    scratch[:, :] = m
    rotate_left_cs(k, math.cos(last), -math.sin(last), scratch)  # R_k(last)^T @ m
    first = math.atan2(-s * scratch[j, k], scratch[j, j])
    rotate_right_cs(i, math.cos(first), -math.sin(first), scratch)  # ... @ R_i(first)^T
    out[0] = first
    out[1] = math.atan2(-s * scratch[k, i], scratch[i, i])
    out[2] = last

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


def axis_angle_matrix(axis, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about the unit vector ``axis`` (Rodrigues)."""
    u = np.asarray(axis, dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return c * np.eye(3) + s * k + (1.0 - c) * np.outer(u, u)


def quat_matrix(q) -> np.ndarray:
    """(3, 3) rotation of the quaternion ``q`` = (w, x, y, z) (normalised here)."""
    w, x, y, z = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_quat(m) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z), w >= 0, of rotation matrices (..., 3, 3)."""
    m = np.asarray(m, dtype=np.float64)
    t = np.stack(
        [
            1 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2],
            1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
            1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2],
            1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2],
        ],
        axis=-1,
    )
    big = np.argmax(t, axis=-1)[..., None]  # the best-conditioned component first
    w = np.stack(
        [
            t[..., 0],
            m[..., 2, 1] - m[..., 1, 2],
            m[..., 0, 2] - m[..., 2, 0],
            m[..., 1, 0] - m[..., 0, 1],
        ],
        axis=-1,
    )
    x = np.stack(
        [
            m[..., 2, 1] - m[..., 1, 2],
            t[..., 1],
            m[..., 1, 0] + m[..., 0, 1],
            m[..., 0, 2] + m[..., 2, 0],
        ],
        axis=-1,
    )
    y = np.stack(
        [
            m[..., 0, 2] - m[..., 2, 0],
            m[..., 1, 0] + m[..., 0, 1],
            t[..., 2],
            m[..., 2, 1] + m[..., 1, 2],
        ],
        axis=-1,
    )
    z = np.stack(
        [
            m[..., 1, 0] - m[..., 0, 1],
            m[..., 0, 2] + m[..., 2, 0],
            m[..., 2, 1] + m[..., 1, 2],
            t[..., 3],
        ],
        axis=-1,
    )
    q = np.take_along_axis(np.stack([w, x, y, z], axis=-2), big[..., None], axis=-1)[..., 0]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def axis_frame_angles(m, order: str = "XYZ") -> np.ndarray:
    """The inverse of :func:`axis_frame`: angles (x, y, z) radians with
    ``axis_frame(order, angles) == m`` for a rotation matrix ``m`` (any of the six orders).

    Exact to rounding away from gimbal lock (the middle angle near +-90 degrees): pick
    the order with :func:`best_axis_order` when the frame is arbitrary.
    """
    i, j, k = (AXIS_INDEX[a] for a in order.lower())
    s = 1.0 if (j - i) % 3 == 1 else -1.0  # cyclic (xyz, yzx, zxy) or not
    mid = np.arctan2(-s * m[k, i], np.hypot(m[i, i], m[j, i]))
    if np.hypot(m[i, i], m[j, i]) > 1e-12:
        first = np.arctan2(s * m[k, j], m[k, k])
        last = np.arctan2(s * m[j, i], m[i, i])
    else:  # gimbal lock: put the whole turn in the first angle
        first = np.arctan2(-s * m[j, k], m[j, j])
        last = 0.0
    out = np.zeros(3)
    out[i], out[j], out[k] = first, mid, last
    return out


def best_axis_order(m) -> str:
    """The axis order whose middle angle keeps furthest from gimbal lock for ``m``."""
    orders = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
    return min(orders, key=lambda o: abs(m[AXIS_INDEX[o[2].lower()], AXIS_INDEX[o[0].lower()]]))


def vector_turn(src, dst) -> np.ndarray:
    """The smallest (3, 3) rotation taking the unit vector ``src`` onto the unit vector
    ``dst``: exactly the identity when they are equal, a half turn about a principal axis
    perpendicular to both when they are opposite principal axes (exact zeros and ones)."""
    a = np.asarray(src, dtype=np.float64)
    b = np.asarray(dst, dtype=np.float64)
    if np.all(a == b):
        return np.eye(3)
    c = np.cross(a, b)
    s = float(np.linalg.norm(c))
    if s < 1e-14:  # opposite: turn half way about the axis least along src
        k = int(np.argmin(np.abs(a)))
        u = np.zeros(3)
        u[k] = 1.0
        u = u - a * np.dot(a, u)
        u /= np.linalg.norm(u)
        return 2.0 * np.outer(u, u) - np.eye(3)
    return axis_angle_matrix(c / s, np.arctan2(s, float(np.dot(a, b))))

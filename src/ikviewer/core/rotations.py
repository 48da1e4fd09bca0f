"""The one rotations module: matrices, Euler angles, rotation vectors, quaternions.

Conventions (Acclaim's, used everywhere in the package): column vectors, right-handed,
angles in radians. An axis sequence listed ``A1 A2 A3`` is applied about fixed axes in the
listed order, so its matrix is ``R_A3 @ R_A2 @ R_A1`` (``"xyz"``: ``Rz @ Ry @ Rx``). A BVH
channel order "ZYX" is the same rotation read the other way round (``Rz @ Ry @ Rx``, the
first channel outermost): its angles are ``matrix_to_euler(r, "xyz")`` reversed.

Representations:

- matrix (..., 3, 3);
- Euler angles (..., 3) about a Tait-Bryan axis sequence (all six orders ASF and BVH use);
- rotation vector (..., 3): axis times angle, the angle in [0, pi] (``log_rotation`` /
  ``exp_rotation``), exact at 0 and at a half turn;
- quaternion (..., 4) as ``(w, x, y, z)``, ``w >= 0``;
- axis and angle.

The numpy functions take any batch shape and load no numba (readers use them). The
compiled helpers for the numba kernels (``log_into``, ``log_relative``, ``exp_into``,
``rotate_left_cs``, ``rotate_right_cs``) live beside it in ``_rotations_kernel.py``; the
log and exp there take the same steps as here, and tests/test_rotations.py holds them equal.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

AXIS_INDEX = {"x": 0, "y": 1, "z": 2}

# Below this cos(middle angle) an Euler decomposition is at gimbal lock: the whole turn
# about the shared axis goes to the last angle (the first comes out 0). Above it the last
# angle's rounding error (~1e-16 / cos) is cancelled by the first two angles, which come
# from the remainder, so the angles rebuild the matrix to rounding; within it to ~cos.
GIMBAL_COS = 1e-12


# ----------------------------------------------------------------------------- numpy


def _mats(r) -> np.ndarray:
    a = np.asarray(r, dtype=np.float64)
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise InputError(f"rotation matrices must have shape (..., 3, 3), got {a.shape}")
    return a


def _vecs(v, n: int, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim < 1 or a.shape[-1] != n:
        raise InputError(f"{what} must have shape (..., {n}), got {a.shape}")
    return a


def _axes(axes) -> list[int]:
    if isinstance(axes, str):
        if any(a not in AXIS_INDEX for a in axes.lower()):
            raise InputError(f"axis sequence {axes!r}: each axis must be x, y or z")
        return [AXIS_INDEX[a] for a in axes.lower()]
    return [int(a) for a in axes]


def axis_rotation(axis: int, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about axis 0 (x), 1 (y) or 2 (z)."""
    return axis_rotations(axis, np.float64(angle))


def axis_rotations(axis: int, angles) -> np.ndarray:
    """(..., 3, 3) rotations about ``axis`` (0 x, 1 y, 2 z) by ``angles`` (...) radians."""
    a = np.asarray(angles, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    r = np.zeros(a.shape + (3, 3))
    r[..., axis, axis] = 1.0
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r[..., i, i] = c
    r[..., j, j] = c
    r[..., i, j] = -s
    r[..., j, i] = s
    return r


def euler_matrix(axes: str | list[int] | tuple[int, ...], angles) -> np.ndarray:
    """(..., 3, 3) matrix of rotations about ``axes`` (e.g. "xyz" or [0, 1, 2]) by
    ``angles`` (..., len(axes)) radians, the first listed applied first:
    ``R_last @ ... @ R_first``."""
    idx = _axes(axes)
    a = _vecs(angles, len(idx), f"angles for the axes {axes!r}") if idx else np.zeros((0,))
    m = np.broadcast_to(np.eye(3), a.shape[:-1] + (3, 3)).copy()
    for k, ax in enumerate(idx):
        m = axis_rotations(ax, a[..., k]) @ m
    return m


def matrix_to_euler(r, axes: str | list[int] | tuple[int, ...]) -> np.ndarray:
    """(..., 3) angles (radians) about the three distinct ``axes`` (e.g. "xyz", first listed
    applied first) with ``euler_matrix(axes, angles) == r`` to rounding, for rotations ``r``
    (..., 3, 3). The middle angle is in [-pi/2, pi/2], the others in (-pi, pi].

    At gimbal lock (middle angle +-90 degrees) only one combined turn is defined: the last
    angle carries it and the first is 0, so ``Rz(30) @ Ry(90)`` gives (0, 90, 30)."""
    i, j, k = _axes(axes) if len(_axes(axes)) == 3 else (0, 0, 0)
    if len({i, j, k}) != 3:
        raise InputError(f"axis sequence {axes!r}: need three different axes, e.g. 'xyz'")
    r = _mats(r)
    s = 1.0 if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else -1.0
    cos_mid = np.hypot(r[..., i, i], r[..., j, i])
    locked = cos_mid < GIMBAL_COS
    # the last angle: from the first axis' image, or at the lock from the second axis'
    last = np.where(
        locked,
        np.arctan2(-s * r[..., i, j], r[..., j, j]),
        np.arctan2(s * r[..., j, i], r[..., i, i]),
    )
    # the rest from N = R_last^T @ R = R_mid @ R_first exactly, so the angles rebuild r
    n = np.swapaxes(axis_rotations(k, last), -1, -2) @ r
    first = np.arctan2(-s * n[..., j, k], n[..., j, j])  # ~0 at the lock
    m = n @ np.swapaxes(axis_rotations(i, first), -1, -2)
    mid = np.arctan2(-s * m[..., k, i], m[..., i, i])
    return np.stack([first, mid, last], axis=-1)


def axis_frame(order: str, angles_xyz) -> np.ndarray:
    """The (3, 3) frame of an ASF ``axis ax ay az ORDER`` line: angles are always given as
    x, y, z (radians); ``order`` (e.g. "XYZ") names the order they are applied in."""
    by_axis = {"x": angles_xyz[0], "y": angles_xyz[1], "z": angles_xyz[2]}
    seq = order.lower()
    return euler_matrix(seq, [by_axis[a] for a in seq])


def euler_degrees_xyz(r) -> list[float]:
    """[rx, ry, rz] degrees with ``r = Rz(rz) @ Ry(ry) @ Rx(rx)`` for one (3, 3) rotation
    (the angles of ``ikviewer solve --orient``, effector and constraint files)."""
    return [float(a) for a in np.degrees(matrix_to_euler(np.reshape(r, (3, 3)), "xyz"))]


def matrix_xyz_degrees(deg) -> np.ndarray:
    """(..., 3, 3) ``Rz(rz) @ Ry(ry) @ Rx(rx)`` of ``deg`` (..., 3) = [rx, ry, rz] degrees."""
    return euler_matrix("xyz", np.radians(_vecs(deg, 3, "angles")))


def log_rotation(r) -> np.ndarray:
    """(..., 3) rotation vectors (axis x angle, angle in [0, pi] radians) of rotations
    ``r`` (..., 3, 3); a single (3, 3) gives (3,). Exact at the identity (0) and at a half
    turn (length pi). The numpy twin of ``_rotations_kernel.log_into`` (same steps)."""
    r = _mats(r)
    v = 0.5 * np.stack(
        [r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]],
        axis=-1,
    )
    s = np.linalg.norm(v, axis=-1)  # sin(angle)
    c = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)  # cos(angle)
    ang = np.arctan2(s, c)
    out = v * np.where(s > 1e-300, ang / np.where(s > 1e-300, s, 1.0), 1.0)[..., None]
    near = c <= -0.99
    if np.any(near):  # the axis from the symmetric part, its sign from the skew part
        rn, cn, vn = r[near], c[near], v[near]
        k = np.argmax(np.diagonal(rn, axis1=-2, axis2=-1), axis=-1)
        col = np.take_along_axis(rn, k[:, None, None], axis=2)[..., 0]
        row = np.take_along_axis(rn, k[:, None, None], axis=1)[:, 0, :]
        a = 0.5 * (col + row)
        a[np.arange(k.size), k] -= cn
        n = np.linalg.norm(a, axis=-1) * np.where(np.sum(a * vn, axis=-1) < 0.0, -1.0, 1.0)
        out[near] = a * (ang[near] / n)[:, None]
    return out


def exp_rotation(v) -> np.ndarray:
    """(..., 3, 3) rotations of rotation vectors ``v`` (..., 3) radians (Rodrigues); exactly
    the identity at 0. The numpy twin of ``_rotations_kernel.exp_into``."""
    v = _vecs(v, 3, "rotation vectors")
    ang = np.linalg.norm(v, axis=-1)
    k = v / np.where(ang > 0.0, ang, 1.0)[..., None]
    s = np.sin(ang)[..., None, None]
    c1 = (2.0 * np.sin(0.5 * ang) ** 2)[..., None, None]  # 1 - cos, no cancellation
    kx = np.zeros(v.shape[:-1] + (3, 3))
    kx[..., 0, 1], kx[..., 0, 2] = -k[..., 2], k[..., 1]
    kx[..., 1, 0], kx[..., 1, 2] = k[..., 2], -k[..., 0]
    kx[..., 2, 0], kx[..., 2, 1] = -k[..., 1], k[..., 0]
    return np.eye(3) + s * kx + c1 * (kx @ kx)


def rotation_angle(r) -> np.ndarray:
    """(...) angles in [0, pi] radians of rotations ``r`` (..., 3, 3)."""
    return np.linalg.norm(log_rotation(r), axis=-1)


def axis_angle(r) -> tuple[np.ndarray, np.ndarray]:
    """(unit axes (..., 3), angles (...) in [0, pi] radians) of rotations ``r``
    (..., 3, 3); the identity's axis is +x."""
    v = log_rotation(r)
    ang = np.linalg.norm(v, axis=-1)
    safe = np.where(ang > 0.0, ang, 1.0)
    axis = np.where((ang > 0.0)[..., None], v / safe[..., None], [1.0, 0.0, 0.0])
    return axis, ang


def from_axis_angle(axis, angle) -> np.ndarray:
    """(..., 3, 3) rotations by ``angle`` (...) radians about ``axis`` (..., 3), which
    need not be unit length (a zero axis is refused)."""
    a = _vecs(axis, 3, "axes")
    n = np.linalg.norm(a, axis=-1)
    if np.any(n == 0.0) or not np.all(np.isfinite(n)):
        raise InputError("a rotation axis must be a finite, non-zero vector")
    return exp_rotation(a / n[..., None] * np.asarray(angle, dtype=np.float64)[..., None])


def matrix_to_quaternion(r) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z), w >= 0, of rotations ``r`` (..., 3, 3)."""
    v = log_rotation(r)
    ang = np.linalg.norm(v, axis=-1)
    # sin(angle / 2) / angle, finite at 0 (np.sinc(x) = sin(pi x) / (pi x))
    f = 0.5 * np.sinc(ang / (2.0 * np.pi))
    return np.concatenate([np.cos(0.5 * ang)[..., None], v * f[..., None]], axis=-1)


def quaternion_to_matrix(q) -> np.ndarray:
    """(..., 3, 3) rotations of quaternions ``q`` (..., 4) as (w, x, y, z); ``q`` is
    normalised first (a zero quaternion is refused)."""
    q = _vecs(q, 4, "quaternions")
    n = np.linalg.norm(q, axis=-1)
    if np.any(n == 0.0) or not np.all(np.isfinite(n)):
        raise InputError("a quaternion must be finite and non-zero")
    w, x, y, z = np.moveaxis(q / n[..., None], -1, 0)
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    out[..., 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[..., 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    out[..., 0, 1] = 2.0 * (x * y - w * z)
    out[..., 1, 0] = 2.0 * (x * y + w * z)
    out[..., 0, 2] = 2.0 * (x * z + w * y)
    out[..., 2, 0] = 2.0 * (x * z - w * y)
    out[..., 1, 2] = 2.0 * (y * z - w * x)
    out[..., 2, 1] = 2.0 * (y * z + w * x)
    return out


def nearest_rotation(m) -> np.ndarray:
    """The rotation (3, 3) nearest the (3, 3) matrix ``m`` (e.g. a gizmo's drifted one)."""
    u, _, vt = np.linalg.svd(np.asarray(m, dtype=np.float64).reshape(3, 3))
    r = u @ vt
    if np.linalg.det(r) < 0:
        u[:, -1] *= -1
        r = u @ vt
    return r


def axis_angle_matrix(axis, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about ``axis`` (see :func:`from_axis_angle`)."""
    return from_axis_angle(axis, angle)


#: quaternion (w, x, y, z) -> matrix, matrix -> quaternion (short names used by readers)
quat_matrix = quaternion_to_matrix
matrix_quat = matrix_to_quaternion


def axis_frame_angles(m, order: str = "XYZ") -> np.ndarray:
    """The inverse of :func:`axis_frame`: angles (x, y, z) radians with
    ``axis_frame(order, angles) == m`` for a rotation ``m`` (3, 3), any of the six orders.
    Pick the order with :func:`best_axis_order` when the frame is arbitrary."""
    seq = order.lower()
    out = np.zeros(3)
    out[[AXIS_INDEX[a] for a in seq]] = matrix_to_euler(m, seq)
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
    if s < 1e-14 and float(np.dot(a, b)) > 0.0:  # the same to rounding
        return np.eye(3)
    if s < 1e-14:  # opposite: turn half way about the axis least along src
        k = int(np.argmin(np.abs(a)))
        u = np.zeros(3)
        u[k] = 1.0
        u = u - a * np.dot(a, u)
        u /= np.linalg.norm(u)
        return 2.0 * np.outer(u, u) - np.eye(3)
    return from_axis_angle(c / s, np.arctan2(s, float(np.dot(a, b))))


def unwound(angles, reference, mask) -> np.ndarray:
    """``angles`` (..., D) radians with each dof where ``mask`` (D,) bool is set moved by
    whole turns to within pi of ``reference``'s (..., D): the same rotations (an Euler
    angle is periodic in 2 pi), so a pose solved from ``reference`` never winds."""
    a = np.array(angles, dtype=np.float64)
    turns = np.round((a - np.asarray(reference, dtype=np.float64)) / (2.0 * np.pi))
    a[..., mask] -= 2.0 * np.pi * turns[..., mask]
    return a


def free_turning(skeleton) -> np.ndarray:
    """(D,) bool: the rotation dofs whose limits span a whole turn or more (the root's,
    and any without limits): the only ones a solve can wind (:func:`unwound`)."""
    lo, hi = skeleton.limits[:, 0], skeleton.limits[:, 1]
    return np.asarray(skeleton.rotation_mask) & ~(hi - lo < 2.0 * np.pi)

"""Compiled transfer of rotations (numba): frame by frame, bone by bone from the root.

Per target bone b driven by source bone s: ``want = G_s(f) @ L_b`` with
``L_b = G0_s^-1 @ A_b @ G0_t`` (:mod:`.rest`), the local rotation
``M = (G_p @ C_p^-1 @ C_b)^-1 @ want`` (the root: ``want @ O^-1``) expressed in the
bone's rotation dofs by :func:`decompose`, and the bone's reached world rotation
``G_b = G_p @ C_p^-1 @ C_b @ M'`` from the angles actually written.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .._kernels import mat3_mul, rotate_left_cs
from .._rotations_kernel import euler_into

TWO_PI = 2.0 * math.pi


@nb.njit(cache=True, inline="always")
def _other(axis):
    if axis == 0:
        return 1, 2
    if axis == 1:
        return 2, 0
    return 0, 1


@nb.njit(cache=True)
def axis_fit(m, axis):
    """The angle about ``axis`` whose rotation is nearest (Frobenius) the 3x3 ``m``."""
    p, q = _other(axis)
    return math.atan2(m[q, p] - m[p, q], m[p, p] + m[q, q])


@nb.njit(cache=True)
def angles_matrix(axes, angles, n, out):
    """out <- ``R_last @ ... @ R_first`` for the first ``n`` axes and angles."""
    for r in range(3):
        for c in range(3):
            out[r, c] = 1.0 if r == c else 0.0
    for k in range(n):
        rotate_left_cs(axes[k], math.cos(angles[k]), math.sin(angles[k]), out)


@nb.njit(cache=True)
def _wrap_near(a, ref):
    return ref + ((a - ref + math.pi) % TWO_PI) - math.pi


@nb.njit(cache=True)
def _euler(m, i, j, k, ref, out, scratch):
    """Exact angles about distinct axes (i, j, k), ``m = R_k @ R_j @ R_i``
    (``_rotations_kernel.euler_into``); of the two solutions the one nearest ``ref``."""
    euler_into(m, i, j, k, scratch, out)
    a, b, c = out[0], out[1], out[2]
    a2, b2, c2 = a + math.pi, math.pi - b, c + math.pi
    d1 = abs(_wrap_near(a, ref[0]) - ref[0]) + abs(_wrap_near(b, ref[1]) - ref[1])
    d1 += abs(_wrap_near(c, ref[2]) - ref[2])
    d2 = abs(_wrap_near(a2, ref[0]) - ref[0]) + abs(_wrap_near(b2, ref[1]) - ref[1])
    d2 += abs(_wrap_near(c2, ref[2]) - ref[2])
    if d2 < d1:
        a, b, c = a2, b2, c2
    out[0], out[1], out[2] = a, b, c


@nb.njit(cache=True)
def decompose(m, axes, n, ref, out, rest):
    """Angles about the first ``n`` of ``axes`` (applied first to last) best matching
    rotation ``m``: exact for 3 distinct axes, least squares for 1 and 2; each within half
    a turn of ``ref``. ``rest``: a 3x3 scratch buffer."""
    if n == 1:
        out[0] = axis_fit(m, axes[0])
    elif n == 2 and axes[0] != axes[1]:
        i, j = axes[0], axes[1]
        k = 3 - i - j
        sign = 1.0 if (j - i) % 3 == 1 else -1.0
        # the first turn keeps axis i: the second is the one taking e_i to m @ e_i
        b = math.atan2(-sign * m[k, i], m[i, i])
        out[1] = b
        rest[:, :] = m
        rotate_left_cs(j, math.cos(b), -math.sin(b), rest)
        out[0] = axis_fit(rest, i)
    elif n == 3 and axes[0] != axes[1] and axes[1] != axes[2] and axes[0] != axes[2]:
        _euler(m, axes[0], axes[1], axes[2], ref, out, rest)
    else:  # repeated axes: fit them one after the other, last first
        rest[:, :] = m
        for kk in range(n - 1, -1, -1):
            out[kk] = axis_fit(rest, axes[kk])
            rotate_left_cs(axes[kk], math.cos(out[kk]), -math.sin(out[kk]), rest)
    for kk in range(n):
        out[kk] = _wrap_near(out[kk], ref[kk])


@nb.njit(cache=True, inline="always")
def _mul_tn(a, b, out):
    """out <- a.T @ b (3x3)."""
    for r in range(3):
        for c in range(3):
            out[r, c] = a[0, r] * b[0, c] + a[1, r] * b[1, c] + a[2, r] * b[2, c]


@nb.njit(cache=True)
def transfer_frames(src_rot, src_vals, driver, left, parent, cpc, o_t, naxes, axes, didx,
                    refidx, out):  # fmt: skip
    """Fill the rotation dofs of ``out`` (F, Dt). Per target bone: ``driver`` source bone
    (-1: none, the bone keeps its rest rotation), ``left`` (3, 3) ``L_b``, ``parent``,
    ``cpc`` ``C_p^-1 @ C_b``, ``naxes``/``axes`` its rotation axes, ``didx`` their pose
    indices, ``refidx`` the source dof indices of the same axes (the first frame's
    reference; -1: none, zero); after the first frame the previous frame's angles are the
    reference, so a rig whose frames differ from the source's (a BVH) never flips between
    its two Euler solutions. ``src_rot``: (F, Bs, 3, 3) source FK."""
    nb_ = driver.shape[0]
    g = np.empty((nb_, 3, 3))
    ref = np.zeros(3)
    ang = np.zeros(3)
    pp = np.empty((3, 3))
    want = np.empty((3, 3))
    m = np.empty((3, 3))
    scratch = np.empty((3, 3))
    o_tt = o_t.T.copy()
    for f in range(src_rot.shape[0]):
        for b in range(nb_):
            n = naxes[b]
            if b > 0:
                mat3_mul(g[parent[b]], cpc[b], pp)
            angles_matrix(axes[b], ang, 0, m)
            if driver[b] >= 0 and n > 0:
                mat3_mul(src_rot[f, driver[b]], left[b], want)
                if b == 0:
                    mat3_mul(want, o_tt, m)
                else:
                    _mul_tn(pp, want, m)
                for k in range(n):
                    if f > 0:  # continuity: of the solutions, the one nearest the last frame
                        ref[k] = out[f - 1, didx[b, k]]
                    elif refidx[b, 0] >= 0:
                        ref[k] = src_vals[f, refidx[b, k]]
                    else:
                        ref[k] = 0.0
                decompose(m, axes[b], n, ref, ang, scratch)
                for k in range(n):
                    out[f, didx[b, k]] = ang[k]
                angles_matrix(axes[b], ang, n, m)
            if b == 0:
                mat3_mul(m, o_t, g[b])
            else:
                mat3_mul(pp, m, g[b])

"""Compiled kernels (numba) shared by forward kinematics and the IK solver.

Skeleton data is packed into three arrays so that a call crosses into compiled code
with few arguments:

- ``ip``: (B, 3) int64 per bone: parent, first dof index, dof count
- ``fp``: (B, 16) float64 per bone: ``L`` (9, row-major) = C_parent^-1 @ C_bone (for the
  root: the pre-set orientation O), local direction ``C^-1 d`` (3; root: the pre-set
  position), length (1), 3 unused
- ``kind``: (D,) int64 per dof: 0 rx, 1 ry, 2 rz, 3 tx, 4 ty, 5 tz, 6 l
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._rotations_kernel import rotate_left_cs, rotate_right_cs  # noqa: F401 (used by kernels)


@nb.njit(cache=True, inline="always")
def mat3_mul_packed(a, packed, out):
    """out <- a @ reshape(packed[0:9], (3, 3))."""
    for r in range(3):
        for c in range(3):
            out[r, c] = a[r, 0] * packed[c] + a[r, 1] * packed[3 + c] + a[r, 2] * packed[6 + c]


@nb.njit(cache=True, inline="always")
def mat3_mul(a, b, out):
    """out <- a @ b (3x3, out must not alias a or b)."""
    for r in range(3):
        for c in range(3):
            out[r, c] = a[r, 0] * b[0, c] + a[r, 1] * b[1, c] + a[r, 2] * b[2, c]


@nb.njit(cache=True, inline="always")
def cholesky_substitute(L, b, x):
    """x <- (L L^T)^-1 b for the lower-triangular Cholesky factor in L (its upper part
    is not read): a forward then a back substitution."""
    m = b.shape[0]
    for i in range(m):
        t = b[i]
        for k in range(i):
            t -= L[i, k] * x[k]
        x[i] = t / L[i, i]
    for i in range(m - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, m):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]


@nb.njit(cache=True, inline="always")
def bone_step(i, q, ip, fp, kind, gparent, sparent, m, a, g, s, e, cs):
    """One bone of the FK pass.

    Given the parent's world rotation ``gparent`` (3, 3) and end point ``sparent`` (3,),
    writes this bone's motion matrix ``m``, ``a`` = G_p @ L, world rotation ``g``, start
    ``s`` and end ``e``. ``q`` is the pose vector (D,).
    """
    for r in range(3):
        for c in range(3):
            m[r, c] = 1.0 if r == c else 0.0
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    extra = 0.0
    k0 = ip[i, 1]
    for k in range(k0, k0 + ip[i, 2]):
        code = kind[k]
        v = q[k]
        if code < 3:
            c_ = math.cos(v)
            s_ = math.sin(v)
            cs[k, 0] = c_
            cs[k, 1] = s_
            rotate_left_cs(code, c_, s_, m)
        elif code == 3:
            t0 += v
        elif code == 4:
            t1 += v
        elif code == 5:
            t2 += v
        else:
            extra += v
    f = fp[i]
    if i == 0:
        # root: G = M @ O, start = end = position + t
        mat3_mul_packed(m, f, g)
        for r in range(3):
            a[r, 0] = f[r * 3 + 0]
            a[r, 1] = f[r * 3 + 1]
            a[r, 2] = f[r * 3 + 2]
        s[0] = f[9] + t0
        s[1] = f[10] + t1
        s[2] = f[11] + t2
        e[0] = s[0]
        e[1] = s[1]
        e[2] = s[2]
        return
    mat3_mul_packed(gparent, f, a)
    mat3_mul(a, m, g)
    ln = f[12] + extra
    for r in range(3):
        s[r] = sparent[r] + a[r, 0] * t0 + a[r, 1] * t1 + a[r, 2] * t2
    for r in range(3):
        e[r] = s[r] + (g[r, 0] * f[9] + g[r, 1] * f[10] + g[r, 2] * f[11]) * ln


@nb.njit(cache=True)
def fk_frames(values, ip, fp, kind, rot, pos, m, a, cs):
    """Forward kinematics of every frame.

    values (F, D); writes rot (F, B, 3, 3) world rotations and pos (F, B, 2, 3) start
    and end points; ``m``, ``a`` (3, 3) and ``cs`` (D, 2) are scratch. Returns False (and
    writes nothing) if a value is NaN or infinite.
    """
    nf = values.shape[0]
    nb_ = ip.shape[0]
    for fr in range(nf):
        for k in range(values.shape[1]):
            if not math.isfinite(values[fr, k]):
                return False
    for fr in range(nf):
        q = values[fr]
        for i in range(nb_):
            p = ip[i, 0]
            if p < 0:
                p = 0
            bone_step(
                i,
                q,
                ip,
                fp,
                kind,
                rot[fr, p],
                pos[fr, p, 1],
                m,
                a,
                rot[fr, i],
                pos[fr, i, 0],
                pos[fr, i, 1],
                cs,
            )
    return True


def pack_skeleton(sk) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ip, fp, kind) arrays of a Skeleton for the kernels (see the module docstring)."""
    b = sk.n_bones
    ip = np.zeros((b, 3), dtype=np.int64)
    fp = np.zeros((b, 16), dtype=np.float64)
    ip[:, 0] = sk.parents
    ip[:, 1] = sk.dof_start
    ip[:, 2] = sk.dof_count
    for i in range(b):
        if i == 0:
            fp[0, :9] = sk.root_frame.ravel()
            fp[0, 9:12] = sk.root_position
            continue
        c = sk.frames[i]
        cp = sk.frames[sk.parents[i]]
        fp[i, :9] = (cp.T @ c).ravel()
        fp[i, 9:12] = c.T @ _unit(sk.directions[i])
        fp[i, 12] = sk.lengths[i]
    return ip, fp, np.ascontiguousarray(sk.dof_kind, dtype=np.int64)


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else np.zeros(3)

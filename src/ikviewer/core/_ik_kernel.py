"""The compiled chain IK loop (numba): the closed-form fast path of one position task
(3 rows, solved in closed form). See ``ik.py`` for the method and its parameters."""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from ._kernels import bone_step, rotate_right_cs
from .solver_constants import CHAIN_STALL as STALL
from .solver_constants import MAX_COORDINATE, PLAIN_DAMPING, PLAIN_ITERATIONS

STATUS_CONVERGED = 0
STATUS_UNREACHABLE = 1
STATUS_MAX_ITERATIONS = 2

# indices into the float parameter vector
(
    P_STEP,
    P_EPS,
    P_DAMP,
    P_CUTOFF,
    P_METHOD,
    P_MAXIT,
    P_LIMITS,
    P_SIGMA0,
    P_TOP,
    P_REACH,
    P_MAXANG,
    P_HEIGHT,
) = range(12)
METHOD_PINV, METHOD_DLS, METHOD_DLS_ADAPTIVE = 0, 1, 2
P_SIZE = 12

#: the chain a solve works on (read-only during it): ``path`` (P,) its bones from the
#: root to the end bone; ``ip``, ``fp``, ``kind`` the packed skeleton; ``col_of_dof`` (D,)
#: the Jacobian column of each dof (-1: none) and ``col_dof`` (K,) the dof of each column;
#: ``lo``, ``hi`` (K,) the solve's limits; ``sw`` (K,) square roots of the dof weights;
#: ``params`` (P_SIZE,) the options (``P_*``)
Chain = namedtuple("Chain", "path ip fp kind col_of_dof col_dof lo hi sw params")
#: FK of one pose along the path: world rotations ``A`` (G_p @ L) and ``G`` (P, 3, 3),
#: starts ``S`` and ends ``E`` (P, 3), cosines and sines of the dofs ``C`` (D, 2)
FKSet = namedtuple("FKSet", "A G S E C")
#: a solve's scratch: the Jacobian ``J`` (3, K); per column ``dq`` (Gauss-Newton step),
#: ``dq2`` (gradient step), ``qkeep``, ``active`` (1: free, 0: held at a limit),
#: ``qstart``; the trial pose ``qt`` (D,); 3 x 3 ``m``, ``a3``, ``v3``, ``t3``; ``w3`` (3,)
#: eigenvalues; ``e`` (3,) the current error vector
Work = namedtuple("Work", "J dq dq2 qkeep active qstart qt m a3 v3 t3 w3 e")


@nb.njit(cache=True)
def sym3_eig(a, w, v):
    """Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations.

    ``a`` (3, 3) is overwritten; eigenvalues go to ``w`` (3,), eigenvectors to the
    columns of ``v`` (3, 3).
    """
    for r in range(3):
        for c in range(3):
            v[r, c] = 1.0 if r == c else 0.0
    for _ in range(32):
        off = a[0, 1] * a[0, 1] + a[0, 2] * a[0, 2] + a[1, 2] * a[1, 2]
        scale = a[0, 0] * a[0, 0] + a[1, 1] * a[1, 1] + a[2, 2] * a[2, 2]
        if off <= 1e-32 * scale or off == 0.0:
            break
        for pq in range(3):
            if pq == 0:
                p, q = 0, 1
            elif pq == 1:
                p, q = 0, 2
            else:
                p, q = 1, 2
            apq = a[p, q]
            if apq == 0.0:
                continue
            theta = (a[q, q] - a[p, p]) / (2.0 * apq)
            t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
            if theta < 0.0:
                t = -t
            c = 1.0 / math.sqrt(t * t + 1.0)
            s = t * c
            for k in range(3):
                akp = a[k, p]
                akq = a[k, q]
                a[k, p] = c * akp - s * akq
                a[k, q] = s * akp + c * akq
            for k in range(3):
                apk = a[p, k]
                aqk = a[q, k]
                a[p, k] = c * apk - s * aqk
                a[q, k] = s * apk + c * aqk
            for k in range(3):
                vkp = v[k, p]
                vkq = v[k, q]
                v[k, p] = c * vkp - s * vkq
                v[k, q] = s * vkp + c * vkq
    for k in range(3):
        w[k] = a[k, k]


@nb.njit(cache=True)
def chain_fk(q, path, ip, fp, kind, A, G, S, E, m, cs, j0=0):
    """FK along ``path`` (root ... end bone); fills A, G (P, 3, 3), S, E (P, 3) and the
    cosine and sine of the path's rotation dofs in cs (D, 2). Entries before path
    position ``j0`` are taken as already filled (bones that do not move)."""
    for j in range(j0, path.shape[0]):
        i = path[j]
        jp = j - 1 if j > 0 else 0
        bone_step(i, q, ip, fp, kind, G[jp], E[jp], m, A[j], G[j], S[j], E[j], cs)


@nb.njit(cache=True)
def jacobian(cs, path, ip, kind, col_of_dof, A, S, p, J, t):
    """Columns of J (3, K): the world axis of each rotation at its place in the bone's
    Euler sequence, crossed with (p - joint position)."""
    for j in range(path.shape[0]):
        i = path[j]
        k0 = ip[i, 1]
        n = ip[i, 2]
        # T = product of the rotations applied after the current one, built backwards
        for r in range(3):
            for c in range(3):
                t[r, c] = 1.0 if r == c else 0.0
        for kk in range(k0 + n - 1, k0 - 1, -1):
            code = kind[kk]
            if code >= 3:
                continue
            col = col_of_dof[kk]
            if col >= 0:
                # axis = A_j @ T @ e_code (root: T @ e_code)
                ax0 = t[0, code]
                ax1 = t[1, code]
                ax2 = t[2, code]
                if i != 0:
                    b0 = A[j, 0, 0] * ax0 + A[j, 0, 1] * ax1 + A[j, 0, 2] * ax2
                    b1 = A[j, 1, 0] * ax0 + A[j, 1, 1] * ax1 + A[j, 1, 2] * ax2
                    b2 = A[j, 2, 0] * ax0 + A[j, 2, 1] * ax1 + A[j, 2, 2] * ax2
                    ax0, ax1, ax2 = b0, b1, b2
                r0 = p[0] - S[j, 0]
                r1 = p[1] - S[j, 1]
                r2 = p[2] - S[j, 2]
                J[0, col] = ax1 * r2 - ax2 * r1
                J[1, col] = ax2 * r0 - ax0 * r2
                J[2, col] = ax0 * r1 - ax1 * r0
            rotate_right_cs(code, cs[kk, 0], cs[kk, 1], t)  # t <- t @ R_code(q)


@nb.njit(cache=True)
def normal_matrix(J, active, a):
    """a (3, 3) = J J^T over the active columns of J (3, K)."""
    k = J.shape[1]
    for r in range(3):
        for c in range(3):
            s = 0.0
            for col in range(k):
                if active[col]:
                    s += J[r, col] * J[c, col]
            a[r, c] = s


@nb.njit(cache=True)
def fill_dq(J, active, z0, z1, z2, dq):
    """dq (K,) = J^T z on the active columns, 0 elsewhere."""
    for col in range(J.shape[1]):
        if active[col]:
            dq[col] = J[0, col] * z0 + J[1, col] * z1 + J[2, col] * z2
        else:
            dq[col] = 0.0


@nb.njit(cache=True)
def eig_z(a, w, v, e, method, damp2, cutoff, sigma0):
    """The eigen-decomposition path of :func:`solve_dq`: (ok, z0, z1, z2) with
    z = (a + damping)^+ e; ok False when a has no positive eigenvalue."""
    sym3_eig(a, w, v)
    lmax = max(w[0], max(w[1], w[2]))
    if lmax <= 0.0:
        return False, 0.0, 0.0, 0.0
    d2 = damp2
    if method == METHOD_DLS_ADAPTIVE:
        smin = math.sqrt(max(min(w[0], min(w[1], w[2])), 0.0))
        if smin < sigma0:
            ratio = smin / sigma0
            d2 = damp2 * (1.0 - ratio * ratio)
        else:
            d2 = 0.0
    y0 = 0.0
    y1 = 0.0
    y2 = 0.0
    for r in range(3):
        y0 += v[r, 0] * e[r]
        y1 += v[r, 1] * e[r]
        y2 += v[r, 2] * e[r]
    lcut = cutoff * cutoff * lmax
    ys = (y0, y1, y2)
    z0 = 0.0
    z1 = 0.0
    z2 = 0.0
    for i in range(3):
        lam = w[i]
        if method == METHOD_PINV:
            inv = 1.0 / lam if lam > lcut and lam > 0.0 else 0.0
        else:
            den = max(lam, 0.0) + d2
            inv = 1.0 / den if den > 1e-300 else 0.0
        yi = ys[i] * inv
        z0 += v[0, i] * yi
        z1 += v[1, i] * yi
        z2 += v[2, i] * yi
    return True, z0, z1, z2


@nb.njit(cache=True)
def solve_dq(J, active, e, method, damp2, cutoff, sigma0, dq, a, w, v):
    """Least-squares, minimum-norm dq with J dq = e (pinv: singular values below
    cutoff * sigma_max ignored; dls: (J J^T + damp2 I)^-1). Returns True when the
    system was well conditioned (solved directly, no eigen decomposition)."""
    k = J.shape[1]
    normal_matrix(J, active, a)
    # fast path: a well-conditioned (damped) 3x3 system is solved directly; the eigen
    # decomposition is needed only near singular poses, where the cut-off matters
    tr = a[0, 0] + a[1, 1] + a[2, 2]
    d2 = damp2 if method == METHOD_DLS else 0.0
    b00 = a[0, 0] + d2
    b11 = a[1, 1] + d2
    b22 = a[2, 2] + d2
    c00 = b11 * b22 - a[1, 2] * a[2, 1]
    c01 = a[0, 2] * a[2, 1] - a[0, 1] * b22
    c02 = a[0, 1] * a[1, 2] - a[0, 2] * b11
    det = b00 * c00 + a[1, 0] * c01 + a[2, 0] * c02
    trb = tr + 3.0 * d2
    # lambda_min >= det / (trace / 2)^2 and lambda_max <= trace for an SPD matrix
    lmin_bound = det / (0.25 * trb * trb) if trb > 0.0 else 0.0
    if method == METHOD_PINV:
        direct = lmin_bound > 4.0 * cutoff * cutoff * trb
    elif method == METHOD_DLS:
        direct = lmin_bound > 1e-12 * trb
    else:
        direct = lmin_bound > sigma0 * sigma0
    if direct:
        c11 = b00 * b22 - a[0, 2] * a[2, 0]
        c12 = a[0, 2] * a[1, 0] - b00 * a[1, 2]
        c22 = b00 * b11 - a[0, 1] * a[1, 0]
        inv = 1.0 / det
        z0 = (c00 * e[0] + c01 * e[1] + c02 * e[2]) * inv
        z1 = (c01 * e[0] + c11 * e[1] + c12 * e[2]) * inv
        z2 = (c02 * e[0] + c12 * e[1] + c22 * e[2]) * inv
        fill_dq(J, active, z0, z1, z2, dq)
        return True
    ok, z0, z1, z2 = eig_z(a, w, v, e, method, damp2, cutoff, sigma0)
    if not ok:
        for col in range(k):
            dq[col] = 0.0
        return False
    fill_dq(J, active, z0, z1, z2, dq)
    return False


@nb.njit(cache=True)
def clamp_step(dq, step, maxang):
    """Scale dq (K,) down so that no dof turns by more than ``maxang`` radians in
    ``step * dq``: a far target's linear model asks for turns of several radians, which
    overshoot and need more iterations to undo."""
    mx = 0.0
    for c in range(dq.shape[0]):
        mx = max(mx, abs(dq[c]))
    if mx * step > maxang:
        f = maxang / (mx * step)
        for c in range(dq.shape[0]):
            dq[c] *= f


@nb.njit(cache=True)
def work_size(npath, k, nd):
    """Floats of scratch space :func:`ik_solve` needs: the sum of the blocks it carves, in
    the order it carves them (``ik_solve`` checks that its offsets end exactly here)."""
    fk_sets = 3 * (9 + 9 + 3 + 3) * npath  # A, G, S, E for the pose and two trial poses
    cs_sets = 3 * 2 * nd  # cosines and sines, same three sets
    per_col = 3 * k + 7 * k  # J, then dq, dq2, qkeep, active, qstart, lo_w, hi_w
    return fk_sets + cs_sets + per_col + nd + 4 * 9 + 3 + 3  # qt, 3x3 m a v t, w, e


@nb.njit(cache=True)
def all_finite(x):
    """True when no entry of the 1-D array ``x`` is NaN or infinite."""
    for v in x:
        if not math.isfinite(v):
            return False
    return True


@nb.njit(cache=True)
def target_ok(t):
    """True when every coordinate of ``t`` is finite and within +-MAX_COORDINATE."""
    for v in t:
        if not abs(v) <= MAX_COORDINATE:
            return False
    return True


@nb.njit(cache=True, inline="always")
def line_search(q, qt, dq, step, scale, err, target, ch, limits, F, m, j0):
    """Try q + step * scale * dq (clamped into ``ch``'s limits), halving scale until the
    error drops.

    Returns (accepted, scale, error); the trial pose is in qt and its FK in the set ``F``,
    from path position ``j0`` on (the entries before it are the same for every pose)."""
    col_dof, lo, hi = ch.col_dof, ch.lo, ch.hi
    k = col_dof.shape[0]
    npath = ch.path.shape[0]
    E = F.E
    while True:
        s = step * scale
        for c in range(k):
            d = col_dof[c]
            v = q[d] + s * dq[c]
            if limits:
                if v < lo[c]:
                    v = lo[c]
                elif v > hi[c]:
                    v = hi[c]
            qt[d] = v
        chain_fk(qt, ch.path, ch.ip, ch.fp, ch.kind, F.A, F.G, F.S, E, m, F.C, j0)
        e0 = target[0] - E[npath - 1, 0]
        e1 = target[1] - E[npath - 1, 1]
        e2 = target[2] - E[npath - 1, 2]
        errt = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        if errt < err * (1.0 - 1e-12) and math.isfinite(errt):
            return True, scale, errt
        scale *= 0.5
        if scale < 1.0 / 1024.0:
            return False, scale, errt


@nb.njit(cache=True)
def plain_loop(q, target, ch, F, W, err0):
    """The plain clamped loop (full damped least-squares step, clamped, no line search)
    from ``W.qstart`` (K,) for PLAIN_ITERATIONS iterations at most, its FK in the set
    ``F``. Writes its best pose into q when it beats ``err0`` and returns that best error
    (else err0). ``W.qt`` (D,) is scratch holding the rest of the pose."""
    path, col_dof, lo, hi, params = ch.path, ch.col_dof, ch.lo, ch.hi, ch.params
    qt, e, active, dq, J = W.qt, W.e, W.active, W.dq, W.J
    npath = path.shape[0]
    k = col_dof.shape[0]
    eps = params[P_EPS]
    damp2 = (PLAIN_DAMPING * params[P_HEIGHT]) ** 2
    for c in range(k):
        qt[col_dof[c]] = W.qstart[c]
        active[c] = 1.0
    best = err0
    for _ in range(PLAIN_ITERATIONS):
        chain_fk(qt, path, ch.ip, ch.fp, ch.kind, F.A, F.G, F.S, F.E, W.m, F.C)
        for r in range(3):
            e[r] = target[r] - F.E[npath - 1, r]
        err = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        if err < best:
            best = err
            for c in range(k):
                q[col_dof[c]] = qt[col_dof[c]]
        if err < eps:
            break
        jacobian(F.C, path, ch.ip, ch.kind, ch.col_of_dof, F.A, F.S, F.E[npath - 1], J, W.t3)
        solve_dq(J, active, e, METHOD_DLS, damp2, 0.0, 0.0, dq, W.a3, W.w3, W.v3)
        for c in range(k):
            d = col_dof[c]
            qt[d] = min(max(qt[d] + dq[c], lo[c]), hi[c])
    for c in range(k):
        qt[col_dof[c]] = q[col_dof[c]]
    return best


@nb.njit(cache=True, inline="always")
def fk_set(wk, o, npath, nd):
    """An :data:`FKSet` carved from ``wk`` at offset ``o``, and the offset after it."""
    m9 = npath * 9
    m3 = npath * 3
    A = wk[o : o + m9].reshape((npath, 3, 3))
    G = wk[o + m9 : o + 2 * m9].reshape((npath, 3, 3))
    o += 2 * m9
    S = wk[o : o + m3].reshape((npath, 3))
    E = wk[o + m3 : o + 2 * m3].reshape((npath, 3))
    o += 2 * m3
    C = wk[o : o + 2 * nd].reshape((nd, 2))
    return FKSet(A, G, S, E, C), o + 2 * nd


@nb.njit(cache=True, inline="always")
def carve_work(wk, npath, k, nd, need):
    """The blocks of :func:`ik_solve`'s scratch space ``wk``, in the order
    :func:`work_size` counts them: three FK sets, the :data:`Work`, then lo_w, hi_w."""
    F1, o = fk_set(wk, 0, npath, nd)
    F2, o = fk_set(wk, o, npath, nd)
    F3, o = fk_set(wk, o, npath, nd)
    J = wk[o : o + 3 * k].reshape((3, k))
    o += 3 * k
    dq = wk[o : o + k]
    dq2 = wk[o + k : o + 2 * k]
    qkeep = wk[o + 2 * k : o + 3 * k]
    active = wk[o + 3 * k : o + 4 * k]
    qstart = wk[o + 4 * k : o + 5 * k]
    lo_w = wk[o + 5 * k : o + 6 * k]
    hi_w = wk[o + 6 * k : o + 7 * k]
    o += 7 * k
    qt = wk[o : o + nd]
    o += nd
    m = wk[o : o + 9].reshape((3, 3))
    a3 = wk[o + 9 : o + 18].reshape((3, 3))
    v3 = wk[o + 18 : o + 27].reshape((3, 3))
    t3 = wk[o + 27 : o + 36].reshape((3, 3))
    o += 36
    w3 = wk[o : o + 3]
    e = wk[o + 3 : o + 6]
    o += 6
    if o != need or wk.shape[0] < need:
        raise RuntimeError("IK workspace: work_size() and the blocks carved disagree")
    W = Work(J, dq, dq2, qkeep, active, qstart, qt, m, a3, v3, t3, w3, e)
    return F1, F2, F3, W, lo_w, hi_w


@nb.njit(cache=True, inline="always")
def start_pose(q, W, col_dof, lo, hi, limits, strict, lo_w, hi_w):
    """Scratch set up for a solve and the start pose of the moving dofs kept in W.qstart.
    The limits of the solve, lo_w/hi_w (K,): the ASF limits ``lo``/``hi`` widened to take
    in the start (a real take's pose is often beyond its own limits; the solve takes no
    dof further beyond one than the start is), or, with ``strict``, the ASF limits with q
    clamped into them."""
    qt, J, active, qstart = W.qt, W.J, W.active, W.qstart
    nd = q.shape[0]
    k = col_dof.shape[0]
    for d in range(nd):
        qt[d] = q[d]
    for c in range(k):
        J[0, c] = 0.0
        J[1, c] = 0.0
        J[2, c] = 0.0
        active[c] = 1.0
    for c in range(k):
        d = col_dof[c]
        lo_w[c] = lo[c]
        hi_w[c] = hi[c]
        if limits and strict:
            if q[d] < lo[c]:
                q[d] = lo[c]
            elif q[d] > hi[c]:
                q[d] = hi[c]
        elif limits:
            lo_w[c] = min(lo[c], q[d])
            hi_w[c] = max(hi[c], q[d])
        qstart[c] = q[d]


@nb.njit(cache=True, inline="always")
def share_top(jt, F1, F2, F3):
    """The bones above path position ``jt`` and the cosines and sines of the set ``F1``
    go into the two trial sets (they do not move during the solve)."""
    nd = F1.C.shape[0]
    for j in range(jt):
        for r in range(3):
            F2.S[j, r] = F3.S[j, r] = F1.S[j, r]
            F2.E[j, r] = F3.E[j, r] = F1.E[j, r]
            for c in range(3):
                F2.A[j, r, c] = F3.A[j, r, c] = F1.A[j, r, c]
                F2.G[j, r, c] = F3.G[j, r, c] = F1.G[j, r, c]
    for d in range(nd):
        F2.C[d, 0] = F3.C[d, 0] = F1.C[d, 0]
        F2.C[d, 1] = F3.C[d, 1] = F1.C[d, 1]


@nb.njit(cache=True, inline="always")
def gn_direction(q, ch, F, W):
    """One iteration's Gauss-Newton direction W.dq (K,) at the pose whose FK is ``F``,
    with the active set of the limits in W.active."""
    col_dof, lo, hi, sw, params = ch.col_dof, ch.lo, ch.hi, ch.sw, ch.params
    J, e, active, dq = W.J, W.e, W.active, W.dq
    k = col_dof.shape[0]
    damp2 = params[P_DAMP] * params[P_DAMP]
    cutoff = params[P_CUTOFF]
    method = int(params[P_METHOD])
    limits = params[P_LIMITS] > 0.0
    sigma0 = params[P_SIGMA0]
    p = F.E[ch.path.shape[0] - 1]
    jacobian(F.C, ch.path, ch.ip, ch.kind, ch.col_of_dof, F.A, F.S, p, J, W.t3)
    # weighted minimum norm: solve in the scaled variables dq' = dq / sqrt(w)
    for c in range(k):
        J[0, c] *= sw[c]
        J[1, c] *= sw[c]
        J[2, c] *= sw[c]
    # active set: a dof at a limit takes part only while it would move inward
    for c in range(k):
        active[c] = 1.0
        if limits:
            d = col_dof[c]
            if q[d] <= lo[c] or q[d] >= hi[c]:
                g = J[0, c] * e[0] + J[1, c] * e[1] + J[2, c] * e[2]
                if (q[d] <= lo[c] and g < 0.0) or (q[d] >= hi[c] and g > 0.0):
                    active[c] = 0.0
    for _round in range(4):
        solve_dq(J, active, e, method, damp2, cutoff, sigma0, dq, W.a3, W.w3, W.v3)
        if not limits:
            break
        changed = False
        for c in range(k):
            if active[c]:
                d = col_dof[c]
                if (q[d] <= lo[c] and dq[c] < 0.0) or (q[d] >= hi[c] and dq[c] > 0.0):
                    active[c] = 0.0
                    changed = True
        if not changed:
            break
    for c in range(k):
        dq[c] *= sw[c]


@nb.njit(cache=True, inline="always")
def gradient_try(q, err, errt, accepted, target, ch, within, W, F3, jt):
    """The steepest-descent (Cauchy) step, tried when the Gauss-Newton step failed or
    barely helps, its trial FK in the set ``F3``. Returns (accepted, errt, swapped):
    swapped when the gradient trial is kept; else W.qt holds the Gauss-Newton trial (if
    it was accepted)."""
    col_dof, sw, params = ch.col_dof, ch.sw, ch.params
    J, e, active, dq2, qkeep, qt = W.J, W.e, W.active, W.dq2, W.qkeep, W.qt
    k = col_dof.shape[0]
    limits = params[P_LIMITS] > 0.0
    maxang = params[P_MAXANG]
    swapped = False
    gg = 0.0
    for c in range(k):
        if active[c]:
            dq2[c] = J[0, c] * e[0] + J[1, c] * e[1] + J[2, c] * e[2]
        else:
            dq2[c] = 0.0
        gg += dq2[c] * dq2[c]
    jg0 = 0.0
    jg1 = 0.0
    jg2 = 0.0
    for c in range(k):
        jg0 += J[0, c] * dq2[c]
        jg1 += J[1, c] * dq2[c]
        jg2 += J[2, c] * dq2[c]
    jj = jg0 * jg0 + jg1 * jg1 + jg2 * jg2
    if gg > 0.0 and jj > 0.0:
        alpha = gg / jj
        for c in range(k):
            dq2[c] *= alpha * sw[c]
        if within:
            clamp_step(dq2, 1.0, maxang)
        if accepted:
            # keep the Gauss-Newton trial in case the gradient does worse
            for c in range(k):
                qkeep[c] = qt[col_dof[c]]
        ok2, _sc, err2 = line_search(q, qt, dq2, 1.0, 1.0, err, target, ch, limits, F3, W.m, jt)
        if ok2 and (not accepted or err2 < errt):
            accepted = True
            errt = err2
            swapped = True
        elif accepted:
            for c in range(k):
                qt[col_dof[c]] = qkeep[c]
    return accepted, errt, swapped


@nb.njit(cache=True, inline="always")
def one_step(q, err, scale, target, ch, within, F1, F2, F3, W, jt):
    """One iteration's trial from the pose ``q`` whose FK is ``F1``: the Gauss-Newton step
    and its line search (its FK in ``F2``), then the gradient step (in ``F3``) when that
    fails or barely helps. Returns (accepted, scale, errt, swapped)."""
    params = ch.params
    step = params[P_STEP]
    maxang = params[P_MAXANG]
    limits = params[P_LIMITS] > 0.0
    gn_direction(q, ch, F1, W)
    if within:
        # a linear model asking for big turns is far from the target: a trust region.
        # A target beyond reach is left to the line search (the chain stretches out
        # toward it along a path of its own, which a bound would only slow down)
        clamp_step(W.dq, step, maxang)
    accepted, scale, errt = line_search(
        q, W.qt, W.dq, step, scale, err, target, ch, limits, F2, W.m, jt
    )
    swapped = False
    if not accepted or errt > err * (1.0 - STALL):
        # the Gauss-Newton direction failed or barely helps (near a singular pose or
        # a limit): try the steepest-descent (Cauchy) step as well, keep the better
        accepted, errt, swapped = gradient_try(
            q, err, errt, accepted, target, ch, within, W, F3, jt
        )
    return accepted, scale, errt, swapped


@nb.njit(cache=True, inline="always")
def retry_plain(q, target, ch, hist, F1, F2, W, status, it, err, within):
    """The final status: the plain clamped loop (its FK in the spare set ``F2``) retried
    after a stall or a crawl; ``F1`` receives the FK of the pose kept. Returns (status,
    iterations, error)."""
    params = ch.params
    eps = params[P_EPS]
    maxit = int(params[P_MAXIT])
    limits = params[P_LIMITS] > 0.0
    crawling = status == STATUS_MAX_ITERATIONS and it >= 20 and err > 0.99 * hist[it - 10]
    if (status == STATUS_UNREACHABLE or crawling) and within and limits:
        # the monotone loop can stall (or crawl: < 1 % in its last 10 iterations) against
        # the limits where the plain clamped loop,
        # free to make things worse on the way, gets through: try it from the start pose
        # and keep its best pose when that is closer
        best = plain_loop(q, target, ch, F2, W, err)
        if best < err:
            chain_fk(q, ch.path, ch.ip, ch.fp, ch.kind, F1.A, F1.G, F1.S, F1.E, W.m, F1.C)
            err = best
            if it < maxit:
                it += 1
            hist[it] = err
            if err < eps:
                status = STATUS_CONVERGED
    return status, it, err


@nb.njit(cache=True, inline="always")
def iterate(q, err, target, ch, hist, within, F1, F2, F3, W, jt):
    """The monotone loop from the pose ``q`` whose FK is ``F1``: one step per iteration,
    its error into ``hist``. Returns (status, iterations, error, the FK set of the pose
    reached, the spare set)."""
    col_dof = ch.col_dof
    qt, e = W.qt, W.e
    npath = ch.path.shape[0]
    k = col_dof.shape[0]
    eps = ch.params[P_EPS]
    maxit = int(ch.params[P_MAXIT])
    it = 0
    status = STATUS_MAX_ITERATIONS
    scale = 1.0
    while True:
        if err < eps:
            status = STATUS_CONVERGED
            break
        if it >= maxit:
            status = STATUS_MAX_ITERATIONS
            break
        accepted, scale, errt, swapped = one_step(
            q, err, scale, target, ch, within, F1, F2, F3, W, jt
        )
        if swapped:
            F2, F3 = F3, F2
        e0 = target[0] - F2.E[npath - 1, 0]
        e1 = target[1] - F2.E[npath - 1, 1]
        e2 = target[2] - F2.E[npath - 1, 2]
        if not accepted or errt > err * (1.0 - STALL):
            # no step makes real progress: the closest pose (within the limits) is found
            for c in range(k):
                qt[col_dof[c]] = q[col_dof[c]]
            status = STATUS_UNREACHABLE
            break
        for c in range(k):
            d = col_dof[c]
            q[d] = qt[d]
        F1, F2 = F2, F1
        e[0] = e0
        e[1] = e1
        e[2] = e2
        err = errt
        it += 1
        hist[it] = err
        if scale < 1.0:
            scale = min(1.0, scale * 2.0)
    return status, it, err, F1, F2


@nb.njit(cache=True)
def ik_solve(
    q, target, path, ip, fp, kind, col_of_dof, col_dof, lo, hi, sw, params, hist, pout, fw_work
):
    """Run the IK loop in place on ``q`` (D,). Returns (status, iterations, error).

    ``col_dof`` (K,) the pose index of each Jacobian column; ``lo``/``hi`` (K,) limits;
    ``hist`` (max_iterations + 1,) receives the error before each iteration and after
    the last; ``pout`` (>= 3,) the final end position in its first three entries.
    """
    npath = path.shape[0]
    k = col_dof.shape[0]
    limits = params[P_LIMITS] > 0.0
    # the top moving bone's joint and everything above it stay put during the solve
    jt = int(params[P_TOP])
    nd = q.shape[0]
    need = work_size(npath, k, nd)
    F1, F2, F3, W, lo_w, hi_w = carve_work(fw_work, npath, k, nd, need)
    strict = params[P_LIMITS] > 1.5
    start_pose(q, W, col_dof, lo, hi, limits, strict, lo_w, hi_w)
    ch = Chain(path, ip, fp, kind, col_of_dof, col_dof, lo_w, hi_w, sw, params)
    chain_fk(q, path, ip, fp, kind, F1.A, F1.G, F1.S, F1.E, W.m, F1.C)
    share_top(jt, F1, F2, F3)
    e = W.e
    for r in range(3):
        e[r] = target[r] - F1.E[npath - 1, r]
    err = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    hist[0] = err
    d0 = target[0] - F1.S[jt, 0]
    d1 = target[1] - F1.S[jt, 1]
    d2 = target[2] - F1.S[jt, 2]
    # the end point stays within `reach` of the top moving joint, which is fixed
    within = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) <= params[P_REACH]
    status, it, err, F1, F2 = iterate(q, err, target, ch, hist, within, F1, F2, F3, W, jt)
    status, it, err = retry_plain(q, target, ch, hist, F1, F2, W, status, it, err, within)
    for r in range(3):
        pout[r] = F1.E[npath - 1, r]
    return status, it, err


@nb.njit(cache=True, _nrt=False)
def ik_solve_packed(q, target, iw, fw, out):
    """:func:`ik_solve` with its index and float data packed into two arrays (see
    :func:`pack_chain`) and one output array ``out`` (3 + max_iterations + 1,): the end
    position, then the error history. Fewer arguments make the per-call dispatch cheaper.
    Compiled without numba's reference counting (``_nrt=False``; the loop allocates
    nothing, every array is a view of the caller's, which outlive the call): counting the
    views' references took a quarter of a solve's time.
    Returns status -1 when the pose holds NaN or infinite values or the target is not
    finite or beyond +-MAX_COORDINATE (the pose is then untouched)."""
    if not (all_finite(q) and target_ok(target)):
        return -1, 0, 0.0
    nb_ = iw[0]
    npath = iw[1]
    nd = iw[2]
    k = iw[3]
    o = 4
    ip = iw[o : o + nb_ * 3].reshape((nb_, 3))
    o += nb_ * 3
    path = iw[o : o + npath]
    o += npath
    kind = iw[o : o + nd]
    o += nd
    col_of_dof = iw[o : o + nd]
    o += nd
    col_dof = iw[o : o + k]
    fp = fw[: nb_ * 16].reshape((nb_, 16))
    f = nb_ * 16
    lo = fw[f : f + k]
    hi = fw[f + k : f + 2 * k]
    sw = fw[f + 2 * k : f + 3 * k]
    params = fw[f + 3 * k : f + 3 * k + P_SIZE]
    work = fw[f + 3 * k + P_SIZE :]
    return ik_solve(
        q, target, path, ip, fp, kind, col_of_dof, col_dof, lo, hi, sw, params, out[3:], out, work
    )


def pack_chain(ip, fp, kind, path, col_of_dof, col_dof, lo, hi):
    """(iw, fw, params view, sqrt-weights view) for :func:`ik_solve_packed`."""
    iw = np.concatenate(
        [
            [ip.shape[0], path.size, kind.size, col_dof.size],
            ip.ravel(),
            path,
            kind,
            col_of_dof,
            col_dof,
        ]
    ).astype(np.int64)
    need = work_size(path.size, col_dof.size, kind.size)
    k = col_dof.size
    fw = np.concatenate([fp.ravel(), lo, hi, np.ones(k), np.zeros(P_SIZE), np.zeros(need)])
    base = fp.size + 3 * k
    return iw, fw, fw[base : base + P_SIZE], fw[base - k : base]

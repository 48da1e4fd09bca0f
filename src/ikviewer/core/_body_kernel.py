"""The compiled full-body IK loop (numba). ``body.py`` explains the method and packs the
arguments; ``docs/ik.md`` has the maths.

Rows of the task: each effector has 3 position rows and/or 3 orientation rows, pins first
(rows ``0 .. m1``), then goals (``m1 .. M``). Columns: the K moving dofs. Everything is in
the skeleton's units: positions in file length units, angles in radians.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from ._kernels import bone_step, cholesky_substitute, rotate_right_cs
from .limits._joint_kernel import fix_limits, set_trial
from .solver_constants import (
    CHEAP_GAIN,
    CLAMP_ANGLE,
    CLAMP_LENGTH,
    DRIFT_MERIT,
    EFFECTOR_STALL,
    JACOBI_SWEEPS,
    LIMIT_ROUNDS,
    LM_DOWN,
    LM_MIN,
    LM_UP,
    PIN_CORRECTIONS,
    PIN_MERIT,
    PIN_POLISH,
    POSTURE_STEPS,
    SEARCH_HALVINGS,
    STALL,
)
from .tasks.orientation import orientation_error, orientation_rows
from .tasks.pin import within
from .tasks.position import position_error, position_rows, translation_row
from .tasks.posture import posture_merit, posture_pull

#: the records the loop passes around (numba named tuples): one pose's FK and task errors
#: (A, G (B, 3, 3): parent-side and world rotations, S, E (B, 3): bone starts and ends, C
#: (D, 2) cosines and sines, m, t3, v3 scratch, e (M,) weighted errors, perr, rerr (E,)
#: each effector's position and orientation error)
WorkSet = namedtuple("WorkSet", "A G S E C m t3 v3 e perr rerr")
#: the skeleton as a solve is given it (:func:`body_solve`): parent/offset table ip, frames
#: fp, dof kinds (``fk.kernel_data``)
Body = namedtuple("Body", "ip fp kind")
#: the skeleton as the kernels take it, and the bones FK visits (fkb)
Skel = namedtuple("Skel", "ip fp kind fkb")
#: the moving dofs: pose index per column, column per dof (-1: fixed), limits, sqrt weights
Dofs = namedtuple("Dofs", "cols col_of_dof lo hi sw")
#: the tasks: effector bones, goal flags (bit 0 position, 1 orientation), first rows, row
#: weights, goals (tp (E, 3), tr (E, 3, 3)), ancestors (E, B), pins count and rows, posture
Tasks = namedtuple("Tasks", "eb ef er rw tp tr anc npins m1 qref")

# indices into the float parameter vector
(
    Q_EPS,
    Q_AEPS,
    Q_MAXIT,
    Q_DAMP,
    Q_SIGMA0,
    Q_CUTOFF,
    Q_METHOD,
    Q_LIMITS,
    Q_MAXANG,
    Q_STRICT,
    Q_PINTOL,
    Q_PINATOL,
    Q_POSTURE,
    Q_STEP,
    Q_HEIGHT,
) = range(15)
Q_SIZE = 15
STATUS_CONVERGED, STATUS_UNREACHABLE, STATUS_MAX_ITERATIONS = 0, 1, 2
#: the start pose holds NaN or infinite values (nothing was done)
STATUS_NOT_FINITE = 3
METHOD_PINV, METHOD_DLS, METHOD_DLS_ADAPTIVE = 0, 1, 2
#: fast-math flags of the small dense products: reordered sums (vectorized) and fused
#: multiply-adds, nothing that changes how NaN or infinities behave
REASSOC = {"reassoc", "contract"}


@nb.njit(cache=True)
def fk_all(q, ip, fp, kind, A, G, S, E, m, cs):
    """FK of every bone: A, G (B, 3, 3), S, E (B, 3); cosines and sines in cs (D, 2)."""
    for i in range(ip.shape[0]):
        p = ip[i, 0]
        if p < 0:
            p = 0
        bone_step(i, q, ip, fp, kind, G[p], E[p], m, A[i], G[i], S[i], E[i], cs)


@nb.njit(cache=True)
def fk_bones(q, ip, fp, kind, A, G, S, E, m, cs, bones):
    """:func:`fk_all` of the bones listed in ``bones`` (ascending, each with its parent
    listed before it); the other bones' entries are left as they are."""
    for n in range(bones.shape[0]):
        i = bones[n]
        p = ip[i, 0]
        if p < 0:
            p = 0
        bone_step(i, q, ip, fp, kind, G[p], E[p], m, A[i], G[i], S[i], E[i], cs)


@nb.njit(cache=True)
def path_bones(anc):
    """(n,) int64 ascending: the bones on some effector's path to the root (anc (E, B))."""
    nb_ = anc.shape[1]
    keep = np.zeros(nb_, dtype=np.bool_)
    n = 0
    for i in range(nb_):
        for k in range(anc.shape[0]):
            if anc[k, i]:
                keep[i] = True
        if i == 0:
            keep[i] = True
        if keep[i]:
            n += 1
    out = np.empty(n, dtype=np.int64)
    n = 0
    for i in range(nb_):
        if keep[i]:
            out[n] = i
            n += 1
    return out


@nb.njit(cache=True)
def task_errors(G, E, eb, ef, er, tp, tr, rw, e, perr, rerr, t3, v3):
    """The weighted error vector e (M,) and each effector's position error perr (E,)
    (length) and orientation error rerr (E,) (radians, the angle of R_goal R^T): the
    position and orientation tasks (``tasks/position.py``, ``tasks/orientation.py``)."""
    for k in range(eb.shape[0]):
        b = eb[k]
        r = er[k]
        perr[k] = 0.0
        rerr[k] = 0.0
        if ef[k] & 1:
            perr[k] = position_error(tp, k, E, b, rw, r, e)
            r += 3
        if ef[k] & 2:
            rerr[k] = orientation_error(tr, k, G, b, rw, r, e, t3, v3)


@nb.njit(cache=True)
def body_jacobian(cs, A, S, E, ip, kind, col_of_dof, eb, ef, er, rw, anc, sw, J, t):
    """J (M, K): the tasks' rows (``tasks/``) per scaled dof, position rows ``a x (p -
    joint)``, orientation rows the world axis ``a`` (rotation dofs); root translations
    move every position by their world axis. Columns are scaled by sw (sqrt of the dof
    weights)."""
    J[:, :] = 0.0
    for j in range(ip.shape[0]):
        k0 = ip[j, 1]
        n = ip[j, 2]
        for r in range(3):
            for c in range(3):
                t[r, c] = 1.0 if r == c else 0.0
        for kk in range(k0 + n - 1, k0 - 1, -1):
            code = kind[kk]
            col = col_of_dof[kk]
            if code >= 3:
                if col >= 0 and code <= 5 and j == 0:
                    for k in range(eb.shape[0]):
                        if anc[k, j] and ef[k] & 1:
                            translation_row(J, er[k], code - 3, col, sw[col], rw)
                continue
            if col >= 0:
                ax0 = t[0, code]
                ax1 = t[1, code]
                ax2 = t[2, code]
                if j != 0:
                    b0 = A[j, 0, 0] * ax0 + A[j, 0, 1] * ax1 + A[j, 0, 2] * ax2
                    b1 = A[j, 1, 0] * ax0 + A[j, 1, 1] * ax1 + A[j, 1, 2] * ax2
                    b2 = A[j, 2, 0] * ax0 + A[j, 2, 1] * ax1 + A[j, 2, 2] * ax2
                    ax0, ax1, ax2 = b0, b1, b2
                s = sw[col]
                for k in range(eb.shape[0]):
                    if not anc[k, j]:
                        continue
                    rr = er[k]
                    if ef[k] & 1:
                        position_rows(J, rr, col, s, ax0, ax1, ax2, E, eb[k], S, j, rw)
                        rr += 3
                    if ef[k] & 2:
                        orientation_rows(J, rr, col, s, ax0, ax1, ax2, rw)
            rotate_right_cs(code, cs[kk, 0], cs[kk, 1], t)  # t <- t @ R_code(q)


@nb.njit(cache=True)
def chol_inverse(a, out):
    """out <- a^-1 for a symmetric positive definite a (m, m), by Cholesky; returns the
    lower bound 1 / |a^-1|_F of a's smallest eigenvalue, or 0.0 when a is not positive
    definite (out is then undefined)."""
    m = a.shape[0]
    L = np.zeros((m, m))
    for j in range(m):
        s = a[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return 0.0
        d = math.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, m):
            t = a[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    # inverse of L (lower triangular), then a^-1 = L^-T L^-1
    li = np.zeros((m, m))
    for j in range(m):
        li[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, m):
            t = 0.0
            for k in range(j, i):
                t -= L[i, k] * li[k, j]
            li[i, j] = t / L[i, i]
    fro = 0.0
    for r in range(m):
        for c in range(r, m):
            t = 0.0
            for k in range(c, m):
                t += li[k, r] * li[k, c]
            out[r, c] = t
            out[c, r] = t
            fro += t * t if r == c else 2.0 * t * t
    return 1.0 / math.sqrt(fro) if fro > 0.0 else 0.0


@nb.njit(cache=True)
def chol_solve(a, damp2, b, x):
    """x <- (a + damp2 I)^-1 b for a symmetric a (m, m) (not modified) by Cholesky;
    False (x undefined) when a + damp2 I is not positive definite."""
    m = a.shape[0]
    L = np.empty((m, m))
    for j in range(m):
        s = a[j, j] + damp2
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, m):
            t = a[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    cholesky_substitute(L, b, x)
    return True


@nb.njit(cache=True)
def jacobi_rotate(b, v, p, q):
    """One Jacobi rotation of the symmetric b (m, m) zeroing b[p, q]; v <- v P."""
    m = b.shape[0]
    apq = b[p, q]
    theta = (b[q, q] - b[p, p]) / (2.0 * apq)
    if abs(theta) > 1e150:
        t = 0.5 / theta
    else:
        t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
        if theta < 0.0:
            t = -t
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    for k in range(m):
        x = b[k, p]
        y = b[k, q]
        b[k, p] = c * x - s * y
        b[k, q] = s * x + c * y
    for k in range(m):
        x = b[p, k]
        y = b[q, k]
        b[p, k] = c * x - s * y
        b[q, k] = s * x + c * y
    for k in range(m):
        x = v[k, p]
        y = v[k, q]
        v[k, p] = c * x - s * y
        v[k, q] = s * x + c * y


@nb.njit(cache=True)
def sym_eigen(a, w, v):
    """Eigenvalues w (m,) and orthonormal eigenvectors v (m, m, columns) of the symmetric
    a (m, m, not modified), by cyclic Jacobi rotations (small matrices; no LAPACK)."""
    m = a.shape[0]
    b = a.copy()
    for i in range(m):
        for j in range(m):
            v[i, j] = 1.0 if i == j else 0.0
    for _sweep in range(JACOBI_SWEEPS):
        off = 0.0
        tot = 0.0
        for i in range(m):
            tot += b[i, i] * b[i, i]
            for j in range(i + 1, m):
                off += b[i, j] * b[i, j]
        if not off > 1e-34 * (tot + off):
            break
        for p in range(m - 1):
            for q in range(p + 1, m):
                if abs(b[p, q]) > 1e-300:
                    jacobi_rotate(b, v, p, q)
    for i in range(m):
        w[i] = b[i, i]


@nb.njit(cache=True)
def eigen_inverse(g, method, damp2, cutoff, sigma0, F, H):
    """:func:`level_inverse` near a singular pose: F and H from the eigen decomposition of
    g = X X^T, each singular value cut (pinv) or damped (dls, dls-adaptive) on its own."""
    m = g.shape[0]
    w = np.empty(m)
    v = np.empty((m, m))
    sym_eigen(g, w, v)
    wmax = 0.0
    for i in range(m):
        wmax = max(wmax, w[i])
    f = np.zeros(m)
    h = np.zeros(m)
    lcut = cutoff * cutoff * wmax
    rank_cut = max(1e-20 * wmax, 1e-300)
    for i in range(m):
        lam = w[i]
        if lam <= rank_cut:
            continue
        if method == METHOD_PINV:
            if lam > lcut:
                f[i] = 1.0 / lam
                h[i] = 1.0 / lam
        else:
            d2 = damp2
            if method == METHOD_DLS_ADAPTIVE:
                sv = math.sqrt(lam)
                d2 = damp2 * (1.0 - (sv / sigma0) ** 2) if sv < sigma0 else 0.0
            f[i] = 1.0 / (lam + d2)
            if lam > 1e-6 * d2:
                h[i] = 1.0 / lam
    for r in range(m):
        for c in range(m):
            sf = 0.0
            sh = 0.0
            for i in range(m):
                x = v[r, i] * v[c, i]
                sf += x * f[i]
                sh += x * h[i]
            F[r, c] = sf
            H[r, c] = sh


@nb.njit(cache=True)
def level_inverse(g0, method, damp2, cutoff, sigma0, F, H, need_h):
    """For one priority level's (projected) Jacobian X (m, K), given g0 = X X^T (m, m, not
    modified): F (m, m) with X^T F the level's damped pseudo-inverse, H (m, m) with
    X^T H X the projector onto its row space.

    Singular values below ``sigma0`` are damped smoothly (dls-adaptive), every one by
    ``damp2`` (dls), or cut below ``cutoff`` x the largest (pinv); H drops directions the
    inverse ignores or damps to nearly nothing. A well-conditioned level (the usual case,
    certified by a bound on its smallest eigenvalue) takes a Cholesky inverse instead of
    the eigen decomposition."""
    m = g0.shape[0]
    if m == 0:
        return
    g = g0.copy()
    tr = 0.0
    for i in range(m):
        tr += g[i, i]
    if tr <= 0.0:
        F[:, :] = 0.0
        H[:, :] = 0.0
        return
    if method == METHOD_DLS and damp2 > 0.0 and not need_h:
        # the damped inverse alone (no lower level needs this one's projector)
        for i in range(m):
            g[i, i] += damp2
        if chol_inverse(g, F) > 0.0:
            return
        g[:, :] = g0
    lmin = chol_inverse(g, H)
    if method == METHOD_PINV:
        well = lmin > cutoff * cutoff * tr
    elif method == METHOD_DLS_ADAPTIVE:
        well = lmin > sigma0 * sigma0
    else:
        well = lmin > 1e-6 * damp2 and lmin > 1e-14 * tr
    if well:
        if method == METHOD_DLS:
            for i in range(m):
                g[i, i] += damp2
            chol_inverse(g, F)
        else:
            F[:, :] = H
        return
    if not regularized_inverse(g0, method, damp2, cutoff, tr, F, H):
        eigen_inverse(g0, method, damp2, cutoff, sigma0, F, H)


@nb.njit(cache=True)
def regularized_inverse(g0, method, damp2, cutoff, tr, F, H):
    """:func:`level_inverse` of a rank-deficient or ill-conditioned level by Cholesky of
    g0 + delta I instead of an eigen decomposition (a level with a redundant row, e.g. a
    toe pinned beside its foot, is the usual case on real takes): with g0 = U S^2 U^T,
    X^T H X = V diag(s^2 / (s^2 + delta)) V^T keeps the directions above delta and drops
    those below, as the hard cut would. pinv: delta = cutoff^2 x trace (F = H); dls: F
    from delta = damp2, H from delta = 1e-6 damp2. False when a factor fails (the eigen
    decomposition is used then)."""
    m = g0.shape[0]
    if method == METHOD_PINV:
        delta = cutoff * cutoff * tr
    elif method == METHOD_DLS:
        delta = 1e-6 * damp2
    else:
        return False
    if not delta > 1e-300:
        return False
    g = g0.copy()
    for i in range(m):
        g[i, i] += delta
    if not chol_inverse(g, H) > 0.0:
        return False
    if method == METHOD_PINV:
        F[:, :] = H
        return True
    for i in range(m):
        g[i, i] += damp2 - delta
    return chol_inverse(g, F) > 0.0


@nb.njit(cache=True, fastmath=REASSOC)
def gram(X, r0, G):
    """G[r0:, r0:] <- X[r0:] X[r0:]^T (symmetric; the rest of G as it is)."""
    m, k = X.shape
    for i in range(r0, m):
        for j in range(i, m):
            t = 0.0
            for c in range(k):
                t += X[i, c] * X[j, c]
            G[i, j] = t
            G[j, i] = t


@nb.njit(cache=True, fastmath=REASSOC)
def mat_vec(X, r0, r1, v, out):
    """out (r1 - r0,) <- X[r0:r1] @ v."""
    for i in range(r1 - r0):
        t = 0.0
        for j in range(X.shape[1]):
            t += X[r0 + i, j] * v[j]
        out[i] = t


@nb.njit(cache=True)
def add_mat_t_vec(X, r0, r1, y, scale, out):
    """out (K,) += scale * X[r0:r1]^T @ y."""
    for i in range(r1 - r0):
        yi = scale * y[i]
        for j in range(X.shape[1]):
            out[j] += X[r0 + i, j] * yi


@nb.njit(cache=True)
def sym_vec(F, v, out):
    """out <- F @ v for a small square F."""
    for i in range(F.shape[0]):
        t = 0.0
        for j in range(F.shape[1]):
            t += F[i, j] * v[j]
        out[i] = t


@nb.njit(cache=True)
def priority_step(
    X, G, e, m1, free, strict, posture, upost, method, damp2, cutoff, sigma0, lm, u, pins, reuse
):  # fmt: skip
    """u (K,) <- the scaled step: pins (rows 0..m1) first, goals (m1..M) in what the pins
    leave free, the posture pull upost (K,) in what both leave (strict); or one weighted
    least-squares level over all rows. X (M, K) is the Jacobian with the columns that take
    no part (free[c] == 0) zeroed, G = X X^T (M, M). The pins use ``method``; the goals
    Levenberg-Marquardt damping ``lm`` (lambda^2), adapted by the caller.

    The goals' projected Jacobian X2 N1 (N1 = I - X1^T H1 X1) is never formed: its Gram
    matrix is G22 - C H1 C^T with C = X2 X1^T, and products with it are matrix-vector
    products with X1 and X2. pins = (F1, H1, CH = C H1, u1 = the pins' part of u) is
    computed here, or with ``reuse`` taken as it is (the pins' rows of X, G and e have not
    changed since)."""
    mrows, k = X.shape
    if not strict:
        m1 = 0
    m2 = mrows - m1
    F1, H1, CH, u1 = pins
    t1 = np.zeros(m1)
    if m1 > 0 and not reuse:
        pins_level(X, G, e, m1, method, damp2, cutoff, sigma0, F1, H1, CH, u1)
    if m1 > 0:
        u[:] = u1
    else:
        u[:] = 0.0
    F2 = np.zeros((m2, m2))
    H2 = np.zeros((m2, m2))
    y2 = np.zeros(m2)
    if m2 > 0:
        goals_level(X, G, e, m1, CH, posture, lm, cutoff, sigma0, F2, H2, y2, t1, u)
    if posture:
        posture_level(X, m1, CH, H1, H2, free, upost, t1, u)


@nb.njit(cache=True)
def pins_level(X, G, e, m1, method, damp2, cutoff, sigma0, F1, H1, CH, u1):
    """The pins' level of :func:`priority_step`: F1, H1, u1 (the pins' part of u) and
    CH = C H1 (C = X2 X1^T)."""
    m2 = X.shape[0] - m1
    y1 = np.zeros(m1)
    u1[:] = 0.0
    level_inverse(G[:m1, :m1], method, damp2, cutoff, sigma0, F1, H1, True)
    sym_vec(F1, e[:m1], y1)
    add_mat_t_vec(X, 0, m1, y1, 1.0, u1)
    if m2 > 0:
        # CH = C H1
        CH[:, :] = 0.0
        for i in range(m2):
            for l in range(m1):
                g = G[m1 + i, l]
                for j in range(m1):
                    CH[i, j] += g * H1[l, j]


@nb.njit(cache=True)
def goals_level(X, G, e, m1, CH, posture, lm, cutoff, sigma0, F2, H2, y2, t1, u):
    """The goals' level of :func:`priority_step` (m2 > 0 goal rows): u += their step in
    what the pins leave free; F2, H2 of their projected Gram matrix G2 = G22 - CH C^T."""
    mrows = X.shape[0]
    m2 = mrows - m1
    G2 = G[m1:, m1:].copy()
    if m1 > 0:
        # G2 -= CH C^T
        for i in range(m2):
            for j in range(i, m2):
                t = 0.0
                for l in range(m1):
                    t += CH[i, l] * G[m1 + j, l]
                G2[i, j] -= t
                if j != i:
                    G2[j, i] -= t
    r2 = np.zeros(m2)
    mat_vec(X, m1, mrows, u, r2)
    for i in range(m2):
        r2[i] = e[m1 + i] - r2[i]
    if posture or not (lm > 0.0 and chol_solve(G2, lm, r2, y2)):
        level_inverse(G2, METHOD_DLS, lm, cutoff, sigma0, F2, H2, posture)
        sym_vec(F2, r2, y2)
    project_t(X, m1, CH, y2, t1, u)


@nb.njit(cache=True)
def posture_level(X, m1, CH, H1, H2, free, upost, t1, u):
    """The posture's level of :func:`priority_step`: u += the pull upost in what the pins
    and the goals leave free."""
    mrows, k = X.shape
    m2 = mrows - m1
    v = upost - u
    for c in range(k):
        if not free[c]:
            v[c] = 0.0
    w1 = np.zeros(m1)
    if m1 > 0:
        mat_vec(X, 0, m1, v, w1)
        sym_vec(H1, w1, t1)
        add_mat_t_vec(X, 0, m1, t1, -1.0, v)
    if m2 > 0:
        # w2 = X2 N1 v = X2 v - CH X1 v (v is in N1's range now: X1 v ~ 0, kept exact)
        w2 = np.zeros(m2)
        mat_vec(X, m1, mrows, v, w2)
        if m1 > 0:
            mat_vec(X, 0, m1, v, w1)
            for i in range(m2):
                t = 0.0
                for l in range(m1):
                    t += CH[i, l] * w1[l]
                w2[i] -= t
        z = np.zeros(m2)
        sym_vec(H2, w2, z)
        for i in range(m2):
            z[i] = -z[i]
        project_t(X, m1, CH, z, t1, v)
    u += v


@nb.njit(cache=True)
def project_t(X, m1, CH, y, t1, out):
    """out += (X2 N1)^T y = X2^T y - X1^T (CH^T y)."""
    mrows = X.shape[0]
    add_mat_t_vec(X, m1, mrows, y, 1.0, out)
    if m1 > 0:
        for l in range(m1):
            t = 0.0
            for i in range(mrows - m1):
                t += CH[i, l] * y[i]
            t1[l] = t
        add_mat_t_vec(X, 0, m1, t1, -1.0, out)


@nb.njit(cache=True)
def limited_step(q, J, e, m1, cols, lo, hi, sw, qref, prm, posture, method, lm, dq, pins):
    """dq (K,) <- the step with hard limits: a dof the step would push past a limit is
    set onto that limit, leaves the problem, and the step is solved again without it.
    pins (see :func:`priority_step`) is work space, with m1 (strict) or 0 pin rows; its
    CH is X2 X1+ of the last round on return."""
    k = cols.shape[0]
    limits = prm[Q_LIMITS] > 0.0
    strict = prm[Q_STRICT] > 0.0
    damp2 = prm[Q_DAMP] * prm[Q_DAMP]
    free = np.ones(k, dtype=np.uint8)
    fixed = np.zeros(k)
    eres = e.copy()
    u = np.zeros(k)
    upost = np.zeros(k)
    posture_pull(q, qref, cols, sw, upost)
    X = J.copy()
    G = np.empty((J.shape[0], J.shape[0]))
    gram(X, 0, G)
    m1e = m1 if strict else 0
    reuse = False
    for _round in range(LIMIT_ROUNDS):
        priority_step(
            X,
            G,
            eres,
            m1,
            free,
            strict,
            posture,
            upost,
            method,
            damp2,
            prm[Q_CUTOFF],
            prm[Q_SIGMA0],
            lm,
            u,
            pins,
            reuse,
        )
        if not limits:
            break
        changed, reuse = fix_limits(q, J, u, m1e, cols, lo, hi, sw, free, fixed, eres, X)
        if not changed:
            break
        if reuse:
            # only the goals' rows changed: their block of G alone
            gram(X, m1e, G)
        else:
            gram(X, 0, G)
    for c in range(k):
        dq[c] = sw[c] * u[c] if free[c] else fixed[c]


@nb.njit(cache=True)
def merits(e, m1, q, qref, cols, sw, posture):
    """(pin part, goal part, posture part) of the squared errors."""
    mp = 0.0
    mg = 0.0
    for r in range(e.shape[0]):
        if r < m1:
            mp += e[r] * e[r]
        else:
            mg += e[r] * e[r]
    mq = posture_merit(q, qref, cols, sw) if posture else 0.0
    return mp, mg, mq


@nb.njit(cache=True)
def done(perr, rerr, ef, prm):
    """True when every effector is within epsilon (position) and angle epsilon."""
    return within(perr, rerr, ef, perr.shape[0], prm[Q_EPS], prm[Q_AEPS])


@nb.njit(cache=True)
def clamp_errors(e, perr, rerr, ef, er, dmax, amax, out):
    """out <- e with each effector's position error shortened to at most dmax and its
    orientation error to at most amax radians: a far goal asks for a step toward a point
    on the way, where the linear model holds, instead of one the line search must cut."""
    for r in range(e.shape[0]):
        out[r] = e[r]
    for k in range(ef.shape[0]):
        r = er[k]
        if ef[k] & 1:
            if perr[k] > dmax:
                f = dmax / perr[k]
                out[r] *= f
                out[r + 1] *= f
                out[r + 2] *= f
            r += 3
        if (ef[k] & 2) and rerr[k] > amax:
            f = amax / rerr[k]
            out[r] *= f
            out[r + 1] *= f
            out[r + 2] *= f


@nb.njit(cache=True)
def progress(perr, rerr, perr_t, rerr_t, ef, prm):
    """True when some effector not yet within its tolerance sees its own error fall by
    more than the EFFECTOR_STALL fraction (a small effector still converging counts,
    however large the others' errors are; one already converged does not)."""
    for k in range(perr.shape[0]):
        if (ef[k] & 1) and perr[k] >= prm[Q_EPS] and perr_t[k] < perr[k] * (1.0 - EFFECTOR_STALL):
            return True
        if (ef[k] & 2) and rerr[k] >= prm[Q_AEPS] and rerr_t[k] < rerr[k] * (1.0 - EFFECTOR_STALL):
            return True
    return False


@nb.njit(cache=True)
def pins_ok(perr, rerr, ef, npins, prm):
    """True when every pin is within the pin tolerance."""
    return within(perr, rerr, ef, npins, prm[Q_PINTOL], prm[Q_PINATOL])


@nb.njit(cache=True)
def trust_region(dq, cols, kind, maxang):
    """Scale dq down so that no rotation dof turns by more than maxang radians."""
    mx = 0.0
    for c in range(dq.shape[0]):
        if kind[cols[c]] < 3:
            mx = max(mx, abs(dq[c]))
    if mx > maxang:
        dq *= maxang / mx


@nb.njit(cache=True)
def gradient_step(J, e, free_all, sw, dq):
    """dq <- the steepest-descent (Cauchy) step of the weighted squared error."""
    mrows, k = J.shape
    g = np.zeros(k)
    add_mat_t_vec(J, 0, mrows, e, 1.0, g)
    jg = np.empty(mrows)
    mat_vec(J, 0, mrows, g, jg)
    gg = 0.0
    for c in range(k):
        gg += g[c] * g[c]
    jj = 0.0
    for r in range(mrows):
        jj += jg[r] * jg[r]
    alpha = gg / jj if jj > 0.0 else 0.0
    for c in range(dq.shape[0]):
        dq[c] = alpha * g[c] * sw[c]
    return gg > 0.0 and jj > 0.0


@nb.njit(cache=True)
def evaluate(qt, sk, dofs, task, posture, ws):
    """FK and task errors of the pose qt into the work set ws; returns its merits (pin
    part, goal part, posture part of the squared errors)."""
    ip, fp, kind, fkb = sk
    cols, _col_of_dof, _lo, _hi, sw = dofs
    eb, ef, er, rw, tp, tr, _anc, _npins, m1, qref = task
    A, G, S, E, C, m, t3, v3, e, perr, rerr = ws
    fk_bones(qt, ip, fp, kind, A, G, S, E, m, C, fkb)
    task_errors(G, E, eb, ef, er, tp, tr, rw, e, perr, rerr, t3, v3)
    return merits(e, m1, qt, qref, cols, sw, posture)


@nb.njit(cache=True)
def work_set(nb_, nd, mrows, ne):
    """Arrays for one pose's FK and task errors."""
    return WorkSet(
        np.zeros((nb_, 3, 3)),
        np.zeros((nb_, 3, 3)),
        np.zeros((nb_, 3)),
        np.zeros((nb_, 3)),
        np.zeros((nd, 2)),
        np.zeros((3, 3)),
        np.zeros((3, 3)),
        np.zeros(3),
        np.zeros(mrows),
        np.zeros(ne),
        np.zeros(ne),
    )


@nb.njit(cache=True)
def jacobian_of(ws, sk, dofs, task, pins_only, J, t3):
    """J <- the task Jacobian at the pose of work set ws (only the pins' rows when
    pins_only; J then has m1 rows)."""
    ip, _fp, kind, _fkb = sk
    _cols, col_of_dof, _lo, _hi, sw = dofs
    eb, ef, er, rw, _tp, _tr, anc, npins, m1, _qref = task
    if pins_only:
        eb, ef, er, rw, anc = eb[:npins], ef[:npins], er[:npins], rw[:m1], anc[:npins]
    body_jacobian(ws.C, ws.A, ws.S, ws.E, ip, kind, col_of_dof, eb, ef, er, rw, anc, sw, J, t3)


@nb.njit(cache=True)
def pin_step(q, ws, sk, dofs, task, prm, J1, t3, dq1):
    """dq1 <- an undamped Newton step on the pins alone at q (whose FK is in ws)."""
    cols, _col_of_dof, lo, hi, sw = dofs
    m1 = task.m1
    qref = task.qref
    jacobian_of(ws, sk, dofs, task, True, J1, t3)
    k = cols.shape[0]
    pins = (np.zeros((m1, m1)), np.zeros((m1, m1)), np.zeros((0, m1)), np.zeros(k))
    e1 = ws.e[:m1]
    limited_step(q, J1, e1, m1, cols, lo, hi, sw, qref, prm, False, METHOD_PINV, 0.0, dq1, pins)


@nb.njit(cache=True)
def corrected_goal_merit(e, m1, CH):
    """|e2 - CH e1|^2: to first order, the goals' squared (weighted) error once a Newton
    step on the pins alone has taken their error e1 (rows 0..m1 of e) back; CH = X2 X1+
    (from :func:`priority_step`)."""
    s = 0.0
    for i in range(e.shape[0] - m1):
        t = e[m1 + i]
        for j in range(m1):
            t -= CH[i, j] * e[j]
        s += t * t
    return s


@nb.njit(cache=True)
def search(q, qt, dq, alpha, mp, mg, cur, tri, sk, dofs, task, prm, scratch, CH):
    """Line search along dq from q (merit parts mp, mg): halve alpha (up to SEARCH_HALVINGS
    times) until the merit falls (with real progress). A trial whose pins drifted is taken
    as it is when :func:`corrected_goal_merit` says the goals gain much once the pins are
    back (and the drift is small against the goals' error); otherwise it gets one Newton
    correction of the pins (at most PIN_CORRECTIONS per iteration, counted in the scratch's
    meter; past them it is judged as it is) and is judged after it. Returns (accepted,
    halvings, pin part, goal part); the trial is in qt, tri."""
    cols, _col_of_dof, lo, hi, _sw = dofs
    ef, npins, m1 = task.ef, task.npins, task.m1
    limits = prm[Q_LIMITS] > 0.0
    posture = prm[Q_POSTURE] > 0.0
    strict = prm[Q_STRICT] > 0.0
    soc = strict and npins > 0
    pin_merit = PIN_MERIT if strict else 1.0
    phi = pin_merit * mp + mg
    band = prm[Q_PINTOL] * prm[Q_PINTOL]
    mgc = corrected_goal_merit(cur.e, m1, CH) if soc else mg
    J1, t3, dq1, meter = scratch
    for half in range(SEARCH_HALVINGS + 1):
        set_trial(q, qt, dq, alpha, cols, lo, hi, limits)
        mpt, mgt, _mqt = evaluate(qt, sk, dofs, task, posture, tri)
        if soc and mpt > band:
            if DRIFT_MERIT * mpt + mgt < DRIFT_MERIT * mp + mg and corrected_goal_merit(
                tri.e, m1, CH
            ) < mgc * (1.0 - CHEAP_GAIN):
                return True, half, mpt, mgt
        if soc and mpt > band and meter[0] < PIN_CORRECTIONS:
            meter[0] += 1
            pin_step(qt, tri, sk, dofs, task, prm, J1, t3, dq1)
            set_trial(qt, qt, dq1, 1.0, cols, lo, hi, limits)
            mpt, mgt, _mqt = evaluate(qt, sk, dofs, task, posture, tri)
        phit = pin_merit * mpt + mgt
        if phit < phi and (
            phit < phi * (1.0 - STALL) or progress(cur.perr, cur.rerr, tri.perr, tri.rerr, ef, prm)
        ):
            return True, half, mpt, mgt
        alpha *= 0.5
    return False, SEARCH_HALVINGS, 0.0, 0.0


@nb.njit(cache=True)
def iterate(q, qt, mp, mg, lm, cur, tri, sk, dofs, task, prm, work):
    """One iteration from q (merit parts mp, mg): the prioritized, limited step toward
    clamped errors (or, when its line search fails, the gradient step) and its line
    search; adapts the goals' LM damping lm. Returns (accepted, pin part, goal part, lm);
    the new pose is in qt and tri."""
    kind = sk.kind
    cols, _col_of_dof, lo, hi, sw = dofs
    ef, er, m1, qref = task.ef, task.er, task.m1, task.qref
    J, ec, dq, scratch, pins = work
    posture = prm[Q_POSTURE] > 0.0
    lm_min = LM_MIN * prm[Q_SIGMA0] * prm[Q_SIGMA0]
    jacobian_of(cur, sk, dofs, task, False, J, cur.t3)
    dmax = CLAMP_LENGTH * prm[Q_HEIGHT]
    clamp_errors(cur.e, cur.perr, cur.rerr, ef, er, dmax, CLAMP_ANGLE, ec)
    method = int(prm[Q_METHOD])
    limited_step(q, J, ec, m1, cols, lo, hi, sw, qref, prm, posture, method, lm, dq, pins)
    trust_region(dq, cols, kind, prm[Q_MAXANG])
    CH = pins[2]  # (F1, H1, CH, u1): see priority_step
    ok, half, mpt, mgt = search(
        q, qt, dq, prm[Q_STEP], mp, mg, cur, tri, sk, dofs, task, prm, scratch, CH
    )
    lm = max(lm / LM_DOWN, lm_min) if ok and half == 0 else lm * LM_UP ** (half + 1)
    if not ok and gradient_step(J, cur.e, True, sw, dq):
        trust_region(dq, cols, kind, prm[Q_MAXANG])
        ok, half, mpt, mgt = search(
            q, qt, dq, 1.0, mp, mg, cur, tri, sk, dofs, task, prm, scratch, CH
        )
    return ok, mpt, mgt, lm


@nb.njit(cache=True)
def polish_pins(q, qt, mp, mg, cur, tri, sk, dofs, task, prm, scratch):
    """Up to PIN_POLISH pin-only Newton steps until every pin is within tolerance.
    Returns (cur, tri, pin part, goal part) with the final pose's FK in cur."""
    cols, _col_of_dof, lo, hi, _sw = dofs
    ef, npins = task.ef, task.npins
    limits = prm[Q_LIMITS] > 0.0
    posture = prm[Q_POSTURE] > 0.0
    J1, t3, dq1, _meter = scratch
    for _polish in range(PIN_POLISH):
        if pins_ok(cur.perr, cur.rerr, ef, npins, prm):
            break
        pin_step(q, cur, sk, dofs, task, prm, J1, t3, dq1)
        alpha = 1.0
        ok = False
        for _half in range(SEARCH_HALVINGS + 1):
            set_trial(q, qt, dq1, alpha, cols, lo, hi, limits)
            mpt, mgt, _mqt = evaluate(qt, sk, dofs, task, posture, tri)
            if mpt < mp and math.isfinite(mpt + mgt):
                ok = True
                break
            alpha *= 0.5
        if not ok:
            break
        for c in range(cols.shape[0]):
            q[cols[c]] = qt[cols[c]]
        cur, tri = tri, cur
        mp, mg = mpt, mgt
    return cur, tri, mp, mg


@nb.njit(cache=True)
def posture_step(q, qt, lm, cur, tri, sk, dofs, task, prm, work):
    """With the goals met: one step that pulls the dofs they leave free toward the posture
    reference (the goals' own step is ~0, the posture's fills their null space). Taken
    (halved up to 3 times) only when it keeps every effector within its tolerance and
    lowers the posture's squared error by the STALL fraction. Returns (taken, pin part,
    goal part); the new pose is in qt and tri."""
    kind = sk.kind
    cols, _col_of_dof, lo, hi, sw = dofs
    ef, m1, qref = task.ef, task.m1, task.qref
    J, _ec, dq, scratch, pins = work
    limits = prm[Q_LIMITS] > 0.0
    mq = merits(cur.e, m1, q, qref, cols, sw, True)[2]
    jacobian_of(cur, sk, dofs, task, False, J, cur.t3)
    method = int(prm[Q_METHOD])
    limited_step(q, J, cur.e, m1, cols, lo, hi, sw, qref, prm, True, method, lm, dq, pins)
    trust_region(dq, cols, kind, prm[Q_MAXANG])
    alpha = 1.0
    for _half in range(4):
        set_trial(q, qt, dq, alpha, cols, lo, hi, limits)
        mpt, mgt, mqt = evaluate(qt, sk, dofs, task, True, tri)
        if mqt < mq * (1.0 - STALL) and done(tri.perr, tri.rerr, ef, prm):
            return True, mpt, mgt
        alpha *= 0.5
    return False, 0.0, 0.0


@nb.njit(cache=True)
def fill_targets(q, sk, eb, ef, tp, tr, ws):
    """Effectors with bit 4 (8) in ef take their position (orientation) goal from the FK
    of q (a pin holding its start-pose value); ws receives that FK."""
    need = False
    for k in range(ef.shape[0]):
        need = need or (ef[k] & 12) != 0
    if not need:
        return
    ip, fp, kind, fkb = sk
    fk_bones(q, ip, fp, kind, ws.A, ws.G, ws.S, ws.E, ws.m, ws.C, fkb)
    for k in range(ef.shape[0]):
        b = eb[k]
        if ef[k] & 4:
            tp[k, :] = ws.E[b]
        if ef[k] & 8:
            tr[k, :, :] = ws.G[b]


@nb.njit(cache=True)
def work_arrays(m1, k, mrows, strict):
    """The loop's work space (J, ec, dq, scratch (J1, t3, dq1, meter: the pin corrections
    of this iteration's line searches), pins (F1, H1, CH, u1)): see :func:`iterate`,
    :func:`pin_step`, :func:`search` and :func:`priority_step`."""
    scratch = (np.zeros((m1, k)), np.zeros((3, 3)), np.zeros(k), np.zeros(1, dtype=np.int64))
    m1e = m1 if strict else 0
    pins = (np.zeros((m1e, m1e)), np.zeros((m1e, m1e)), np.zeros((mrows - m1e, m1e)), np.zeros(k))
    return (np.zeros((mrows, k)), np.zeros(mrows), np.zeros(k), scratch, pins)


@nb.njit(cache=True)
def prepare(q, sk, dofs, task, prm, ws):
    """Before the loop: False if q holds NaN or infinite values (nothing done); else the
    pins' start-pose goals filled in (see :func:`fill_targets`, ws receives that FK) and q
    clamped into the limits, True."""
    cols, _col_of_dof, lo, hi, _sw = dofs
    for d in range(q.shape[0]):
        if not math.isfinite(q[d]):
            return False
    fill_targets(q, sk, task.eb, task.ef, task.tp, task.tr, ws)
    if prm[Q_LIMITS] > 0.0:
        for c in range(cols.shape[0]):
            q[cols[c]] = min(max(q[cols[c]], lo[c]), hi[c])
    return True


#: what :func:`settle` tells the loop: go on (a posture step was taken), converged, stop
#: (out of iterations), take an iteration
ACT_CONTINUE, ACT_CONVERGED, ACT_STOP, ACT_ITERATE = 0, 1, 2, 3


@nb.njit(cache=True)
def settle(q, qt, lm, extra, it, mp, mg, cur, tri, sk, dofs, task, prm, work, hist, checkpoint):
    """The goals are met (in :func:`body_solve`): a posture step, or the pins made exact.
    Returns (action (ACT_*), extra, it, pin part, goal part, cur, tri, whether checkpoint
    received q)."""
    cols = dofs.cols
    ef, npins = task.ef, task.npins
    posture = prm[Q_POSTURE] > 0.0
    soc = prm[Q_STRICT] > 0.0 and npins > 0
    if posture and extra < POSTURE_STEPS and it < int(prm[Q_MAXIT]):
        extra += 1
        ok, mp_t, mg_t = posture_step(q, qt, lm, cur, tri, sk, dofs, task, prm, work)
        if ok:
            for c in range(cols.shape[0]):
                q[cols[c]] = qt[cols[c]]
            cur, tri = tri, cur
            mp, mg = mp_t, mg_t
            it += 1
            hist[it] = math.sqrt(mp + mg)
            return ACT_CONTINUE, extra, it, mp, mg, cur, tri, False
    if not soc or pins_ok(cur.perr, cur.rerr, ef, npins, prm):
        return ACT_CONVERGED, extra, it, mp, mg, cur, tri, False
    # pins that drifted within epsilon: made exact now, which moves the goals a
    # little; the loop goes on if that took one out of its tolerance
    qt[:] = q
    cur, tri, mp, mg = polish_pins(q, qt, mp, mg, cur, tri, sk, dofs, task, prm, work[3])
    pinned = False
    if pins_ok(cur.perr, cur.rerr, ef, npins, prm):
        checkpoint[:] = q
        pinned = True
    if done(cur.perr, cur.rerr, ef, prm):
        return ACT_CONVERGED, extra, it, mp, mg, cur, tri, pinned
    if it >= int(prm[Q_MAXIT]):
        return ACT_STOP, extra, it, mp, mg, cur, tri, pinned
    return ACT_ITERATE, extra, it, mp, mg, cur, tri, pinned


@nb.njit(cache=True)
def advance(q, qt, it, mp, mg, lm, lm0, cur, tri, sk, dofs, task, prm, work, hist):
    """One iteration of :func:`body_solve`, taken into q when it succeeds. Returns (ok, it,
    pin part, goal part, lm, cur, tri)."""
    cols = dofs.cols
    lm_in = lm
    work[3][3][0] = 0  # no pin corrections yet in this iteration
    ok, mp_t, mg_t, lm = iterate(q, qt, mp, mg, lm, cur, tri, sk, dofs, task, prm, work)
    if not ok and lm_in != lm0:
        # no step with the damping reached here: the one a call from this pose starts
        # with judges (so that a result said unreachable, solved again, takes no step)
        ok, mp_t, mg_t, lm = iterate(q, qt, mp, mg, lm0, cur, tri, sk, dofs, task, prm, work)
    if not ok:
        return False, it, mp, mg, lm, cur, tri
    for c in range(cols.shape[0]):
        q[cols[c]] = qt[cols[c]]
    cur, tri = tri, cur
    mp, mg = mp_t, mg_t
    it += 1
    hist[it] = math.sqrt(mp + mg)
    return True, it, mp, mg, lm, cur, tri


@nb.njit(cache=True)
def finish(q, qt, status, mp, mg, cur, tri, sk, dofs, task, prm, scratch, cp, start):
    """After the loop of :func:`body_solve`: the pins polished, or the checkpoint taken
    back if they cannot be or it is better (cp = (checkpoint, have one, its merit)); an
    unreachable result no better than the start (see :func:`back_to_start`) gives the
    start back. Returns (status, pin part, goal part, cur)."""
    checkpoint, have_cp, phi_cp = cp
    ef, npins = task.ef, task.npins
    posture = prm[Q_POSTURE] > 0.0
    soc = prm[Q_STRICT] > 0.0 and npins > 0
    qt[:] = q
    if soc:
        cur, tri, mp, mg = polish_pins(q, qt, mp, mg, cur, tri, sk, dofs, task, prm, scratch)
    worse = status != STATUS_CONVERGED and PIN_MERIT * mp + mg > phi_cp
    if have_cp and (worse or not pins_ok(cur.perr, cur.rerr, ef, npins, prm)):
        q[:] = checkpoint
        mp, mg, _mq = evaluate(q, sk, dofs, task, posture, cur)
        if status == STATUS_MAX_ITERATIONS:
            status = STATUS_UNREACHABLE
    if status == STATUS_CONVERGED and not done(cur.perr, cur.rerr, ef, prm):
        status = STATUS_UNREACHABLE
    if status == STATUS_UNREACHABLE and back_to_start(mp, mg, cur, task, prm, start):
        q[:] = start[0]
        mp, mg, _mq = evaluate(q, sk, dofs, task, posture, cur)
    return status, mp, mg, cur


@nb.njit(cache=True)
def back_to_start(mp, mg, cur, task, prm, start):
    """True when an unreachable result (merit parts mp, mg, FK in cur) should give way to
    the start ``start`` = (q0, its merit, whether it held the pins): the start held the
    pins and the result neither lowers the merit by the STALL fraction nor holds the pins
    better. So a call from a pose it says is unreachable returns that pose unmoved (solving
    again stays put); with a posture reference (the clip's frames) the result is kept."""
    _q0, phi0, start_ok = start
    if prm[Q_POSTURE] > 0.0 or not start_ok:
        return False
    strict = prm[Q_STRICT] > 0.0
    phi = (PIN_MERIT if strict else 1.0) * mp + mg
    return not phi < phi0 * (1.0 - STALL)


@nb.njit(cache=True)
def body_solve(q, body, dofs, task, prm, hist):
    """Run the full-body loop in place on q (D,) for the skeleton ``body`` (:data:`Body`),
    the moving dofs ``dofs`` (:data:`Dofs`) and the tasks ``task`` (:data:`Tasks`), with
    the parameters ``prm`` (``Q_*`` slots). Returns (status, iterations, error, E (B, 3)
    ends, G (B, 3, 3) rotations, position and orientation errors (E,)) of the final pose;
    hist (max_iterations + 1,) receives the weighted error before each iteration and after
    the last (see :func:`iterate`)."""
    # FK only along the effectors' paths: the other bones change nothing the loop reads
    ip, cols, eb, ef, npins, m1 = body.ip, dofs.cols, task.eb, task.ef, task.npins, task.m1
    sk = Skel(ip, body.fp, body.kind, path_bones(task.anc))
    rw = task.rw
    mrows, posture, soc = rw.shape[0], prm[Q_POSTURE] > 0.0, prm[Q_STRICT] > 0.0 and npins > 0
    cur = work_set(ip.shape[0], q.shape[0], mrows, eb.shape[0])
    tri = work_set(ip.shape[0], q.shape[0], mrows, eb.shape[0])
    work = work_arrays(m1, cols.shape[0], mrows, prm[Q_STRICT] > 0.0)
    if not prepare(q, sk, dofs, task, prm, cur):
        return STATUS_NOT_FINITE, 0, math.nan, cur.E, cur.G, cur.perr, cur.rerr
    qt = q.copy()
    # the goals' Levenberg-Marquardt damping (lambda^2): down after a full step, up after
    # a shortened one
    lm = lm0 = max(prm[Q_DAMP] * prm[Q_DAMP], LM_MIN * prm[Q_SIGMA0] * prm[Q_SIGMA0])
    mp, mg, _mq = evaluate(q, sk, dofs, task, posture, cur)
    hist[0] = math.sqrt(mp + mg)
    it, status, extra = 0, STATUS_MAX_ITERATIONS, 0  # extra: posture steps, goals met
    # the last pose with every pin within tolerance and its merit (see finish); the start
    # (clamped into the limits), its merit and whether it holds the pins (back_to_start)
    checkpoint = q.copy()
    have_checkpoint = soc and pins_ok(cur.perr, cur.rerr, ef, npins, prm)
    phi_cp = (PIN_MERIT if soc else 1.0) * mp + mg
    start = (q.copy(), phi_cp, have_checkpoint or not soc)
    while it < int(prm[Q_MAXIT]) or done(cur.perr, cur.rerr, ef, prm):
        if done(cur.perr, cur.rerr, ef, prm):
            act, extra, it, mp, mg, cur, tri, pinned = settle(
                q, qt, lm, extra, it, mp, mg, cur, tri, sk, dofs, task, prm, work, hist, checkpoint
            )
            if pinned:
                have_checkpoint, phi_cp = True, PIN_MERIT * mp + mg
            if act == ACT_CONTINUE:
                continue
            if act == ACT_CONVERGED:
                status = STATUS_CONVERGED
                break
            if act == ACT_STOP:
                break
        ok, it, mp, mg, lm, cur, tri = advance(
            q, qt, it, mp, mg, lm, lm0, cur, tri, sk, dofs, task, prm, work, hist
        )
        if not ok:
            status = STATUS_UNREACHABLE
            break
        if soc and pins_ok(cur.perr, cur.rerr, ef, npins, prm):
            checkpoint[:] = q
            have_checkpoint, phi_cp = True, PIN_MERIT * mp + mg
    cp = (checkpoint, have_checkpoint, phi_cp)
    status, mp, mg, cur = finish(
        q, qt, status, mp, mg, cur, tri, sk, dofs, task, prm, work[3], cp, start
    )
    return status, it, math.sqrt(mp + mg), cur.E, cur.G, cur.perr, cur.rerr

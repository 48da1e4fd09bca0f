"""Compiled per-frame solve of several effector goals (numba).

The bones that matter are the effector bones and their ancestors (a sub-tree, indices
increasing, parents first). One frame's solve is damped, weighted Gauss-Newton on the
stacked residual ``w * (goal - effector)`` (positions) and ``w * rotvec(goal G^T)``
(orientations, scaled by a length so both are length units), with a forward-difference
Jacobian over the moving dofs (FK of the sub-tree only, a few microseconds); a step that
does not lower the cost is halved. ``solve_frames`` runs the frames in order, each one
starting from the previous frame's change against the source.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .._kernels import bone_step, cholesky_substitute
from .._rotations_kernel import exp_into, log_into, log_relative

# params vector layout
P_TOL, P_TOL_ORI, P_MAXIT, P_DAMP, P_MAXSTEP, P_ORI_SCALE = 0, 1, 2, 3, 4, 5
N_PARAMS = 6
#: steps taken even when the start already meets the goals: each one pulls the dofs the
#: goals leave free back toward the source (no drift from the warm start)
MIN_ITERATIONS = 2


@nb.njit(cache=True)
def subtree_fk(q, bones, par, ip, fp, kind, G, S, E, m, a, cs):
    """FK of the sub-tree ``bones`` (parents first; ``par`` their parent's position)."""
    for j in range(bones.shape[0]):
        pj = par[j]
        if pj < 0:
            pj = 0
        bone_step(bones[j], q, ip, fp, kind, G[pj], E[pj], m, a, G[j], S[j], E[j], cs)


@nb.njit(cache=True)
def residual(G, E, eff, goal_p, goal_r, wp, wr, ori_scale, r):
    """Fill r (6 * n_eff,): weighted position and orientation residuals; returns the
    largest unweighted position error and orientation error (radians) of active goals."""
    pmax = 0.0
    omax = 0.0
    for k in range(eff.shape[0]):
        pe, oe = effector_residual(G, E, eff, k, goal_p, goal_r, wp, wr, ori_scale, r)
        if wp[k] > 0 and pe > pmax:
            pmax = pe
        if wr[k] > 0 and oe > omax:
            omax = oe
    return pmax, omax


@nb.njit(cache=True, inline="always")
def effector_residual(G, E, eff, k, goal_p, goal_r, wp, wr, ori_scale, r):
    """Rows 6k..6k+5 of the residual (effector k); returns its position and orientation
    error (unweighted)."""
    j = eff[k]
    d2 = 0.0
    for c in range(3):
        d = goal_p[k, c] - E[j, c]
        r[6 * k + c] = wp[k] * d
        d2 += d * d
    # the rotation vector from G to the goal (a half turn is pi, not 0)
    o0, o1, o2 = log_relative(goal_r[k], G[j])
    s = wr[k] * ori_scale
    r[6 * k + 3] = s * o0
    r[6 * k + 4] = s * o1
    r[6 * k + 5] = s * o2
    return math.sqrt(d2), math.sqrt(o0 * o0 + o1 * o1 + o2 * o2)


@nb.njit(cache=True)
def cholesky_solve(A, b, x):
    """x <- A^-1 b for a symmetric positive definite A (overwritten by its factor)."""
    n = A.shape[0]
    for i in range(n):
        for j in range(i + 1):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            if i == j:
                A[i, i] = math.sqrt(s) if s > 1e-300 else 1e-150
            else:
                A[i, j] = s / A[j, j]
    cholesky_substitute(A, b, x)


@nb.njit(cache=True)
def cost_at(q, tree, goal, osc, G, S, E, m, a, cs, r):
    """FK of the sub-tree at q, the residual r, and (|r|^2, position error, orientation
    error). ``tree`` = (bones, par, ip, fp, kind, eff); ``goal`` = (gp, gr, wp, wr)."""
    bones, par, ip, fp, kind, eff = tree
    gp, gr, wp, wr = goal
    subtree_fk(q, bones, par, ip, fp, kind, G, S, E, m, a, cs)
    pm, om = residual(G, E, eff, gp, gr, wp, wr, osc, r)
    c = 0.0
    for i in range(r.shape[0]):
        c += r[i] * r[i]
    return c, pm, om


@nb.njit(cache=True)
def prior_cost(q, cols, sw, src, lam2):
    """lam2 * |(q - src) / sw|^2 over the moving dofs: the pull toward the source pose."""
    c = 0.0
    for k in range(cols.shape[0]):
        d = (q[cols[k]] - src[cols[k]]) / sw[k]
        c += d * d
    return lam2 * c


@nb.njit(cache=True)
def solve_one(q, src, dofs, tree, goal, prm):
    """Solve one frame in place (q (D,) is the start and the result; ``src`` (D,) the
    source pose; ``dofs`` = (cols, sw, moves, reaches)). Minimises
    ``|r|^2 + lam^2 |(q - src) / sw|^2``: the goals, and among the poses that meet them
    the one nearest the source (``lam`` pulls every dof the goals do not need back to the
    source, so the solution does not drift from frame to frame; it leaves position goals
    ~1e-5 heights off, but holds the weak orientation goals only to ~1e-2 radians).
    Returns the steps taken, the final position and orientation error."""
    lam = prm[P_DAMP]
    return gauss_newton(q, src, dofs, tree, goal, prm, lam * lam, int(prm[P_MAXIT]))


@nb.njit(cache=True, inline="always")
def copy_bone(G, S, E, G2, S2, E2, j):
    """Bone j's rotation, start and end from (G, S, E) into (G2, S2, E2)."""
    for i in range(3):
        S2[j, i] = S[j, i]
        E2[j, i] = E[j, i]
        for i2 in range(3):
            G2[j, i, i2] = G[j, i, i2]


@nb.njit(cache=True)
def fd_jacobian(q, dofs, tree, goal, osc, G, S, E, G2, S2, E2, m, a, cs, r, r2, J):
    """J (R, K) <- d r / d z by forward differences (``z = dq / sw``) at q, whose FK is in
    G, S, E and residual in r. A dof moves only the bones below it (``moves``) and the
    effectors among them (``reaches``): only those are recomputed, in G2, S2, E2; the
    column of a dof that moves no active goal is 0."""
    cols, sw, moves, reaches = dofs
    bones, par, ip, fp, kind, eff = tree
    gp, gr, wp, wr = goal
    nb_, ne, nr = bones.shape[0], eff.shape[0], r.shape[0]
    for j in range(nb_):
        copy_bone(G, S, E, G2, S2, E2, j)
    h = 1e-7
    for k in range(cols.shape[0]):
        live = False
        for e in range(ne):
            if reaches[k, e] and (wp[e] > 0 or wr[e] > 0):
                live = True
        for i in range(nr):
            J[i, k] = 0.0
        if not live:
            continue
        c = cols[k]
        v = q[c]
        q[c] = v + h
        for j in range(nb_):
            if moves[k, j]:
                pj = max(par[j], 0)
                bone_step(bones[j], q, ip, fp, kind, G2[pj], E2[pj], m, a, G2[j], S2[j], E2[j], cs)
        q[c] = v
        for e in range(ne):
            if reaches[k, e]:
                effector_residual(G2, E2, eff, e, gp, gr, wp, wr, osc, r2)
                for i in range(6 * e, 6 * e + 6):
                    J[i, k] = (r2[i] - r[i]) / h * sw[k]
        for j in range(nb_):
            if moves[k, j]:
                copy_bone(G, S, E, G2, S2, E2, j)


@nb.njit(cache=True)
def normal_equations(J, r, q, src, dofs, wp, wr, lam2, rows, A, g):
    """A <- J^T J + lam2 I and g <- -J^T r + lam2 (src - q) / sw, over the rows of the
    active goals only (the others are 0)."""
    cols, sw, _moves, _reaches = dofs
    na = 0
    for e in range(wp.shape[0]):
        if wp[e] > 0 or wr[e] > 0:
            for i in range(6 * e, 6 * e + 6):
                rows[na] = i
                na += 1
    for k in range(cols.shape[0]):
        s = 0.0
        for ii in range(na):
            s -= J[rows[ii], k] * r[rows[ii]]
        g[k] = s + lam2 * (src[cols[k]] - q[cols[k]]) / sw[k]
        for l2 in range(k + 1):
            s = 0.0
            for ii in range(na):
                s += J[rows[ii], k] * J[rows[ii], l2]
            A[k, l2] = s
            A[l2, k] = s
        A[k, k] += lam2


@nb.njit(cache=True)
def gauss_newton(q, src, dofs, tree, goal, prm, lam2, maxit):
    """Damped Gauss-Newton on ``|r|^2 + lam2 |(q - src) / sw|^2`` from q (in place): at
    most ``maxit`` steps and at least :data:`MIN_ITERATIONS`; stops early when every goal
    is met or a step no longer lowers the cost by a relative 1e-12. A step is clamped to
    ``max_step`` per dof and halved (up to 8 times) until it lowers the cost."""
    cols, sw, _moves, _reaches = dofs
    nb_, nk, nr = tree[0].shape[0], cols.shape[0], 6 * tree[5].shape[0]
    G, G2 = np.empty((nb_, 3, 3)), np.empty((nb_, 3, 3))
    S, S2, E, E2 = np.empty((nb_, 3)), np.empty((nb_, 3)), np.empty((nb_, 3)), np.empty((nb_, 3))
    m, a, cs = np.empty((3, 3)), np.empty((3, 3)), np.empty((q.shape[0], 2))
    r, r2, rows = np.empty(nr), np.empty(nr), np.empty(nr, dtype=np.int64)
    J, A = np.empty((nr, nk)), np.empty((nk, nk))
    g, dz, q0 = np.empty(nk), np.empty(nk), np.empty(nk)
    tol, tol_o, osc, maxstep = prm[P_TOL], prm[P_TOL_ORI], prm[P_ORI_SCALE], prm[P_MAXSTEP]
    cost, pm, om = cost_at(q, tree, goal, osc, G, S, E, m, a, cs, r)
    cost += prior_cost(q, cols, sw, src, lam2)
    it = 0
    while it < maxit and (pm >= tol or om >= tol_o or it < MIN_ITERATIONS):
        fd_jacobian(q, dofs, tree, goal, osc, G, S, E, G2, S2, E2, m, a, cs, r, r2, J)
        normal_equations(J, r, q, src, dofs, goal[2], goal[3], lam2, rows, A, g)
        cholesky_solve(A, g, dz)
        big = 0.0
        for k in range(nk):
            dz[k] *= sw[k]
            big = max(big, abs(dz[k]))
            q0[k] = q[cols[k]]
        scale = maxstep / big if big > maxstep else 1.0
        accepted = False
        for _ in range(8):
            for k in range(nk):
                q[cols[k]] = q0[k] + scale * dz[k]
            c2, pm2, om2 = cost_at(q, tree, goal, osc, G, S, E, m, a, cs, r2)
            c2 += prior_cost(q, cols, sw, src, lam2)
            if c2 < cost:
                accepted = True
                break
            scale *= 0.5
        it += 1
        if not accepted:
            for k in range(nk):
                q[cols[k]] = q0[k]
            cost_at(q, tree, goal, osc, G, S, E, m, a, cs, r)
            break
        small = cost - c2 < 1e-12 * cost
        cost, pm, om = c2, pm2, om2
        for i in range(nr):
            r[i] = r2[i]
        if small and it >= MIN_ITERATIONS:
            break
    return it, pm, om


@nb.njit(cache=True)
def blend_goals(q, tree, gp, gr, bw, gp2, gr2):
    """Goals of the effectors whose blend weight ``bw`` is in (0, 1): ``bw`` of the way
    from where the pose ``q`` has them to what they hold (positions linearly,
    orientations along one axis); the others keep their goal."""
    bones, par, ip, fp, kind, eff = tree
    nb_ = bones.shape[0]
    G = np.empty((nb_, 3, 3))
    S = np.empty((nb_, 3))
    E = np.empty((nb_, 3))
    m = np.empty((3, 3))
    a = np.empty((3, 3))
    cs = np.empty((q.shape[0], 2))
    subtree_fk(q, bones, par, ip, fp, kind, G, S, E, m, a, cs)
    rel = np.empty((3, 3))
    v = np.empty(3)
    for k in range(eff.shape[0]):
        w = bw[k]
        for i in range(3):
            gp2[k, i] = gp[k, i]
            for j in range(3):
                gr2[k, i, j] = gr[k, i, j]
        if w <= 0.0 or w >= 1.0:
            continue
        j0 = eff[k]
        for i in range(3):
            gp2[k, i] = E[j0, i] + w * (gp[k, i] - E[j0, i])
        # rel = goal @ G^T, turned by w, applied to G
        for i in range(3):
            for j in range(3):
                rel[i, j] = (
                    gr[k, i, 0] * G[j0, j, 0]
                    + gr[k, i, 1] * G[j0, j, 1]
                    + gr[k, i, 2] * G[j0, j, 2]
                )
        log_into(rel, v)
        for i in range(3):
            v[i] *= w
        exp_into(v, rel)
        for i in range(3):
            for j in range(3):
                gr2[k, i, j] = (
                    rel[i, 0] * G[j0, 0, j] + rel[i, 1] * G[j0, 1, j] + rel[i, 2] * G[j0, 2, j]
                )


@nb.njit(cache=True)
def solve_frames(src, frames, dofs, tree, gp, gr, wp, wr, bw, prm, disp, err, n0, n1):
    """Solve ``frames`` (N,) of ``src`` (F, D) in order. A frame right after a solved one
    starts from that frame's change against the source (over ``cols``); the first frame
    of a run starts from the source. ``bw`` (N, E) is each effector's blend weight: the
    goals at 1 are solved first, then, if some are in (0, 1), those join with goals
    ``bw`` of the way from where the first solve left them (so a goal fading in or out
    pulls gradually). ``dofs`` = (cols, sw, moves, reaches): the moving dofs, their
    weights, and which sub-tree bones and effectors each moves; ``tree`` = (bones, par,
    ip, fp, kind, eff). Writes disp (N, K) (solution - source over
    cols) and err (N, 2) (position and orientation error). Returns the total iterations."""
    cols = dofs[0]
    nk, ne = cols.shape[0], tree[5].shape[0]
    q = np.empty(src.shape[1])
    wp1, wr1 = np.empty(ne), np.empty(ne)
    gp2, gr2 = np.empty((ne, 3)), np.empty((ne, 3, 3))
    total = 0
    for n in range(n0, n1):
        f = frames[n]
        q[:] = src[f]
        if n > 0 and frames[n - 1] == f - 1:
            for k in range(nk):
                q[cols[k]] += disp[n - 1, k]
        partial = False
        for k in range(ne):
            full = bw[n, k] >= 1.0
            wp1[k] = wp[n, k] if full else 0.0
            wr1[k] = wr[n, k] if full else 0.0
            partial = partial or 0.0 < bw[n, k] < 1.0
        it, pm, om = solve_one(q, src[f], dofs, tree, (gp[n], gr[n], wp1, wr1), prm)
        total += it
        if partial:
            blend_goals(q, tree, gp[n], gr[n], bw[n], gp2, gr2)
            it, pm, om = solve_one(q, src[f], dofs, tree, (gp2, gr2, wp[n], wr[n]), prm)
            total += it
        for k in range(nk):
            disp[n, k] = q[cols[k]] - src[f, cols[k]]
        err[n, 0] = pm
        err[n, 1] = om
    return total

"""The clip solve's frame loop (numba): every frame is one solve of the IK engine
(``core/_body_kernel.body_solve``) with the source frame as the posture reference and the
previous frame's solution as the start.

Per frame, the effectors with a goal in force become the engine's tasks: those a pin
constraint holds are pins (first priority, exact), the others goals (weighted); the
posture pulls every dof they leave free back to the source. Limits: the take's ranges
(given), narrowed per frame by the velocity limit ``vmax`` around the previous frame's
solution. Positions in file length units, angles in radians.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .. import _body_kernel as K
from .._rotations_kernel import exp_into, log_into
from ..limits._velocity_kernel import velocity_bounds


@nb.njit(cache=True)
def frame_tasks(sel, pin, eff, anc_all, gp, gr, wp, wr, olen):
    """The engine's task arrays for the effectors k with sel[k]: (idx, eb, ef, er, rw, tp,
    tr, anc, npins, m1), idx the effector index of each task. A pinned effector is a pin
    (first priority), except that the orientation of one with a pinned effector below it
    is a goal (positions win: a foot's mean orientation cannot always hold beside its
    toe's position); the others are goals."""
    soft = np.zeros(sel.shape[0], dtype=np.bool_)  # a pin whose orientation is a goal
    for k in range(sel.shape[0]):
        for j in range(sel.shape[0]):
            if j != k and sel[j] and pin[j] and anc_all[j, eff[k]] and wp[j] > 0.0:
                soft[k] = sel[k] and pin[k] and wp[k] > 0.0 and wr[k] > 0.0
    n = 0
    for k in range(sel.shape[0]):
        if sel[k]:
            n += 2 if soft[k] else 1
    idx = np.empty(n, dtype=np.int64)
    ef = np.empty(n, dtype=np.int64)
    j = 0
    npins = 0
    for first in (True, False):
        for k in range(sel.shape[0]):
            if not sel[k]:
                continue
            flags = (1 if wp[k] > 0.0 else 0) | (2 if wr[k] > 0.0 else 0)
            if soft[k]:
                flags = (flags & 1) if first else (flags & 2)
            elif pin[k] != first:
                flags = 0
            if flags:
                idx[j] = k
                ef[j] = flags
                j += 1
        if first:
            npins = j
    eb, er, rw, tp, tr, anc, m1 = task_rows(idx, ef, npins, eff, anc_all, gp, gr, wp, wr, olen)
    return idx, eb, ef, er, rw, tp, tr, anc, npins, m1


@nb.njit(cache=True)
def task_rows(idx, ef, npins, eff, anc_all, gp, gr, wp, wr, olen):
    """The tasks' bones, first rows, row weights, goals and ancestors, and the pins' rows
    m1, for the tasks on effectors ``idx`` with goal flags ``ef`` (see frame_tasks)."""
    n = idx.shape[0]
    eb = np.empty(n, dtype=np.int64)
    er = np.empty(n, dtype=np.int64)
    tp = np.empty((n, 3))
    tr = np.empty((n, 3, 3))
    anc = np.empty((n, anc_all.shape[1]), dtype=np.uint8)
    rows = 0
    m1 = 0
    for j in range(n):
        k = idx[j]
        eb[j] = eff[k]
        er[j] = rows
        rows += 3 * ((ef[j] & 1) + (ef[j] >> 1))
        if j < npins:
            m1 = rows
        tp[j] = gp[k]
        tr[j] = gr[k]
        anc[j] = anc_all[k]
    rw = np.empty(rows)
    for j in range(n):
        k = idx[j]
        r = er[j]
        if ef[j] & 1:
            rw[r : r + 3] = wp[k]
            r += 3
        if ef[j] & 2:
            rw[r : r + 3] = wr[k] * olen
    return eb, er, rw, tp, tr, anc, m1


@nb.njit(cache=True)
def blend_goals(q, lay, gp, gr, bw, gp2, gr2):
    """Goals of the effectors whose blend weight ``bw`` is in (0, 1): ``bw`` of the way
    from where the pose ``q`` has them to what they hold (positions linearly,
    orientations along one axis); the others keep their goal."""
    ip, fp, kind, eff = lay[0], lay[1], lay[2], lay[8]
    nb_ = ip.shape[0]
    A, G = np.empty((nb_, 3, 3)), np.empty((nb_, 3, 3))
    S, E = np.empty((nb_, 3)), np.empty((nb_, 3))
    K.fk_all(q, ip, fp, kind, A, G, S, E, np.empty((3, 3)), np.empty((q.shape[0], 2)))
    rel = np.empty((3, 3))
    v = np.empty(3)
    for k in range(eff.shape[0]):
        w = bw[k]
        gp2[k] = gp[k]
        gr2[k] = gr[k]
        if w <= 0.0 or w >= 1.0:
            continue
        b = eff[k]
        for i in range(3):
            gp2[k, i] = E[b, i] + w * (gp[k, i] - E[b, i])
        for i in range(3):
            for j in range(3):
                rel[i, j] = gr[k, i, 0] * G[b, j, 0] + gr[k, i, 1] * G[b, j, 1]
                rel[i, j] += gr[k, i, 2] * G[b, j, 2]
        log_into(rel, v)
        v *= w
        exp_into(v, rel)
        for i in range(3):
            for j in range(3):
                t = rel[i, 0] * G[b, 0, j] + rel[i, 1] * G[b, 1, j]
                gr2[k, i, j] = t + rel[i, 2] * G[b, 2, j]


@nb.njit(cache=True)
def solve_one(q, ref, lo, hi, sel, pin, lay, gp, gr, wp, wr, prm, err):
    """One engine solve of the effectors with sel[k] from q (in place) toward their goals
    (gp, gr, weights wp, wr), posture ``ref``; err (2,) <- the largest position and
    orientation error among them. Returns the iterations."""
    ip, fp, kind, cols, col_of_dof, sw, anc_all, olen, eff = lay
    idx, eb, ef, er, rw, tp, tr, anc, npins, m1 = frame_tasks(
        sel, pin, eff, anc_all, gp, gr, wp, wr, olen
    )
    hist = np.empty(int(prm[K.Q_MAXIT]) + 1)
    body, dofs = K.Body(ip, fp, kind), K.Dofs(cols, col_of_dof, lo, hi, sw)
    task = K.Tasks(eb, ef, er, rw, tp, tr, anc, npins, m1, ref)
    _status, it, _err, _ends, _rots, perr, rerr = K.body_solve(q, body, dofs, task, prm, hist)
    err[0] = 0.0
    err[1] = 0.0
    for j in range(idx.shape[0]):
        if ef[j] & 1:
            err[0] = max(err[0], perr[j])
        if ef[j] & 2:
            err[1] = max(err[1], rerr[j])
    return it


@nb.njit(cache=True)
def solve_frames(src, frames, lay, lo, hi, vmax, goals, prm, disp, err, n0, n1):
    """Solve frames[n0:n1] of ``src`` (F, D) in order; see the module docstring.

    A frame right after a solved one starts from that frame's change against the source
    (over the columns) and moves each column at most ``vmax`` (K,) from it; the first
    frame of a run starts from the source. ``goals`` = (gp (N, E, 3), gr (N, E, 3, 3),
    wp, wr (N, E) weights, bw (N, E) blend weights, pin (N, E) bool): the goals at blend
    weight 1 are solved first, then, if some are in (0, 1), those join with goals ``bw``
    of the way from where the first solve left them. Writes disp (N, K) and err (N, 2);
    returns the total iterations."""
    gp, gr, wp, wr, bw, pin = goals
    cols = lay[3]
    nk, ne = cols.shape[0], gp.shape[1]
    q = np.empty(src.shape[1])
    lo_f, hi_f = np.empty(nk), np.empty(nk)
    gp2, gr2 = np.empty((ne, 3)), np.empty((ne, 3, 3))
    full, some = np.empty(ne, dtype=np.bool_), np.empty(ne, dtype=np.bool_)
    held = np.empty(ne, dtype=np.bool_)
    total = 0
    for n in range(n0, n1):
        f = frames[n]
        q[:] = src[f]
        lo_f[:] = lo
        hi_f[:] = hi
        if n > 0 and frames[n - 1] == f - 1:
            for k in range(nk):
                c = cols[k]
                q[c] += disp[n - 1, k]
                lo_f[k], hi_f[k] = velocity_bounds(lo, hi, vmax, k, src[f - 1, c] + disp[n - 1, k])
        partial = False
        for k in range(ne):
            full[k] = bw[n, k] >= 1.0 and (wp[n, k] > 0.0 or wr[n, k] > 0.0)
            some[k] = bw[n, k] > 0.0 and (wp[n, k] > 0.0 or wr[n, k] > 0.0)
            partial = partial or (some[k] and not full[k])
        total += solve_one(
            q, src[f], lo_f, hi_f, full, pin[n], lay, gp[n], gr[n], wp[n], wr[n], prm, err[n]
        )
        if partial:
            # the goals fading in or out are goals, not pins: blended at different weights,
            # a foot's and its toe's goals need not keep the toe's length between them
            for k in range(ne):
                held[k] = pin[n, k] and full[k]
            blend_goals(q, lay, gp[n], gr[n], bw[n], gp2, gr2)
            total += solve_one(
                q, src[f], lo_f, hi_f, some, held, lay, gp2, gr2, wp[n], wr[n], prm, err[n]
            )
        for k in range(nk):
            disp[n, k] = q[cols[k]] - src[f, cols[k]]
        if not math.isfinite(err[n, 0]):
            err[n, 0] = math.inf
    return total

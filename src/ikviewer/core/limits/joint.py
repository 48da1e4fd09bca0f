"""The joint-limit: each moving dof within its range (see ``limits/__init__.py``).

The policy (numpy, at the solve's set-up): :func:`take_limits` and :func:`widen`. Inside
the engine's step (numba): :func:`fix_limits` sets a dof the step would push past a limit
onto it and takes it out of the problem; :func:`set_trial` clamps a line-search trial.
Shapes: ``lo``, ``hi`` (K,) per moving dof, radians (rotations) or file units.
"""

from __future__ import annotations

import numba as nb
import numpy as np


def widen(lo: np.ndarray, hi: np.ndarray, values: np.ndarray):
    """(lo, hi) (K,) each widened to take in ``values`` ((N, K) frames, or (K,) one pose):
    no solve takes a dof further beyond a limit than what it starts from already goes."""
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:  # no frames, or no moving dofs
        return lo, hi
    v = v.reshape(-1, lo.shape[0])
    return np.minimum(lo, v.min(axis=0)), np.maximum(hi, v.max(axis=0))


def take_limits(skeleton, source: np.ndarray, columns: np.ndarray, strict: bool):
    """(lo, hi) (K,) limits of the dofs ``columns`` for solving frames of ``source`` (F, D):
    the ASF limits, each widened to the range the take itself goes through (a real take
    leaves its own limits in nearly every frame; no solve takes a dof further beyond a
    limit than the source goes), or the ASF limits alone with ``strict``."""
    lo = skeleton.limits[columns, 0].copy()
    hi = skeleton.limits[columns, 1].copy()
    if not strict:
        lo, hi = widen(lo, hi, source[:, columns])
    return np.ascontiguousarray(lo), np.ascontiguousarray(hi)


@nb.njit(cache=True)
def set_trial(q, qt, dq, alpha, cols, lo, hi, limits):
    """qt <- q + alpha dq on the moving dofs, clamped into the limits."""
    for c in range(cols.shape[0]):
        v = q[cols[c]] + alpha * dq[c]
        qt[cols[c]] = min(max(v, lo[c]), hi[c]) if limits else v


@nb.njit(cache=True)
def fix_limits(q, J, u, m1e, cols, lo, hi, sw, free, fixed, eres, X):
    """One round of the engine's limited step: each free dof that u (K,) (scaled dofs)
    pushes past a limit is set onto it (fixed), leaves the problem (free, its column of X
    zeroed) and its move is taken out of the errors eres. Returns (changed, reuse: no pin
    row changed)."""
    changed = False
    reuse = True
    for c in range(cols.shape[0]):
        if not free[c]:
            continue
        d = cols[c]
        v = q[d] + sw[c] * u[c]
        if v < lo[c] or v > hi[c]:
            lim = lo[c] if v < lo[c] else hi[c]
            free[c] = 0
            fixed[c] = lim - q[d]
            changed = True
            uf = fixed[c] / sw[c]
            for r in range(eres.shape[0]):
                eres[r] -= J[r, c] * uf
                if r < m1e and J[r, c] != 0.0:
                    reuse = False
            X[:, c] = 0.0
    return changed, reuse

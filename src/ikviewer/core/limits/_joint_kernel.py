"""The joint limit inside the engine's step (numba); the policy is ``joint.py``.

Shapes: ``lo``, ``hi`` (K,) per moving dof, radians (rotations) or file units; ``q``,
``qt`` (D,) poses; ``dq``, ``u`` (K,) steps (``u`` in scaled dofs, ``dq = sw u``).
"""

from __future__ import annotations

import numba as nb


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

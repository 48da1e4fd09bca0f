"""The posture task: each moving dof pulled toward a reference pose (the source frame
in a clip solve, the start pose elsewhere) in what the other tasks leave free, weighted
per dof (see ``tasks/__init__.py``).

Shapes: ``q``, ``qref`` (D,) poses (radians, file units for translations), ``cols``
(K,) the pose index of each moving dof, ``sw`` (K,) its column scale (sqrt weight).
In scaled dofs ``u = dq / s`` the error is ``(q_ref - q) / s`` and the Jacobian the
identity.
"""

from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def posture_pull(q, qref, cols, sw, out):
    """out (K,) <- the posture error in scaled dofs, (qref - q) / s per moving dof."""
    for c in range(cols.shape[0]):
        out[c] = (qref[cols[c]] - q[cols[c]]) / sw[c]


@nb.njit(cache=True)
def posture_merit(q, qref, cols, sw):
    """The squared norm of :func:`posture_pull`'s error."""
    mq = 0.0
    for c in range(cols.shape[0]):
        x = (qref[cols[c]] - q[cols[c]]) / sw[c]
        mq += x * x
    return mq

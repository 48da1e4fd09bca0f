"""The full-body engine's parameter vector (``_body_kernel``'s ``Q_*`` slots) for a
:class:`~ikviewer.core.options.SolverOptions`: plain Python, so that packing a solve
needs no numba (the constants come from the kernel module's interpreted copy while numba
is not loaded: the same source)."""

from __future__ import annotations

import numpy as np

from ._interpreted import kernels
from .options import SolverOptions
from .solver_constants import HISTORY_CHUNK, PIN_TOLERANCE, SIGMA0

K = kernels("_body_kernel")
_METHOD = {"pinv": K.METHOD_PINV, "dls": K.METHOD_DLS, "dls-adaptive": K.METHOD_DLS_ADAPTIVE}


def engine_params(o: SolverOptions, height: float, posture: bool) -> np.ndarray:
    """The engine's parameter vector for options ``o`` on a skeleton of ``height``: every
    length option is a fraction of the height (see :class:`SolverOptions`)."""
    prm = np.zeros(K.Q_SIZE)
    prm[K.Q_EPS] = o.epsilon
    prm[K.Q_AEPS] = o.angle_epsilon
    prm[K.Q_DAMP] = o.damping * height
    prm[K.Q_SIGMA0] = SIGMA0 * height
    prm[K.Q_HEIGHT] = height
    prm[K.Q_CUTOFF] = o.cutoff
    prm[K.Q_METHOD] = _METHOD[o.method]
    prm[K.Q_LIMITS] = 1.0 if o.use_limits else 0.0
    prm[K.Q_MAXANG] = o.max_angle
    prm[K.Q_STRICT] = 1.0 if o.priorities == "strict" else 0.0
    prm[K.Q_PINTOL] = PIN_TOLERANCE * height
    prm[K.Q_PINATOL] = PIN_TOLERANCE
    prm[K.Q_POSTURE] = 1.0 if posture else 0.0
    prm[K.Q_STEP] = o.step
    prm[K.Q_MAXIT] = min(o.max_iterations, HISTORY_CHUNK)
    return prm

"""The joint-limit: each moving dof within its range (see ``limits/__init__.py``).

The policy (numpy, at the solve's set-up; no numba, so that a one-shot command running
ahead-of-time kernels never imports it): :func:`take_limits` and :func:`widen`. Inside
the engine's step (numba, ``_joint_kernel.py``): ``fix_limits`` sets a dof the step
would push past a limit onto it and takes it out of the problem; ``set_trial`` clamps a
line-search trial.
Shapes: ``lo``, ``hi`` (K,) per moving dof, radians (rotations) or file units.
"""

from __future__ import annotations

import numpy as np


def widen(lo: np.ndarray, hi: np.ndarray, values: np.ndarray):
    """(lo, hi) (K,) each widened to take in ``values`` ((N, K) frames, or (K,) one pose):
    no solve takes a dof further beyond a limit than what it starts from already goes."""
    v = np.asarray(values, dtype=np.float64)
    if v.ndim == 1:  # one pose (every full-body solve): no reductions
        return np.minimum(lo, v), np.maximum(hi, v)
    if v.shape[0] == 0:  # no frames
        return lo, hi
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

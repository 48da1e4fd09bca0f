"""The velocity limit: over time, each moving dof moves at most ``vmax`` from one
solved frame to the next, a hard bound inside every frame's solve (pins included) that
narrows the joint range around the previous frame (see ``limits/__init__.py``).

Shapes: ``vmax``, ``lo``, ``hi`` (K,) per moving dof, radians (rotations) or file units
(translations) per frame. The per-frame bounds inside the frame loop (numba) are
``_velocity_kernel.py``.
"""

from __future__ import annotations

import numpy as np

from ..solver_constants import VELOCITY_ANGLE, VELOCITY_FACTOR, VELOCITY_LENGTH


def velocity_limits(skeleton, source: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """(K,) the most each dof of ``columns`` may move from one solved frame to the next:
    VELOCITY_FACTOR x the source's largest step of that dof, plus VELOCITY_ANGLE radians
    (rotations) or VELOCITY_LENGTH x height (translations). ``source`` (F, D)."""
    steps = np.zeros(columns.size)
    if source.shape[0] > 1:
        steps = np.abs(np.diff(source[:, columns], axis=0)).max(axis=0)
    rot = skeleton.rotation_mask[columns]
    extra = np.where(rot, VELOCITY_ANGLE, VELOCITY_LENGTH * skeleton.height())
    return VELOCITY_FACTOR * steps + extra

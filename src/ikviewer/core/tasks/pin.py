"""The pin: a position and/or orientation task (``position.py``, ``orientation.py``) put
in the first priority level and held exactly, to the pin tolerance (see
``tasks/__init__.py``). Its rows come first in the task, ``0 .. m1``; this file says when
pins (and goals) count as met.

Shapes: ``perr``, ``rerr`` (E,) each effector's position (length) and orientation
(radians) error, ``ef`` (E,) its goal flags (bit 0 position, bit 1 orientation).
"""

from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def within(perr, rerr, ef, n, tol, atol):
    """True when each of the first n effectors is within tol (position, length) and atol
    (orientation, radians) of the goals it has (pins are the first ``npins``)."""
    for k in range(n):
        if (ef[k] & 1) and not perr[k] < tol:
            return False
        if (ef[k] & 2) and not rerr[k] < atol:
            return False
    return True

"""The velocity limit inside the clip frame loop (numba); the limit itself is
``velocity.py``. ``lo``, ``hi``, ``vmax`` (K,) per moving dof, radians or file units.
"""

from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def velocity_bounds(lo, hi, vmax, k, prev):
    """(lo, hi) of dof k this frame: its joint range narrowed to ``prev`` (its value in
    the previous solved frame) +- vmax[k]."""
    return max(lo[k], prev - vmax[k]), min(hi[k], prev + vmax[k])

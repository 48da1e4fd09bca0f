"""Numbers as text for the writers: the shortest decimal that reads back bit for bit.

A value kept in radians but written in degrees goes through two roundings (``x * 180/pi``
when written, ``d * pi/180`` when read), which need not give ``x`` back. For each value
the writer looks for the shortest decimal ``d`` whose reading gives exactly ``x`` (the
readers multiply by ``math.pi / 180.0``, as :data:`DEG2RAD`); such a ``d`` exists for
every value that was itself read from a degree file, so ``load(save(x)) == x`` bit for
bit and a second save is byte-identical. A value with no such ``d`` (one computed in
radians, e.g. by IK) is written as the nearest degree value.
"""

from __future__ import annotations

import math

import numpy as np

DEG2RAD = math.pi / 180.0
RAD2DEG = 180.0 / math.pi


def number_text(v: float) -> str:
    """The shortest text that reads back to ``v`` exactly: ``repr`` without a trailing
    ``.0`` (``1``, ``-0``, ``0.1``, ``1e-07``, ``inf``, ``-inf``)."""
    s = repr(float(v))
    return s[:-2] if s.endswith(".0") else s


def texts(values, to_degrees: np.ndarray | bool = False) -> list[str]:
    """Texts of ``values`` (any shape, flattened in C order); where ``to_degrees`` is
    True (a bool or a bool array broadcast to ``values``) the value is in radians and is
    written in degrees such that reading it back as degrees gives the same double."""
    x = np.asarray(values, dtype=np.float64)
    mask = np.broadcast_to(np.asarray(to_degrees, dtype=bool), x.shape).ravel()
    x = x.ravel()
    if not mask.any():
        return [number_text(v) for v in x.tolist()]
    d = np.where(mask, x * RAD2DEG, x)
    miss = np.flatnonzero(mask & (d * DEG2RAD != x) & np.isfinite(x))
    for k in miss.tolist():
        d[k] = _degree_preimage(float(x[k]), float(d[k]))
    out = [number_text(v) for v in d.tolist()]
    for k in np.flatnonzero(mask).tolist():
        if len(out[k]) > 12:  # a shorter decimal may read back the same
            out[k] = number_text(_shortest(float(x[k]), float(d[k])))
    return out


def _degree_preimage(x: float, d: float) -> float:
    """A double within 8 ulps of ``d`` whose product with DEG2RAD is ``x``; else ``d``."""
    lo = hi = d
    for _ in range(8):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
        if hi * DEG2RAD == x:
            return hi
        if lo * DEG2RAD == x:
            return lo
    return d


def _shortest(x: float, d: float) -> float:
    """The double of fewest significant digits that reads back to ``x`` (as ``d`` does
    when it does), else ``d``."""
    if d * DEG2RAD != x:
        return d
    for digits in range(1, 17):
        c = float(f"{d:.{digits}g}")
        if c * DEG2RAD == x:
            return c
    return d

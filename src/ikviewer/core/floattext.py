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


def number_texts(x: np.ndarray) -> list[str]:
    """:func:`number_text` of each value of ``x`` (N,) float64, with ``repr`` run over the
    whole list at once (a third of the time of one call per value)."""
    if not x.size:
        return []
    out = repr(x.tolist())[1:-1].split(", ")
    whole = np.isfinite(x) & (x == np.rint(x)) & (np.abs(x) < 1e16)  # repr ends in ".0"
    for i in np.flatnonzero(whole).tolist():
        out[i] = out[i][:-2]
    return out


def texts(values, to_degrees: np.ndarray | bool = False) -> list[str]:
    """Texts of ``values`` (any shape, flattened in C order); where ``to_degrees`` is
    True (a bool or a bool array broadcast to ``values``) the value is in radians and is
    written in degrees such that reading it back as degrees gives the same double: the
    decimal of fewest digits that does (:func:`exact_decimals`)."""
    x = np.asarray(values, dtype=np.float64)
    mask = np.broadcast_to(np.asarray(to_degrees, dtype=bool), x.shape).ravel()
    x = x.ravel()
    if not mask.any():
        return number_texts(x)
    m, k = exact_decimals(x, mask)
    found = k >= 0
    out = number_texts(np.copysign(m / POW10[np.where(found, k, 0)], x))
    rest = np.flatnonzero(~found)
    for i, text in zip(rest.tolist(), fallback_texts(x[rest], mask[rest]), strict=True):
        out[i] = text
    return out


#: exact powers of ten (10**22 is the last one a double holds exactly)
POW10 = 10.0 ** np.arange(23)
_EXACT_MAX = 2.0**53


def exact_decimals(x: np.ndarray, to_degrees: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each value of ``x`` (N,) the decimal ``m * 10**-k`` of fewest decimals that
    reads back to it exactly (where ``to_degrees``: whose product with ``DEG2RAD`` is the
    value): (m (N,) float64 integers, k (N,) int64), ``k = -1`` where there is none in
    the plain range ``1e-4 <= |text| < 1e15``, ``m < 2**53``, ``k <= 22`` (then
    :func:`other_text` writes it). Each try, ``rint(|d| * 10**k) / 10**k``, is the double
    nearest that decimal (both operands exact, one rounding), so ``repr`` of it is the
    decimal. The compiled writer (``_amc_kernel.decimal_parts``) makes the same tries."""
    a = np.abs(x)
    d = np.where(to_degrees, a * RAD2DEG, a)
    m = np.zeros(x.shape)
    k = np.full(x.shape, -1, dtype=np.int64)
    plain = (d == 0) | ((d >= 1e-4) & (d < 1e15))
    todo = np.flatnonzero(np.isfinite(a) & plain)
    for kk in range(POW10.size):
        if not todo.size:
            break
        mm = np.rint(d[todo] * POW10[kk])
        c = mm / POW10[kk]
        deg = to_degrees[todo]
        raw = np.where(deg, c * DEG2RAD == a[todo], c == a[todo])
        over = mm >= _EXACT_MAX
        hit = raw & ~over & ((c == 0) | ((c >= 1e-4) & (c < 1e15)))
        m[todo[hit]] = mm[hit]
        k[todo[hit]] = kk
        todo = todo[~raw & ~over]
    return m, k


def fallback_text(x: float, to_degrees: bool) -> str:
    """The text of a value :func:`exact_decimals` found none for: in degrees, the 17
    significant digits of the degree value that reads back to ``x`` (or of the nearest
    one), when that is plain; else :func:`other_text`. The compiled writer
    (``_amc_kernel._digits17``) makes the same digits."""
    if to_degrees and math.isfinite(x):
        d = x * RAD2DEG
        if d * DEG2RAD != x:
            d = _degree_preimage(x, d)
        if d != 0 and 1e-4 <= abs(d) < 1e15:
            return f"{d:.17g}"
    return other_text(x, to_degrees)


def fallback_texts(x: np.ndarray, to_degrees: np.ndarray) -> list[str]:
    """:func:`fallback_text` of each value of ``x`` (N,) float64 (``to_degrees`` (N,)
    bool), the degree preimages searched for all at once."""
    x = np.asarray(x, dtype=np.float64)
    deg = np.asarray(to_degrees, dtype=bool) & np.isfinite(x)
    with np.errstate(over="ignore", invalid="ignore"):
        d = np.where(deg, x * RAD2DEG, x)
        todo = deg & (d * DEG2RAD != x)
        lo, hi = d.copy(), d.copy()
        for _ in range(8):  # as _degree_preimage: the upper neighbour first at each step
            if not todo.any():
                break
            hi, lo = np.nextafter(hi, np.inf), np.nextafter(lo, -np.inf)
            for near in (hi, lo):
                hit = todo & (near * DEG2RAD == x)
                d[hit] = near[hit]
                todo &= ~hit
    a = np.abs(d)
    plain = deg & (d != 0) & (a >= 1e-4) & (a < 1e15)
    out = [""] * x.size
    _put(out, plain, map("{:.17g}".format, d[plain].tolist()))
    # the others as other_text makes them: radians as they are, degrees as the degree
    # value found (its shortest reading-back form when that text is long)
    rad = ~plain & ~np.asarray(to_degrees, dtype=bool)
    _put(out, rad, number_texts(x[rad]))
    rest = np.flatnonzero(~plain & ~rad)
    for i, text in zip(rest.tolist(), number_texts(d[rest]), strict=True):
        out[i] = number_text(_shortest(float(x[i]), float(d[i]))) if len(text) > 12 else text
    return out


def _put(out: list[str], where: np.ndarray, texts) -> None:
    """``out[i] = text`` for each True ``where[i]``, the texts in order."""
    for i, text in zip(np.flatnonzero(where).tolist(), texts, strict=False):
        out[i] = text


def other_text(x: float, to_degrees: bool) -> str:
    """The text of a value outside :func:`exact_decimals`' plain range (or of one whose
    degrees no short decimal reads back to: the nearest degree value)."""
    if not to_degrees:
        return number_text(x)
    d = x * RAD2DEG
    if math.isfinite(x) and d * DEG2RAD != x:
        d = _degree_preimage(x, d)
    text = number_text(d)
    return number_text(_shortest(x, d)) if len(text) > 12 else text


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

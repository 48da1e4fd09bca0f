"""A compiled number scanner for the BVH MOTION section (numba).

It reads whitespace-separated decimal numbers into a float64 array, correctly rounded as
Python's ``float`` would: up to 15 significant digits and powers of ten up to 1e22 exactly
by one multiplication or division of exact doubles; otherwise (16 to 18 digits: the shortest
text of a double has up to 17; or exponents down to 1e-300) by a double-double division whose
rounding is decided unless the value lies within 1e-7 ulp of a rounding boundary. Those rare
tokens, and longer or huge ones, are returned to the caller to be read with ``float``; a
token that is not a number stops the scan.
"""

from __future__ import annotations

import numba as nb
import numpy as np

_POW10 = np.array([10.0**k for k in range(23)])
_MAX_K = 300
# 10**k as a double-double hi + lo (lo: the rounding error of hi, itself rounded)
_POW10_HI = np.array([float(10**k) for k in range(_MAX_K + 1)])
_POW10_LO = np.array([float(10**k - int(float(10**k))) for k in range(_MAX_K + 1)])
_TWO53 = 2**53
_MAX_W = 10**18
_SPLIT = 134217729.0  # 2**27 + 1


@nb.njit(cache=True, inline="always")
def _is_space(c):
    return c == 32 or c == 10 or c == 9 or c == 13  # space, LF, tab, CR


@nb.njit(cache=True, inline="always")
def _two_prod(a, b):
    """(p, e) with p = fl(a * b) and a * b = p + e exactly (Dekker)."""
    p = a * b
    t = _SPLIT * a
    ah = t - (t - a)
    al = a - ah
    t = _SPLIT * b
    bh = t - (t - b)
    bl = b - bh
    e = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    return p, e


@nb.njit(cache=True)
def _divide(w, k, hi, lo):
    """(w / 10**k correctly rounded, ok) for 0 < w < 10**18 and 0 < k <= 300; ok is False
    where the rounding is too close to call (or the result is not a normal double)."""
    wh = float(w)
    wl = float(w - np.int64(wh))
    p10 = hi[k]
    q0 = wh / p10
    if q0 < 1e-290:
        return 0.0, False
    ph, pl = _two_prod(q0, p10)
    d = ((((wh - ph) - pl) + wl) - q0 * lo[k]) / p10
    # d is exact to ~1e-16 ulp of q0: the rounding of q0 + d is decided unless moving d by
    # ~1e-7 ulp changes it
    margin = q0 * 1e-23
    v = q0 + d
    if q0 + (d + margin) != v or q0 + (d - margin) != v:
        return 0.0, False
    return v, True


@nb.njit(cache=True, inline="always")
def _number(buf, pos, pow10, hi, lo):
    """(value, status, end) of the token at ``pos`` (it ends at ``end``, the next blank):
    status 0 ok, 1 hard (use float()), 2 not a decimal number."""
    end = buf.shape[0]
    neg = False
    if buf[pos] == 45 or buf[pos] == 43:  # - +
        neg = buf[pos] == 45
        pos += 1
    w = np.int64(0)
    digits = 0
    sig = 0
    exp10 = 0
    while pos < end and 48 <= buf[pos] <= 57:
        if sig < 19:
            w = w * 10 + (buf[pos] - 48)
            if w:
                sig += 1
        else:
            exp10 += 1
            sig += 1
        digits += 1
        pos += 1
    if pos < end and buf[pos] == 46:  # .
        pos += 1
        while pos < end and 48 <= buf[pos] <= 57:
            if sig < 19:
                w = w * 10 + (buf[pos] - 48)
                exp10 -= 1
                if w:
                    sig += 1
            else:
                sig += 1
            digits += 1
            pos += 1
    if digits == 0:
        return 0.0, 2, pos
    if pos < end and (buf[pos] == 101 or buf[pos] == 69):  # e E
        pos += 1
        eneg = False
        if pos < end and (buf[pos] == 45 or buf[pos] == 43):
            eneg = buf[pos] == 45
            pos += 1
        e = 0
        ed = 0
        while pos < end and 48 <= buf[pos] <= 57:
            if e < 100000:
                e = e * 10 + (buf[pos] - 48)
            ed += 1
            pos += 1
        if ed == 0:
            return 0.0, 2, pos
        exp10 += -e if eneg else e
    if pos < end and not _is_space(buf[pos]):
        return 0.0, 2, pos
    v, status = _compose(w, sig, exp10, hi, lo, pow10)
    return (-v if neg else v), status, pos


@nb.njit(cache=True, inline="always")
def _compose(w, sig, exp10, hi, lo, pow10):
    """(w * 10**exp10, status) for the digits ``w`` (``sig`` significant ones): status 0
    ok, 1 hard (use float())."""
    if w == 0:
        return 0.0, 0
    if sig > 18 or w >= _MAX_W:
        return 0.0, 1
    if w <= _TWO53 and 0 <= exp10 <= 22:
        return float(w) * pow10[exp10], 0
    if w <= _TWO53 and -22 <= exp10 < 0:
        return float(w) / pow10[-exp10], 0
    if exp10 == 0:
        return float(w), 0
    if -_MAX_K <= exp10 < 0:
        v, ok = _divide(w, -exp10, hi, lo)
        return v, (0 if ok else 1)
    return 0.0, 1


@nb.njit(cache=True)
def scan_numbers(buf, out, hard, width=0):
    """Read the numbers of ``buf`` (uint8) into ``out`` (float64, capacity N), ``width``
    numbers on each line that is not blank (LF, CR or CRLF line ends, as ``str.splitlines``;
    ``width`` 0: any number per line).

    ``hard`` (N, 2) int64 receives (index, byte start) of tokens left for ``float()``.
    Returns (count, hard count, status): status 0 ok, 1 too many numbers for ``out``,
    2 a token that is not a number (count = its index), 3 a line without ``width``
    numbers."""
    n = buf.shape[0]
    pos = 0
    k = 0
    nh = 0
    on_line = 0
    while True:
        while pos < n and _is_space(buf[pos]):
            if buf[pos] == 10 or buf[pos] == 13:
                if on_line != 0 and on_line != width and width > 0:
                    return k, nh, 3
                on_line = 0
            pos += 1
        if pos >= n:
            if on_line != 0 and on_line != width and width > 0:
                return k, nh, 3
            return k, nh, 0
        start = pos
        if k >= out.shape[0]:
            return k, nh, 1
        v, status, pos = _number(buf, start, _POW10, _POW10_HI, _POW10_LO)
        if status == 2:
            return k, nh, 2
        if status == 1:
            hard[nh, 0] = k
            hard[nh, 1] = start
            nh += 1
        out[k] = v
        k += 1
        on_line += 1

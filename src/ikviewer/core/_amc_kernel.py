"""A compiled scanner for the usual AMC body (numba).

It reads frames whose bones come in one fixed order, one bone per line, and parses the
numbers itself. Numbers it cannot convert exactly as Python's ``float`` would (more than
15 significant digits, exponents beyond 1e22, ``inf``/``nan``) and any other surprise make it
give up, and the careful reader takes over, so results never differ between the two.
"""

from __future__ import annotations

import numba as nb
import numpy as np

_POW10 = np.array([10.0**k for k in range(23)])
_MAX_MANTISSA = 10**15


@nb.njit(cache=True, inline="always")
def _is_blank(c):
    return c == 32 or c == 9 or c == 13  # space, tab, CR


@nb.njit(cache=True)
def _skip_blank(buf, pos):
    n = buf.shape[0]
    while pos < n and _is_blank(buf[pos]):
        pos += 1
    return pos


@nb.njit(cache=True)
def _skip_space(buf, pos):
    n = buf.shape[0]
    while pos < n and (_is_blank(buf[pos]) or buf[pos] == 10):
        pos += 1
    return pos


@nb.njit(cache=True)
def _number(buf, pos, pow10):
    """(value, new position, ok) for the number at ``pos``."""
    n = buf.shape[0]
    neg = False
    if pos < n and (buf[pos] == 45 or buf[pos] == 43):  # - +
        neg = buf[pos] == 45
        pos += 1
    m = 0
    digits = 0
    exp10 = 0
    while pos < n and 48 <= buf[pos] <= 57:
        m = m * 10 + (buf[pos] - 48)
        digits += 1
        if m >= _MAX_MANTISSA:
            return 0.0, pos, False
        pos += 1
    if pos < n and buf[pos] == 46:  # .
        pos += 1
        while pos < n and 48 <= buf[pos] <= 57:
            m = m * 10 + (buf[pos] - 48)
            digits += 1
            exp10 -= 1
            if m >= _MAX_MANTISSA:
                return 0.0, pos, False
            pos += 1
    if digits == 0:
        return 0.0, pos, False
    if pos < n and (buf[pos] == 101 or buf[pos] == 69):  # e E
        pos += 1
        eneg = False
        if pos < n and (buf[pos] == 45 or buf[pos] == 43):
            eneg = buf[pos] == 45
            pos += 1
        e = 0
        ed = 0
        while pos < n and 48 <= buf[pos] <= 57:
            e = e * 10 + (buf[pos] - 48)
            ed += 1
            if e > 400:
                return 0.0, pos, False
            pos += 1
        if ed == 0:
            return 0.0, pos, False
        exp10 += -e if eneg else e
    if pos < n and not (_is_blank(buf[pos]) or buf[pos] == 10):
        return 0.0, pos, False
    if m == 0:
        v = 0.0
    elif exp10 >= 0:
        if exp10 > 22:
            return 0.0, pos, False
        v = float(m) * pow10[exp10]  # both exact: one rounding, as strtod
    else:
        if -exp10 > 22:
            return 0.0, pos, False
        v = float(m) / pow10[-exp10]
    return (-v if neg else v), pos, True


@nb.njit(cache=True)
def scan_frames(buf, names, name_off, counts, cols, out, nums):
    """Parse frames of the fixed layout into ``out`` (F_max, D) and ``nums`` (F_max,).

    ``names``/``name_off``: the bone names of one frame, in order, as bytes and offsets;
    ``counts``: values per bone; ``cols``: the pose column of each value, in file order.
    Returns the number of frames read, or -1 when the body is not of this layout.
    """
    n = buf.shape[0]
    nbones = counts.shape[0]
    pos = _skip_space(buf, 0)
    f = 0
    while pos < n:
        if f >= nums.shape[0]:
            return -1
        v = 0
        nd = 0
        while pos < n and 48 <= buf[pos] <= 57:
            v = v * 10 + (buf[pos] - 48)
            nd += 1
            pos += 1
        pos = _skip_blank(buf, pos)
        if nd == 0 or nd > 15 or (pos < n and buf[pos] != 10):
            return -1
        nums[f] = v
        c = 0
        for b in range(nbones):
            pos = _skip_space(buf, pos)
            s0 = name_off[b]
            ln = name_off[b + 1] - s0
            if pos + ln > n:
                return -1
            for j in range(ln):
                if buf[pos + j] != names[s0 + j]:
                    return -1
            pos += ln
            if pos < n and not _is_blank(buf[pos]) and buf[pos] != 10:
                return -1
            for _ in range(counts[b]):
                pos = _skip_blank(buf, pos)
                x, pos, ok = _number(buf, pos, _POW10)
                if not ok:
                    return -1
                out[f, cols[c]] = x
                c += 1
            pos = _skip_blank(buf, pos)
            if pos < n and buf[pos] != 10:
                return -1
        f += 1
        pos = _skip_space(buf, pos)
    return f

"""A compiled scanner for the usual AMC body (numba).

It reads frames whose bones come in one fixed order, one bone per line, and parses the
numbers itself. Numbers it cannot convert exactly as Python's ``float`` would (more than
15 significant digits, exponents beyond 1e22, ``inf``/``nan``) and any other surprise make it
give up, and the careful reader takes over, so results never differ between the two.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._bvh_kernel import _two_prod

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


# ----- writing ------------------------------------------------------------------------
_DEG2RAD = np.pi / 180.0
_RAD2DEG = 180.0 / np.pi
_EXACT_MAX = 2.0**53


@nb.njit(cache=True)
def decimal_parts(values, deg, m, k):
    """The text of each value as a decimal ``m * 10**-k``: (F, D) int64 ``m`` and ``k``;
    ``k = -1`` where the Python writer must make it (``floattext.fallback_text``). Returns
    how many those are. The same choice as ``floattext.texts``, value for value: the
    decimal of fewest decimals that reads back to the value (``deg[col]``: whose product
    with pi/180 does) with ``m < 2**53``; else, in degrees, the 17 significant digits of
    the degree value that reads back to it (or of the nearest one)."""
    nf, nd = values.shape
    bad = 0
    for f in range(nf):
        for j in range(nd):
            x = values[f, j]
            mm, kk = _exact_decimal(x, deg[j])
            if kk < 0 and deg[j] and np.isfinite(x):
                mm, kk = _digits17(_degree_preimage(x))
            m[f, j] = mm
            k[f, j] = kk
            if kk < 0:
                bad += 1
    return bad


@nb.njit(cache=True)
def _exact_decimal(x, deg):
    a = abs(x)
    if not np.isfinite(a):
        return 0, -1
    d = a * _RAD2DEG if deg else a
    if not _plain(d):
        return 0, -1
    for kk in range(23):
        s = _POW10[kk]
        mm = np.rint(d * s)
        if mm >= _EXACT_MAX:
            return 0, -1
        c = mm / s
        if (c * _DEG2RAD == a) if deg else (c == a):
            if not _plain(c):
                return 0, -1
            return np.int64(mm), kk
    return 0, -1


@nb.njit(cache=True, inline="always")
def _plain(d):
    """|d| is 0 or in [1e-4, 1e15): written without an exponent."""
    return d == 0.0 or 1e-4 <= abs(d) < 1e15


@nb.njit(cache=True)
def _degree_preimage(x):
    """As ``floattext._degree_preimage(x, x * 180 / pi)``: a double within 8 ulps of the
    degree value whose product with pi/180 is ``x``, else the degree value."""
    d = x * _RAD2DEG
    if d * _DEG2RAD == x:
        return d
    lo = d
    hi = d
    for _ in range(8):
        lo = np.nextafter(lo, -np.inf)
        hi = np.nextafter(hi, np.inf)
        if hi * _DEG2RAD == x:
            return hi
        if lo * _DEG2RAD == x:
            return lo
    return d


@nb.njit(cache=True)
def _digits17(d):
    """(m, k): ``d`` rounded to 17 significant digits (half to even, as ``%.17g``) as
    ``m * 10**-k``, trailing zeros dropped; k = -1 unless ``d`` is plain and non-zero."""
    a = abs(d)
    if a == 0.0 or not _plain(a):
        return 0, -1
    k = 16 - int(np.floor(np.log10(a)))
    for _ in range(3):  # log10 may be one off near a power of ten
        if k < 0 or k > 22:
            return 0, -1
        p, e = _two_prod(a, _POW10[k])  # a * 10**k = p + e exactly; p >= 1e16 > 2**53
        m = np.int64(p) + np.int64(np.rint(e))  # p is an even integer: ties go to even
        if m >= 10**17:
            k -= 1
        elif m < 10**16:
            k += 1
        else:
            while k > 0 and m % 10 == 0:
                m //= 10
                k -= 1
            return m, k
    return 0, -1


@nb.njit(cache=True)
def _put_int(out, p, v):
    """Write the decimal digits of ``v`` >= 0 at ``p``; returns the new position."""
    tmp = np.empty(20, np.uint8)
    n = 0
    while True:
        tmp[n] = 48 + v % 10
        v //= 10
        n += 1
        if v == 0:
            break
    for i in range(n - 1, -1, -1):
        out[p] = tmp[i]
        p += 1
    return p


@nb.njit(cache=True)
def _put_decimal(out, p, neg, m, k):
    """``[-]digits`` of ``m`` with a point before its last ``k`` digits (at least one
    digit before it): the text ``repr`` gives the double nearest ``m * 10**-k``, without
    a trailing ``.0``."""
    tmp = np.empty(24, np.uint8)
    n = 0
    while m > 0 or n <= k:
        tmp[n] = 48 + m % 10
        m //= 10
        n += 1
    if neg:
        out[p] = 45
        p += 1
    for i in range(n - 1, -1, -1):
        out[p] = tmp[i]
        p += 1
        if i == k and k > 0:
            out[p] = 46
            p += 1
    return p


@nb.njit(cache=True)
def write_frames(values, m, k, slot, extra, extra_off, cols, counts, names, name_off, nums, out):
    """The AMC frames as text into ``out`` (uint8, large enough); returns its length.

    Per frame: the number ``nums[f]``, then a line per bone: its name (``names`` bytes,
    ``name_off`` offsets) and its ``counts[b]`` values, pose columns ``cols`` in order.
    A value with ``k >= 0`` is written from its decimal parts; one with ``k < 0`` is
    copied from ``extra`` (its text at ``slot[f, col]``, offsets ``extra_off``)."""
    p = 0
    nb_ = counts.shape[0]
    for f in range(values.shape[0]):
        v = nums[f]
        if v < 0:
            out[p] = 45
            p += 1
            v = -v
        p = _put_int(out, p, v)
        out[p] = 10
        p += 1
        c = 0
        for b in range(nb_):
            for i in range(name_off[b], name_off[b + 1]):
                out[p] = names[i]
                p += 1
            for _ in range(counts[b]):
                col = cols[c]
                c += 1
                out[p] = 32
                p += 1
                kk = k[f, col]
                if kk >= 0:
                    x = values[f, col]
                    neg = math.copysign(1.0, x) < 0.0
                    p = _put_decimal(out, p, neg, m[f, col], kk)
                else:
                    s = slot[f, col]
                    for i in range(extra_off[s], extra_off[s + 1]):
                        out[p] = extra[i]
                        p += 1
            out[p] = 10
            p += 1
    return p

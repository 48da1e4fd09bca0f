"""Decimal number tokens to doubles in bulk (numpy): the same doubles as Python's
``float()``, which is correctly rounded.

``float(str)`` costs ~0.2 us a token, most of it per call; a take of 170,000 numbers spends
~40 ms there. Here all the tokens of a text are converted with whole-array operations. A
token ``[+-] digits [. digits] [e [+-] digits]`` whose digits (dot removed) make an integer
``m < 2**53`` and whose decimal exponent ``t`` has ``|t| <= 22`` is ``m * 10**t`` or
``m / 10**-t``: both operands are exact doubles, so the one rounding of that product or
quotient is the correctly rounded value (Clinger's fast path; no digits but zeros give 0
for any exponent). The 16 characters before each token's end are read as two 64-bit words
of byte codes (:func:`codes`: a digit's value, or a flag bit for the other characters),
tested a byte at a time with word arithmetic and summed up eight digits at a time
(products by 10 * 256 + 1, 100 * 65536 + 1 and 10000 * 2**32 + 1 pair the digits up).
Longer tokens and those outside that range go through ``float()`` one by one.
"""

from __future__ import annotations

import re

import numpy as np

#: byte codes (:func:`codes`): a digit is its value; the other characters of numbers are
#: one flag bit; WORD (other printable ASCII), BAD (``#``, other control characters,
#: non-ASCII), BLANK (space, tab) and LF (LF and CR) have the OTHER bit (the last two are
#: the highest codes: a token is a run of codes below BLANK)
DOT, SIGN, EXP, OTHER = 0x10, 0x20, 0x40, 0x80
WORD, BAD, BLANK, LF = OTHER | 4, OTHER | 8, 0xFE, 0xFF
_CODE = bytearray([BAD] * 256)
_CODE[33:127] = bytes([WORD]) * 94
_CODE[48:58] = bytes(range(10))
for _c, _k in ((".", DOT), ("+", SIGN), ("-", SIGN), ("e", EXP), ("E", EXP), ("#", BAD)):
    _CODE[ord(_c)] = _k
for _c in " \t":
    _CODE[ord(_c)] = BLANK
_CODE[10] = _CODE[13] = LF
_CODE = bytes(_CODE)
_DECIMAL = re.compile(rb"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")

_U = np.uint64
_WIDTH = 16  # characters read from the two words
_FULL = (1 << 64) - 1
_BYTES = _U(0x0101010101010101)
_LOW = _U(0x0F0F0F0F0F0F0F0F)


def _last(n: int) -> int:
    """The mask of a little-endian word's last ``n`` (0-8) bytes (its last characters)."""
    return (_FULL << (8 * (8 - n))) & _FULL if n else 0


#: masks of the last n characters of a window of two words, n = 0..16 (first, second word)
_KEEP0 = np.array([_last(max(n - 8, 0)) for n in range(17)], dtype=_U)
_KEEP1 = np.array([_last(min(n, 8)) for n in range(17)], dtype=_U)
_POW10 = 10.0 ** np.arange(23)
_IPOW10 = np.array([10**k for k in range(17)], dtype=_U)


def codes(text: bytes) -> bytes:
    """The code of each byte of ``text`` (see DOT...BAD above)."""
    return text.translate(_CODE)


def tokens(code: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """(starts, ends) (T,) int64 of the runs of codes below BLANK, and the number of line
    ends (LF codes) before the last token's end."""
    inside = np.zeros(code.size + 2, dtype=bool)
    np.less(code, BLANK, out=inside[1:-1])
    edges = np.flatnonzero(inside[1:] != inside[:-1])
    starts, ends = edges[0::2], edges[1::2]
    last = int(ends[-1]) if ends.size else 0
    line_ends = np.equal(code[:last], LF, out=inside[:last])
    return starts, ends, int(np.count_nonzero(line_ends))


class Windows:
    """The 16 codes before any position of the codes from ``offset`` on in ``padded``
    (uint8) as two uint64 words (the first code in the lowest byte of the first word);
    ``padded`` must have 16 codes before ``offset`` and 8 after the last position read."""

    def __init__(self, padded: np.ndarray, offset: int = _WIDTH):
        size = padded.size - offset - 7
        base = offset - _WIDTH
        self._first = np.ndarray(
            buffer=padded, dtype="<u8", shape=(size,), strides=(1,), offset=base
        )
        self._second = np.ndarray(
            buffer=padded, dtype="<u8", shape=(size,), strides=(1,), offset=base + 8
        )

    def before(self, ends: np.ndarray, lengths: np.ndarray):
        """(first words, second words, their masks) (T,) uint64 each: the codes before
        each of ``ends``, all but the last ``lengths`` (at most 16) of them zeroed."""
        k0, k1 = _KEEP0[lengths], _KEEP1[lengths]
        return self._first[ends] & k0, self._second[ends] & k1, k0, k1

    def second(self, ends: np.ndarray) -> np.ndarray:
        """(T,) uint64: the 8 codes before each of ``ends``."""
        return self._second[ends]


def _bytes(flag: int) -> np.uint64:
    return _U(flag * 0x0101010101010101)


#: tokens converted at a time: their arrays (~128 kB) stay in the core's cache and are
#: reused from one block to the next instead of being new memory each time
BLOCK = 16384
#: by the place of a one-word token's dot (0-7; 8: no dot): the digits after it; what
#: the digits read with the dot as a 0 are divided by to give those before the dot; and
#: what those, times the power, are to take off (the dot's 0 removed:
#: m - 9 * (m // 10**(f+1)) * 10**f)
_FRAC = np.array([7 - p for p in range(8)] + [0], dtype=np.int64)
_HIGH = np.array([10 ** (8 - p) for p in range(8)] + [1 << 63], dtype=_U)
_NINES = np.array([9 * 10 ** (7 - p) for p in range(8)] + [0], dtype=_U)
_SCALE = 10.0**_FRAC


def decimals(win: Windows, raw: np.ndarray, starts: np.ndarray, ends: np.ndarray):
    """Values (T,) float64 of the tokens ``[starts, ends)`` (of the codes ``win`` reads,
    :func:`codes` of the bytes ``raw`` (N,) uint8), or None when one is not a decimal
    (``1.2.3``, ``-``, ``1e``, ``e5``, ``1x``). Values may be infinite (``1e999``), as
    from float(). Tokens of at most 8 characters without an exponent (most) are read from
    one word, a block at a time; the others all at once from two (:func:`_long`)."""
    out = np.empty(starts.size)
    longs = []
    for i in range(0, starts.size, BLOCK):
        long = _short(win, starts[i : i + BLOCK], ends[i : i + BLOCK], out[i : i + BLOCK])
        if long is None:
            return None
        longs.append(long + i)
    long = np.concatenate(longs) if longs else np.zeros(0, dtype=np.int64)
    if long.size:
        got = _long(win, raw, starts[long], ends[long])
        if got is None:
            return None
        out[long] = got
    np.negative(out, out=out, where=raw[starts] == 45)
    return out


def _short(win: Windows, starts: np.ndarray, ends: np.ndarray, out: np.ndarray):
    """Write the values (without signs) of the tokens ``[starts, ends)`` that are at most
    8 characters long into ``out``; return the indices of the others (longer, or with an
    exponent letter), or None when one is not ``[+-] digits [. digits]`` with a digit."""
    length = ends - starts
    n = np.minimum(length, 8)
    keep = _KEEP1[n]
    w = win.second(ends) & keep
    long = np.flatnonzero((length > 8) | ((w & _bytes(EXP)) != 0))
    bad, m, place = _word(w, keep, n)
    bad[long] = False
    if np.any(bad):
        return None
    np.divide(m, _SCALE[place], out=out)
    return long


def _word(w, keep, n):
    """(whether the token is not ``[+-] digits [. digits]`` with a digit, m: its digits
    with the dot removed (T,) uint64, the dot's place (8 for none)) of one-word tokens:
    their last ``n`` (at most 8) codes ``w`` (mask ``keep``)."""
    d = w & _bytes(DOT)
    bad = (w & _bytes(OTHER)) | (w & (keep << _U(8)) & _bytes(SIGN))  # or a late sign
    bad = (bad != 0) | (np.bitwise_count(d) > 1)
    bad |= n <= np.bitwise_count(w & _bytes(DOT | SIGN))  # no digit
    m = _eight_digits(w & _LOW)
    place = np.bitwise_count(d - _U(1)) >> 3  # the dot's place, 8 for none
    m -= (m // _HIGH[place]) * _NINES[place]
    return bad, m, place


def _long(win: Windows, raw: np.ndarray, starts: np.ndarray, ends: np.ndarray):
    """Values (without their signs) of tokens of more characters or an exponent: the
    exponent from the last word, a mantissa of up to 8 characters from one word, a
    longer one from two; those of more than 16 characters before the exponent or outside
    Clinger's range by ``float()``; or None when one is not a decimal."""
    length = ends - starts
    n = np.minimum(length, _WIDTH)
    w0, w1, k0, k1 = win.before(ends, n)
    slow = np.flatnonzero(length > _WIDTH)
    w0[slow] = w1[slow] = 0  # read by float() below
    if np.any((w0 | w1) & _bytes(OTHER)):
        return None
    m = np.zeros(ends.size, dtype=_U)
    t = np.zeros(ends.size, dtype=np.int64)  # the decimal exponent
    two = np.ones(ends.size, dtype=bool)  # the mantissa read from two words
    k = np.flatnonzero((w0 | w1) & _bytes(EXP))
    if k.size:
        got = _exponents(w0[k], w1[k], raw, ends[k])
        if got is None:
            return None
        after, t[k], long_exp = got
        slow = np.concatenate((slow, k[long_exp]))
        n[k] -= after + 1
        mend = ends[k] - after - 1
        one = n[k] <= 8
        if one.any():
            ko, keep = k[one], _KEEP1[n[k[one]]]
            bad, m[ko], place = _word(win.second(mend[one]) & keep, keep, n[ko])
            if np.any(bad):
                return None
            t[ko] -= _FRAC[place]
            two[ko] = False
        kt = k[~one]
        w0[kt], w1[kt], k0[kt], k1[kt] = win.before(mend[~one], n[kt])
    r = np.flatnonzero(two)
    mr, frac = _mantissas(w0[r], w1[r], k0[r], k1[r], n[r])
    if mr is None:
        return None
    m[r] = mr
    t[r] -= frac
    values = m.astype(np.float64)
    big = (m >= _U(2**53)) | ((np.abs(t) > 22) & (m != 0))
    _scale(values, t)
    for i in np.concatenate((slow, np.flatnonzero(big))).tolist():
        text = raw[starts[i] : ends[i]].tobytes()
        if _DECIMAL.fullmatch(text) is None:
            return None
        values[i] = float(text.lstrip(b"+-"))  # (the sign is set by the caller)
    return values


def digits_only(win: Windows, starts: np.ndarray, ends: np.ndarray) -> bool:
    """Whether every token ``[starts, ends)`` is 1 to 15 ASCII digits."""
    length = ends - starts
    if np.any((length < 1) | (length > 15)):
        return False
    w0, w1, _, _ = win.before(ends, length)
    return not np.any((w0 | w1) & _U(0xF0F0F0F0F0F0F0F0))


def _bit_place(f0: np.ndarray, f1: np.ndarray) -> np.ndarray:
    """The character place (0-15) of the one flag bit in the words ``f0``, ``f1`` (T,)
    (where neither has one: 0)."""
    bit = np.where(f1 != 0, 64 + np.bitwise_count(f1 - _U(1)), np.bitwise_count(f0 - _U(1)))
    return (bit // 8).astype(np.int64)


def _exponents(w0, w1, raw, ends):
    """For tokens with an exponent letter (their words): (the characters after the
    letter, the exponent, whether it has more than 8 characters (read by float())), or
    None when a token has two letters or a bad exponent (``1e``, ``1e+``, ``1e5.0``,
    ``1e-+5``)."""
    e0, e1 = w0 & _bytes(EXP), w1 & _bytes(EXP)
    if np.any((e0 & (e0 - _U(1))) | (e1 & (e1 - _U(1))) | (e0 & -(e1 != 0).astype(_U))):
        return None  # two letters
    after = 15 - _bit_place(e0, e1)
    shown = np.minimum(after, 8)
    part = w1 & _KEEP1[shown]
    signs = part & _bytes(SIGN)
    first = np.where(shown > 0, _U(SIGN) << (_U(8) * (8 - shown).astype(_U)), _U(0))
    bad = (part & _bytes(DOT)) | (signs & ~first)  # a dot, or a sign not first
    signed = signs != 0
    if np.any(bad) or np.any(after <= signed):  # (and "no digits")
        return None
    e = _eight_digits(part & _LOW).astype(np.int64)
    neg = signed & (raw[ends - after] == 45)
    return after, np.where(neg, -e, e), after > 8


def _mantissas(w0, w1, k0, k1, n):
    """(m (T,) uint64: the digits of the last ``n`` characters of the words ``w0``,
    ``w1`` (T,) (masks ``k0``, ``k1``), dot removed; the digits after the dot (T,)
    int64), or (None, None) unless every token is ``[+-] digits [. digits]`` with a
    digit. A dot reads as a 0 digit first; the digits before it are then shifted down a
    place."""
    sign, dot = _bytes(SIGN), _bytes(DOT)
    # a sign after the first character (the mask of all but the first: one byte up)
    late = (w0 & (k0 << _U(8)) | w1 & ((k1 << _U(8)) | (k0 >> _U(56)))) & sign
    d0, d1 = w0 & dot, w1 & dot
    dots = np.bitwise_count(d0) + np.bitwise_count(d1)
    signs = np.bitwise_count((w0 | w1) & sign)
    if np.any(late) or np.any(dots > 1) or np.any(n <= dots + signs):
        return None, None  # a late sign, two dots, or no digit
    has = dots != 0
    m = _eight_digits(w0 & _LOW) * _U(10**8) + _eight_digits(w1 & _LOW)
    frac = np.where(has, 15 - _bit_place(d0, d1), 0)
    r = m % _IPOW10[frac]
    m = np.where(has, (m - r) // _U(10) + r, m)
    return m, frac


def _eight_digits(w: np.ndarray) -> np.ndarray:
    """The integers of words of eight digit values (0-9 a byte, the first digit in the
    lowest byte): pairs, then fours, then eights (unsigned products wrap, as meant)."""
    w = ((w * _U(2561)) >> _U(8)) & _U(0x00FF00FF00FF00FF)
    w = ((w * _U(6553601)) >> _U(16)) & _U(0x0000FFFF0000FFFF)
    return (w * _U(42949672960001)) >> _U(32)


def _scale(x: np.ndarray, t: np.ndarray) -> None:
    """``x *= 10**t`` with one rounding where ``x < 2**53`` and ``|t| <= 22``."""
    x /= _POW10[np.clip(-t, 0, 22)]
    up = np.flatnonzero(t > 0)
    x[up] *= _POW10[np.minimum(t[up], 22)]

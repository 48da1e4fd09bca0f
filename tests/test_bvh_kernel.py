"""The compiled BVH number scanner reads every number exactly as Python's float does."""

from __future__ import annotations

import numpy as np

from ikviewer.core._bvh_kernel import scan_numbers


def _scan(tokens: list[str], sep: str = " ") -> np.ndarray:
    body = sep.join(tokens)
    buf = np.frombuffer(body.encode(), dtype=np.uint8)
    out = np.empty(len(tokens))
    hard = np.empty((len(tokens), 2), dtype=np.int64)
    count, n_hard, status = scan_numbers(buf, out, hard)
    assert (count, status) == (len(tokens), 0)
    for k, start in hard[:n_hard].tolist():  # left for float(), as the reader does
        out[k] = float(body[start:].split(None, 1)[0])
    return out


def test_numbers_read_bit_for_bit_as_float_does():
    rng = np.random.default_rng(7)
    vals = np.concatenate(
        [
            rng.uniform(-360, 360, 40000),
            rng.normal(0, 1e-3, 10000),
            10 ** rng.uniform(-300, 15, 20000) * rng.choice([-1, 1], 20000),
        ]
    )
    tokens = [repr(float(v)) for v in vals]  # the shortest text: up to 17 digits
    tokens += [f"{v:.6f}" for v in vals[:20000]] + [f"{v:.18g}" for v in vals[:20000]]
    tokens += [f"{v:.16e}" for v in vals[:20000]]
    tokens += ["0", "-0", "+5", ".5", "5.", "1e5", "1E-3", "00012.500", "9007199254740993"]
    tokens += ["123456789012345678", "1234567890123456789012", "0.5e-320", "1e308", "-0.0"]
    got = _scan(tokens, " \t\r\n")
    want = np.array([float(t) for t in tokens])
    assert np.array_equal(got.view(np.int64), want.view(np.int64))


def test_a_token_that_is_not_a_number_stops_the_scan():
    for bad in ["1.2.3", "abc", "nan", "inf", "1e", "-", "1,5", "0x10"]:
        buf = np.frombuffer(f"1 2 {bad} 4".encode(), dtype=np.uint8)
        out, hard = np.empty(4), np.empty((4, 2), dtype=np.int64)
        assert scan_numbers(buf, out, hard)[0::2] == (2, 2), bad

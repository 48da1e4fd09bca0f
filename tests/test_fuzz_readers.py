"""Fuzzing the ASF/AMC readers with mutants of the bundled and real files (hypothesis).

Every mutant either loads (with finite values, limits min <= max) or raises the
package's error naming file and line; the compiled AMC scanner and the careful reader give
the same frames or the same error. Bounded for CI (``IKVIEWER_FUZZ_EXAMPLES``, default 120
per test, well under a minute in all); run long with e.g. ``IKVIEWER_FUZZ_EXAMPLES=20000``.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from conftest import ASSETS_DIR, _find_data_dir  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import ikviewer as ik  # noqa: E402
from ikviewer import AmcError, AsfError  # noqa: E402

EXAMPLES = int(os.environ.get("IKVIEWER_FUZZ_EXAMPLES", "120"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# what the attacks put in: odd digits, line breaks, huge and non-finite numbers
PIECES = [
    "0",
    "7",
    "-",
    "+",
    ".",
    "e",
    "E",
    " ",
    "\t",
    "\n",
    "\r",
    "\r\n",
    "\r\r\n",
    "\f",
    "\v",
    "\x1c",
    "\x85",
    "\xb2",
    "\xa0",
    "#",
    "(",
    ")",
    ",",
    ":",
    "inf",
    "-inf",
    "nan",
    "1e400",
    "1e308",
    "-0",
    "9" * 25,
    "9" * 5000,
    "\x00",
    "root",
    "begin",
    "end",
    "limits",
    "dof",
]


def _base_texts() -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(ASF texts, (ASF text, AMC head) pairs): the bundled files, plus real ones if there."""
    asf = [(ASSETS_DIR / "default.asf").read_text()]
    wave = (ASSETS_DIR / "wave.amc").read_text()
    amc = [(asf[0], _first_frames(wave, 6))]
    data = _find_data_dir()
    if data is not None:
        for a, m in (("01.asf", "01_01.amc"), ("HDM_dg.asf", "HDM_dg_06-03_03_120.amc")):
            if (data / a).is_file() and (data / m).is_file():
                text = (data / a).read_bytes().decode("latin-1")
                asf.append(text)
                amc.append((text, _first_frames((data / m).read_bytes().decode("latin-1"), 4)))
    return asf, amc


def _first_frames(text: str, n: int) -> str:
    """The header and the first ``n`` frames of an AMC text."""
    lines = text.splitlines(keepends=True)
    starts = [k for k, line in enumerate(lines) if line.strip().isdigit()]
    return "".join(lines[: starts[n]] if len(starts) > n else lines)


ASF_TEXTS, AMC_PAIRS = _base_texts()


@st.composite
def mutants(draw, text: str, pieces: list[str] = PIECES) -> str:
    """``text`` with 1-4 edits: insert, overwrite or delete a piece (of ``pieces``, or up to
    3 random characters); repeat or drop a line."""
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["insert", "overwrite", "delete", "line", "cut"]))
        pos = draw(st.integers(0, max(len(text) - 1, 0)))
        piece = draw(st.sampled_from(pieces) | st.text(max_size=3))
        if kind == "insert":
            text = text[:pos] + piece + text[pos:]
        elif kind == "overwrite":
            text = text[:pos] + piece + text[pos + len(piece) :]
        elif kind == "delete":
            text = text[:pos] + text[pos + draw(st.integers(1, 40)) :]
        elif kind == "line":
            start = text.rfind("\n", 0, pos) + 1
            end = text.find("\n", pos) + 1 or len(text)
            line = text[start:end]
            text = text[:start] + line * draw(st.integers(0, 3)) + text[end:]
        else:
            text = text[:pos]
    return text


def _check_skeleton(sk) -> None:
    for name in ("directions", "lengths", "axis_angles", "root_position", "root_orientation"):
        assert np.isfinite(getattr(sk, name)).all(), name
    lo, hi = sk.limits[:, 0], sk.limits[:, 1]
    assert np.all(lo <= hi) and not np.any(lo == math.inf) and not np.any(hi == -math.inf)
    norms = np.linalg.norm(sk.directions, axis=1)
    assert np.all((np.abs(norms - 1) < 1e-9) | (norms == 0))


def _located(err, path: str) -> bool:
    return err.path == path and isinstance(err.line, int) and err.line >= 1


@FUZZ
@given(data=st.data())
def test_every_asf_mutant_loads_sound_or_fails_with_file_and_line(data):
    text = data.draw(mutants(data.draw(st.sampled_from(ASF_TEXTS))))
    try:
        sk = ik.parse_asf(text, "m.asf")
    except AsfError as err:
        assert _located(err, "m.asf"), str(err)
        return
    _check_skeleton(sk)


def _read(text: str, sk, fast: bool):
    try:
        mo = ik.parse_amc(text, sk, "m.amc", fast=fast)
    except AmcError as err:
        assert _located(err, "m.amc"), str(err)
        return str(err)
    assert np.isfinite(mo.values).all()
    return mo.values.tobytes(), mo.frame_numbers.tolist(), mo.angle_unit


@FUZZ
@given(data=st.data())
def test_every_amc_mutant_reads_the_same_on_both_paths_or_fails_alike(data):
    asf, amc = data.draw(st.sampled_from(AMC_PAIRS))
    sk = _skeleton(asf)
    text = data.draw(mutants(amc))
    assert _read(text, sk, fast=True) == _read(text, sk, fast=False)


_SKELETONS: dict[str, object] = {}


def _skeleton(text: str):
    if text not in _SKELETONS:
        _SKELETONS[text] = ik.parse_asf(text)
    return _SKELETONS[text]


def _line_by_line(text: str, sk):
    """What the line-by-line reader makes of ``text``: a comment line at the end sends
    any file to it (and changes nothing else)."""
    return _read(text + "\n# read line by line\n", sk, fast=False)


_NUMBER_CHARS = st.sampled_from(list("0123456789.+-eE") + ["e-0", "9" * 17, "1e30", " "])


@FUZZ
@given(data=st.data())
def test_every_number_mutant_reads_the_same_in_bulk_and_line_by_line(data):
    # the numbers of a regular take rewritten: the bulk reader (numpy, a first read) gives
    # the careful reader's frames, or sends the file to it (which then names the error)
    asf, amc = data.draw(st.sampled_from(AMC_PAIRS))
    sk = _skeleton(asf)
    lines = amc.splitlines(keepends=True)
    for _ in range(data.draw(st.integers(1, 5))):
        k = data.draw(st.integers(0, len(lines) - 1))
        toks = lines[k].split(" ")
        if len(toks) < 2:
            continue
        j = data.draw(st.integers(1, len(toks) - 1))
        new = "".join(data.draw(st.lists(_NUMBER_CHARS, min_size=1, max_size=12)))
        toks[j] = new + ("\n" if toks[j].endswith("\n") else "")
        lines[k] = " ".join(toks)
    text = "".join(lines)
    assert _read(text, sk, fast=False) == _line_by_line(text, sk)

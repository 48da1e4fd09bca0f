"""Hardening the BVH reader and writer: fuzzed mutants of written takes, and the odd
numbers at its edges.

Every mutant either reads (finite skeleton and values) or raises BvhError naming the file
and line; the compiled scanner and the careful reader give the same frames or the same
error (one grammar); whatever is read, written with ``order=None,
keep_empty_joints=True``, reads back bit for bit. Bounded for CI by
``IKVIEWER_FUZZ_EXAMPLES`` (default 120 per test); run long with e.g.
``IKVIEWER_FUZZ_EXAMPLES=20000 pytest tests/test_hardening_bvh.py``.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from conftest import ASSETS_DIR, _find_data_dir  # noqa: E402
from hypothesis import event, given, seed  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from test_fuzz_readers import FUZZ, PIECES, _check_skeleton, _located, mutants  # noqa: E402

import ikviewer as ik  # noqa: E402
from ikviewer import BvhError  # noqa: E402
from ikviewer.core.bvh import MAX_OFFSET  # noqa: E402

#: the seed of the fuzz run (IKVIEWER_FUZZ_SEED; a long run may take others)
SEED = int(os.environ.get("IKVIEWER_FUZZ_SEED", "19"))

BVH_PIECES = PIECES + [
    "{", "}", "JOINT", "End Site", "OFFSET", "CHANNELS", "Xrotation", "yposition", "MOTION",
    "Frames:", "Frame Time:", "1e-320", "1e300", "1e160", "99999999999999", "7" * 5000,
    "ROOT", "joint", "0.008333333333333333",
]  # fmt: skip


def _takes() -> list[str]:
    """BVH texts written from the bundled takes (and real ones where they are), a few
    frames each, in two rotation orders, one of them with the dof-less joints kept."""
    pairs = [(ASSETS_DIR / "default.asf", ASSETS_DIR / "wave.amc")]
    data = _find_data_dir()
    if data is not None and (data / "01.asf").is_file():
        pairs.append((data / "01.asf", data / "01_01.amc"))
    out = []
    for asf, amc in pairs:
        sk, mo = ik.load_files(asf, amc)
        mo = ik.Motion(sk, mo.values[:: max(mo.n_frames // 3, 1)][:3], frame_rate=mo.frame_rate)
        out.append(ik.format_bvh(sk, mo))
        out.append(ik.format_bvh(sk, mo, order="XZY", keep_empty_joints=True))
    return out


TAKES = _takes()


@st.composite
def bvh_mutants(draw) -> str:
    text = draw(st.sampled_from(TAKES))
    return draw(mutants(text, BVH_PIECES))


def _read(text: str, fast: bool):
    """(skeleton, motion) or the error's text; an error must be a located BvhError."""
    try:
        return ik.parse_bvh(text, "m.bvh", fast=fast)
    except BvhError as err:
        assert _located(err, "m.bvh") or err.line is None and err.path == "m.bvh", str(err)
        return str(err)


def _key(result):
    if isinstance(result, str):
        return result
    sk, mo = result
    return _skeleton_key(sk), None if mo is None else (mo.values.tobytes(), mo.frame_rate)


def _skeleton_key(sk) -> tuple:
    arrays = (sk.parents, sk.directions, sk.lengths, sk.root_position, sk.axis_angles)
    return sk.names, sk.dofs, tuple(a.tobytes() for a in arrays)


def _round_trip(sk, mo):
    """The skeleton and motion read back from their BVH written as read."""
    empty = ik.Motion(sk, np.zeros((0, sk.n_dofs)))
    text = ik.format_bvh(sk, mo if mo is not None else empty, order=None, keep_empty_joints=True)
    return ik.parse_bvh(text, "back.bvh")


@FUZZ
@seed(SEED)
@given(text=bvh_mutants())
def test_every_bvh_mutant_reads_alike_on_both_paths_and_round_trips_bit_for_bit(text):
    fast, careful = _read(text, True), _read(text, False)
    assert _key(fast) == _key(careful)
    if isinstance(fast, str):
        event("refused: BvhError")
        return
    event("read, then round trip")
    sk, mo = fast
    _check_skeleton(sk)
    assert np.isfinite(sk.height())
    if mo is not None:
        assert np.isfinite(mo.values).all() and np.isfinite(mo.frame_rate)
        assert np.isfinite(ik.forward_kinematics(sk, mo.values[:2]).ends).all()
    assert _key(_round_trip(sk, mo)) == _key(fast)


# ----- hand-made odd files ------------------------------------------------------------
def _bvh(offset="0 0 0", channels="CHANNELS 3 Zrotation Xrotation Yrotation", frames=1,
         frame_time="0.0333333", rows=None) -> str:  # fmt: skip
    rows = (
        ["0 0 0"] * (frames if isinstance(frames, int) and frames < 10 else 1)
        if rows is None
        else rows
    )
    return (
        f"HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  {channels}\n  JOINT Leg\n  {{\n"
        f"    OFFSET {offset}\n    CHANNELS 0\n    End Site\n    {{\n      OFFSET 0 -1 0\n"
        f"    }}\n  }}\n}}\nMOTION\nFrames: {frames}\nFrame Time: {frame_time}\n"
        + "".join(r + "\n" for r in rows)
    )


@pytest.mark.parametrize(
    "text, where",
    [
        (_bvh(channels="CHANNELS " + "9" * 5000), "CHANNELS"),
        (_bvh(frames="9" * 5000), "Frames"),
        (_bvh(frames=10**13), "Frames"),
        (_bvh(frame_time="1e-320"), "Frame Time"),
        (_bvh(frame_time="1e300"), "Frame Time"),
        (_bvh(frame_time="1e-300"), "Frame Time"),
        (_bvh(offset="1e160 0 0"), "OFFSET"),
        (_bvh(offset=f"{MAX_OFFSET * 2:g} 0 0"), "OFFSET"),
        (_bvh(rows=["0 0 0 0 0 0"], frames=2), "frame 1"),
    ],
    ids=[
        "huge-channel-count",
        "4300-digit-frames",
        "huge-frames",
        "denormal-frame-time",
        "1e300-frame-time",
        "1e-300-frame-time",
        "offset-1e160",
        "offset-past-bound",
        "two-frames-on-one-line",
    ],  # fmt: skip
)
def test_numbers_at_the_edges_are_bvh_errors_with_file_and_line(text, where):
    for fast in (True, False):
        with pytest.raises(BvhError) as err:
            ik.parse_bvh(text, "odd.bvh", fast=fast)
        assert err.value.path == "odd.bvh" and err.value.line is not None
        assert where in str(err.value)


def test_frame_times_at_both_ends_of_the_documented_range_read():
    lo, hi = ik.core.skeleton.FRAME_RATE_RANGE
    assert ik.parse_bvh(_bvh(frame_time=repr(1 / hi)))[1].frame_rate == hi
    assert ik.parse_bvh(_bvh(frame_time=repr(1 / lo)))[1].frame_rate == lo


def test_a_skeleton_without_channels_reads_and_has_forward_kinematics():
    sk, mo = ik.parse_bvh(_bvh(channels="CHANNELS 0", rows=[""], frames=2))
    assert mo.values.shape == (2, 0)
    assert np.isfinite(ik.forward_kinematics(sk, mo.values).ends).all()


def test_a_hierarchy_deeper_than_300_reads_and_round_trips():
    depth = 1000
    text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n"
    for k in range(1, depth):
        text += f"JOINT j{k}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n"
    text += "End Site\n{\nOFFSET 0 1 0\n}\n" + "}\n" * depth
    text += "MOTION\nFrames: 1\nFrame Time: 0.01\n" + " ".join(["-0.5"] * depth) + "\n"
    sk, mo = ik.parse_bvh(text)
    assert sk.n_bones >= depth
    assert _key(_round_trip(sk, mo)) == _key((sk, mo))

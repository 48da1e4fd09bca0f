"""Reading BVH: channel orders and subsets, End Sites, layout freedom, errors, fuzzing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_bvh_reference import reference_bvh_fk

import ikviewer as ik
from ikviewer import BvhError

# a hierarchy that mixes what real files do: ZXY and XYZ orders, 6 channels on a
# non-root joint, 2 or 1 rotation channels, position-only channels, zero offsets, a
# joint whose children sit at different offsets, End Sites
MIXED = """HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 5 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    JOINT Neck
    {
      OFFSET 0 0 0
      CHANNELS 6 Zrotation Xposition Yrotation Yposition Zposition Xrotation
      End Site
      {
        OFFSET 0 2 0
      }
    }
    JOINT LArm
    {
      OFFSET 3 1 0
      CHANNELS 2 Yrotation Zrotation
      End Site
      {
        OFFSET 4 0 0
      }
    }
  }
  JOINT Leg
  {
    OFFSET -1 -1 0.5
    CHANNELS 1 Xrotation
    JOINT Foot
    {
      OFFSET 0 -6 0
      CHANNELS 3 Xposition Yposition Zposition
      End Site
      {
        OFFSET 0 0 2
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.04
"""


def _mixed(seed: int = 1, frames: int = 3) -> str:
    rng = np.random.default_rng(seed)
    rows = rng.uniform(-170, 170, (frames, 21))
    return MIXED.replace("Frames: 3", f"Frames: {frames}") + "".join(
        " ".join(f"{v:.6f}" for v in r) + "\n" for r in rows
    )


def _assert_same_points(text: str, sk, mo) -> None:
    where, sites, _ = reference_bvh_fk(text)
    fk = ik.forward_kinematics(sk, mo.values)
    for name, p in where.items():
        assert np.abs(fk.starts[:, sk.bone_index(name)] - p).max() < 1e-9, name
    for name, p in sites.items():
        assert np.abs(fk.ends[:, sk.bone_index(name)] - p).max() < 1e-9, name


def test_any_channel_order_and_subset_gives_the_reference_positions():
    text = _mixed()
    sk, mo = ik.parse_bvh(text)
    _assert_same_points(text, sk, mo)


def test_channels_are_intrinsic_in_the_listed_order():
    text = """HIERARCHY
ROOT a
{
  OFFSET 0 0 0
  CHANNELS 2 Zrotation Xrotation
  JOINT b
  {
    OFFSET 0 1 0
    CHANNELS 0
    End Site
    {
      OFFSET 0 1 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.01
90 90
"""
    sk, mo = ik.parse_bvh(text)
    fk = ik.forward_kinematics(sk, mo.values[0])
    # R = Rz(90) @ Rx(90): y goes to z under Rx, z stays z under Rz
    np.testing.assert_allclose(fk.starts[sk.bone_index("b")], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(fk.ends[sk.bone_index("b")], [0, 0, 2], atol=1e-12)


def test_values_become_radians_and_the_rate_comes_from_frame_time():
    sk, mo = ik.parse_bvh(_mixed())
    assert mo.frame_rate == 25.0 and mo.n_frames == 3
    assert np.abs(mo.values[:, sk.rotation_mask]).max() <= math.radians(170)
    assert sk.dofs[0] == ("tx", "ty", "tz", "ry", "rx", "rz")  # Z X Y reversed
    assert tuple(sk.root_position) == (1.0, 2.0, 3.0)


def test_children_at_different_offsets_hang_from_connector_bones():
    sk, _ = ik.parse_bvh(_mixed())
    # Spine's children sit at (0 0 0) and (3 1 0): Spine gets length 0, LArm a connector
    assert sk.lengths[sk.bone_index("Spine")] == 0
    link = sk.bone_index("Spine_LArm")
    assert sk.dofs[link] == () and sk.names[sk.parents[sk.bone_index("LArm")]] == "Spine_LArm"
    assert sk.names[sk.parents[sk.bone_index("Neck")]] == "Spine"
    assert sk.lengths[link] == pytest.approx(math.sqrt(10))


def test_tabs_crlf_blank_lines_and_extra_spaces_read_the_same():
    text = _mixed()
    messy = "\n\n" + text.replace("  ", "\t \t").replace("\n", "  \r\n").replace(
        "OFFSET", "OFFSET   "
    )
    a_sk, a_mo = ik.parse_bvh(text)
    b_sk, b_mo = ik.parse_bvh(messy)
    assert a_sk.names == b_sk.names and np.array_equal(a_mo.values, b_mo.values)


def test_braces_on_the_name_line_are_accepted():
    text = _mixed().replace("ROOT Hips\n{", "ROOT Hips {").replace("JOINT Leg\n  {", "JOINT Leg{")
    sk, mo = ik.parse_bvh(text)
    assert "Leg" in sk.names and mo.n_frames == 3


def test_zero_frames_give_the_skeleton_alone():
    text = MIXED.replace("Frames: 3", "Frames: 0")
    sk, mo = ik.parse_bvh(text)
    assert mo is None and sk.n_bones == 9  # 6 joints, 3 connectors


def test_load_files_dispatches_on_the_extension_in_any_case(tmp_path):
    p = tmp_path / "take.BVH"
    p.write_text(_mixed())
    sk, mo = ik.load_files(p)
    assert sk.names[0] == "Hips" and mo.n_frames == 3
    sk2, mo2 = ik.load_files(p, p)
    assert sk2.names == sk.names and np.array_equal(mo2.values, mo.values)


def test_an_amc_written_for_a_bvh_skeleton_loads_on_it(tmp_path):
    p = tmp_path / "take.bvh"
    p.write_text(_mixed())
    sk, mo = ik.load_files(p)
    ik.save_motion(mo, tmp_path / "take.amc")
    _, back = ik.load_files(p, tmp_path / "take.amc")
    assert np.allclose(back.values, mo.values, rtol=1e-9, atol=1e-12)


# ----- errors -------------------------------------------------------------------------
HEAD = "HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
TAIL = "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n"

BAD = [
    ("", 1, "empty file: expected HIERARCHY"),
    ("HIERARCH\n", 1, "expected HIERARCHY, found 'HIERARCH'"),
    ("HIERARCHY\nJOINT a\n", 2, "expected ROOT, found 'JOINT'"),
    (HEAD.replace("OFFSET 0 0 0", "OFFSET 0 x 0") + TAIL, 4, "expected a finite number, found 'x'"),
    (HEAD.replace("OFFSET 0 0 0", "OFFSET 0 0") + TAIL, 5, "expected a finite number, found"),
    (HEAD.replace("3 Zrotation", "3 Zrot"), 5, "expected one of Xposition"),
    (HEAD.replace("CHANNELS 3", "CHANNELS three"), 5, "expected a count from 0 to 6"),
    (HEAD.replace("Xrotation Yrotation", "Xrotation Xrotation"), 5, "listed twice"),
    (HEAD + "  Bogus\n" + TAIL, 6, "expected OFFSET, CHANNELS, JOINT, End Site or '}'"),
    (HEAD + TAIL.replace("  }\n}\n", "  }\n"), 10, "found 'MOTION'"),
    (HEAD + TAIL.replace("MOTION\n", ""), 11, "expected MOTION after the root joint"),
    (HEAD + TAIL.replace("Frames: 2", "Frames: two"), 12, "Frames: expected a whole number"),
    (HEAD + TAIL.replace("Frame Time: 0.1", "Frame Time: -1"), 13, "Frame Time: expected"),
    (HEAD + TAIL.replace("Frame Time: 0.1", "Frame Rate: 10"), 13, "expected 'Frame Time:'"),
    (HEAD + TAIL + "1 2 3\n4 5\n", 15, "frame 2: expected 3 values (one per channel), found 2"),
    (HEAD + TAIL + "1 2 3\n4 5 nan\n", 15, "frame 2: expected a finite number, found 'nan'"),
    (HEAD + TAIL + "1 2 3\n", 14, "expected 2 frames (Frames: at line 12), found 1 (truncated?)"),
    (
        HEAD + TAIL + "1 2 3\n1 2 3\n1 2 3\n",
        16,
        "expected 2 frames (Frames: at line 12), found more",
    ),
    (
        HEAD + "  JOINT a\n  {\n    OFFSET 0 1 0\n  }\n" + TAIL,
        6,
        "found 'a' again (first at line 2)",
    ),
    (HEAD + "  End Site\n  {\n  OFFSET 1 1 1\n  }\n" + TAIL, 10, "expected one End Site"),
    (HEAD, 5, "found end of file (truncated?)"),
]


@pytest.mark.parametrize("text,line,message", BAD, ids=[b[2][:40] for b in BAD])
def test_bad_bvh_names_the_line_and_what_was_expected(text, line, message):
    with pytest.raises(BvhError) as err:
        ik.parse_bvh(text, "bad.bvh")
    assert err.value.line == line, str(err.value)
    assert message in err.value.message
    assert str(err.value).startswith(f"bad.bvh:{line}: ")


def test_a_missing_file_is_a_bvh_error(tmp_path):
    with pytest.raises(BvhError, match="cannot read file"):
        ik.load_bvh(tmp_path / "nope.bvh")


def test_a_bvh_motion_on_an_asf_skeleton_is_refused(tmp_path, default_asf):
    p = tmp_path / "take.bvh"
    p.write_text(_mixed())
    with pytest.raises(ik.InputError, match="holds its own skeleton"):
        ik.load_files(default_asf, p)


# ----- fuzzing ------------------------------------------------------------------------
_SEED = _mixed(frames=2)
_PIECES = [
    "{",
    "}",
    "OFFSET",
    "CHANNELS",
    "JOINT x",
    "End Site",
    "MOTION",
    "Frames:",
    "-",
    "1e999",
    "nan",
    "7",
    "0.5",
    "\t",
    "\r\n",
    "\n",
    " ",
    "Xrotation",
    "ROOT",
    ":",
    "",
]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    edits=st.lists(
        st.tuples(st.integers(0, len(_SEED)), st.integers(0, 12), st.sampled_from(_PIECES)),
        min_size=1,
        max_size=4,
    )
)
def test_reader_raises_only_bvh_errors_on_damaged_files(edits):
    text = _SEED
    for at, cut, piece in edits:
        at = min(at, len(text))
        text = text[:at] + piece + text[at + cut :]
    try:
        sk, mo = ik.parse_bvh(text, "fuzz.bvh")
    except BvhError as exc:
        assert exc.line is not None and exc.path == "fuzz.bvh"
        return
    if mo is not None:  # whatever loads has finite values and computes
        assert np.isfinite(mo.values).all()
        ik.forward_kinematics(sk, mo.values)


@settings(max_examples=100, deadline=None)
@given(
    st.text(alphabet=st.sampled_from(list("HIERARCHYROTJNMOFSE{}0123456789.-: \n\t")), max_size=200)
)
def test_reader_raises_only_bvh_errors_on_random_text(text):
    try:
        ik.parse_bvh("HIERARCHY\nROOT a\n" + text, "fuzz.bvh")
    except BvhError:
        pass


def test_numbers_split_by_other_whitespace_still_read():
    # a no-break space separates numbers for Python's split(), not for the compiled
    # scanner: the careful reader takes over and gives the same values
    text = _mixed(frames=2)
    head, body = text.split("Frame Time: 0.04\n")
    odd = head + "Frame Time: 0.04\n" + body.replace(" ", "\xa0", 5)
    assert np.array_equal(ik.parse_bvh(odd)[1].values, ik.parse_bvh(text)[1].values)


def test_python_only_number_forms_are_refused():
    for bad in ("1_0", "\u0661"):  # float() takes both
        text = HEAD + TAIL + f"1 2 3\n4 5 {bad}\n"
        with pytest.raises(BvhError, match="expected a finite number"):
            ik.parse_bvh(text)


def test_save_motion_file_writes_by_extension_and_reloads(tmp_path):
    from ikviewer.core.formats import save_motion_file

    p = tmp_path / "take.bvh"
    p.write_text(_mixed())
    sk, mo = ik.load_files(p)
    save_motion_file(mo, tmp_path / "out.BVH", order="XYZ", decimals=8)
    save_motion_file(mo, tmp_path / "out.amc")
    assert "CHANNELS 3 Xrotation Yrotation Zrotation" in (tmp_path / "out.BVH").read_text()
    _, amc = ik.load_files(p, tmp_path / "out.amc")
    assert np.allclose(amc.values, mo.values, rtol=1e-9, atol=1e-12)
    bsk, bmo = ik.load_files(tmp_path / "out.BVH")
    # every joint in place (bone starts; the rest end of Leg, whose child Foot has
    # position channels, is not a joint: the writer gives Foot OFFSET 0, see conventions)
    a = ik.forward_kinematics(sk, mo.values).starts
    b = ik.forward_kinematics(bsk, bmo.values).starts
    assert np.abs(a - b[:, [bsk.bone_index(n) for n in sk.names]]).max() < 1e-6


def test_acclaim_skeleton_names_the_root_root_and_moves_a_clash_aside(tmp_path):
    from ikviewer.core.formats import acclaim_skeleton

    text = _mixed().replace("JOINT Leg", "JOINT Root")
    sk, _ = ik.parse_bvh(text)
    ask = acclaim_skeleton(sk)
    assert ask.names[0] == "root" and "root_2" in ask.names and "Root" not in ask.names
    ik.save_skeleton(ask, tmp_path / "s.asf")
    assert ik.load_skeleton(tmp_path / "s.asf").names == ask.names

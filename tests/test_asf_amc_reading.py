"""Reading ASF/AMC: every real file, every convention of the notes, every bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import PAIRS, SKELETONS, TWO_BONES, TWO_BONES_HIER, asf_text

import ikviewer as ik
from ikviewer import AmcError, AsfError, IkViewerError


@pytest.mark.parametrize("asf", SKELETONS)
def test_every_real_skeleton_loads_without_warnings(data_file, asf):
    sk = ik.load_skeleton(data_file(asf))
    assert sk.n_bones == 31 and sk.n_dofs == 62
    assert sk.warnings == []
    assert sk.names[0] == "root"
    assert all(sk.parents[i] < i for i in range(1, sk.n_bones))
    assert sk.length_unit == 0.45 and sk.angle_unit == "deg"
    # dof-less hip joints take no columns of the pose
    assert sk.dof_count[sk.bone_index("lhipjoint")] == 0
    assert np.allclose(np.linalg.norm(sk.directions[1:], axis=1), 1.0)


@pytest.mark.parametrize("asf,amc", PAIRS)
def test_every_real_motion_loads_with_all_frames(data_file, asf, amc):
    sk = ik.load_skeleton(data_file(asf))
    mo = ik.load_motion(data_file(amc), sk)
    expected = {
        "01_01.amc": 2751,
        "11_01.amc": 597,
        "HDM_dg_06-03_03_120.amc": 202,
        "IK.amc": 1,
        "walk.amc": 173,
        "running.amc": 148,
    }[amc]
    assert mo.n_frames == expected
    assert mo.values.shape == (expected, 62)
    assert mo.frame_numbers[0] == 1 and mo.frame_numbers[-1] == expected
    assert mo.frame_rate == 120.0
    assert np.isfinite(mo.values).all()


def test_amc_values_follow_the_asf_dof_order_and_become_radians(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    # first frame of the file: "rhumerus -29.5133 -11.7797 -80.4307", "lfoot -16.1868 6.57726"
    assert np.allclose(
        mo.values[0, sk.dof_slice("rhumerus")], np.radians([-29.5133, -11.7797, -80.4307])
    )
    assert np.allclose(mo.values[0, sk.dof_slice("lfoot")], np.radians([-16.1868, 6.57726]))
    # root translations stay in file units, rotations become radians
    root = mo.values[0, sk.dof_slice("root")]
    assert np.allclose(root[:3], [9.37216, 17.8693, -17.3198])
    assert np.allclose(root[3:], np.radians([-2.01677, -7.59696, -3.23164]))


def test_latin1_amc_header_is_read(data_file):
    sk = ik.load_skeleton(data_file("HDM_dg.asf"))
    raw = data_file("HDM_dg_06-03_03_120.amc").read_bytes()
    with pytest.raises(UnicodeDecodeError):
        raw.decode("utf-8")
    mo = ik.load_motion(data_file("HDM_dg_06-03_03_120.amc"), sk)
    assert mo.n_frames == 202


def test_single_frame_file_keeps_out_of_limit_values(data_file):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    mo = ik.load_motion(data_file("IK.amc"), sk)
    assert mo.n_frames == 1
    lthumb = mo.values[0, sk.dof_slice("lthumb")]
    assert math.isclose(math.degrees(lthumb[1]), -286.656, rel_tol=1e-9)


def test_limits_are_read_per_dof_in_radians(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    lim = sk.limits[sk.dof_slice("lfemur")]
    assert np.allclose(np.degrees(lim), [[-160, 20], [-70, 70], [-60, 70]])
    assert np.isinf(sk.limits[sk.dof_slice("root")]).all()


def test_crlf_and_lf_give_the_same_skeleton(data_file):
    text = data_file("01.asf").read_bytes().decode("latin-1")
    assert "\r\n" in text
    a = ik.parse_asf(text)
    b = ik.parse_asf(text.replace("\r\n", "\n"))
    assert a.names == b.names and np.array_equal(a.limits, b.limits)


# ----- synthetic conventions ------------------------------------------------------------
def test_radians_units_and_inf_limits_on_one_line():
    bones = TWO_BONES.replace(
        "limits (-90 90) (-90 90) (-90 90)", "limits (-1.5 1.5) (-inf inf) (0 0)"
    )
    sk = ik.parse_asf(asf_text(bones, TWO_BONES_HIER, units="mass 1\nlength 1\nangle rad"))
    assert sk.angle_unit == "rad"
    lim = sk.limits[sk.dof_slice("a")]
    assert np.allclose(lim[0], [-1.5, 1.5]) and np.isinf(lim[1]).all() and np.all(lim[2] == 0)


def test_dof_subsets_in_any_order_and_translation_and_length_dofs():
    bones = TWO_BONES.replace("dof rx ry rz", "dof rz tx rx l").replace(
        "limits (-90 90) (-90 90) (-90 90)", "limits (-10 10) (-1 1) (-20 20) (0 3)"
    )
    sk = ik.parse_asf(asf_text(bones, TWO_BONES_HIER))
    assert sk.dofs[sk.bone_index("a")] == ("rz", "tx", "rx", "l")
    lim = sk.limits[sk.dof_slice("a")]
    assert np.allclose(lim, [np.radians([-10, 10]), [-1, 1], np.radians([-20, 20]), [0, 3]])


def test_amc_radians_header_overrides_the_asf_unit_and_bone_order_is_free():
    sk = ik.parse_asf(asf_text(TWO_BONES, TWO_BONES_HIER))
    amc = ":FULLY-SPECIFIED\n:RADIANS\n1\nb 0.5\na 0.1 0.2 0.3\nroot 1 2 3 0 0 0\n"
    mo = ik.parse_amc(amc, sk)
    assert mo.angle_unit == "rad"
    assert np.allclose(mo.values[0, sk.dof_slice("a")], [0.1, 0.2, 0.3])
    assert np.allclose(mo.values[0, sk.dof_slice("b")], [0.5])


def test_any_number_of_header_lines_and_comments():
    sk = ik.parse_asf(asf_text(TWO_BONES, TWO_BONES_HIER))
    amc = (
        "# one\n#two\n# three\n:FULLY-SPECIFIED\n\n:DEGREES\n1\nroot 0 0 0 0 0 0\n"
        "a 1 2 3 # trailing comment\nb 4\n2\nroot 0 0 0 0 0 0\na 1 2 3\nb 5\n"
    )
    mo = ik.parse_amc(amc, sk)
    assert mo.n_frames == 2 and np.isclose(mo.values[1, -1], math.radians(5))


def test_odd_but_legal_content_loads_with_warnings():
    text = asf_text(TWO_BONES.replace("length 1\n", "length 1\nbodymass 3\n"), TWO_BONES_HIER)
    text += ":skin\nsomething.obj\n"
    sk = ik.parse_asf(text, "odd.asf")
    assert any("bodymass" in w for w in sk.warnings)
    assert any(":skin" in w for w in sk.warnings)
    mo = ik.parse_amc(":FOO-BAR\n1\nroot 0 0 0 0 0 0\na 0 0 0\nb 0\n", sk)
    assert any(":FOO-BAR" in w for w in mo.warnings)


# ----- bad input: each names the file and line ------------------------------------------
def _asf_error(text: str) -> AsfError:
    with pytest.raises(AsfError) as info:
        ik.parse_asf(text, "bad.asf")
    return info.value


def _line_of(text: str, needle: str) -> int:
    return next(n for n, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.mark.parametrize(
    "mutate,needle,words",
    [
        (lambda t: t.replace("direction 1 0 0", "direction 1 0"), "direction 1 0", "3 numbers"),
        (lambda t: t.replace("length 2", "length two"), "length two", "number"),
        (lambda t: t.replace("dof rx\n", "dof rx rw\n"), "dof rx rw", "rw"),
        (lambda t: t.replace("name b", "name a"), "name a\ndirection 1", "duplicate"),
        (lambda t: t.replace("a b\nend", "a c\nend"), "a c", "unknown bone 'c'"),
        (
            lambda t: t.replace("limits (-inf inf)", "limits (-inf inf) (0 1)"),
            "limits (-inf inf)",
            "pairs",
        ),
    ],
)
def test_bad_asf_names_the_line_and_the_problem(mutate, needle, words):
    text = mutate(asf_text(TWO_BONES, TWO_BONES_HIER))
    err = _asf_error(text)
    first = needle.split("\n")[0]
    lines = [
        n
        for n, line in enumerate(text.splitlines(), 1)
        if line.strip() == first.strip() or first in line
    ]
    assert err.path == "bad.asf"
    assert err.line in lines
    assert words in err.message
    assert str(err).startswith(f"bad.asf:{err.line}: ")


def test_bone_missing_from_hierarchy_is_an_error_at_its_definition():
    text = asf_text(TWO_BONES, "root a")
    err = _asf_error(text)
    assert "'b' has no parent" in err.message
    assert err.line == _line_of(text, "name b")


def test_cycle_in_hierarchy_is_an_error():
    bones = TWO_BONES + "\nbegin\nname c\ndirection 0 1 0\nlength 1\naxis 0 0 0 XYZ\nend"
    text = asf_text(bones, "root a\nb c\nc b")  # b and c are each other's parent
    err = _asf_error(text)
    assert "cycle" in err.message and "b" in err.message and "c" in err.message
    assert err.line == _line_of(text, ":hierarchy")


def test_a_second_parent_is_an_error_at_its_line():
    text = asf_text(TWO_BONES, "root a\na b\nroot b")
    err = _asf_error(text)
    assert "'b' already has parent 'a'" in err.message
    assert err.line == _line_of(text, "root b")


def test_truncated_and_empty_asf():
    text = asf_text(TWO_BONES, TWO_BONES_HIER)
    cut = text[: text.index("name b") + 10]
    err = _asf_error(cut)
    assert "end of file" in err.message and err.line == len(cut.splitlines())
    err = _asf_error("")
    assert "empty" in err.message and err.line == 1
    err = _asf_error("# only a comment\n\n")
    assert "empty" in err.message


def _amc_error(text: str, sk) -> AmcError:
    with pytest.raises(AmcError) as info:
        ik.parse_amc(text, sk, "bad.amc")
    return info.value


GOOD_AMC = (
    ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\na 1 2 3\nb 4\n"
    "2\nroot 0 0 0 0 0 0\na 1 2 3\nb 4\n"
)


@pytest.mark.parametrize(
    "old,new,line,words",
    [
        ("b 4\n2", "c 4\n2", 6, "unknown bone 'c'"),
        ("a 1 2 3\nb 4\n2", "a 1 2\nb 4\n2", 5, "expected 3 values"),
        ("b 4\n2", "b four\n2", 6, "expected a number"),
        ("1\nroot", "root 0 0 0 0 0 0\n1\nroot", 3, "frame number before"),
        ("b 4\n2", "b 4\na 1 2 3\n2", 7, "twice"),
    ],
)
def test_bad_amc_names_the_line_and_the_problem(old, new, line, words):
    sk = ik.parse_asf(asf_text(TWO_BONES, TWO_BONES_HIER))
    err = _amc_error(GOOD_AMC.replace(old, new, 1), sk)
    assert err.line == line, str(err)
    assert words in err.message
    assert str(err).startswith(f"bad.amc:{line}: ")


def test_truncated_and_empty_amc():
    sk = ik.parse_asf(asf_text(TWO_BONES, TWO_BONES_HIER))
    err = _amc_error(GOOD_AMC.rsplit("b 4", 1)[0], sk)
    assert "truncated" in err.message and "b" in err.message and err.line == 7
    assert "empty" in _amc_error("", sk).message
    assert "found end of file" in _amc_error(":FULLY-SPECIFIED\n:DEGREES\n", sk).message


def test_reader_never_leaks_python_errors(data_file, tmp_path):
    """Every way of cutting a real file either loads or raises the package's error."""
    raw = data_file("skeleton.asf").read_text()
    amc = data_file("IK.amc").read_text()
    sk = ik.parse_asf(raw)
    rng = np.random.default_rng(1)
    for n in range(0, len(raw), 97):
        try:
            ik.parse_asf(raw[:n])
        except IkViewerError:
            pass
    for n in range(0, len(amc), 7):
        try:
            ik.parse_amc(amc[:n], sk)
        except IkViewerError:
            pass
    for _ in range(200):
        b = bytearray(amc.encode())
        for _ in range(3):
            b[rng.integers(len(b))] = int(rng.integers(32, 127))
        try:
            ik.parse_amc(b.decode("latin-1"), sk)
        except IkViewerError:
            pass


def test_missing_file_is_a_package_error(tmp_path):
    with pytest.raises(AsfError, match="cannot read"):
        ik.load_skeleton(tmp_path / "nope.asf")


@pytest.mark.parametrize("asf,amc", PAIRS)
def test_fast_and_careful_amc_readers_agree(data_file, asf, amc):
    sk = ik.load_skeleton(data_file(asf))
    text = data_file(amc).read_bytes().decode("latin-1")
    fast = ik.parse_amc(text, sk, fast=True)
    careful = ik.parse_amc(text, sk, fast=False)
    assert np.array_equal(fast.values, careful.values)
    assert np.array_equal(fast.frame_numbers, careful.frame_numbers)
    assert fast.warnings == careful.warnings


@pytest.mark.parametrize("asf,amc", PAIRS)
def test_the_numpy_and_line_by_line_amc_readers_agree(data_file, asf, amc):
    # without numba a usual file is read token by token; a comment line sends the same
    # frames through the line-by-line reader
    sk = ik.load_skeleton(data_file(asf))
    text = data_file(amc).read_bytes().decode("latin-1")
    plain = ik.parse_amc(text, sk, fast=False)
    lines = ik.parse_amc(text + "# a comment sends the file line by line\n", sk, fast=False)
    assert plain.values.tobytes() == lines.values.tobytes()
    assert np.array_equal(plain.frame_numbers, lines.frame_numbers)
    assert plain.warnings == lines.warnings


def _bulk_and_line_by_line(text: str, sk) -> list:
    """What a first read (the bulk reader, or the careful reader it hands a file to) and
    the line-by-line reader (a comment line at the end sends any file there) make of
    ``text``: (values, numbers, warnings) or the error text."""
    out = []
    for t in (text, text + "# a comment sends the file line by line\n"):
        try:
            mo = ik.parse_amc(t, sk, "m.amc", fast=False)
            out.append((mo.values.tobytes(), mo.frame_numbers.tolist(), mo.warnings))
        except AmcError as exc:
            out.append(str(exc))
    return out


@pytest.mark.parametrize(
    "old,new",
    [
        ("a 1 2 3\n", "a\t1 2 3\n"),  # a tab after the name
        ("a 1 2 3\n", "a 1\t2  3  \n"),  # tabs and spaces between numbers
        ("a 1 2 3\n", " a 1 2 3\n"),  # a blank before the name
        ("b 4\n2", "b 4\n\n2"),  # a blank line
        ("\n2\n", "\n+2\n"),  # a signed frame number
        ("\n2\n", "\n02\n"),
        ("\n2\n", "\n2.0\n"),
        ("\n2\n", "\n1234567890123456\n"),
        ("a 1 2 3\n", "a 1e5 -2.5E-3 +.5\n"),
        ("a 1 2 3\n", "a 1.2345678901234567 0.30000000000000004 123456789012345678\n"),
        ("a 1 2 3\n", "a 1e-400 4.9e-324 1e+0000000000000005\n"),
        ("a 1 2 3\n", "a 0.00000000000000000000001 -0 -0.0\n"),
        ("a 1 2 3\n", "a 1.2.3 2 3\n"),
        ("a 1 2 3\n", "a 1e 2 3\n"),
        ("a 1 2 3\n", "a 1e5e5 2 3\n"),
        ("a 1 2 3\n", "a -- 2 3\n"),
        ("a 1 2 3\n", "a 1_0 2 3\n"),
        ("a 1 2 3\n", "a inf 2 3\n"),
        ("a 1 2 3\n", "a 1e999 2 3\n"),
        ("a 1 2 3\n", "a 1 2\n"),
        ("a 1 2 3\n", "a 1 2 3 4\n"),
        ("a 1 2 3\nb 4\n2", "b 4\na 1 2 3\n2"),  # bones in another order in frame 1
        ("2\nroot 0 0 0 0 0 0\na 1 2 3\nb 4", "2\nroot 0 0 0 0 0 0\nb 4\na 1 2 3"),
        ("a 1 2 3\n", "A 1 2 3\n"),  # a name in another case
        ("a 1 2 3\n", "a 1 2 3\r\n"),  # one CRLF among LFs
        ("a 1 2 3\n", "a 1 2 3\r"),  # a lone CR
        ("a 1 2 3\n", "a 1 2 3 # note\n"),
        ("a 1 2 3\n", ":keyword\na 1 2 3\n"),
        ("a 1 2 3\n", "a 1 2 \u00b3\n"),
        ("b 4\n", "b 4\n\n\n"),
        ("b 4\n2", "b 4\n2\n"),  # an empty frame
    ],
)
def test_a_first_read_agrees_with_the_line_by_line_reader_on_irregular_files(old, new):
    sk = _two_bone_skeleton()
    text = GOOD_AMC.replace(old, new, 1)
    assert text != GOOD_AMC
    for t in (text, text.replace("\n", "\r\n")):
        bulk, lines = _bulk_and_line_by_line(t, sk)
        assert bulk == lines


@pytest.mark.parametrize(
    "value",
    [
        "1.23456789012345678",
        "1e-30",
        "-0",
        "+2.5",
        ".5",
        "5.",
        "1E+3",
        "0.000001234",
        "123456789012345",
    ],
)
def test_any_number_reads_exactly_as_python_float_does(value):
    sk = ik.parse_asf(asf_text(TWO_BONES, TWO_BONES_HIER, units="angle rad"))
    frame = f"root 0 0 0 0 0 0\na {value} 0 0\nb 1\n"
    mo = ik.parse_amc(":RADIANS\n1\n" + frame + "2\n" + frame, sk)
    expected = float(value)
    got = mo.values[:, sk.dof_slice("a").start]
    assert np.all(got == expected) and np.all(np.signbit(got) == np.signbit(expected))


# ----- hardening: frame numbers, line breaks, non-finite numbers -------------------------
def _two_bone_skeleton():
    return ik.parse_asf(asf_text(TWO_BONES, TWO_BONES_HIER))


def _both_readers(text: str, sk) -> list:
    """What each AMC reader makes of ``text``: (values, numbers) or the error text."""
    out = []
    for fast in (True, False):
        try:
            mo = ik.parse_amc(text, sk, "m.amc", fast=fast)
            out.append((mo.values.tobytes(), mo.frame_numbers.tolist()))
        except AmcError as exc:
            out.append(str(exc))
    return out


@pytest.mark.parametrize(
    "number",
    [b"\xb2", b"9" * 5000, b"99999999999999999999", b"9223372036854775808", b"-1\xb9"],
)
def test_a_frame_number_no_int_can_hold_is_an_amc_error_at_its_line(tmp_path, number):
    sk = _two_bone_skeleton()
    path = tmp_path / "m.amc"
    path.write_bytes(GOOD_AMC.encode().replace(b"\n2\n", b"\n" + number + b"\n"))
    with pytest.raises(AmcError) as info:
        ik.load_motion(path, sk)
    assert info.value.line == 7 and str(info.value).startswith(f"{path}:7: ")
    assert "frame number" in info.value.message


@pytest.mark.parametrize(
    "text",
    [
        "\f" * 4 + GOOD_AMC,  # form feeds in the header: one frame's line count
        GOOD_AMC.replace(":DEGREES\n", ":DEGREES\r\r\n" * 4),
        GOOD_AMC.replace("\n", "\r\n"),
        GOOD_AMC + "3\nroot 0 0 0 0 0 0\na 1 2\r3\nb 4\n",  # a lone CR in frame 3
        GOOD_AMC.replace("a 1 2 3\nb 4\n2", "a 1 2 3\nb 4\x0c\n2"),
        GOOD_AMC.replace("b 4\n2", "b 4\v\n2"),
        GOOD_AMC + "\r",
    ],
)
def test_fast_and_careful_readers_agree_on_odd_line_breaks(text):
    fast, careful = _both_readers(text, _two_bone_skeleton())
    assert fast == careful


def test_a_header_of_form_feeds_keeps_the_first_frame():
    mo = ik.parse_amc("\f" * 4 + GOOD_AMC.replace("b 4\n2", "b 7\n2"), _two_bone_skeleton())
    assert mo.n_frames == 2 and mo.frame_numbers.tolist() == [1, 2]
    assert np.isclose(mo.values[0, -1], math.radians(7))


@pytest.mark.parametrize("value", ["1e400", "inf", "-inf", "-1e999"])
def test_a_non_finite_amc_value_is_an_error_at_its_line(value):
    for fast in (True, False):
        with pytest.raises(AmcError) as info:
            ik.parse_amc(
                GOOD_AMC.replace("a 1 2 3\nb 4\n2", f"a 1 {value} 3\nb 4\n2"),
                _two_bone_skeleton(),
                "bad.amc",
                fast=fast,
            )
        assert info.value.line == 5 and "finite" in info.value.message


@pytest.mark.parametrize(
    "old,new,words",
    [
        ("axis 0 0 0 XYZ\ndof rx\n", "axis inf 0 0 XYZ\ndof rx\n", "finite"),
        ("direction 1 0 0", "direction 1 1e999 0", "finite"),
        ("length 1\n", "length inf\n", "finite"),
        ("limits (-inf inf)", "limits (inf inf)", "empty"),
        ("limits (-inf inf)", "limits (-inf -inf)", "empty"),
        ("limits (-inf inf)", "limits (1e999 2e999)", "empty"),
        ("limits (-inf inf)", "limits (5 -5)", "greater"),
    ],
)
def test_a_value_that_must_be_finite_is_an_error_at_its_line(old, new, words):
    text = asf_text(TWO_BONES.replace(old, new), TWO_BONES_HIER)
    err = _asf_error(text)
    assert err.line == _line_of(text, new.split("\n")[0]) and words in err.message


@pytest.mark.parametrize("field", ["position", "orientation"])
def test_an_infinite_root_value_is_an_error_at_its_line(field):
    root = f"order TX TY TZ RX RY RZ\naxis XYZ\n{field} 0 -inf 0"
    text = asf_text(TWO_BONES, TWO_BONES_HIER, root=root)
    err = _asf_error(text)
    assert err.line == _line_of(text, f"{field} 0 -inf") and "finite" in err.message


def test_open_limit_ends_stay_legal():
    bones = TWO_BONES.replace(
        "limits (-90 90) (-90 90) (-90 90)", "limits (-inf 10) (-10 inf) (-inf inf)"
    )
    lim = ik.parse_asf(asf_text(bones, TWO_BONES_HIER)).limits[1:4]
    assert lim[0, 0] == -math.inf and lim[1, 1] == math.inf and np.isinf(lim[2]).all()


@pytest.mark.parametrize("scale", ["1e308", "1e-320"])
def test_a_huge_or_tiny_direction_is_made_a_unit_vector(scale):
    bones = TWO_BONES.replace("direction 1 0 0", f"direction {scale} {scale} 0")
    sk = ik.parse_asf(asf_text(bones, TWO_BONES_HIER))
    d = sk.directions[sk.bone_index("b")]
    assert np.allclose(d, [math.sqrt(0.5), math.sqrt(0.5), 0]) and sk.warnings == []

"""Writing ASF/AMC: round trips for every real file, atomic saves."""

from __future__ import annotations

import os

import numpy as np
import pytest
from conftest import ASSETS_DIR
from helpers import PAIRS, SKELETONS

import ikviewer as ik
from ikviewer import IkViewerError


@pytest.mark.parametrize("asf", SKELETONS)
def test_skeleton_round_trips(data_file, tmp_path, asf):
    sk = ik.load_skeleton(data_file(asf))
    ik.save_skeleton(sk, tmp_path / "out.asf")
    back = ik.load_skeleton(tmp_path / "out.asf")
    assert back.names == sk.names and back.dofs == sk.dofs
    assert np.array_equal(back.parents, sk.parents)
    for attr in ("directions", "lengths", "axis_angles", "limits", "root_position"):
        assert np.allclose(getattr(back, attr), getattr(sk, attr), rtol=1e-9, atol=1e-12), attr
    rest_a = ik.forward_kinematics(sk, sk.rest_pose()).ends
    rest_b = ik.forward_kinematics(back, back.rest_pose()).ends
    assert np.allclose(rest_a, rest_b, atol=1e-9)


@pytest.mark.parametrize("asf,amc", PAIRS)
def test_motion_round_trips_to_the_printed_precision(data_file, tmp_path, asf, amc):
    sk = ik.load_skeleton(data_file(asf))
    mo = ik.load_motion(data_file(amc), sk)
    ik.save_motion(mo, tmp_path / "out.amc")
    back = ik.load_motion(tmp_path / "out.amc", sk)
    assert back.n_frames == mo.n_frames
    assert np.array_equal(back.frame_numbers, mo.frame_numbers)
    assert np.allclose(back.values, mo.values, rtol=1e-9, atol=1e-12)
    # a second round trip is byte-identical
    ik.save_motion(back, tmp_path / "again.amc")
    assert (tmp_path / "again.amc").read_bytes() == (tmp_path / "out.amc").read_bytes()


def test_motion_written_in_radians_reads_back_equal(data_file, tmp_path):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    mo = ik.load_motion(data_file("walk.amc"), sk)
    ik.save_motion(mo, tmp_path / "rad.amc", angle_unit="rad")
    assert ":RADIANS" in (tmp_path / "rad.amc").read_text()
    assert np.allclose(ik.load_motion(tmp_path / "rad.amc", sk).values, mo.values, rtol=1e-9)


def test_failed_save_keeps_the_old_file(data_file, tmp_path, monkeypatch):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    mo = ik.load_motion(data_file("IK.amc"), sk)
    target = tmp_path / "keep.amc"
    target.write_text("old contents\n")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(IkViewerError, match="No space left"):
        ik.save_motion(mo, target)
    assert target.read_text() == "old contents\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.amc"]


def test_save_into_missing_folder_is_a_package_error(data_file, tmp_path):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    with pytest.raises(IkViewerError, match="cannot write"):
        ik.save_skeleton(sk, tmp_path / "no" / "such" / "dir.asf")


# ----- bit-exact round trips, on the real files and on the bundled ones ------------------
BUNDLED = [
    (ASSETS_DIR / "default.asf", ASSETS_DIR / "wave.amc"),
    (ASSETS_DIR / "default.asf", ASSETS_DIR / "default_pose.amc"),
]


def _same_bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


SKELETON_FIELDS = (
    "directions",
    "lengths",
    "axis_angles",
    "limits",
    "root_position",
    "root_orientation",
)


def _check_skeleton_round_trip(src, tmp_path, unit):
    sk = ik.load_skeleton(src)
    ik.save_skeleton(sk, tmp_path / "a.asf", angle_unit=unit)
    back = ik.load_skeleton(tmp_path / "a.asf")
    for name in SKELETON_FIELDS:
        assert _same_bits(getattr(back, name), getattr(sk, name)), name
    ik.save_skeleton(back, tmp_path / "b.asf", angle_unit=unit)
    assert (tmp_path / "b.asf").read_bytes() == (tmp_path / "a.asf").read_bytes()


def _check_motion_round_trip(asf, amc, tmp_path, unit):
    sk = ik.load_skeleton(asf)
    mo = ik.load_motion(amc, sk)
    ik.save_motion(mo, tmp_path / "a.amc", angle_unit=unit)
    back = ik.load_motion(tmp_path / "a.amc", sk)
    assert _same_bits(back.values, mo.values)
    ik.save_motion(back, tmp_path / "b.amc", angle_unit=unit)
    assert (tmp_path / "b.amc").read_bytes() == (tmp_path / "a.amc").read_bytes()


@pytest.mark.parametrize("unit", ["deg", "rad"])
@pytest.mark.parametrize("asf", SKELETONS)
def test_a_saved_skeleton_reads_back_bit_for_bit(data_file, tmp_path, asf, unit):
    _check_skeleton_round_trip(data_file(asf), tmp_path, unit)


@pytest.mark.parametrize("unit", ["deg", "rad"])
@pytest.mark.parametrize("asf,amc", PAIRS)
def test_a_saved_motion_reads_back_bit_for_bit(data_file, tmp_path, asf, amc, unit):
    _check_motion_round_trip(data_file(asf), data_file(amc), tmp_path, unit)


@pytest.mark.parametrize("unit", ["deg", "rad"])
@pytest.mark.parametrize("asf,amc", BUNDLED, ids=["wave", "default_pose"])
def test_the_bundled_files_read_back_bit_for_bit(tmp_path, asf, amc, unit):
    _check_skeleton_round_trip(asf, tmp_path, unit)
    _check_motion_round_trip(asf, amc, tmp_path, unit)


def test_radian_values_from_ik_survive_a_radian_save_exactly(tmp_path):
    sk = ik.load_skeleton(ASSETS_DIR / "default.asf")
    rng = np.random.default_rng(3)
    values = rng.uniform(-3, 3, size=(5, sk.n_dofs))  # full-precision doubles
    mo = ik.Motion(skeleton=sk, values=values, angle_unit="rad")
    ik.save_motion(mo, tmp_path / "r.amc")
    assert _same_bits(ik.load_motion(tmp_path / "r.amc", sk).values, values)


@pytest.mark.parametrize("unit", ["deg", "rad"])
@pytest.mark.parametrize("asf,amc", PAIRS)
def test_the_compiled_amc_writer_gives_the_same_text(data_file, asf, amc, unit):
    sk = ik.load_skeleton(data_file(asf))
    mo = ik.load_motion(data_file(amc), sk)
    assert ik.format_amc(mo, unit, fast=True) == ik.format_amc(mo, unit, fast=False)


def test_the_compiled_amc_writer_gives_the_same_text_for_odd_values():
    sk = ik.load_skeleton(ASSETS_DIR / "default.asf")
    rng = np.random.default_rng(5)
    shape = (40, sk.n_dofs)
    values = rng.normal(size=shape) * 10.0 ** rng.integers(-9, 9, size=shape)
    values[::2] = np.round(values[::2], 4)
    edge = [0.0, -0.0, 1e-300, 5e-324, -1e20, 1e-4, 9.99e-5, 1e15, np.inf, -np.inf, np.nan]
    values[3, : len(edge)] = edge[: sk.n_dofs]
    mo = ik.Motion(skeleton=sk, values=values, frame_numbers=np.arange(-5, 35), angle_unit="deg")
    for unit in ("deg", "rad"):
        assert ik.format_amc(mo, unit, fast=True) == ik.format_amc(mo, unit, fast=False)


def test_the_fallback_texts_at_once_are_those_made_one_by_one():
    from ikviewer.core.floattext import fallback_text, fallback_texts

    rng = np.random.default_rng(7)
    x = rng.normal(size=4000) * 10.0 ** rng.integers(-30, 30, size=4000)
    x[:11] = [0.0, -0.0, 1e-300, 5e-324, -1e20, 1e-4, 9.99e-5, 1e15, np.inf, -np.inf, np.nan]
    deg = rng.random(4000) < 0.7
    one_by_one = [fallback_text(float(v), bool(d)) for v, d in zip(x, deg, strict=True)]
    assert fallback_texts(x, deg) == one_by_one


def test_a_non_normalised_direction_is_stable_after_one_save(tmp_path):
    text = (ASSETS_DIR / "default.asf").read_text()
    sk = ik.load_skeleton(ASSETS_DIR / "default.asf")
    name = sk.names[sk.file_order[3]]
    start = text.index(f"name {name}")
    line_start = text.index("direction", start)
    line_end = text.index("\n", line_start)
    odd = text[:line_start] + "direction 0.3 -2.7 1.1" + text[line_end:]
    (tmp_path / "odd.asf").write_text(odd)
    _check_skeleton_round_trip(tmp_path / "odd.asf", tmp_path, "deg")


# ----- saves killed mid-way, permissions ----------------------------------------------
_SLOW_SAVE = """
import sys
from ikviewer.core.files import write_atomic

def chunks():
    yield "new contents " * 100000
    print("half written", flush=True)
    sys.stdin.readline()  # never answered: the parent kills us here
    yield "end"

write_atomic(sys.argv[1], chunks(), unnamed=sys.argv[2] == "unnamed")
"""


def _kill_mid_save(target, how: str) -> None:
    import subprocess
    import sys

    child = subprocess.Popen(
        [sys.executable, "-c", _SLOW_SAVE, str(target), how],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "half written"
    finally:
        child.kill()
        child.wait()
        child.stdin.close()
        child.stdout.close()


def test_a_save_killed_mid_way_leaves_nothing_behind(tmp_path):
    target = tmp_path / "keep.amc"
    target.write_text("old contents\n")
    _kill_mid_save(target, "unnamed")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.amc"]
    assert target.read_text() == "old contents\n"


def test_the_next_save_removes_what_a_killed_named_save_left(tmp_path):
    sk = ik.load_skeleton(ASSETS_DIR / "default.asf")
    target = tmp_path / "keep.amc"
    target.write_text("old contents\n")
    _kill_mid_save(target, "named")
    assert target.read_text() == "old contents\n"
    ik.save_motion(ik.load_motion(ASSETS_DIR / "wave.amc", sk), target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.amc"]
    assert ik.load_motion(target, sk).n_frames > 1


@pytest.fixture
def umask():
    """Set the process umask for one test."""
    old = os.umask(0o022)
    os.umask(old)

    def set_mask(mask: int) -> None:
        os.umask(mask)

    yield set_mask
    os.umask(old)


@pytest.mark.parametrize("mask,mode", [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)])
@pytest.mark.parametrize("unnamed", [True, False])
def test_a_new_file_follows_the_umask(tmp_path, umask, mask, mode, unnamed):
    from ikviewer.core.files import write_atomic

    umask(mask)
    write_atomic(tmp_path / "new.amc", "text\n", unnamed=unnamed)
    assert (tmp_path / "new.amc").stat().st_mode & 0o777 == mode


def test_save_motion_gives_a_new_file_the_umask_mode(tmp_path, umask):
    sk = ik.load_skeleton(ASSETS_DIR / "default.asf")
    umask(0o022)
    ik.save_motion(ik.load_motion(ASSETS_DIR / "wave.amc", sk), tmp_path / "w.amc")
    ik.save_skeleton(sk, tmp_path / "s.asf")
    assert (tmp_path / "w.amc").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "s.asf").stat().st_mode & 0o777 == 0o644


@pytest.mark.parametrize("unnamed", [True, False])
def test_replacing_a_file_keeps_its_mode(tmp_path, umask, unnamed):
    from ikviewer.core.files import write_atomic

    umask(0o077)
    target = tmp_path / "shared.amc"
    target.write_text("old\n")
    target.chmod(0o664)
    write_atomic(target, "new\n", unnamed=unnamed)
    assert target.stat().st_mode & 0o777 == 0o664 and target.read_text() == "new\n"


def test_saving_over_a_folder_is_a_package_error(tmp_path):
    sk = ik.load_skeleton(ASSETS_DIR / "default.asf")
    (tmp_path / "dir.asf").mkdir()
    with pytest.raises(IkViewerError, match="cannot write"):
        ik.save_skeleton(sk, tmp_path / "dir.asf")

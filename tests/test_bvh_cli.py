"""The command line with BVH: convert in both directions, info/fk/solve on a .bvh."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_ikviewer as run

import ikviewer as ik


@pytest.fixture(scope="module")
def take(tmp_path_factory, assets_dir):
    """The bundled wave take written as BVH by the CLI at 60 fps."""
    out = tmp_path_factory.mktemp("bvh") / "wave.bvh"
    run(
        "convert", assets_dir / "wave.amc", out, "--skeleton", assets_dir / "default.asf",
        "--fps", "60",
    )  # fmt: skip
    return out


def test_convert_amc_to_bvh_keeps_the_fk(take, assets_dir):
    sk, mo = ik.load_files(assets_dir / "default.asf", assets_dir / "wave.amc")
    bsk, bmo = ik.load_bvh(take)
    assert bmo.frame_rate == 60 and bmo.n_frames == mo.n_frames
    a = ik.forward_kinematics(sk, mo.values).ends
    b = ik.forward_kinematics(bsk, bmo.values).ends
    cols = [bsk.bone_index(n) for n in sk.names if n.lower() in bsk._index]
    rows = [i for i, n in enumerate(sk.names) if n.lower() in bsk._index]
    assert np.abs(a[:, rows] - b[:, cols]).max() < 1e-9 * sk.height()
    assert "Frame Time: 0.016666666666666666" in take.read_text()


def test_convert_order_and_decimals_options(tmp_path, assets_dir):
    out = tmp_path / "o.bvh"
    run(
        "convert", assets_dir / "wave.amc", out, "--skeleton", assets_dir / "default.asf",
        "--order", "zxy", "--decimals", "3", "--keep-empty-joints",
    )  # fmt: skip
    text = out.read_text()
    assert "JOINT lhipjoint" in text
    assert "CHANNELS 3 Zrotation Xrotation Yrotation" in text
    row = text.split("Frame Time:")[1].splitlines()[1].split()
    assert all(len(v.split(".")[1]) == 3 for v in row)


def test_convert_bvh_to_amc_writes_its_asf_beside_it(take, tmp_path):
    proc = run("convert", take, tmp_path / "w.amc")
    assert (tmp_path / "w.asf").is_file() and (tmp_path / "w.amc").is_file()
    assert "wrote" in proc.stdout
    sk, mo = ik.load_files(tmp_path / "w.asf", tmp_path / "w.amc")
    bsk, bmo = ik.load_bvh(take)
    assert sk.names[0] == "root" and sk.names[1:] == bsk.names[1:]
    a = ik.forward_kinematics(sk, mo.values).ends
    b = ik.forward_kinematics(bsk, bmo.values).ends
    assert np.abs(a - b).max() < 1e-7 * sk.height()  # AMC: 10 significant digits


def test_convert_bvh_to_amc_against_a_matching_skeleton(take, tmp_path):
    run("convert", take, tmp_path / "s.asf")
    run("convert", take, tmp_path / "m.amc", "--skeleton", tmp_path / "s.asf")
    assert not (tmp_path / "m.asf").exists()
    sk, mo = ik.load_files(tmp_path / "s.asf", tmp_path / "m.amc")
    assert mo.n_frames == ik.load_bvh(take)[1].n_frames


def test_convert_bvh_to_amc_refuses_a_skeleton_that_does_not_match(take, tmp_path, default_asf):
    proc = run("convert", take, tmp_path / "m.amc", "--skeleton", default_asf, check=False)
    assert proc.returncode == 2
    assert proc.stderr.startswith("ikviewer: convert: ") and "does not match" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not (tmp_path / "m.amc").exists()


def test_info_and_fk_take_a_bvh_in_place_of_asf_and_amc(take):
    out = run("info", take).stdout
    assert "bones: " in out and "60 Hz" in out
    doc = json.loads(run("fk", take, "--frames", "0,5", "--json").stdout)
    sk, mo = ik.load_bvh(take)
    fk = ik.forward_kinematics(sk, mo.values[[0, 5]])
    order = list(sk.file_order)
    assert np.allclose(doc["frames"][1]["end"], fk.ends[1][order], atol=1e-12)


def test_solve_takes_a_bvh(take):
    doc = json.loads(
        run(
            "solve", take, "--start", "lhumerus", "--end", "lhand", "--target", "5", "15", "5",
            "--json",
        ).stdout
    )  # fmt: skip
    assert doc["status"] in ("converged", "unreachable", "max_iterations")
    assert {"lhumerus", "lhand"} <= set(doc["chain"])


def test_a_bad_bvh_is_one_line_on_stderr(tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT a\n{\n  OFFSET 0 zero 0\n}\n")
    proc = run("info", bad, check=False)
    assert proc.returncode == 2
    assert proc.stderr == f"ikviewer: {bad}:4: OFFSET: expected a finite number, found 'zero'\n"


def test_convert_asf_to_bvh_writes_the_rest_pose(tmp_path, default_asf):
    run("convert", default_asf, tmp_path / "rest.bvh")
    sk, mo = ik.load_bvh(tmp_path / "rest.bvh")
    src = ik.load_skeleton(default_asf)
    assert mo.n_frames == 1 and "Frames: 1" in (tmp_path / "rest.bvh").read_text()
    a = ik.forward_kinematics(src, src.rest_pose()).ends
    b = ik.forward_kinematics(sk, mo.values[0]).ends
    rows = [i for i, n in enumerate(src.names) if n.lower() in sk._index]
    assert np.abs(a[rows] - b[[sk.bone_index(src.names[i]) for i in rows]]).max() < 1e-12


def test_convert_rejects_bad_decimals_in_one_line(tmp_path, assets_dir):
    proc = run(
        "convert", assets_dir / "wave.amc", tmp_path / "o.bvh", "--skeleton",
        assets_dir / "default.asf", "--decimals", "40", check=False,
    )  # fmt: skip
    assert proc.returncode == 2 and proc.stderr.startswith("ikviewer: decimals must be")
    assert not (tmp_path / "o.bvh").exists()

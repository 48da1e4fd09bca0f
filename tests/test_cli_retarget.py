"""``ikviewer retarget`` and ``ikviewer batch --retarget-to`` on real files."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from helpers import run_ikviewer

import ikviewer as ik
from ikviewer.core.retarget import REPORT_KEYS


@pytest.fixture
def short_take(tmp_path, data_file):
    """01.asf and the first 240 frames of 01_01 (2 s) in a temporary folder."""
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    shutil.copy(data_file("01.asf"), tmp_path / "01.asf")
    ik.save_motion(ik.Motion(sk, mo.values[:240]), tmp_path / "01_01.amc")
    return tmp_path


def test_retarget_writes_the_motion_and_the_report(short_take, data_file):
    out, rep = short_take / "out.amc", short_take / "r.json"
    proc = run_ikviewer("retarget", short_take / "01.asf", short_take / "01_01.amc", "--to",
                        data_file("11.asf"), "--out", out, "--report", rep)  # fmt: skip
    assert proc.stdout.startswith(f"wrote {out}: 240 frames, 31 bones mapped")
    report = json.loads(rep.read_text())
    assert list(report) == list(REPORT_KEYS)
    mo = ik.load_motion(out, ik.load_skeleton(data_file("11.asf")))
    assert mo.n_frames == 240
    assert max(report["slide_after"]) <= 1e-3 * ik.load_skeleton(data_file("11.asf")).height()


def test_retarget_onto_a_bvh_target_writes_bvh(short_take, data_file):
    sk = ik.load_skeleton(data_file("11.asf"))
    rig = short_take / "rig.bvh"
    ik.save_bvh(sk, ik.Motion(sk, np.zeros((1, sk.n_dofs))), rig)
    out = short_take / "out.bvh"
    run_ikviewer("retarget", short_take / "01.asf", short_take / "01_01.amc", "--to", rig,
                 "--out", out, "--in-place", "--no-ik")  # fmt: skip
    tk, mo = ik.load_bvh(out)
    assert mo.n_frames == 240 and tk.names == ik.load_bvh(rig)[0].names


def test_print_map_prints_json_to_pass_back(short_take, data_file):
    proc = run_ikviewer("retarget", "--print-map", short_take / "01.asf", "--to",
                        data_file("HDM_dg.asf"))  # fmt: skip
    doc = json.loads(proc.stdout)
    assert doc["map"]["lfemur"] == "lfemur" and doc["format"] == "ikviewer-bonemap"
    doc["map"] = {"lfemur": "lfemur", "ltibia": "ltibia", "root": "root"}
    path = short_take / "map.json"
    path.write_text(json.dumps(doc))
    proc = run_ikviewer("retarget", "--print-map", short_take / "01.asf", "--to",
                        data_file("HDM_dg.asf"), "--map", path)  # fmt: skip
    assert json.loads(proc.stdout)["map"] == doc["map"]


def test_print_map_names_the_files_not_this_machines_paths(short_take, data_file):
    """The map is a file to share: it names the skeletons as the viewer's Save map does."""
    proc = run_ikviewer("retarget", "--print-map", short_take / "01.asf", "--to",
                        data_file("HDM_dg.asf"))  # fmt: skip
    doc = json.loads(proc.stdout)
    assert (doc["source"], doc["target"]) == ("01.asf", "HDM_dg.asf")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--map", "BAD"], "bone map: the target has no bone 'Nope'"),
        (["--out", "x.txt"], "expected a file name ending in .amc or .bvh"),
        ([], "give --out"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(short_take, data_file, args, message):
    bad = short_take / "bad.json"
    bad.write_text(json.dumps({"map": {"lfemur": "Nope"}}))
    args = [str(bad) if a == "BAD" else a for a in args]
    if "--out" not in args and "give --out" not in message:
        args += ["--out", str(short_take / "o.amc")]
    proc = run_ikviewer("retarget", short_take / "01.asf", short_take / "01_01.amc", "--to",
                        data_file("11.asf"), *args, check=False)  # fmt: skip
    assert proc.returncode == 2
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_a_target_without_legs_is_refused(short_take, data_file):
    (short_take / "stick.bvh").write_text(
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        " JOINT Spine\n {\n  OFFSET 0 5 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
        "  End Site\n  {\n   OFFSET 0 5 0\n  }\n }\n}\nMOTION\nFrames: 1\n"
        "Frame Time: 0.0083333\n0 0 0 0 0 0\n"
    )
    args = ("retarget", short_take / "01.asf", short_take / "01_01.amc", "--to",
            short_take / "stick.bvh", "--out", short_take / "o.bvh")  # fmt: skip
    proc = run_ikviewer(*args, check=False)
    assert proc.returncode == 2 and "no legs found" in proc.stderr


def test_batch_retargets_a_folder_and_resumes(short_take, data_file):
    dest = short_take / "out"
    args = ("batch", short_take, "--retarget-to", data_file("skeleton.asf"), "--out", dest,
            "--jobs", "1")  # fmt: skip
    proc = run_ikviewer(*args)
    assert "retargeted 1 clip (240 frames)" in proc.stdout
    mo = ik.load_motion(dest / "01_01.amc", ik.load_skeleton(data_file("skeleton.asf")))
    assert mo.n_frames == 240
    assert "1 up to date" in run_ikviewer(*args).stdout

"""The command line: info, fk --json, solve --json/--out, convert, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import ikviewer as ik


def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [sys.executable, "-m", "ikviewer", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    if check and proc.returncode != 0:
        raise AssertionError(proc.stderr)
    return proc


def test_info_lists_bones_dofs_limits_units_and_frames(data_file):
    out = run("info", data_file("01.asf"), data_file("01_01.amc")).stdout
    assert "bones: 31" in out and "dofs: 62" in out
    assert "length 0.45" in out and "angle deg" in out
    assert "lfemur" in out and "rx [-160, 20]" in out
    assert "frames: 2751" in out and "120 Hz" in out


def test_fk_json_has_the_documented_shape_and_values(data_file):
    asf, amc = data_file("01.asf"), data_file("01_01.amc")
    doc = json.loads(run("fk", asf, amc, "--frames", "0,10,2750", "--json").stdout)
    assert set(doc) == {"bones", "frames"}
    sk = ik.load_skeleton(asf)
    assert doc["bones"][0] == "root"
    assert doc["bones"] == [sk.names[i] for i in sk.file_order]
    assert doc["bones"][1] == "lhipjoint"  # ASF order, not breadth-first
    assert [f["index"] for f in doc["frames"]] == [0, 10, 2750]
    assert [f["number"] for f in doc["frames"]] == [1, 11, 2751]
    mo = ik.load_motion(amc, sk)
    fk = ik.forward_kinematics(sk, mo.values[10])
    frame = doc["frames"][1]
    assert set(frame) == {"index", "number", "start", "end"}
    for k, name in enumerate(doc["bones"]):
        i = sk.bone_index(name)
        assert np.allclose(frame["start"][k], fk.starts[i])
        assert np.allclose(frame["end"][k], fk.ends[i])


def test_fk_without_motion_gives_the_rest_pose(data_file):
    asf = data_file("skeleton.asf")
    doc = json.loads(run("fk", asf, "--json").stdout)
    assert len(doc["frames"]) == 1 and doc["frames"][0]["index"] == 0
    sk = ik.load_skeleton(asf)
    i = doc["bones"].index("ltibia")
    b = sk.bone_index("ltibia")
    delta = np.subtract(doc["frames"][0]["end"][i], doc["frames"][0]["start"][i])
    assert np.allclose(delta, sk.directions[b] * sk.lengths[b])


def test_solve_json_and_out_give_a_pose_that_reaches_the_target(data_file, tmp_path):
    asf, amc = data_file("skeleton.asf"), data_file("IK.amc")
    out = tmp_path / "solved.amc"
    proc = run(
        "solve",
        asf,
        "--motion",
        amc,
        "--start",
        "lowerback",
        "--end",
        "rfingers",
        "--target",
        "3",
        "17",
        "-10",
        "--epsilon",
        "1e-5",
        "--json",
        "--out",
        out,
    )
    doc = json.loads(proc.stdout)
    assert set(doc) == {"status", "iterations", "error", "end_position", "chain", "pose"}
    assert doc["status"] == "converged" and doc["error"] < 1e-5
    assert doc["chain"][0] == "rfingers" and doc["chain"][-1] == "lowerback"
    sk = ik.load_skeleton(asf)
    assert set(doc["pose"]) == {sk.names[i] for i in range(sk.n_bones) if sk.dof_count[i]}
    assert len(doc["pose"]["root"]) == 6 and len(doc["pose"]["rhand"]) == 2
    pose = sk.pose_from_dict(doc["pose"], "deg")
    end = ik.forward_kinematics(sk, pose).ends[sk.bone_index("rfingers")]
    assert np.allclose(end, [3, 17, -10], atol=1e-4)
    written = ik.load_motion(out, sk)
    assert written.n_frames == 1
    assert np.allclose(written.values[0], pose, atol=1e-9)


def test_convert_degrees_to_radians_and_crlf_to_lf(data_file, tmp_path):
    asf, amc = data_file("11.asf"), data_file("11_01.amc")
    run("convert", amc, tmp_path / "r.amc", "--skeleton", asf, "--angles", "radians")
    run("convert", asf, tmp_path / "c.asf")
    raw = (tmp_path / "r.amc").read_bytes()
    assert b"\r\n" not in raw and b":RADIANS" in raw
    sk = ik.load_skeleton(tmp_path / "c.asf")
    assert np.allclose(
        ik.load_motion(tmp_path / "r.amc", sk).values,
        ik.load_motion(amc, ik.load_skeleton(asf)).values,
        rtol=1e-9,
    )


def _solve_01(d, end="rhand", target="1 2 3", *extra):
    """``ikviewer solve`` arguments on 01.asf from lowerback."""
    return ["solve", d("01.asf"), "--start", "lowerback", "--end", end, "--target"] + [
        *target.split(),
        *extra,
    ]


@pytest.mark.parametrize(
    "make_args,words",
    [
        (lambda d, t: ["info", t / "missing.asf"], "cannot read"),
        (lambda d, t: ["fk", d("01.asf"), d("IK.amc"), "--frames", "5"], "out of range"),
        (lambda d, t: _solve_01(d, "nose", "0 0 0"), "unknown bone 'nose'"),
        (lambda d, t: _solve_01(d, "rhand", "nan 0 0"), "finite"),
        (
            lambda d, t: _solve_01(d, "rhand", "1 2 3", "--max-angle", "0"),
            "--max-angle must be a number of degrees > 0",
        ),
    ],
)
def test_bad_input_prints_one_line_and_exits_2(data_file, tmp_path, make_args, words):
    proc = run(*make_args(data_file, tmp_path), check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0]
    assert "Traceback" not in proc.stderr


def test_bad_file_error_names_file_and_line(data_file, tmp_path):
    bad = tmp_path / "bad.amc"
    text = data_file("IK.amc").read_text().replace("rtibia 66.7935", "rtibia 66.7935 1")
    bad.write_text(text)
    proc = run("info", data_file("skeleton.asf"), bad, check=False)
    assert proc.returncode == 2
    line = next(n for n, s in enumerate(text.splitlines(), 1) if s.startswith("rtibia"))
    assert f"bad.amc:{line}: bone 'rtibia': expected 1 values" in proc.stderr


@pytest.mark.parametrize(
    "argv,expected",
    [
        ([], ["view"]),
        (["01.asf", "01_01.amc"], ["view", "01.asf", "01_01.amc"]),
        (["--quit-after-frames", "3"], ["view", "--quit-after-frames", "3"]),
        (["info", "01.asf"], ["info", "01.asf"]),
        (["--help"], ["--help"]),
    ],
)
def test_the_viewer_is_the_default_command(argv, expected):
    from ikviewer.cli import with_default_command

    assert with_default_command(argv) == expected

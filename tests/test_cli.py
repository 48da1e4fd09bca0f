"""The command line: info, fk --json, solve --json/--out, convert, one-line errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import run_ikviewer as run

import ikviewer as ik
from ikviewer.core.lexer import MAX_FILE_BYTES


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


# ----- every bad invocation: one line, exit 2, never a traceback -------------------------
ASSETS = Path(__file__).resolve().parent.parent / "assets" / "asf_amc"
ASF, AMC = str(ASSETS / "default.asf"), str(ASSETS / "wave.amc")  # wave.amc: 480 frames
SOLVE = ["solve", ASF, "--start", "lowerback", "--end", "rhand", "--target", "1", "2", "3"]


def _odd_files(t: Path) -> dict[str, str]:
    """A FIFO, a folder, an over-size (sparse) file and a bad AMC under ``t``."""
    os.mkfifo(t / "fifo.amc")
    (t / "folder.asf").mkdir()
    with open(t / "huge.amc", "wb") as f:
        f.truncate(MAX_FILE_BYTES + 1)
    (t / "bad.amc").write_text(Path(AMC).read_text().replace("\n1\n", "\n\xb2\n", 1))
    names = ("fifo.amc", "folder.asf", "huge.amc", "bad.amc")
    return {k.split(".")[0]: str(t / k) for k in names}


BAD_INVOCATIONS = [
    ("info", "{missing}"),
    ("info", "{fifo}"),
    ("info", ASF, "{fifo}"),
    ("info", "/dev/zero"),
    ("info", ASF, "/dev/zero"),
    ("info", "{folder}"),
    ("info", ASF, "{huge}"),
    ("info", ASF, "{bad}"),
    ("info", ASF, AMC, "--frame-rate", "0"),
    ("info", ASF, "--frame-rate", "fast"),
    ("info",),
    ("info", ASF, "--bogus"),
    ("convert", "{fifo}", "{tmp}/out.amc", "--skeleton", ASF),
    ("convert", ASF, "{tmp}/no/such/folder/out.asf"),
    ("convert", ASF, "{folder}"),
    ("convert", AMC, "{tmp}/out.amc"),
    ("fk", ASF, AMC, "--frames", "0-10000000000"),
    ("fk", ASF, AMC, "--frames", "1--2"),
    ("fk", ASF, AMC, "--frames", "3-1"),
    ("fk", ASF, AMC, "--frames", "480"),
    ("fk", ASF, AMC, "--frames", "-1"),
    ("fk", ASF, AMC, "--frames", "1.5"),
    ("fk", ASF, AMC, "--frames", "5-"),
    ("fk", ASF, AMC, "--frames", "\xb2"),
    ("fk", ASF, AMC, "--frames", "9" * 5000),
    ("fk", ASF, AMC, "--frames", ","),
    ("fk", ASF, "--frames", "1"),
    (*SOLVE, "--max-iterations", "1000000000000"),
    (*SOLVE, "--max-iterations", "1e12"),
    (*SOLVE, "--max-iterations", "1e30"),
    (*SOLVE, "--max-iterations", "-1"),
    (*SOLVE, "--max-iterations", "2.5"),
    (*SOLVE, "--max-iterations", "inf"),
    (*SOLVE, "--max-iterations", "nan"),
    (*SOLVE, "--frame", "x"),
    (*SOLVE, "--method", "newton"),
    (*SOLVE, "--out", "{tmp}/no/such/folder/pose.amc"),
    (*SOLVE, "--out", "{folder}"),
    ("solve", ASF, "--start", "lowerback", "--end", "rhand", "--target", "1", "2"),
    ("render", ASF, "--out", "{tmp}"),
    ("render", ASF, "--out", "{tmp}/"),
    ("render", ASF, "--out", "{tmp}/picture"),
    ("render", ASF, "--out", "{tmp}/picture.jpg"),
    ("render", ASF, "--out", "/proc/picture.png"),
    ("render", ASF, "--out", "{tmp}/no/such/folder/picture.png"),
    ("render", ASF, "--out", "{tmp}/x.png", "--size", "10x10"),
    ("render", ASF, "--out", "{tmp}/x.png", "--size", "big"),
    ("render", ASF),
    ("frobnicate",),
]


@pytest.fixture
def bad_invocation_files(tmp_path):
    names = _odd_files(tmp_path)
    return {**names, "tmp": str(tmp_path), "missing": str(tmp_path / "missing.asf")}


@pytest.mark.parametrize(
    "argv", BAD_INVOCATIONS, ids=lambda a: " ".join(Path(x).name for x in a)[:60]
)
def test_every_bad_invocation_is_one_line_and_exit_2(bad_invocation_files, capsys, argv):
    from ikviewer.cli import main

    status = main([a.format(**bad_invocation_files) for a in argv])
    out = capsys.readouterr()
    assert status == 2
    lines = out.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("ikviewer: "), out.err
    assert not lines[0].startswith("ikviewer: ikviewer")
    assert "Traceback" not in out.err and out.out == ""


def test_render_refuses_a_missing_folder_as_solve_and_convert_do(tmp_path, capsys):
    from ikviewer.cli import main

    for argv in (
        ["render", ASF, "--out", str(tmp_path / "new" / "x.png")],
        [*SOLVE, "--out", str(tmp_path / "new" / "x.amc")],
        ["convert", ASF, str(tmp_path / "new" / "x.asf")],
    ):
        assert main(argv) == 2
        assert "does not exist" in capsys.readouterr().err
    assert sorted(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "spec,frames",
    [("0,10,479", [0, 10, 479]), ("5-7", [5, 6, 7]), ("3-3, 1", [3, 1]), (None, None)],
)
def test_fk_frames_accepts_indices_and_ranges(capsys, spec, frames):
    from ikviewer.cli import main

    assert main(["fk", ASF, AMC, "--json"] + (["--frames", spec] if spec else [])) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [f["index"] for f in doc["frames"]] == (frames or list(range(480)))


def test_convert_writes_a_file_with_the_umask_mode(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "ikviewer", "convert", AMC, tmp_path / "w.amc", "--skeleton", ASF],
        capture_output=True,
        text=True,
        umask=0o022,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "w.amc").stat().st_mode & 0o777 == 0o644


# ----- the same commands on the bundled files (a clone without ../shared tests them) ------
def test_info_on_the_bundled_files(capsys):
    from ikviewer.cli import main

    assert main(["info", ASF, AMC]) == 0
    out = capsys.readouterr().out
    assert "bones: 31" in out and "frames: 480" in out and "angle deg" in out


def test_convert_of_the_bundled_files_reads_back_bit_for_bit(tmp_path, capsys):
    from ikviewer.cli import main

    assert main(["convert", ASF, str(tmp_path / "s.asf"), "--angles", "radians"]) == 0
    args = ["convert", AMC, str(tmp_path / "m.amc"), "--skeleton", ASF, "--angles", "radians"]
    assert main(args) == 0
    sk = ik.load_skeleton(ASF)
    back_sk = ik.load_skeleton(tmp_path / "s.asf")
    assert back_sk.axis_angles.tobytes() == sk.axis_angles.tobytes()
    assert back_sk.limits.tobytes() == sk.limits.tobytes()
    back = ik.load_motion(tmp_path / "m.amc", back_sk)
    assert back.values.tobytes() == ik.load_motion(AMC, sk).values.tobytes()


def test_solve_on_the_bundled_skeleton_reaches_a_near_target(capsys):
    from ikviewer.cli import main

    sk = ik.load_skeleton(ASF)
    end = ik.forward_kinematics(sk, sk.rest_pose()).ends[sk.bone_index("rhand")]
    target = [f"{v:.6f}" for v in end + [0.5, 0.5, 0.5]]
    argv = ["solve", ASF, "--start", "lowerback", "--end", "rhand", "--target", *target]
    assert main([*argv, "--epsilon", "1e-4", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "converged" and doc["error"] < 1e-4

"""``ikviewer render``: one frame offscreen through EGL (no window), with the viewer's
renderer, after solving IK when a target is given."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from ikviewer.cli import main


def png(path):
    with Image.open(path) as im:
        return im.size, np.asarray(im.convert("RGB")).astype(np.int16)


def test_render_default_skeleton(default_asf, tmp_path, capsys):
    out = tmp_path / "default.png"
    assert main(["render", str(default_asf), "--out", str(out)]) == 0
    size, px = png(out)
    assert size == (1280, 720)
    assert px.std() > 5
    assert "wrote" in capsys.readouterr().out


def test_render_real_data_frame_and_size(data_file, tmp_path):
    out = tmp_path / "walk.png"
    rc = main(
        [
            "render",
            str(data_file("01.asf")),
            str(data_file("01_01.amc")),
            "--frame",
            "120",
            "--size",
            "640x360",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    size, _ = png(out)
    assert size == (640, 360)


def test_target_changes_the_image(default_asf, tmp_path, capsys):
    pose = default_asf.parent / "default_pose.amc"
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    common = [
        "render",
        str(default_asf),
        str(pose),
        "--size",
        "480x320",
        "--start",
        "lowerback",
        "--end",
        "rhand",
    ]
    assert main([*common, "--out", str(a)]) == 0
    assert main([*common, "--target", "-8", "22", "10", "--out", str(b)]) == 0
    assert "IK converged" in capsys.readouterr().out
    (sa, pa), (sb, pb) = png(a), png(b)
    assert sa == sb == (480, 320)
    assert np.abs(pa - pb).mean() > 1.0


def test_render_through_the_installed_command(data_file, tmp_path):
    out = tmp_path / "cmd.png"
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}  # EGL needs no display
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "ikviewer",
            "render",
            str(data_file("HDM_dg.asf")),
            str(data_file("HDM_dg_06-03_03_120.amc")),
            "--target",
            "0",
            "40",
            "10",
            "--size",
            "400x300",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    assert png(out)[0] == (400, 300)


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["--size", "big"], r"--size"),
        (["--end", "no_such_bone"], r"no_such_bone"),
        (["--frame", "5"], r"--frame"),
    ],
)
def test_bad_arguments_exit_2(default_asf, tmp_path, capsys, args, pattern):
    rc = main(["render", str(default_asf), "--out", str(tmp_path / "x.png"), *args])
    assert rc == 2
    assert re.search(pattern, capsys.readouterr().err)
    assert not (tmp_path / "x.png").exists()


def test_bad_file_exits_2_with_file_and_line(tmp_path, capsys, default_asf):
    bad = tmp_path / "bad.asf"
    bad.write_text(":version 1.10\n:units\n  length seven\n")
    rc = main(["render", str(bad), "--out", str(tmp_path / "x.png")])
    assert rc == 2
    err = capsys.readouterr().err
    assert re.search(rf"{re.escape(str(bad))}:\d+: ", err), err
    bad_amc = tmp_path / "bad.amc"
    bad_amc.write_text(":DEGREES\n1\nroot 0 0 zero 0 0 0\n")
    rc = main(["render", str(default_asf), str(bad_amc), "--out", str(tmp_path / "x.png")])
    assert rc == 2
    assert re.search(rf"{re.escape(str(bad_amc))}:\d+: ", capsys.readouterr().err)

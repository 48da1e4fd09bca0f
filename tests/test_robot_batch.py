"""``ikviewer batch DIR --retarget-to ROBOT.xml``: every take of a folder onto a robot, the
same qpos whatever the number of jobs, and a second run skips what is done."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run_ikviewer

from ikviewer.core.amc import save_motion
from ikviewer.core.formats import load_files
from ikviewer.core.skeleton import Motion


def short_takes(data_file, folder):
    """01.asf and two short pieces of 01_01 in ``folder``."""
    folder.mkdir()
    (folder / "01.asf").symlink_to(data_file("01.asf"))
    sk, mo = load_files(data_file("01.asf"), data_file("01_01.amc"))
    for name, (a, b) in {"01_01a.amc": (0, 150), "01_01b.amc": (400, 560)}.items():
        save_motion(Motion(sk, mo.values[a:b], frame_rate=120.0), folder / name)


def test_batch_retargets_every_take_identically_with_one_or_two_jobs(data_file, g1_dir, tmp_path):
    src = tmp_path / "takes"
    short_takes(data_file, src)
    robot = g1_dir / "g1_mocap_29dof.xml"
    outs = {}
    for jobs in (1, 2):
        out = tmp_path / f"out{jobs}"
        proc = run_ikviewer("batch", src, "--retarget-to", robot, "--out", out,
                            "--jobs", jobs)  # fmt: skip
        assert "retargeted 2 clips (310 frames)" in proc.stdout
        outs[jobs] = out
    for name in ("01_01a.npz", "01_01b.npz"):
        with np.load(outs[1] / name) as a, np.load(outs[2] / name) as b:
            assert set(a.files) == {"qpos", "root_pos", "root_quat", "dof_pos",
                                    "joint_names", "fps"}  # fmt: skip
            assert np.array_equal(a["qpos"], b["qpos"])
    again = run_ikviewer("batch", src, "--retarget-to", robot, "--out", outs[1])
    assert "2 up to date; 0 failed" in again.stdout


def test_batch_on_a_local_ray_writes_what_the_local_run_writes(data_file, g1_dir, tmp_path):
    pytest.importorskip("ray")
    src = tmp_path / "takes"
    short_takes(data_file, src)
    robot = g1_dir / "g1_mocap_29dof.xml"
    local, on_ray = tmp_path / "local", tmp_path / "ray"
    run_ikviewer("batch", src, "--retarget-to", robot, "--out", local, "--jobs", 1)
    proc = run_ikviewer("batch", src, "--retarget-to", robot, "--out", on_ray, "--jobs", 2,
                        "--ray", timeout=600)  # fmt: skip
    assert "retargeted 2 clips (310 frames)" in proc.stdout
    for name in ("01_01a.npz", "01_01b.npz"):
        with np.load(local / name) as a, np.load(on_ray / name) as b:
            assert np.array_equal(a["qpos"], b["qpos"])

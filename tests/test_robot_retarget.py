"""A CMU take retargeted onto the G1: the files ``ikviewer retarget ... --to`` writes, and
its quality checked with MuJoCo's own FK of the output."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_ikviewer

from ikviewer.cli_robot import write_robot_output
from ikviewer.core.formats import load_files
from ikviewer.core.robot_io import csv_header, load_robot

mujoco = pytest.importorskip("mujoco")

G1 = "g1_mocap_29dof.xml"
NPZ_KEYS = {"qpos", "root_pos", "root_quat", "dof_pos", "joint_names", "fps"}


@pytest.fixture(scope="module")
def take(data_file, g1_dir, tmp_path_factory):
    """01_01 onto the G1 through the CLI: (npz arrays, report, robot, MuJoCo model)."""
    d = tmp_path_factory.mktemp("retarget")
    out, rep = d / "g1.npz", d / "report.json"
    proc = run_ikviewer("retarget", data_file("01.asf"), data_file("01_01.amc"), "--to",
                        g1_dir / G1, "--out", out, "--report", rep)  # fmt: skip
    assert "limit violations" in proc.stdout
    with np.load(out) as z:
        arrays = {k: z[k] for k in z.files}
    model = mujoco.MjModel.from_xml_path(str(g1_dir / G1))
    return arrays, json.loads(rep.read_text()), load_robot(g1_dir / G1), model


def mujoco_bodies(model, qpos, names):
    data = mujoco.MjData(model)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in names]
    out = np.empty((qpos.shape[0], len(ids), 3))
    for f, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[f] = data.xpos[ids]
    return out


def test_the_npz_holds_exactly_the_qpos_arrays_in_mujoco_order(take):
    z, report, robot, model = take
    assert set(z) == NPZ_KEYS
    n = report["frames"]
    assert n == 2751 and z["qpos"].shape == (n, model.nq) and float(z["fps"]) == 120.0
    names = [model.joint(i).name for i in range(1, model.njnt)]
    assert z["joint_names"].tolist() == names
    assert np.array_equal(z["qpos"], np.hstack([z["root_pos"], z["root_quat"], z["dof_pos"]]))
    assert np.allclose(np.linalg.norm(z["root_quat"], axis=1), 1.0, atol=1e-12)


def test_mujoco_fk_of_the_output_keeps_limits_and_planted_feet(take):
    z, report, robot, model = take
    q = z["dof_pos"]
    lo, hi = model.jnt_range[1:].T
    assert int(((q < lo - 1e-9) | (q > hi + 1e-9)).sum()) == 0
    feet = list(report["foot_contacts"])
    pos = mujoco_bodies(model, z["qpos"], feet)
    checked = 0
    for k, foot in enumerate(feet):
        sole = report["sole_height_m"][foot]
        for a, b in report["foot_contacts"][foot]:
            p = pos[a : b + 1, k]
            assert np.linalg.norm(p[:, :2] - p[0, :2], axis=1).max() <= 0.005  # slide
            assert np.abs(p[:, 2] - sole).max() <= 0.005  # on the floor (z up)
            checked += b - a + 1
    assert checked > 1000  # 01_01 stands and lands on its feet for most of the take


def test_no_joint_jumps_further_than_the_source_and_the_first_frame_is_settled(take):
    z, report, robot, model = take
    step = np.degrees(np.abs(np.diff(z["dof_pos"], axis=0)).max())
    assert step <= 1.5 * report["source_max_step_deg"]
    assert report["first_frame_error_m"] <= 2 * report["median_error_m"] + 0.005


def test_csv_and_amc_outputs_hold_the_same_motion(take, data_file, g1_dir, tmp_path):
    z, report, robot, model = take
    from ikviewer.core.skeleton import Motion

    motion = Motion(robot.skeleton, robot.pose_from_qpos(z["qpos"][:50]), frame_rate=120.0)
    csv, amc = tmp_path / "g1.csv", tmp_path / "g1.amc"
    write_robot_output(robot, motion, csv)
    write_robot_output(robot, motion, amc)
    lines = csv.read_text().splitlines()
    assert lines[0].split(",") == csv_header(robot)
    assert np.abs(np.loadtxt(csv, delimiter=",", skiprows=1) - z["qpos"][:50]).max() < 1e-12
    sk, mo = load_files(g1_dir / G1, amc)
    assert np.abs(robot.qpos_from_pose(mo.values)[:, 7:] - z["dof_pos"][:50]).max() < 1e-12


def test_a_bad_robot_file_is_one_line_naming_it_and_exit_2(data_file, tmp_path):
    bad = tmp_path / "robot.xml"
    bad.write_text("<mujoco><worldbody><body name='b'><joint type='ball'/></body></worldbody>")
    proc = run_ikviewer("retarget", data_file("01.asf"), data_file("01_01.amc"), "--to", bad,
                        "--out", tmp_path / "x.npz", check=False)  # fmt: skip
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "robot.xml" in proc.stderr


@pytest.mark.parametrize(
    "asf,amc", [("11.asf", "11_01.amc"), ("HDM_dg.asf", "HDM_dg_06-03_03_120.amc")]
)
def test_other_subjects_takes_keep_their_feet_planted_on_the_g1(data_file, g1_dir, asf, amc):
    from ikviewer.core.robot_retarget import retarget_to_robot

    sk, mo = load_files(data_file(asf), data_file(amc))
    res = retarget_to_robot(sk, mo, load_robot(g1_dir / G1))
    r = res.report
    assert sum(b - a + 1 for runs in r["foot_contacts"].values() for a, b in runs) > 50
    assert r["limit_violations"] == 0
    assert r["foot_slide_mm"] <= 5.0 and r["foot_height_mm"] <= 5.0
    assert r["max_joint_step_deg"] <= 1.5 * r["source_max_step_deg"]

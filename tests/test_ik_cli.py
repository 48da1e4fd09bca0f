"""`ikviewer solve`: options from SolverOptions and presets, statuses, bad budgets."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_ikviewer as run

import ikviewer as ik
from ikviewer.core.options import PRESETS


def _chain(asf, *extra):
    return ["solve", asf, "--start", "lowerback", "--end", "rhand", *extra]


def test_preset_natural_gives_the_api_solve_with_that_preset(default_asf):
    target = [-5.0, 15.0, 8.0]
    doc = json.loads(
        run(*_chain(default_asf, "--target", *target, "--preset", "natural", "--json")).stdout
    )
    sk = ik.load_skeleton(default_asf)
    res = ik.IKSolver(sk, "lowerback", "rhand").solve(sk.rest_pose(), target, PRESETS["natural"])
    assert doc["status"] == res.status and doc["iterations"] == res.iterations
    assert np.allclose(sk.pose_from_dict(doc["pose"], "deg"), res.pose, atol=1e-9)


def test_an_option_given_changes_only_that_field_of_the_preset(default_asf):
    target = [-5.0, 15.0, 8.0]
    args = ("--target", *target, "--preset", "natural", "--epsilon", "1e-7", "--json")
    doc = json.loads(run(*_chain(default_asf, *args)).stdout)
    sk = ik.load_skeleton(default_asf)
    opts = PRESETS["natural"].replace(epsilon=1e-7)
    res = ik.IKSolver(sk, "lowerback", "rhand").solve(sk.rest_pose(), target, opts)
    assert doc["iterations"] == res.iterations and doc["error"] == pytest.approx(res.error)


def test_budget_spent_while_improving_prints_max_iterations(default_asf):
    args = ("--target", -25, 8, 0, "--step", "0.1", "--max-iterations", "3")
    out = run(*_chain(default_asf, *args)).stdout
    assert out.startswith("status: max_iterations  iterations: 3")


@pytest.mark.parametrize("budget", ["1e30", "1000000000000", "inf", "nan", "2.5", "ten"])
def test_bad_budget_is_one_line_and_exit_2(default_asf, budget):
    proc = run(*_chain(default_asf, "--target", 1, 2, 3, "--max-iterations", budget), check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and ("max-iterations" in lines[0] or "max_iterations" in lines[0])
    assert "Traceback" not in proc.stderr


def test_far_target_is_one_line_and_exit_2(default_asf):
    proc = run(*_chain(default_asf, "--target", "1e300", 0, 0), check=False)
    assert proc.returncode == 2 and "within" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_effectors_pins_and_orientation_json(default_asf, assets_dir, tmp_path):
    amc = assets_dir / "wave.amc"
    out = tmp_path / "pose.amc"
    sk = ik.load_skeleton(default_asf)
    mo = ik.load_motion(amc, sk)
    fk = ik.forward_kinematics(sk, mo.pose(30))
    goal = fk.ends[sk.bone_index("rhand")] + [1.0, 1.0, 0.0]
    args = ["solve", default_asf, "--motion", amc, "--frame", "30", "--pin", "lfoot"]
    args += ["--pin", "rfoot", "--effector", "rhand", *goal, "--orient", "rhand", 10, 20, 30]
    args += ["--root", "free", "--epsilon", "1e-6", "--json", "--out", out]
    doc = json.loads(run(*args).stdout)
    assert set(doc) == {"status", "iterations", "effectors", "notices", "pose"}
    assert doc["status"] == "converged"
    assert [e["bone"] for e in doc["effectors"]] == ["lfoot", "rfoot", "rhand"]
    keys = {"bone", "kind", "target", "orientation", "position", "error"}
    keys |= {"orientation_error_deg", "status"}
    for e in doc["effectors"]:
        assert set(e) == keys
    rhand = doc["effectors"][2]
    assert rhand["kind"] == "goal" and np.allclose(rhand["target"], goal)
    assert np.allclose(rhand["orientation"], [10, 20, 30])
    assert rhand["orientation_error_deg"] < 0.06
    assert set(doc["pose"]) == set(sk.names)  # every bone, [] for those without dofs
    pose = sk.pose_from_dict({k: v for k, v in doc["pose"].items() if v}, "deg")
    now = ik.forward_kinematics(sk, pose)
    assert np.allclose(now.ends[sk.bone_index("rhand")], goal, atol=1e-5)
    assert np.allclose(now.ends[sk.bone_index("lfoot")], fk.ends[sk.bone_index("lfoot")])
    a = np.radians([10, 20, 30])
    assert np.allclose(
        now.rotations[sk.bone_index("rhand")],
        ik.Effector("rhand", orientation=a).orientation,
        atol=1e-3,
    )
    assert np.allclose(ik.load_motion(out, sk).values[0], pose, atol=1e-9)


@pytest.mark.parametrize(
    "extra,words",
    [
        (["--effector", "nose", 1, 2, 3], "unknown bone 'nose'"),
        (["--pin", "rhand", "--effector", "rhand", 1, 2, 3], "both as a pin and as a goal"),
        (["--effector", "rhand", 1, 2, 3, "--effector", "RHAND", 1, 2, 3], "given twice"),
        (["--pin", "lfoot", "--pin", "lfoot"], "given twice"),
        (["--effector", "rhand", "nan", 2, 3], "finite"),
        (["--orient", "rhand", 1, "x", 3], "expected a number"),
        (["--effector", "rhand", 1, 2], "expected 4 arguments"),
        (["--pin", "rhand", "--start", "lowerback"], "either"),
        (["--pin", "rhand", "--root", "loose"], "invalid choice"),
        ([], "needs"),
    ],
)
def test_bad_effector_arguments_are_one_line_and_exit_2(default_asf, extra, words):
    proc = run("solve", default_asf, *extra, check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], proc.stderr
    assert lines[0].startswith("ikviewer: ")


def test_an_orientation_at_a_90_degree_tilt_keeps_its_turn_in_the_json(default_asf):
    args = ["solve", default_asf, "--effector", "rhand", 0, 20, 0]
    args += ["--orient", "rhand", 0, 90, 30, "--max-iterations", 1, "--json"]
    rhand = json.loads(run(*args, check=False).stdout)["effectors"][0]
    assert np.allclose(rhand["orientation"], [0, 90, 30], atol=1e-9)


def test_solve_has_no_frame_rate_option(default_asf):
    # a one-pose solve has no use for a frame rate: the option is refused, not ignored
    proc = run("solve", default_asf, "--pin", "lfoot", "--frame-rate", 60, check=False)
    assert proc.returncode == 2 and "--frame-rate" in proc.stderr


def test_strict_limits_clamp_a_start_beyond_its_limits_and_the_default_does_not(data_file):
    asf, amc = data_file("skeleton.asf"), data_file("IK.amc")
    sk = ik.load_skeleton(asf)
    pose = ik.load_motion(amc, sk).pose(0)
    lo = float(np.degrees(sk.limits[sk.dof_slice("lthumb").start + 1, 0]))
    target = ik.forward_kinematics(sk, pose).ends[sk.bone_index("lthumb")] + [0.5, 0.5, 0.0]
    args = ["solve", asf, "--motion", amc, "--frame", "0", "--start", "lclavicle"]
    args += ["--end", "lthumb", "--target", *target.tolist(), "--json"]
    thumb = [
        json.loads(run(*args, *extra).stdout)["pose"]["lthumb"][1]
        for extra in ([], ["--strict-limits"])
    ]
    assert thumb[0] < lo - 100  # -286.656 deg in IK.amc: left where the take has it
    assert thumb[1] >= lo - 1e-9  # clamped onto the ASF limit


def test_pins_that_miss_are_said_to_miss_in_the_json(data_file):
    # weighted priorities let a far goal drag the pinned feet: the JSON says so
    args = ["solve", data_file("01.asf"), "--pin", "lfoot", "--pin", "rfoot"]
    args += ["--effector", "lhand", 0, 60, 0, "--priorities", "weighted", "--damping", 5]
    doc = json.loads(run(*args, "--root", "free", "--json").stdout)
    feet = [e for e in doc["effectors"] if e["kind"] == "pin"]
    assert all(e["status"] != "converged" and e["error"] > 1e-3 for e in feet)
    assert any("pin on lfoot misses by" in n for n in doc["notices"])

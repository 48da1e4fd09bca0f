"""`ikviewer solve`: options from SolverOptions and presets, statuses, bad budgets."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core.options import PRESETS


def run(*args, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [sys.executable, "-m", "ikviewer", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    if check and proc.returncode != 0:
        raise AssertionError(proc.stderr)
    return proc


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

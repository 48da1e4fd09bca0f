"""The solver's options and statuses: SolverOptions wiring, what `unreachable` means across
repeated calls, budgets and targets that must be refused, the one-shot solve_ik."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ikviewer as ik
from ikviewer import InputError
from ikviewer.core.options import METHODS, PRESETS, SolverOptions


@pytest.fixture
def sk(default_asf):
    return ik.load_skeleton(default_asf)


def _far_left_target(sk, solver):
    """The viewer's case of issue 8: the hand's rest position moved to x = -25."""
    t = ik.forward_kinematics(sk, sk.rest_pose()).ends[solver.end].copy()
    t[0] = -25.0
    return t


def test_repeated_small_budgets_keep_approaching_then_hold_still(sk):
    """The viewer calls solve every frame with 10 iterations from the last pose: the chain
    must keep approaching (status max_iterations) until the closest pose, then hold."""
    solver = ik.IKSolver(sk, "lowerback", "rhand", weights="natural")
    target = _far_left_target(sk, solver)
    opts = SolverOptions(step=0.1, max_iterations=10, damping=0.1)
    pose, errors, statuses = sk.rest_pose(), [], []
    for _ in range(200):
        res = solver.solve(pose, target, opts)
        pose = res.pose
        errors.append(res.error)
        statuses.append(res.status)
        if res.status == "unreachable":
            break
    assert statuses[-1] == "unreachable"
    # every call that spent its whole budget improving says so, not "unreachable"
    assert all(s == "max_iterations" for s in statuses[:-1])
    assert len(statuses) > 1
    assert np.all(np.diff(errors) <= 0)
    # the closest pose a single long solve finds
    long = solver.solve(sk.rest_pose(), target, opts.replace(max_iterations=100_000))
    assert long.status == "unreachable"
    assert errors[-1] == pytest.approx(long.error, rel=1e-3)
    # and from there it holds still
    again = solver.solve(pose, target, opts)
    assert again.status == "unreachable" and again.iterations == 0
    assert np.array_equal(again.pose, pose)


def test_a_budget_that_runs_out_while_improving_is_max_iterations(sk):
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    target = _far_left_target(sk, solver)
    res = solver.solve(sk.rest_pose(), target, step=0.1, max_iterations=3)
    assert res.status == "max_iterations" and res.iterations == 3


def test_options_object_and_overrides_give_the_same_solve(sk):
    solver = ik.IKSolver(sk, "lowerback", "rfingers")
    target = ik.forward_kinematics(sk, sk.rest_pose()).ends[solver.end] + [1.0, 2.0, 1.0]
    opts = SolverOptions(method="dls", damping=0.1, epsilon=1e-6)
    a = solver.solve(sk.rest_pose(), target, opts)
    b = ik.IKSolver(sk, "lowerback", "rfingers").solve(
        sk.rest_pose(), target, method="dls", damping=0.1, epsilon=1e-6
    )
    c = solver.solve(sk.rest_pose(), target, SolverOptions(), **opts.solve_kwargs())
    assert np.array_equal(a.pose, b.pose) and np.array_equal(a.pose, c.pose)


def test_a_preset_sets_the_weights_too(sk):
    pose = sk.rest_pose()
    natural = PRESETS["natural"]
    target = ik.forward_kinematics(sk, pose).ends[sk.bone_index("rhand")] + [1.0, 3.0, 4.0]
    a = ik.IKSolver(sk, "lowerback", "rhand").solve(pose, target, natural)
    b = ik.IKSolver(sk, "lowerback", "rhand", weights="natural").solve(
        pose, target, method=natural.method
    )
    assert np.array_equal(a.pose, b.pose)


def test_solver_methods_are_the_options_methods(sk):
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    target = ik.forward_kinematics(sk, sk.rest_pose()).ends[solver.end] + [1.0, 1.0, 1.0]
    for method in METHODS:
        assert solver.solve(sk.rest_pose(), target, method=method).status == "converged"


@pytest.mark.parametrize("budget", [math.inf, math.nan, 1.5, -1, 10**12, 1e30, "10", True, None])
def test_bad_iteration_budgets_are_input_errors(sk, budget):
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    with pytest.raises(InputError, match="max_iterations"):
        solver.solve(sk.rest_pose(), (0.0, 10.0, 5.0), max_iterations=budget)
    with pytest.raises(InputError, match="max_iterations"):
        SolverOptions(max_iterations=budget)


def test_a_huge_budget_allocates_only_what_the_iterations_use(sk):
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    target = ik.forward_kinematics(sk, sk.rest_pose()).ends[solver.end] + [1.0, 2.0, 1.0]
    res = solver.solve(sk.rest_pose(), target, step=0.01, epsilon=1e-9, max_iterations=10**6)
    assert res.status == "converged"
    assert res.history.shape == (res.iterations + 1,)
    assert res.iterations > 512  # more than one chunk of history
    assert np.all(np.diff(res.history) <= 0) and res.history[-1] == res.error


def test_unknown_solve_option_is_an_input_error(sk):
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    with pytest.raises(InputError, match="unknown solve option"):
        solver.solve(sk.rest_pose(), (0.0, 10.0, 5.0), epsilom=1e-3)


@pytest.mark.parametrize("value", [1e300, -1e13, 1.7e308])
def test_targets_beyond_the_documented_magnitude_are_refused(sk, value):
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    with pytest.raises(InputError, match="within"):
        solver.solve(sk.rest_pose(), (value, 0.0, 0.0))


def test_a_far_but_allowed_target_gives_a_finite_error(sk):
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    res = solver.solve(sk.rest_pose(), (1e12, 1e12, -1e12))
    assert res.status == "unreachable" and math.isfinite(res.error)
    assert np.isfinite(res.pose).all()


def test_solve_ik_gives_what_a_kept_solver_gives(sk):
    pose = sk.rest_pose()
    target = ik.forward_kinematics(sk, pose).ends[sk.bone_index("rfingers")] + [1.0, 2.0, 0.5]
    kept = ik.IKSolver(sk, "lowerback", "rfingers", weights="natural")
    for _ in range(2):  # the second call reuses the cached set-up
        res = ik.solve_ik(sk, pose, "lowerback", "rfingers", target, weights="natural")
        assert np.array_equal(res.pose, kept.solve(pose, target).pose)
    opts = PRESETS["natural"]
    a = ik.solve_ik(sk, pose, "lowerback", "rfingers", target, options=opts)
    b = ik.IKSolver(sk, "lowerback", "rfingers").solve(pose, target, opts)
    assert np.array_equal(a.pose, b.pose)
    # a later call with other weights is not affected by the cached solver's last ones
    c = ik.solve_ik(sk, pose, "lowerback", "rfingers", target)
    d = ik.IKSolver(sk, "lowerback", "rfingers").solve(pose, target)
    assert np.array_equal(c.pose, d.pose)

"""A bounded IK stress test: random start poses, effectors, goals (reachable and not) and
options on the bundled skeleton. Every solve must give a finite pose, no limit violated,
nothing moved outside the solver's dofs, and pins exact.

Run it long with ``IKVIEWER_STRESS=100000 scripts/test -k stress`` (the number of solves
of each kind; the default keeps the suite fast).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core.body import BodySolver
from ikviewer.core.effectors import Effector
from ikviewer.core.options import METHODS, SolverOptions

SOLVES = int(os.environ.get("IKVIEWER_STRESS", "300"))
LEAVES = ("lfoot", "rfoot", "lhand", "rhand", "head", "ltoes", "rthumb", "lfingers")


@pytest.fixture(scope="module")
def sk(assets_dir):
    return ik.load_skeleton(assets_dir / "default.asf")


def _random_pose(sk, rng, inside=True):
    lo = np.where(np.isfinite(sk.limits[:, 0]), sk.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(sk.limits[:, 1]), sk.limits[:, 1], np.pi)
    pose = rng.uniform(lo, hi)
    if not inside:
        pose += rng.normal(0, 0.3, sk.n_dofs)
    pose[sk.dof_kind >= 3] = rng.uniform(-5, 5, int((sk.dof_kind >= 3).sum()))
    return pose


def _random_effectors(sk, rng, height):
    names = rng.choice(LEAVES, size=rng.integers(1, 5), replace=False)
    goal_fk = ik.forward_kinematics(sk, _random_pose(sk, rng))
    effs = []
    for name in names:
        b = sk.bone_index(name)
        if rng.random() < 0.35:
            effs.append(Effector.pin(name))
            continue
        pos = goal_fk.ends[b] + (rng.normal(0, height, 3) if rng.random() < 0.3 else 0.0)
        rot = goal_fk.rotations[b] if rng.random() < 0.5 else None
        effs.append(Effector(name, pos if rot is None or rng.random() < 0.7 else None, rot))
    return effs


def test_random_full_body_solves_hold_their_guarantees(sk):
    rng = np.random.default_rng(2026)
    height = sk.height()
    solvers = {root: BodySolver(sk, root) for root in ("fixed", "rotate", "free")}
    for n in range(SOLVES):
        root = ("fixed", "rotate", "free")[n % 3]
        solver = solvers[root]
        inside = rng.random() < 0.8
        start = _random_pose(sk, rng, inside)
        effs = _random_effectors(sk, rng, height)
        opts = SolverOptions(
            method=METHODS[n % len(METHODS)],
            step=float(rng.choice([1.0, 0.5])),
            max_iterations=int(rng.integers(1, 60)),
            max_angle=float(rng.choice([1.0, np.inf])),
        )
        res = solver.solve(start, effs, opts)
        cols = solver.columns_for([sk.bone_index(e.bone) for e in effs])
        assert np.isfinite(res.pose).all(), n
        assert _no_further_beyond(sk, start, res.pose, cols), n
        others = np.setdiff1d(np.arange(sk.n_dofs), cols)
        assert np.array_equal(res.pose[others], start[others]), n
        if inside:
            for e in res.effectors:
                if e.kind == "pin":
                    assert e.error <= 1e-9 * height, (n, e)
                    assert e.orientation_error <= 1e-9, (n, e)


def _no_further_beyond(sk, start, pose, cols) -> bool:
    """Every dof of ``cols`` within its limits, or no further beyond one than the start
    (the one limits policy, docs/ik.md)."""
    lo = np.minimum(sk.limits[cols, 0], start[cols])
    hi = np.maximum(sk.limits[cols, 1], start[cols])
    q = pose[cols]
    return bool(np.all(q >= lo) and np.all(q <= hi))


def test_random_chain_solves_hold_their_guarantees(sk):
    rng = np.random.default_rng(7)
    chains = [("lowerback", "rfingers"), ("lfemur", "ltoes"), ("lhand", "rhand")]
    solvers = [ik.IKSolver(sk, s, e, include_root=bool(i % 2)) for i, (s, e) in enumerate(chains)]
    for n in range(3 * SOLVES):
        solver = solvers[n % len(solvers)]
        start = _random_pose(sk, rng, inside=rng.random() < 0.8)
        target = rng.normal(0, 15, 3)
        opts = SolverOptions(
            method=METHODS[n % len(METHODS)],
            step=float(rng.choice([1.0, 0.3])),
            max_iterations=int(rng.integers(1, 80)),
        )
        res = solver.solve(start, target, opts)
        assert np.isfinite(res.pose).all() and np.isfinite(res.error)
        assert _no_further_beyond(sk, start, res.pose, solver.columns), n
        assert np.all(np.diff(res.history) <= 0), n

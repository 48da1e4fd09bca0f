"""The engine's tasks and limits, one file each (core/tasks, core/limits): each task's
error, computed by its own file, changes with every dof as its Jacobian rows say
(central finite differences: d error / d dof = -J, the error being goal minus what the
pose achieves), and the limits narrow ranges as documented. Real skeletons when
../shared is there, the bundled one always."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import SKELETONS

import ikviewer as ik
from ikviewer.core.body import BodySolver
from ikviewer.core.effectors import Effector
from ikviewer.core.limits import take_limits, velocity_limits
from ikviewer.core.limits._velocity_kernel import velocity_bounds
from ikviewer.core.limits.joint import widen
from ikviewer.core.tasks.orientation import orientation_error
from ikviewer.core.tasks.pin import within
from ikviewer.core.tasks.position import position_error
from ikviewer.core.tasks.posture import posture_merit, posture_pull

H = 1e-6


@pytest.fixture
def skeleton(data_file, assets_dir, request):
    name = request.param
    path = assets_dir / name if name == "default.asf" else data_file(name)
    return ik.load_skeleton(path)


def _case(sk, seed):
    """(pose, two leaf bones, the solver) of a random pose with the root free."""
    rng = np.random.default_rng(seed)
    pose = rng.uniform(-1.0, 1.0, sk.n_dofs)
    leaves = [b for b in range(1, sk.n_bones) if not sk.children[b]]
    bones = [int(b) for b in rng.choice(leaves, size=min(2, len(leaves)), replace=False)]
    return pose, bones, BodySolver(sk, "free")


def _errors(sk, pose, bones, goals, kind):
    """The task's own error rows (3 per bone, unit weights) at ``pose``."""
    fk = ik.forward_kinematics(sk, pose)
    e, rw = np.zeros(3 * len(bones)), np.ones(3 * len(bones))
    t3, v3 = np.zeros((3, 3)), np.zeros(3)
    for k, b in enumerate(bones):
        if kind == "position":
            position_error(goals, k, fk.ends, b, rw, 3 * k, e)
        else:
            orientation_error(goals, k, fk.rotations, b, rw, 3 * k, e, t3, v3)
    return e


def _check_rows(sk, pose, bones, goals, kind, effectors, solver):
    jac = solver.jacobian(pose, effectors)
    cols = solver.columns_for(bones)
    for c, d in enumerate(cols):
        qp, qm = pose.copy(), pose.copy()
        qp[d] += H
        qm[d] -= H
        fd = (_errors(sk, qp, bones, goals, kind) - _errors(sk, qm, bones, goals, kind)) / (2 * H)
        scale = max(np.linalg.norm(fd), 1.0)
        assert np.linalg.norm(fd + jac[:, c]) / scale < 1e-6, (kind, c)


@pytest.mark.parametrize("skeleton", [*SKELETONS, "default.asf"], indirect=True)
def test_position_rows_are_the_derivative_of_the_position_error(skeleton):
    sk = skeleton
    pose, bones, solver = _case(sk, 3)
    goals = np.random.default_rng(4).normal(0, sk.height(), (len(bones), 3))
    effs = [Effector(sk.names[b], position=goals[k]) for k, b in enumerate(bones)]
    _check_rows(sk, pose, bones, goals, "position", effs, solver)


@pytest.mark.parametrize("skeleton", [*SKELETONS, "default.asf"], indirect=True)
def test_orientation_rows_are_the_derivative_of_the_orientation_error_at_its_goal(skeleton):
    """At the goal the rotation log's own Jacobian is the identity, so there the error's
    derivative is exactly minus the rows (away from it the engine's linear model is that
    first-order one)."""
    sk = skeleton
    pose, bones, solver = _case(sk, 5)
    goals = np.array(ik.forward_kinematics(sk, pose).rotations)[bones]
    effs = [Effector(sk.names[b], orientation=goals[k]) for k, b in enumerate(bones)]
    _check_rows(sk, pose, bones, goals, "orientation", effs, solver)


def test_orientation_error_is_the_angle_also_at_a_half_turn():
    g = np.eye(3)[None]
    half = np.diag([1.0, -1.0, -1.0])[None]  # pi about x
    e = np.zeros(3)
    angle = orientation_error(half, 0, g, 0, np.ones(3), 0, e, np.zeros((3, 3)), np.zeros(3))
    assert angle == pytest.approx(np.pi) and np.linalg.norm(e) == pytest.approx(np.pi)


def test_posture_rows_are_the_identity_in_scaled_dofs():
    rng = np.random.default_rng(2)
    q, qref = rng.normal(size=9), rng.normal(size=9)
    cols, sw = np.array([1, 4, 7]), rng.uniform(0.5, 2.0, 3)
    out = np.zeros(3)
    posture_pull(q, qref, cols, sw, out)
    for c in range(3):  # a step u in scaled dofs moves q by sw u: the error by -u
        qp, qm = q.copy(), q.copy()
        qp[cols[c]] += sw[c] * H
        qm[cols[c]] -= sw[c] * H
        up, um = np.zeros(3), np.zeros(3)
        posture_pull(qp, qref, cols, sw, up)
        posture_pull(qm, qref, cols, sw, um)
        assert np.allclose((up - um) / (2 * H), -np.eye(3)[c], atol=1e-8)
    assert posture_merit(q, qref, cols, sw) == pytest.approx(out @ out)


def test_pins_count_as_held_only_within_their_tolerance():
    perr, rerr = np.array([1e-10, 2e-3]), np.array([0.0, 1e-12])
    ef = np.array([3, 1], dtype=np.int64)  # position and orientation; position only
    assert within(perr, rerr, ef, 1, 1e-9, 1e-9)
    assert not within(perr, rerr, ef, 2, 1e-9, 1e-9)
    assert not within(perr, np.array([1e-6, 0.0]), ef, 1, 1e-9, 1e-9)


def test_joint_limits_widen_to_what_the_take_goes_through(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    cols = np.flatnonzero(sk.rotation_mask)
    lo, hi = take_limits(sk, mo.values, cols, strict=False)
    src = mo.values[:, cols]
    assert np.all(lo <= src.min(axis=0)) and np.all(hi >= src.max(axis=0))
    assert np.all(lo <= sk.limits[cols, 0]) and np.all(hi >= sk.limits[cols, 1])
    slo, shi = take_limits(sk, mo.values, cols, strict=True)
    assert np.array_equal(slo, sk.limits[cols, 0]) and np.array_equal(shi, sk.limits[cols, 1])
    wlo, whi = widen(sk.limits[cols, 0], sk.limits[cols, 1], mo.values[0, cols])
    assert np.array_equal(wlo, np.minimum(sk.limits[cols, 0], mo.values[0, cols]))
    assert np.array_equal(whi, np.maximum(sk.limits[cols, 1], mo.values[0, cols]))


def test_velocity_limit_narrows_the_range_around_the_previous_frame(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    cols = np.flatnonzero(sk.rotation_mask)
    vmax = velocity_limits(sk, mo.values, cols)
    steps = np.abs(np.diff(mo.values[:, cols], axis=0)).max(axis=0)
    assert np.all(vmax > steps)  # the source's own steps always fit
    lo, hi = np.full(cols.size, -1.0), np.full(cols.size, 1.0)
    assert velocity_bounds(lo, hi, vmax, 0, 0.0) == (max(-1.0, -vmax[0]), min(1.0, vmax[0]))
    assert velocity_bounds(lo, hi, vmax, 0, 5.0) == (max(-1.0, 5.0 - vmax[0]), 1.0)


def test_widening_with_no_moving_dofs_or_no_frames_keeps_the_limits():
    """A pin on a bone whose path moves no dof (root fixed) has no columns at all."""
    empty = np.zeros(0)
    assert [a.size for a in widen(empty, empty, empty)] == [0, 0]
    lo, hi = np.array([-1.0]), np.array([1.0])
    assert widen(lo, hi, np.zeros((0, 1))) == (lo, hi)

"""The IK solver: exact Jacobian, convergence, limits, out of reach, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import SKELETONS

import ikviewer as ik
from ikviewer import IkViewerError, InputError

#: every solver test that needs no file of ../shared runs on the bundled skeleton too
WITH_DEFAULT = ["default.asf", "01.asf"]


@pytest.fixture
def skeleton_file(data_file, assets_dir):
    """``skeleton_file(name)``: the bundled ``default.asf`` or a real data file."""

    def get(name):
        return assets_dir / name if name == "default.asf" else data_file(name)

    return get


CHAINS = [
    ("lowerback", "rfingers"),
    ("lowerback", "lhand"),
    ("lfemur", "ltoes"),
    ("thorax", "head"),
    ("rclavicle", "rthumb"),
]


def _random_pose(sk, rng, columns, scale=0.6):
    """The rest pose with the chain's dofs drawn within their limits."""
    pose = sk.rest_pose()
    lim = sk.limits
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], -np.pi)
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], np.pi)
    mid = (lo + hi) / 2
    rot = sk.rotation_mask
    drawn = mid + rng.uniform(-0.5, 0.5, sk.n_dofs) * (hi - lo) * scale
    pose[columns] = drawn[columns]
    assert rot[columns].all()
    return pose


@pytest.mark.parametrize("asf", [*SKELETONS, "default.asf"])
def test_jacobian_matches_central_finite_differences(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    rng = np.random.default_rng(7)
    h = 1e-6
    for start, end in CHAINS:
        for include_root in (False, True):
            solver = ik.IKSolver(sk, start, end, include_root=include_root)
            for _ in range(3):
                pose = rng.uniform(-np.pi, np.pi, sk.n_dofs)
                jac = solver.jacobian(pose)
                for c, d in enumerate(solver.columns):
                    qp, qm = pose.copy(), pose.copy()
                    qp[d] += h
                    qm[d] -= h
                    fd = (
                        ik.forward_kinematics(sk, qp).ends[solver.end]
                        - ik.forward_kinematics(sk, qm).ends[solver.end]
                    ) / (2 * h)
                    scale = max(np.linalg.norm(fd), 1e-3 * solver.reach)
                    assert np.linalg.norm(jac[:, c] - fd) / scale < 1e-6, (start, end, d)


def test_jacobian_is_not_the_final_rotation_columns(data_file):
    """The seed's Jacobian used G's columns as axes: wrong for all but the first rotation."""
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    solver = ik.IKSolver(sk, "rhumerus", "rradius")
    pose = sk.rest_pose()
    pose[sk.dof_slice("rhumerus")] = [0.5, 0.7, 0.9]
    fk = ik.forward_kinematics(sk, pose)
    b = sk.bone_index("rhumerus")
    r = fk.ends[solver.end] - fk.starts[b]
    naive = np.stack([np.cross(fk.rotations[b][:, k], r) for k in range(3)], axis=1)
    cols = [
        list(solver.columns).index(d) for d in range(sk.dof_slice(b).start, sk.dof_slice(b).stop)
    ]
    exact = solver.jacobian(pose)[:, cols]
    # rx acts first, so G's x column is its true axis; ry and rz are wrong in the seed
    assert np.allclose(exact[:, 0], naive[:, 0])
    assert not np.allclose(exact[:, 1], naive[:, 1], atol=1e-3)
    assert not np.allclose(exact[:, 2], naive[:, 2], atol=1e-3)


@pytest.mark.parametrize("asf", [*SKELETONS, "default.asf"])
@pytest.mark.parametrize("method", ["pinv", "dls"])
def test_reachable_targets_converge_within_limits(skeleton_file, asf, method):
    sk = ik.load_skeleton(skeleton_file(asf))
    rng = np.random.default_rng(3)
    converged = total = 0
    for start, end in CHAINS:
        solver = ik.IKSolver(sk, start, end)
        lim = sk.limits[solver.columns]
        for _ in range(8):
            goal_pose = _random_pose(sk, rng, solver.columns)
            target = ik.forward_kinematics(sk, goal_pose).ends[solver.end]
            res = solver.solve(
                sk.rest_pose(),
                target,
                epsilon=1e-4 * solver.reach,
                max_iterations=200,
                method=method,
            )
            q = res.pose[solver.columns]
            assert np.all(q >= lim[:, 0]) and np.all(q <= lim[:, 1])
            end_pos = ik.forward_kinematics(sk, res.pose).ends[solver.end]
            assert np.allclose(end_pos, res.end_position)
            assert np.isclose(np.linalg.norm(target - end_pos), res.error)
            total += 1
            converged += res.status == "converged"
    # targets made from in-limit poses are reachable; limits can still trap a local solver
    assert converged / total >= 0.9


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_unlimited_arm_converges_in_few_iterations(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "rhumerus", "rhand")
    rng = np.random.default_rng(5)
    its = []
    for _ in range(40):
        goal = sk.rest_pose()
        goal[solver.columns] = rng.uniform(-1, 1, solver.n_columns)
        target = ik.forward_kinematics(sk, goal).ends[solver.end]
        res = solver.solve(sk.rest_pose(), target, epsilon=1e-6 * solver.reach, use_limits=False)
        assert res.status == "converged"
        its.append(res.iterations)
    assert np.median(its) <= 8


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_no_dof_turns_more_than_max_angle_in_one_iteration(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "rhumerus", "rhand")
    rng = np.random.default_rng(11)
    biggest = {0.5: 0.0, 0.3: 0.0, np.inf: 0.0}
    for _ in range(20):
        goal = sk.rest_pose()
        goal[solver.columns] = rng.uniform(-2, 2, solver.n_columns)
        target = ik.forward_kinematics(sk, goal).ends[solver.end]
        for max_angle in biggest:
            res = solver.solve(
                sk.rest_pose(), target, max_iterations=1, use_limits=False, max_angle=max_angle
            )
            turn = np.abs(res.pose - sk.rest_pose()).max()
            biggest[max_angle] = max(biggest[max_angle], turn)
    assert biggest[0.3] <= 0.3 + 1e-12
    assert biggest[0.5] <= 0.5 + 1e-12
    assert biggest[np.inf] > 0.5  # the plain step turns further: the bound is what holds it


@pytest.mark.parametrize("asf", ["default.asf", "skeleton.asf"])
def test_limits_hold_after_every_iteration(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "lowerback", "rfingers")
    lim = sk.limits[solver.columns]
    target = np.array([-10.0, 25.0, 10.0])
    pose = sk.rest_pose()
    for n in range(1, 15):
        res = solver.solve(pose, target, max_iterations=n)
        q = res.pose[solver.columns]
        assert np.all(q >= lim[:, 0]) and np.all(q <= lim[:, 1]), n


def _ik_amc_lthumb(data_file):
    sk = ik.load_skeleton(data_file("skeleton.asf"))
    pose = ik.load_motion(data_file("IK.amc"), sk).pose(0)
    solver = ik.IKSolver(sk, "lclavicle", "lthumb")
    d = sk.dof_slice("lthumb").start + 1
    assert pose[d] < sk.limits[d, 0]  # -286.656 deg
    target = ik.forward_kinematics(sk, pose).ends[solver.end] + [0.5, 0.5, 0.0]
    return sk, pose, solver, target


def test_a_start_pose_beyond_a_limit_goes_no_further_beyond_it(data_file):
    sk, pose, solver, target = _ik_amc_lthumb(data_file)
    res = solver.solve(pose, target)
    cols = solver.columns
    q = res.pose[cols]
    lo = np.minimum(sk.limits[cols, 0], pose[cols])
    hi = np.maximum(sk.limits[cols, 1], pose[cols])
    assert np.all(q >= lo) and np.all(q <= hi)
    # the dof beyond its limit is not snapped onto it
    assert (q < sk.limits[cols, 0] - 1.0).any()
    others = np.setdiff1d(np.arange(sk.n_dofs), cols)
    assert np.array_equal(res.pose[others], pose[others])


def test_strict_limits_clamp_a_start_pose_outside_them(data_file):
    sk, pose, solver, target = _ik_amc_lthumb(data_file)
    res = solver.solve(pose, target, ik.SolverOptions(strict_limits=True))
    q = res.pose[solver.columns]
    lim = sk.limits[solver.columns]
    assert np.all(q >= lim[:, 0]) and np.all(q <= lim[:, 1])
    # dofs outside the chain are returned as given
    others = np.setdiff1d(np.arange(sk.n_dofs), solver.columns)
    assert np.array_equal(res.pose[others], pose[others])


@pytest.mark.parametrize("asf", ["default.asf", "skeleton.asf"])
def test_without_limits_the_pose_may_leave_them(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "rhumerus", "rfingers")
    fk = ik.forward_kinematics(sk, sk.rest_pose())
    target = fk.starts[sk.bone_index("rhumerus")] + [0.0, 0.0, -6.0]  # behind the back
    free = solver.solve(sk.rest_pose(), target, use_limits=False)
    assert free.status == "converged"
    lim = sk.limits[solver.columns]
    q = free.pose[solver.columns]
    assert np.any(q < lim[:, 0]) or np.any(q > lim[:, 1])


@pytest.mark.parametrize("asf", WITH_DEFAULT)
@pytest.mark.parametrize("method", ["pinv", "dls", "dls-adaptive"])
def test_out_of_reach_target_is_reported_and_the_chain_points_at_it(skeleton_file, asf, method):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "rhumerus", "rhand")
    shoulder = ik.forward_kinematics(sk, sk.rest_pose()).starts[sk.bone_index("rhumerus")]
    direction = np.array([-0.3, 0.4, 0.8]) / np.linalg.norm([-0.3, 0.4, 0.8])
    target = shoulder + direction * solver.reach * 3
    res = solver.solve(sk.rest_pose(), target, method=method, use_limits=False)
    assert res.status == "unreachable"
    assert np.all(np.diff(res.history) <= 0)  # never worse than before: no flailing
    reach_dir = (res.end_position - shoulder) / np.linalg.norm(res.end_position - shoulder)
    assert reach_dir @ direction > 0.999
    assert res.error == pytest.approx(np.linalg.norm(target - shoulder) - solver.reach, rel=1e-3)
    # calling again with the same target does not move the pose
    again = solver.solve(res.pose, target, method=method, use_limits=False)
    assert np.allclose(again.pose, res.pose, atol=1e-6)
    assert again.status == "unreachable"


@pytest.mark.parametrize("radius,use_limits", [(40.0, False), (12.0, True), (12.0, False)])
@pytest.mark.parametrize("asf", ["default.asf", "skeleton.asf"])
def test_slowly_moving_target_gives_a_smoothly_moving_pose(skeleton_file, asf, radius, use_limits):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "lowerback", "rfingers")
    pose = sk.rest_pose()
    center = ik.forward_kinematics(sk, pose).starts[sk.bone_index("rhumerus")]
    jumps, statuses = [], set()
    for k in range(100):
        a = 0.01 * k
        target = center + radius * np.array([np.cos(a), 0.2, np.sin(a)])
        res = solver.solve(pose, target, max_iterations=20, use_limits=use_limits)
        if k > 5:
            jumps.append(np.abs(res.pose - pose).max())
            statuses.add(res.status)
        pose = res.pose
    assert max(jumps) < 0.05  # radians per frame, for 0.01 rad of target motion per frame
    if radius > solver.reach:
        # still approaching the moving target (max_iterations) or closest already
        assert statuses <= {"unreachable", "max_iterations"}
    else:
        assert statuses == {"converged"}


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_chain_through_the_common_ancestor(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "lhand", "rhand")
    names = solver.chain_names
    assert names[0] == "rhand" and names[-1] == "lhand" and "thorax" in names
    moving = {sk.names[b] for b in solver.moving}
    assert "lhand" not in moving and "rhand" in moving and "thorax" in moving


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_dofless_bones_give_no_columns_and_root_only_when_asked(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    legs = ik.IKSolver(sk, "root", "lfoot")
    assert legs.n_columns == 3 + 1 + 2  # lfemur rx ry rz, ltibia rx, lfoot rx rz
    with_root = ik.IKSolver(sk, "root", "lfoot", include_root=True)
    assert with_root.n_columns == legs.n_columns + 3  # rotations only, not TX TY TZ
    fk = ik.forward_kinematics(sk, sk.rest_pose())
    res = with_root.solve(sk.rest_pose(), fk.ends[with_root.end] + [0, 3, 3])
    assert not np.allclose(res.pose[3:6], 0)
    assert np.allclose(res.pose[:3], 0)


@pytest.mark.parametrize("asf", WITH_DEFAULT)
@pytest.mark.parametrize(
    "kwargs,words",
    [
        ({"target": [np.nan, 0, 0]}, "finite"),
        ({"target": [np.inf, 0, 0]}, "finite"),
        ({"target": [1, 2]}, "3 numbers"),
        ({"epsilon": -1.0}, "epsilon"),
        ({"step": 0.0}, "step"),
        ({"step": -0.5}, "step"),
        ({"method": "newton"}, "method"),
        ({"max_iterations": -1}, "max_iterations"),
        ({"max_angle": 0.0}, "max_angle"),
        ({"max_angle": np.nan}, "max_angle"),
        ({"target": [1, 2, 3, 4]}, "3 numbers"),
        ({"target": np.zeros(4)}, "3 numbers"),
    ],
)
def test_bad_solver_arguments_are_clear_value_errors(skeleton_file, asf, kwargs, words):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    args = {"target": [0.0, 10.0, 5.0]} | kwargs
    target = args.pop("target")
    with pytest.raises(InputError, match=words) as info:
        solver.solve(sk.rest_pose(), target, **args)
    assert isinstance(info.value, ValueError) and isinstance(info.value, IkViewerError)


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_unknown_bones_and_equal_bones_are_errors(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    with pytest.raises(InputError, match="unknown bone 'rhnad'"):
        ik.IKSolver(sk, "lowerback", "rhnad")
    with pytest.raises(InputError, match="same"):
        ik.IKSolver(sk, "rhand", "RHAND")


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_result_carries_the_error_history(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = ik.IKSolver(sk, "lowerback", "rhand")
    target = ik.forward_kinematics(sk, sk.rest_pose()).ends[solver.end] + [2.0, 3.0, 4.0]
    res = solver.solve(sk.rest_pose(), target, epsilon=1e-8)
    assert res.history.shape == (res.iterations + 1,)
    assert res.history[0] == pytest.approx(np.linalg.norm([2.0, 3.0, 4.0]))
    assert res.history[-1] == res.error
    budget = solver.solve(sk.rest_pose(), target, epsilon=1e-12, max_iterations=2)
    assert budget.status == "max_iterations" and budget.iterations == 2


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_natural_weights_keep_the_trunk_stiller_and_still_reach(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    pose = sk.rest_pose()
    fk = ik.forward_kinematics(sk, pose)
    target = fk.ends[sk.bone_index("rhand")] + [1.0, 3.0, 4.0]
    trunk = np.r_[sk.dof_slice("lowerback"), sk.dof_slice("upperback"), sk.dof_slice("thorax")]
    moved = {}
    for weights in ("uniform", "natural"):
        solver = ik.IKSolver(sk, "lowerback", "rhand", weights=weights)
        res = solver.solve(pose, target, epsilon=1e-6)
        assert res.status == "converged"
        moved[weights] = np.abs(res.pose[trunk]).sum()
    assert moved["natural"] < 0.7 * moved["uniform"]
    # a dict names bones; the solve with all weights 1 equals the uniform one
    a = ik.IKSolver(sk, "lowerback", "rhand", weights={"thorax": 1.0}).solve(pose, target)
    b = ik.IKSolver(sk, "lowerback", "rhand").solve(pose, target)
    assert np.array_equal(a.pose, b.pose)


@pytest.mark.parametrize("asf", WITH_DEFAULT)
@pytest.mark.parametrize(
    "weights,words",
    [
        ("stiff", "weights must be"),
        ({"thorax": 0.0}, "must be > 0"),
        ({"thorax": np.nan}, "must be > 0"),
        ({"nose": 1.0}, "unknown bone"),
    ],
)
def test_bad_weights_are_clear_errors(skeleton_file, asf, weights, words):
    sk = ik.load_skeleton(skeleton_file(asf))
    with pytest.raises(InputError, match=words):
        ik.IKSolver(sk, "lowerback", "rhand", weights=weights)


def _plain_clamped_loop(sk, solver, q0, target, eps, n=100):
    """The plain loop: full least-squares step, clamped into the limits, no line search."""
    q = q0.copy()
    lim = sk.limits[solver.columns]
    for _ in range(n):
        e = target - ik.forward_kinematics(sk, q).ends[solver.end]
        if np.linalg.norm(e) < eps:
            return True
        dq = np.linalg.pinv(solver.jacobian(q), rcond=1e-4) @ e
        q[solver.columns] = np.clip(q[solver.columns] + dq, lim[:, 0], lim[:, 1])
    return False


def _targets_within_limits(sk, solver, rng, n):
    lim = sk.limits[solver.columns]
    lo = np.where(np.isfinite(lim[:, 0]), lim[:, 0], -np.pi)
    hi = np.where(np.isfinite(lim[:, 1]), lim[:, 1], np.pi)
    for _ in range(n):
        goal = sk.rest_pose()
        goal[solver.columns] = rng.uniform(lo, hi)
        yield ik.forward_kinematics(sk, goal).ends[solver.end]


def test_never_worse_than_the_plain_clamped_loop_on_issue_cases(data_file):
    """CMU 01, random targets within the full limits, from the rest pose: the solves that
    ended unreachable / max_iterations before, and that the plain clamped loop reaches."""
    sk = ik.load_skeleton(data_file("01.asf"))
    rng = np.random.default_rng(0)
    cases = {"rhand": {1075, 1603, 1962}, "rfingers": {315, 615, 887, 1022, 1171, 1507}}
    for end, wanted in cases.items():
        solver = ik.IKSolver(sk, "lowerback", end)
        for k, target in enumerate(_targets_within_limits(sk, solver, rng, 2000)):
            if k in wanted:
                res = solver.solve(sk.rest_pose(), target)
                assert res.status == "converged", (end, k, res)
                assert np.all(np.diff(res.history) <= 0)


@pytest.mark.parametrize("asf", WITH_DEFAULT)
def test_targets_the_plain_clamped_loop_reaches_converge(skeleton_file, asf):
    sk = ik.load_skeleton(skeleton_file(asf))
    rng = np.random.default_rng(1)
    solver = ik.IKSolver(sk, "lowerback", "rfingers")
    for target in _targets_within_limits(sk, solver, rng, 300):
        res = solver.solve(sk.rest_pose(), target)
        if res.status != "converged":
            assert not _plain_clamped_loop(sk, solver, sk.rest_pose(), target, 1e-3)

"""Full-body IK: exact Jacobians, pins held with goals out of reach, hard limits, posture,
smoothness, per-effector status, bad input. Runs on the bundled skeleton and motion, and
on the real skeletons when ../shared is there."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import SKELETONS

import ikviewer as ik
from ikviewer import InputError
from ikviewer.core.body import BodySolver, solve_body
from ikviewer.core.effectors import Effector
from ikviewer.core.options import SolverOptions


@pytest.fixture
def skeleton_file(data_file, assets_dir):
    def get(name):
        return assets_dir / name if name == "default.asf" else data_file(name)

    return get


@pytest.fixture(scope="module")
def body(assets_dir):
    """The bundled skeleton and its wave motion (480 frames)."""
    sk = ik.load_skeleton(assets_dir / "default.asf")
    return sk, ik.load_motion(assets_dir / "wave.amc", sk)


def _rotvec(r):
    """Rotation vector of a rotation matrix near the identity (test-side, plain numpy)."""
    angle = np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2
    return v * (angle / np.sin(angle) if angle > 1e-12 else 1.0)


def _four(sk, mo, start, goal_frame, height_shift=0.0):
    """Both feet pinned, both hands with position and orientation goals from FK of
    another frame (moved with the root so they stay reachable)."""
    fk0 = ik.forward_kinematics(sk, mo.pose(start))
    fk1 = ik.forward_kinematics(sk, mo.pose(goal_frame))
    shift = fk0.starts[0] - fk1.starts[0] + [0.0, height_shift, 0.0]
    hands = [
        Effector(h, fk1.ends[sk.bone_index(h)] + shift, fk1.rotations[sk.bone_index(h)])
        for h in ("lhand", "rhand")
    ]
    return [Effector.pin("lfoot"), Effector.pin("rfoot"), *hands]


def _within_limits(sk, pose, cols):
    lim = sk.limits[cols]
    return np.all(pose[cols] >= lim[:, 0]) and np.all(pose[cols] <= lim[:, 1])


@pytest.mark.parametrize("asf", [*SKELETONS, "default.asf"])
@pytest.mark.parametrize("root", ["fixed", "free"])
def test_jacobian_matches_central_finite_differences(skeleton_file, asf, root):
    sk = ik.load_skeleton(skeleton_file(asf))
    solver = BodySolver(sk, root)
    rng = np.random.default_rng(5)
    leaves = [b for b in range(1, sk.n_bones) if not sk.children[b]]
    bones = [sk.names[b] for b in rng.choice(leaves, size=min(4, len(leaves)), replace=False)]
    effs = [Effector(b, position=(0, 0, 0), orientation=np.eye(3)) for b in bones]
    h = 1e-6
    for _ in range(2):
        pose = rng.uniform(-np.pi, np.pi, sk.n_dofs)
        pose[sk.dof_kind >= 3] = rng.uniform(-5, 5, int((sk.dof_kind >= 3).sum()))
        jac = solver.jacobian(pose, effs)
        cols = solver.columns_for([sk.bone_index(b) for b in bones])
        assert jac.shape == (6 * len(bones), cols.size)
        for c, d in enumerate(cols):
            qp, qm = pose.copy(), pose.copy()
            qp[d] += h
            qm[d] -= h
            fp, fm = ik.forward_kinematics(sk, qp), ik.forward_kinematics(sk, qm)
            for k, name in enumerate(bones):
                b = sk.bone_index(name)
                dpos = (fp.ends[b] - fm.ends[b]) / (2 * h)
                drot = _rotvec(fp.rotations[b] @ fm.rotations[b].T) / (2 * h)
                scale = max(np.linalg.norm(dpos), 1.0)
                assert np.linalg.norm(jac[6 * k : 6 * k + 3, c] - dpos) / scale < 1e-6
                assert np.linalg.norm(jac[6 * k + 3 : 6 * k + 6, c] - drot) < 1e-6


def test_four_effectors_converge_with_pins_exact(body):
    sk, mo = body
    height = sk.height()
    opts = SolverOptions(epsilon=1e-6 * height, angle_epsilon=1e-6)
    for start, goal in [(0, 120), (60, 300), (200, 450)]:
        effs = _four(sk, mo, start, goal)
        res = solve_body(sk, mo.pose(start), effs, root="free", options=opts)
        assert res.status == "converged"
        assert [e.status for e in res.effectors] == ["converged"] * 4
        for e in res.effectors[:2]:
            assert e.kind == "pin" and e.error <= 1e-9 * height
            assert e.orientation_error <= 1e-9
        fk = ik.forward_kinematics(sk, res.pose)
        for e in res.effectors:
            assert np.allclose(fk.ends[sk.bone_index(e.bone)], e.position)


def test_pins_stay_exact_and_still_with_a_goal_out_of_reach(body):
    sk, mo = body
    height = sk.height()
    pose = mo.pose(0)
    fk = ik.forward_kinematics(sk, pose)
    far = fk.ends[sk.bone_index("rhand")] + [3 * height, 0.0, 0.0]
    effs = [Effector.pin("lfoot"), Effector.pin("rfoot"), Effector("rhand", far)]
    res = solve_body(sk, pose, effs, root="free", max_iterations=500)
    assert res.status == "unreachable"
    assert res.effectors[2].status == "unreachable"
    for k, foot in enumerate(("lfoot", "rfoot")):
        b = sk.bone_index(foot)
        now = ik.forward_kinematics(sk, res.pose)
        assert np.linalg.norm(now.ends[b] - fk.ends[b]) <= 1e-9 * height
        assert np.abs(now.rotations[b] - fk.rotations[b]).max() <= 1e-9
        assert res.effectors[k].error <= 1e-9 * height
    cols = BodySolver(sk, "free").columns_for([sk.bone_index(n) for n in ("lfoot", "rhand")])
    assert _within_limits(sk, res.pose, cols)
    # the closest pose holds still: a second call does not move it
    again = solve_body(sk, res.pose, effs, root="free", max_iterations=500)
    assert again.status == "unreachable" and again.iterations == 0
    assert np.array_equal(again.pose, res.pose)


def test_small_budgets_report_max_iterations_until_the_closest_pose(body):
    sk, mo = body
    pose = mo.pose(0)
    far = ik.forward_kinematics(sk, pose).ends[sk.bone_index("rhand")] + [40.0, 10.0, 0.0]
    effs = [Effector.pin("lfoot"), Effector.pin("rfoot"), Effector("rhand", far)]
    statuses, errors = [], []
    for _ in range(300):
        res = solve_body(sk, pose, effs, root="free", step=0.3, max_iterations=5)
        statuses.append(res.status)
        errors.append(res.effectors[2].error)
        pose = res.pose
        if res.status == "unreachable":
            break
    assert statuses[-1] == "unreachable" and len(statuses) > 1
    assert set(statuses[:-1]) == {"max_iterations"}


def test_a_dof_at_its_limit_leaves_the_problem_and_pins_keep_their_accuracy(body):
    sk, mo = body
    height = sk.height()
    pose = mo.pose(100)
    fk = ik.forward_kinematics(sk, pose)
    # the right hand pulled far behind and up: elbow and shoulder limits are hit
    far = fk.ends[sk.bone_index("rhand")] + [0.0, 0.5 * height, -height]
    effs = [Effector.pin("lfoot"), Effector.pin("rfoot"), Effector("rhand", far)]
    res = solve_body(sk, pose, effs, root="free", max_iterations=300)
    cols = BodySolver(sk, "free").columns_for(
        [sk.bone_index(n) for n in ("lfoot", "rfoot", "rhand")]
    )
    lim = sk.limits[cols]
    q = res.pose[cols]
    assert _within_limits(sk, res.pose, cols)
    at_limit = np.isclose(q, lim[:, 0]) | np.isclose(q, lim[:, 1])
    assert at_limit.any()  # the case really exercises the limits
    assert res.effectors[0].error <= 1e-9 * height
    assert res.effectors[1].error <= 1e-9 * height


def test_posture_with_no_goals_leaves_the_pose_unchanged(body):
    sk, mo = body
    pose = mo.pose(50)
    effs = [Effector.pin("lfoot"), Effector.pin("rfoot"), Effector.pin("head")]
    res = solve_body(sk, pose, effs, posture=pose)
    assert res.status == "converged" and res.iterations == 0
    assert np.array_equal(res.pose, pose)
    none = solve_body(sk, pose, [], posture=pose)
    assert np.array_equal(none.pose, pose) and none.status == "converged"


def test_posture_pulls_the_dofs_the_goals_do_not_need(body):
    sk, mo = body
    start, ref = mo.pose(0), mo.pose(240)
    fk = ik.forward_kinematics(sk, start)
    goal = fk.ends[sk.bone_index("rhand")] + [1.0, 2.0, 1.0]
    effs = [Effector("rhand", goal)]
    opts = SolverOptions(epsilon=1e-6)
    plain = solve_body(sk, start, effs, root="fixed", options=opts)
    pulled = solve_body(sk, start, effs, root="fixed", options=opts, posture=ref)
    assert plain.status == "converged" and pulled.status == "converged"
    cols = BodySolver(sk, "fixed").columns_for([sk.bone_index("rhand")])
    assert np.linalg.norm(pulled.pose[cols] - ref[cols]) < np.linalg.norm(
        plain.pose[cols] - ref[cols]
    )


def test_slowly_moving_goal_gives_a_smoothly_moving_pose(body):
    sk, mo = body
    pose = mo.pose(0)
    fk = ik.forward_kinematics(sk, pose)
    center = fk.ends[sk.bone_index("rhand")]
    jumps = []
    for k in range(80):
        a = 0.02 * k
        goal = center + 3.0 * np.array([np.cos(a) - 1, np.sin(a), 0.0])
        effs = [Effector.pin("lfoot"), Effector.pin("rfoot"), Effector("rhand", goal)]
        res = solve_body(sk, pose, effs, root="free", max_iterations=20)
        assert np.isfinite(res.pose).all()
        if k:
            jumps.append(np.abs(res.pose - pose).max())
        pose = res.pose
    assert max(jumps) < 0.05


def test_each_effector_has_its_own_status(body):
    sk, mo = body
    pose = mo.pose(0)
    fk = ik.forward_kinematics(sk, pose)
    # the left leg and the right arm share no dof while the root holds still
    near = fk.ends[sk.bone_index("lfoot")] + [0.5, 0.5, 0.0]
    far = fk.ends[sk.bone_index("rhand")] + [100.0, 0.0, 0.0]
    res = solve_body(sk, pose, [Effector("lfoot", near), Effector("rhand", far)], root="fixed")
    assert res.status == "unreachable"
    assert [e.status for e in res.effectors] == ["converged", "unreachable"]
    assert [e.bone for e in res.effectors] == ["lfoot", "rhand"]


def test_orientation_as_three_angles_is_rz_ry_rx(body):
    sk, mo = body
    angles = (0.3, -0.2, 0.5)
    c, s = np.cos(angles), np.sin(angles)
    rx = np.array([[1, 0, 0], [0, c[0], -s[0]], [0, s[0], c[0]]])
    ry = np.array([[c[1], 0, s[1]], [0, 1, 0], [-s[1], 0, c[1]]])
    rz = np.array([[c[2], -s[2], 0], [s[2], c[2], 0], [0, 0, 1]])
    assert np.allclose(Effector("rhand", orientation=angles).orientation, rz @ ry @ rx)


def _beyond_start(sk, mo):
    """Frame 10 of the take with every limited dof of the right arm and left leg 0.5 rad
    beyond its upper limit, the solver's columns, and the effectors."""
    pose = mo.pose(10)
    cols = BodySolver(sk, "free").columns_for([sk.bone_index("rhand"), sk.bone_index("lfoot")])
    lim = sk.limits[cols]
    finite = np.isfinite(lim[:, 1])
    pose[cols[finite]] = lim[finite, 1] + 0.5
    goal = ik.forward_kinematics(sk, mo.pose(10)).ends[sk.bone_index("rhand")]
    return pose, cols, [Effector.pin("lfoot", position=None), Effector("rhand", goal)]


def test_a_start_pose_beyond_its_limits_goes_no_further_beyond_them(body):
    sk, mo = body
    pose, cols, effs = _beyond_start(sk, mo)
    res = solve_body(sk, pose, effs, root="free")
    assert np.isfinite(res.pose).all()
    lo = np.minimum(sk.limits[cols, 0], pose[cols])
    hi = np.maximum(sk.limits[cols, 1], pose[cols])
    assert np.all(res.pose[cols] >= lo) and np.all(res.pose[cols] <= hi)


def test_strict_limits_bring_a_start_pose_beyond_them_within(body):
    sk, mo = body
    pose, cols, effs = _beyond_start(sk, mo)
    res = solve_body(sk, pose, effs, root="free", options=SolverOptions(strict_limits=True))
    assert np.isfinite(res.pose).all()
    assert _within_limits(sk, res.pose, cols)


def test_weighted_priorities_reach_reachable_goals(body):
    sk, mo = body
    effs = _four(sk, mo, 0, 120)
    opts = SolverOptions(priorities="weighted")
    res = solve_body(sk, mo.pose(0), effs, root="free", options=opts)
    assert res.status == "converged"


@pytest.mark.parametrize(
    "make,words",
    [
        (lambda: [Effector("nose", (0, 0, 0))], "unknown bone"),
        (lambda: [Effector("rhand", (0, 0, 0)), Effector.pin("RHAND")], "given twice"),
        (lambda: [Effector("rhand", (np.nan, 0, 0))], "finite"),
        (lambda: [Effector("rhand", (1, 2))], "3 numbers"),
        (lambda: [Effector("rhand", orientation=np.ones((3, 3)))], "not a rotation"),
        (lambda: [Effector("rhand")], "needs a position or an orientation"),
        (lambda: [Effector("rhand", (0, 0, 0), kind="hold")], "kind"),
        (lambda: [Effector("rhand", (0, 0, 0), position_weight=0)], "position_weight"),
        (lambda: [Effector("rhand", (1e300, 0, 0))], "within"),
    ],
)
def test_bad_effectors_are_input_errors(body, make, words):
    sk, _ = body
    with pytest.raises(InputError, match=words):
        solve_body(sk, sk.rest_pose(), make())


def test_bad_root_mode_and_pose_are_input_errors(body):
    sk, _ = body
    with pytest.raises(InputError, match="root must be"):
        solve_body(sk, sk.rest_pose(), [], root="loose")
    with pytest.raises(InputError, match="pose"):
        solve_body(sk, np.zeros(3), [Effector.pin("rhand")])
    with pytest.raises(InputError, match="max_iterations"):
        solve_body(sk, sk.rest_pose(), [Effector.pin("rhand")], max_iterations=float("inf"))

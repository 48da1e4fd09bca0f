"""The one IK engine on real takes: the clip solve honours its options, the limits
policy (no dof further beyond a limit than the source goes), cleanup of a take whose legs
are straight at mid-stance, continuity, retries before ``unreachable``, and the full-body
solver's refusals of bad effectors. The takes are built here from ../shared data."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import ikviewer as ik
from ikviewer import InputError
from ikviewer.core.body import solve_body
from ikviewer.core.clip import Constraint, cleanup_feet, max_dof_steps, solve_clip
from ikviewer.core.effectors import Effector
from ikviewer.core.ik import solve_ik
from ikviewer.core.options import SolverOptions
from ikviewer.core.solver_constants import STALL

#: random problems of the bounded full-body fuzz (``IKVIEWER_FUZZ_EXAMPLES`` for a long run)
BODY_PROBLEMS = int(os.environ.get("IKVIEWER_FUZZ_EXAMPLES", "60"))
FRAMES = 2751  # all of 01_01 (its standing turn at 890-1222 is where straight legs missed)
TIGHT = {"lfoot": "(-20.0 40.0)\n(-30.0 0.0)", "rfoot": "(-20.0 40.0)\n(0.0 30.0)"}
TIGHT |= {"ltoes": "(-30.0 10.0)", "rtoes": "(-30.0 10.0)"}
TIGHT |= {"ltibia": "(0.0 90.0)", "rtibia": "(0.0 90.0)"}


def tight_asf(text: str) -> str:
    """A copy of 01.asf with tighter foot, toe and knee limits."""
    for bone, limits in TIGHT.items():
        pattern = rf"(name {bone}\b.*?limits )\(.*?\)(\s*\(.*?\))*(\s*end)"
        swap = lambda m, s=limits: m.group(1) + s + m.group(3)  # noqa: E731
        text, n = re.subn(pattern, swap, text, count=1, flags=re.S)
        assert n == 1, bone
    return text


@pytest.fixture(scope="module")
def take01(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    return sk, ik.load_motion(data_file("01_01.amc"), sk).values[:FRAMES].copy()


@pytest.fixture(scope="module")
def tight(data_file):
    sk = ik.parse_asf(tight_asf(data_file("01.asf").read_text()))
    values = ik.load_motion(data_file("01_01.amc"), sk).values[:FRAMES].copy()
    return sk, values, cleanup_feet(sk, values, 120.0)


def straight_legs(sk, values, keep=0.15):
    """01_01 with the knees nearly straight and the root raised so that the lower foot
    stays where it was: the legs straight at mid-stance."""
    before = ik.forward_kinematics(sk, values).ends
    out = values.copy()
    for b in ("ltibia", "rtibia"):
        out[:, int(sk.dof_start[sk.bone_index(b)])] *= keep
    after = ik.forward_kinematics(sk, out).ends
    feet = [sk.bone_index(b) for b in ("lfoot", "rfoot")]
    ty = next(d for d in range(int(sk.dof_count[0])) if sk.dof_kind[d] == 4)
    out[:, ty] += before[:, feet, 1].min(axis=1) - after[:, feet, 1].min(axis=1)
    return out


@pytest.fixture(scope="module")
def straight(take01):
    sk, values = take01
    v = straight_legs(sk, values)
    return sk, v, cleanup_feet(sk, v, 120.0)


def _beyond(sk, values):
    """(D,) how far each dof goes beyond its limits at worst (<= 0 when within)."""
    lo, hi = sk.limits[:, 0], sk.limits[:, 1]
    return np.maximum(lo - values, values - hi).max(axis=0)


def _no_pops(sk, source, edited):
    allowance = np.where(sk.rotation_mask, np.radians(0.5), 1e-3 * sk.height())
    return np.all(max_dof_steps(edited) <= 1.2 * max_dof_steps(source) + allowance)


# ----- limits policy --------------------------------------------------------------------
def test_the_source_leaves_the_tightened_limits(tight):
    sk, values, _res = tight
    legs = [sk.bone_index(b) for b in TIGHT]
    dofs = [d for d in range(sk.n_dofs) if int(sk.dof_bone[d]) in legs]
    assert (_beyond(sk, values)[dofs] > np.radians(5)).any()


def test_cleanup_takes_no_dof_further_beyond_a_limit_than_the_source(tight):
    sk, values, res = tight
    extra = _beyond(sk, res.values) - np.maximum(_beyond(sk, values), 0.0)
    assert extra.max() <= 1e-9


def test_cleanup_on_the_tightened_take_pins_the_contacts_without_pops(tight):
    sk, values, res = tight
    assert max(res.slide_after) <= 1e-3 * sk.height()
    assert _no_pops(sk, values, res.values)


def test_strict_limits_keep_the_solved_dofs_within_the_asf_limits(data_file):
    sk = ik.parse_asf(tight_asf(data_file("01.asf").read_text()))
    values = ik.load_motion(data_file("01_01.amc"), sk).values[:200].copy()
    pin = Constraint("lfoot", 60, 120, "pin", 10, 10)
    res = solve_clip(sk, values, [pin], SolverOptions(strict_limits=True))
    cols = res.columns[sk.rotation_mask[res.columns]]
    frames = slice(60, 121)
    lo, hi = sk.limits[cols, 0], sk.limits[cols, 1]
    solved = res.values[frames][:, cols]
    assert np.all((solved >= lo - 1e-12) & (solved <= hi + 1e-12))


# ----- the straight-leg take --------------------------------------------------------------
def test_the_straight_leg_take_has_its_legs_straight_at_mid_stance(straight):
    sk, v, _res = straight
    fk = ik.forward_kinematics(sk, v)
    femur, foot = sk.bone_index("lfemur"), sk.bone_index("lfoot")
    reach = sk.lengths[sk.bone_index("lfemur")] + sk.lengths[sk.bone_index("ltibia")]
    leg = np.linalg.norm(fk.starts[:, foot] - fk.starts[:, femur], axis=1)
    assert leg.max() > 0.99 * reach


def test_cleanup_of_the_straight_leg_take_pins_every_contact(straight):
    sk, _v, res = straight
    assert max(res.slide_after) <= 1e-3 * sk.height()


def test_cleanup_of_the_straight_leg_take_makes_no_contact_worse_and_no_pops(straight):
    sk, v, res = straight
    assert all(a <= b + 1e-9 for a, b in zip(res.slide_after, res.slide_before, strict=True))
    assert _no_pops(sk, v, res.values)


# ----- options with one meaning -------------------------------------------------------------
@pytest.mark.parametrize(
    "change",
    [{"priorities": "weighted"}, {"use_limits": False}, {"weights": "natural"}, {"damping": 0.5}],
)
def test_the_clip_solve_honours_its_options(take01, change):
    sk, values = take01
    values = values[:160]
    cons = [
        Constraint("lfoot", 30, 130, "pin", 10, 10),
        Constraint("lhand", 40, 120, "goal", 10, 10, position=[5.0, 15.0, 3.0]),
    ]
    base = solve_clip(sk, values, cons)
    other = solve_clip(sk, values, cons, SolverOptions(**change))
    assert not np.array_equal(base.values, other.values)


def test_strict_limits_must_be_true_or_false():
    with pytest.raises(InputError, match="strict_limits"):
        SolverOptions(strict_limits="yes")


# ----- continuity and retries ---------------------------------------------------------------
def test_a_chain_dragged_out_of_reach_and_back_converges(take01):
    sk, values = take01
    pose = values[0].copy()
    fk = ik.forward_kinematics(sk, pose)
    start = fk.ends[sk.bone_index("rhand")].copy()
    far = start + np.array([0.0, 40.0, 40.0])
    for t in np.linspace(0.0, 1.0, 12).tolist() + np.linspace(1.0, 0.05, 12).tolist():
        res = solve_ik(sk, pose, "lowerback", "rhand", start + t * (far - start), step=0.17)
        pose = res.pose
    assert res.status == "converged", res


def test_a_full_body_result_said_unreachable_stays_put_when_solved_again(take01):
    sk, values = take01
    pose = values[0]
    effs = [Effector.pin("lfoot"), Effector("rhand", position=[0.0, 80.0, 0.0])]
    first = solve_body(sk, pose, effs, root="fixed")
    assert first.status == "unreachable"
    again = solve_body(sk, first.pose, effs, root="fixed")
    # the closest pose stays put (issue 19: moves of more than 1 unit)
    assert again.error <= first.error + 1e-9
    assert np.abs(again.pose - first.pose).max() < 1e-6


def test_an_unreachable_result_from_which_the_engine_only_wanders_is_returned_unmoved(
    assets_dir,
):
    """Problem 15284 of ``benchmarks/fuzz_body.py 30000 23``: a bare pin and a heavy goal
    out of reach. Solved again (the pin holding what it held), the result moved and gained
    more than the stall fraction: its last kernel call had ended no better than its start
    yet returned where it had wandered. A call that ends unreachable no better than its
    start gives the start back, so the result is a fixed point."""
    sk = ik.load_skeleton(assets_dir / "default.asf")
    goal = [8.667165716251619, -1.8694386089346866, 18.877906234861324]
    effs = [Effector("head", goal, position_weight=2522.128915844028), Effector.pin(28)]
    opts = SolverOptions(damping=0.01, max_iterations=513, priorities="strict")
    first = solve_body(sk, sk.rest_pose(), effs, root="free", options=opts)
    assert first.status == "unreachable"
    pin = first.effectors[1]
    same = [effs[0], Effector.pin(28, pin.target, pin.target_orientation)]
    again = solve_body(sk, first.pose, same, root="free", options=opts)
    assert again.status == "unreachable"
    assert np.array_equal(again.pose, first.pose)


# ----- full-body solver refusals (issue 19/24) --------------------------------------------
def test_a_bone_given_three_times_is_refused_naming_the_effectors(take01):
    sk, values = take01
    effs = [Effector("lhand", position=[0, 10, 0]) for _ in range(2)]
    effs.append(Effector(sk.bone_index("lhand"), position=[0, 10, 0]))
    with pytest.raises(InputError, match="lhand.*given twice"):
        solve_body(sk, values[0], effs)


@pytest.mark.parametrize("bone", [{"name": "lhand"}, ["lhand"], 1.0, True, None])
def test_an_effector_bone_that_is_not_a_name_or_an_index_is_refused(bone):
    with pytest.raises(InputError, match="bone must be a name or an index"):
        Effector(bone, position=[0, 1, 0])


@pytest.mark.parametrize("w", [1e300, 1e-300, float("inf"), 0.0, -1.0])
def test_weights_the_arithmetic_cannot_carry_are_refused(w):
    with pytest.raises(InputError, match="position_weight"):
        Effector("lhand", position=[0, 1, 0], position_weight=w)


def test_random_hostile_full_body_problems_give_finite_honest_results(assets_dir):
    """Bounded fuzz (issue 19): bones by name and index, heavy and light weights, bare
    pins, weighted mode with a large damping, goals out of reach. Only InputError may
    escape; results are finite; an effector reads converged only within its tolerance;
    a result said unreachable, solved again, stays put."""
    sk = ik.load_skeleton(assets_dir / "default.asf")
    rng = np.random.default_rng(19)
    h = sk.height()
    leaves = ["lfoot", "rfoot", "lhand", "rhand", "head", "ltoes"]
    for n in range(BODY_PROBLEMS):
        effs = []
        for name in rng.choice(leaves, size=int(rng.integers(1, 5)), replace=False).tolist():
            bone = sk.bone_index(name) if rng.random() < 0.3 else name
            if rng.random() < 0.4:
                effs.append(Effector.pin(bone))
                continue
            w = float(10.0 ** rng.uniform(-6, 6))
            effs.append(Effector(bone, rng.normal(0, h, 3), position_weight=w))
        opts = SolverOptions(
            priorities=("strict", "weighted")[n % 2],
            damping=float(rng.choice([0.05, 10.0])),
            max_iterations=40,
        )
        root = ("fixed", "free")[n % 2]
        res = solve_body(sk, sk.rest_pose(), effs, root=root, options=opts)
        assert np.isfinite(res.pose).all() and np.isfinite(res.error), n
        assert np.isfinite(res.history).all(), n
        for e in res.effectors:
            assert np.isfinite(e.error), n
            if e.status == "converged":
                assert e.error < opts.epsilon, n
        if res.status == "unreachable":
            # the closest pose: solved again (the same problem: bare pins hold what they
            # held) it stays put, or gains no more than the stall fraction
            same = [
                Effector.pin(e.bone, r.target, r.target_orientation)
                if e.kind == "pin" and e.position is None and e.orientation is None
                else e
                for e, r in zip(effs, res.effectors, strict=True)
            ]
            again = solve_body(sk, res.pose, same, root=root, options=opts)
            moved = np.abs(again.pose - res.pose)
            rot = sk.rotation_mask
            put = moved[rot].max(initial=0) < 1e-6 and moved[~rot].max(initial=0) < 1e-6 * h
            assert put or again.error >= res.error * (1 - STALL), n


def test_pins_that_cannot_hold_with_the_root_fixed_say_so(take01):
    sk, values = take01
    fk = ik.forward_kinematics(sk, values[0])
    far = fk.ends[sk.bone_index("lfoot")] + [0.0, -30.0, 0.0]
    res = solve_body(sk, values[0], [Effector.pin("lfoot", far)], root="fixed")
    (pin,) = res.effectors
    assert pin.status != "converged" and pin.error > 1.0
    assert any("lfoot misses by" in n for n in res.notices)
    assert any("free the root" in n for n in res.notices)

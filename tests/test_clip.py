"""Whole-clip editing: contacts, cleanup figures, constraints over time, the JSON format."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core.clip import (
    Constraint,
    ContactThresholds,
    Key,
    cleanup_feet,
    constraint_weights,
    constraints_path,
    detect_contacts,
    load_constraints,
    max_dof_steps,
    parse_constraints,
    save_constraints,
    solve_clip,
)
from ikviewer.errors import ConstraintsError, InputError

# bounded real clips: (skeleton, motion, frames used)
CLIPS = [
    ("01.asf", "01_01.amc", 900),
    ("11.asf", "11_01.amc", 597),
    ("skeleton.asf", "walk.amc", 173),
    ("HDM_dg.asf", "HDM_dg_06-03_03_120.amc", 202),
]


def _load(data_file, asf, amc, frames=None):
    sk = ik.load_skeleton(data_file(asf))
    mo = ik.load_motion(data_file(amc), sk)
    return sk, mo.values[:frames].copy()


@pytest.fixture(scope="module", params=CLIPS, ids=[c[1] for c in CLIPS])
def cleaned(request, data_file):
    asf, amc, frames = request.param
    sk, values = _load(data_file, asf, amc, frames)
    return sk, values, cleanup_feet(sk, values, 120.0)


def _covered(result, n):
    """(F,) True on the frames inside some constraint's range plus blends."""
    cover = np.zeros(n, dtype=bool)
    for c in result.constraints:
        cover[c.first : c.last(n) + 1] = True
    return cover


def test_cleanup_pins_every_contact_within_a_thousandth_of_the_height(cleaned):
    sk, _values, res = cleaned
    h = sk.height()
    assert res.contacts
    assert max(res.slide_after) <= 1e-3 * h
    assert max(res.slide_before) > 1e-3 * h  # the takes do slide before


def test_cleanup_makes_no_pops(cleaned):
    sk, values, res = cleaned
    src, out = max_dof_steps(values), max_dof_steps(res.values)
    allowance = np.where(sk.rotation_mask, np.radians(0.5), 1e-3 * sk.height())
    assert np.all(out <= 1.2 * src + allowance)


def test_outside_contacts_and_blends_every_dof_is_the_source_exactly(cleaned):
    _sk, values, res = cleaned
    outside = ~_covered(res, values.shape[0])
    assert np.array_equal(res.values[outside], values[outside])


def test_cleanup_changes_only_leg_dofs_and_root_translation(cleaned):
    sk, values, res = cleaned
    changed = np.nonzero((res.values != values).any(axis=0))[0]
    legs = {b for foot in ("lfoot", "ltoes", "rfoot", "rtoes") for b in sk.ancestors(foot)}
    for d in changed:
        bone = int(sk.dof_bone[d])
        assert bone in legs
        assert bone != 0 or sk.dof_kind[d] >= 3, sk.dof_names[d]


def test_cleanup_runs_on_the_bundled_skeleton_and_motion(default_asf, assets_dir):
    sk = ik.load_skeleton(default_asf)
    mo = ik.load_motion(assets_dir / "wave.amc", sk)
    res = cleanup_feet(sk, mo.values)
    assert {c.bone for c in res.contacts} == {"lfoot", "ltoes", "rfoot", "rtoes"}
    assert max(res.slide_after) <= 1e-3 * sk.height()


def test_contacts_last_at_least_the_minimum_duration_and_follow_the_thresholds(data_file):
    sk, values = _load(data_file, "11.asf", "11_01.amc")
    ends = ik.forward_kinematics(sk, values).ends
    loose = detect_contacts(sk, ends, ["lfoot", "rfoot"], 120.0)
    assert loose and all(c.n_frames >= 12 for c in loose)
    strict = detect_contacts(
        sk, ends, ["lfoot", "rfoot"], 120.0, ContactThresholds(speed_on=0.05, speed_off=0.08)
    )
    assert sum(c.n_frames for c in strict) < sum(c.n_frames for c in loose)


def test_contact_thresholds_reject_off_below_on():
    with pytest.raises(InputError):
        ContactThresholds(height_on=0.05, height_off=0.01)


def test_a_skeleton_without_feet_needs_them_named(data_file):
    sk, values = _load(data_file, "01.asf", "01_01.amc", 50)
    with pytest.raises(InputError, match="name the feet"):
        cleanup_feet(ik.parse_asf(_no_feet_asf()), np.zeros((5, 6)))
    res = cleanup_feet(sk, values, feet=["lfoot"])
    assert {c.bone for c in res.contacts} <= {"lfoot"}


def _no_feet_asf() -> str:
    return (
        ":version 1.10\n:units\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n"
        "  position 0 0 0\n  orientation 0 0 0\n:bonedata\n  begin\n    name a\n"
        "    direction 0 1 0\n    length 1\n    axis 0 0 0 XYZ\n  end\n:hierarchy\n"
        "  begin\n    root a\n  end\n"
    )


# ----- constraints over time -------------------------------------------------------------
def test_weights_are_one_over_the_range_and_ramp_smoothly_to_zero():
    c = Constraint("lhand", 20, 30, blend_in=5, blend_out=8)
    w = constraint_weights(c, 60)
    assert np.all(w[20:31] == 1.0)
    assert np.all(w[:15] == 0.0) and np.all(w[39:] == 0.0)
    assert np.all(np.diff(w[14:21]) > 0) and np.all(np.diff(w[30:40]) < 0)
    assert 0 < w[15] < 0.1 and 0.9 < w[19] < 1


def _hand_setup(data_file):
    sk, values = _load(data_file, "01.asf", "01_01.amc", 240)
    fk = ik.forward_kinematics(sk, values)
    return sk, values, fk, sk.bone_index("lhand")


def test_a_fixed_pin_holds_the_bone_where_the_range_starts(data_file):
    sk, values, fk, hand = _hand_setup(data_file)
    c = Constraint("lhand", 60, 120, "pin", 20, 20)
    out = solve_clip(sk, values, [c])
    ends = ik.forward_kinematics(sk, out.values).ends[60:121, hand]
    assert np.abs(ends - fk.ends[60, hand]).max() < 1e-3
    assert np.array_equal(out.values[:40], values[:40])
    assert np.array_equal(out.values[141:], values[141:])


def test_a_pin_with_orientation_holds_the_bone_rotation(data_file):
    sk, values, fk, hand = _hand_setup(data_file)
    c = Constraint("lhand", 60, 100, "pin", 10, 10, orient=True)
    out = ik.forward_kinematics(sk, solve_clip(sk, values, [c]).values)
    turn = np.einsum("fij,ij->f", out.rotations[60:101, hand], fk.rotations[60, hand])
    # orientations are soft (positions win): held to about a degree
    assert np.all(np.arccos(np.clip((turn - 1) / 2, -1, 1)) < 0.02)


def test_an_orientation_pin_a_half_turn_off_is_turned_to_not_counted_as_met(data_file):
    from ikviewer.core.rotations import axis_rotation, rotation_angle

    sk, values, fk, hand = _hand_setup(data_file)
    goal = axis_rotation(0, np.pi) @ fk.rotations[40, hand]
    c = Constraint("lhand", 40, 60, "pin", orient=True, orientation=goal)
    now = ik.forward_kinematics(sk, solve_clip(sk, values, [c]).values).rotations[41:61, hand]
    # the old small-angle error (sin of the angle) read 0 there and left it ~179 degrees off
    assert np.degrees(rotation_angle(goal @ np.swapaxes(now, -1, -2))).max() < 15


def test_keyframes_are_met_at_their_frames(data_file):
    sk, values, fk, hand = _hand_setup(data_file)
    p0 = fk.ends[80, hand]
    keys = (Key(80, p0), Key(110, p0 + [0, 2, 0]), Key(140, p0 + [2, 2, 0]))
    c = Constraint("lhand", 80, 140, "pin", 10, 10, "keyframes", keys=keys)
    ends = ik.forward_kinematics(sk, solve_clip(sk, values, [c]).values).ends[:, hand]
    for k in keys:
        assert np.linalg.norm(ends[k.frame] - k.position) < 1e-3
    steps = np.linalg.norm(np.diff(ends[80:141], axis=0), axis=1)
    assert steps.max() < 0.2  # smooth between the keys


def test_follow_plus_offset_moves_the_bone_along_its_own_path(data_file):
    sk, values, fk, hand = _hand_setup(data_file)
    c = Constraint("lhand", 50, 150, "goal", 10, 10, "follow", offset=np.array([0, 1.0, 0]))
    ends = ik.forward_kinematics(sk, solve_clip(sk, values, [c]).values).ends[:, hand]
    # a goal is met to about a thousandth of the skeleton's height
    assert np.abs(ends[50:151] - fk.ends[50:151, hand] - [0, 1.0, 0]).max() < 2e-3 * sk.height()


def test_a_goal_does_not_move_the_root(data_file):
    sk, values, _fk, _hand = _hand_setup(data_file)
    c = Constraint("lhand", 50, 100, "goal", 5, 5, position=np.array([0.0, 20.0, 0.0]))
    out = solve_clip(sk, values, [c])
    assert np.array_equal(out.values[:, sk.dof_slice("root")], values[:, sk.dof_slice("root")])


def test_a_constraint_on_an_unknown_bone_is_refused(data_file):
    sk, values, _fk, _hand = _hand_setup(data_file)
    with pytest.raises(InputError, match="unknown bone"):
        solve_clip(sk, values, [Constraint("nosuchbone", 0, 10)])


# ----- the JSON format -------------------------------------------------------------------
def test_constraints_round_trip_through_json_beside_the_amc(tmp_path, data_file):
    sk, values, fk, hand = _hand_setup(data_file)
    p0 = fk.ends[80, hand]
    cons = [
        Constraint("lhand", 60, 100, "pin", 10, 12, orient=True),
        Constraint("rhand", 10, 40, "goal", 0, 5, position=p0, orientation=np.eye(3)),
        Constraint("lhand", 120, 160, "pin", 5, 5, "keyframes", keys=(Key(120, p0),)),
        Constraint("rfoot", 5, 9, "pin", hold="follow", offset=np.array([0, 0.5, 0])),
    ]
    path = constraints_path(tmp_path / "take.amc")
    assert path.name == "take.constraints.json"
    save_constraints(cons, path, "take.amc")
    back = load_constraints(path, sk)
    a = solve_clip(sk, values, cons).values
    b = solve_clip(sk, values, back).values
    assert np.abs(a - b).max() < 1e-6
    assert json.loads(path.read_text())["format"] == "ikviewer-constraints"


BAD = [
    ("{", "not valid JSON"),
    ('{"format": "x", "version": 1, "constraints": []}', "format: expected"),
    (None, "constraints[0].frames: expected 0 <= first <= last"),
    ('[{"bone": "lhand", "frames": [1, 2], "kind": "grab"}]', "constraints[0].kind"),
    ('[{"bone": "nope", "frames": [1, 2]}]', "constraints[0].bone: no bone 'nope'"),
    ('[{"bone": "lhand", "frames": [1, 2], "position": [1, 2]}]', "constraints[0].position"),
    ('[{"bone": "lhand", "frames": [1, 2], "blend_in": -3}]', "constraints[0].blend_in"),
    ('[{"bone": "lhand", "frames": [1, 2], "colour": 1}]', "constraints[0].colour: unknown"),
    (
        '[{"bone": "lhand", "frames": [1, 2], "hold": "keyframes", "keys": [{"frame": 1}]}]',
        "constraints[0].keys[0].position: missing",
    ),  # fmt: skip
    (
        '[{"bone": "lhand", "frames": [1, 2], "hold": "follow", "position": [1, 2, 3]}]',
        "constraints[0].position: not used by hold 'follow'",
    ),  # fmt: skip
]


@pytest.mark.parametrize(("body", "message"), BAD, ids=[m for _b, m in BAD])
def test_a_bad_constraints_file_names_the_file_and_the_field(tmp_path, data_file, body, message):
    sk = ik.load_skeleton(data_file("01.asf"))
    if body is None:
        body = '[{"bone": "lhand", "frames": [9, 2]}]'
    if body.startswith("["):
        body = f'{{"format": "ikviewer-constraints", "version": 1, "constraints": {body}}}'
    path = tmp_path / "bad.json"
    path.write_text(body)
    with pytest.raises(ConstraintsError) as info:
        load_constraints(path, sk)
    assert str(info.value).startswith(f"{path}")
    assert message in str(info.value)


def test_parse_constraints_reads_text_without_a_skeleton():
    text = '{"format": "ikviewer-constraints", "version": 1, "constraints": []}'
    assert parse_constraints(text) == []


def test_the_per_frame_goal_solver_reaches_goals_and_moves_only_their_chains(data_file):
    from ikviewer.core.clip import GoalSolver

    sk, values, fk, hand = _hand_setup(data_file)
    solver = GoalSolver(sk, ["lhand", "rfoot"])
    goal = fk.ends[0, hand] + [1.0, 1.0, 0.0]
    foot = fk.ends[0, sk.bone_index("rfoot")]
    pose, err = solver.solve(values[0], [goal, foot])
    after = ik.forward_kinematics(sk, pose).ends
    assert np.linalg.norm(after[hand] - goal) < 1e-3
    assert np.linalg.norm(after[sk.bone_index("rfoot")] - foot) < 1e-3
    assert err[0] < 1e-3
    others = np.setdiff1d(np.arange(sk.n_dofs), solver.columns)
    assert np.array_equal(pose[others], values[0][others])


def test_a_solve_reports_progress_and_stops_when_asked(data_file):
    from ikviewer.errors import Cancelled

    sk, values = _load(data_file, "11.asf", "11_01.amc")
    seen: list[float] = []
    res = cleanup_feet(sk, values, progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) > 1
    assert np.array_equal(res.values, cleanup_feet(sk, values).values)  # chunks change nothing
    with pytest.raises(Cancelled):
        cleanup_feet(sk, values, progress=lambda f: f < 0.5)

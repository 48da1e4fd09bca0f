"""The viewer's effector set without a window (app/effectors.py, effector_edits.py,
effector_solve.py, effector_file.py): edits and undo, the full-body solve per frame,
playback with planted and following effectors, the JSON beside the motion, the bake, the
scene's markers."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from ikviewer.app import effector_edits as E
from ikviewer.app import effector_file
from ikviewer.app.document import BakeInputs, bake_motion, state_from_files
from ikviewer.app.scene_view import scene_for
from ikviewer.core.fk import forward_kinematics
from ikviewer.errors import InputError


@pytest.fixture()
def files(tmp_path, assets_dir):
    """The bundled skeleton and wave motion, copied where a set may be saved beside."""
    asf, amc = tmp_path / "default.asf", tmp_path / "wave.amc"
    shutil.copy(assets_dir / "default.asf", asf)
    shutil.copy(assets_dir / "wave.amc", amc)
    return asf, amc


@pytest.fixture()
def state(files):
    return state_from_files(*files)


def bone(st, name):
    return st.skeleton.bone_index(name)


def solve(st, frames=200):
    for _ in range(frames):
        st.solve_step()
        if not st.dirty:
            break
    return st.result


# ------------------------------------------------------------------ edits, undo
def test_clicking_bones_in_effector_mode_adds_effectors_and_undo_removes_them(state):
    st = state
    assert st.pick(bone(st, "lhand"), "effector")
    assert st.pick(bone(st, "rfoot"), "effector")
    es = st.effectors
    assert [st.skeleton.names[e.bone] for e in es.items] == ["lhand", "rfoot"]
    assert es.selected == 1
    # the new goal is where the bone is: nothing moves
    assert np.allclose(es.items[1].position, st.fk.ends[bone(st, "rfoot")])
    assert st.undo() and len(es) == 1
    assert st.undo() and len(es) == 0
    assert st.redo() and st.redo() and len(es) == 2


def test_the_feet_presets_pin_the_feet_and_free_the_root(state):
    st = state
    assert st.effectors.root == "fixed"  # as solve --root's default
    assert E.apply_preset(st, "pin both feet")
    assert [(st.skeleton.names[e.bone], e.kind) for e in st.effectors.items] == [
        ("lfoot", "pin"),
        ("rfoot", "pin"),
    ]
    assert st.effectors.root == "free"
    assert st.undo() and st.effectors.root == "fixed" and not st.effectors


def test_remove_then_undo_brings_the_effector_back(state):
    st = state
    E.apply_preset(st, "feet pinned, hands reach")
    before = st.effectors.items
    assert E.remove(st, 0)
    assert len(st.effectors) == 3
    assert st.undo()
    assert st.effectors.items == before


def test_edits_of_an_effector_are_undo_steps(state):
    st = state
    E.add_bone(st, bone(st, "rhand"))
    E.edit(st, 0, position_weight=3.0)
    E.toggle_pin(st)
    assert st.effectors.items[0].kind == "pin"
    assert st.undo() and st.effectors.items[0].kind == "goal"
    assert st.undo() and st.effectors.items[0].position_weight == 1.0


def test_reset_pose_puts_the_goals_on_that_pose_so_it_stays(state):
    st = state
    E.apply_preset(st, "feet pinned, hands reach")
    st.set_target(st.target + [1.0, 1.0, 1.0])
    solve(st)
    st.reset_pose()
    solve(st)
    assert np.allclose(st.pose, st.motion.pose(0))
    assert st.undo() and not np.allclose(st.pose, st.motion.pose(0))


def test_a_goal_needs_position_or_orientation(state):
    E.add_bone(state, bone(state, "rhand"))
    with pytest.raises(InputError):
        state.effectors.edit(0, use_position=False, use_orientation=False)


# ---------------------------------------------------------------------- solving
def test_pinned_feet_stay_exact_while_a_hand_goal_moves(state):
    st = state
    h = st.skeleton.height()
    E.apply_preset(st, "pin both feet")
    st.effectors.set_root("free")
    feet = [bone(st, "lfoot"), bone(st, "rfoot")]
    before = st.fk.ends[feet].copy()
    E.add_bone(st, bone(st, "rhand"))
    for step in range(20):  # a drag: the goal moves a little every frame
        st.set_target(st.target + [0.15, 0.1, 0.05])
        st.solve_step()
        assert np.abs(st.fk.ends[feet] - before).max() <= 1e-9 * h, step
    res = solve(st)
    assert res.status == "converged"
    assert np.linalg.norm(st.fk.ends[bone(st, "rhand")] - st.target) < st.options.epsilon


def test_an_orientation_goal_is_reached(state):
    st = state
    E.apply_preset(st, "pin both feet")
    E.add_bone(st, bone(st, "rhand"))
    g = st.fk.rotations[bone(st, "rhand")]
    c, s = np.cos(0.4), np.sin(0.4)
    E.turn_selected(st, np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ g)
    res = solve(st)
    hand = res.effectors[2]
    assert hand.orientation_error is not None and hand.orientation_error < 1e-3


def test_an_empty_set_keeps_the_single_chain_solve(state):
    st = state
    st.set_target(st.target + [1.0, 0.5, 0.0])
    res = solve(st)
    assert not hasattr(res, "effectors")  # an IKResult, from the chain solver
    assert np.linalg.norm(st.end_position - st.target) < st.options.epsilon


def test_posture_pulls_the_dofs_the_goal_leaves_free_toward_the_rest_pose(files):
    away, to_rest = {}, {}
    for posture, weight in (("off", 0.0), ("rest", 0.5), ("rest", 1.0)):
        st = state_from_files(*files)
        E.add_bone(st, bone(st, "rhand"))
        st.effectors.set_posture(posture, weight)
        st.set_target(st.target + [1.5, 1.0, 0.5])
        assert solve(st).status == "converged"
        away[weight] = np.linalg.norm(st.pose - st.motion.pose(0))
        to_rest[weight] = np.linalg.norm(st.pose - st.skeleton.rest_pose())
    assert away[0.0] < away[0.5] < away[1.0]  # a heavier pull moves further
    assert to_rest[1.0] < to_rest[0.0]


# --------------------------------------------------------------------- playback
def test_a_planted_foot_stays_still_over_100_frames_of_playback(state):
    st = state
    h = st.skeleton.height()
    E.add_bone(st, bone(st, "lfoot"), "pin")
    E.add_bone(st, bone(st, "rhand"))  # a hand goal held in the world, too
    st.effectors.set_root("free")
    foot = bone(st, "lfoot")
    planted = st.fk.ends[foot].copy()
    st.clock.playing = True
    frames = set()
    for _ in range(100):
        st.update(1.0 / st.clock.frame_rate)  # the clock injected: one frame per update
        frames.add(st.shown_frame)
        assert np.abs(st.fk.ends[foot] - planted).max() <= 1e-9 * h
    assert len(frames) == 100


def test_pinned_feet_stay_still_while_a_real_take_plays(data_file):
    st = state_from_files(data_file("01.asf"), data_file("01_01.amc"))
    E.apply_preset(st, "feet pinned, hands reach")
    st.effectors.set_root("free")
    feet = [bone(st, "lfoot"), bone(st, "rfoot")]
    planted = st.fk.ends[feet].copy()
    st.clock.playing = True
    statuses = set()
    for _ in range(600):  # the take moves the feet away from the pins after ~300 frames
        st.update(1.0 / st.clock.frame_rate)
        statuses.add(st.result.status)
        assert np.abs(st.fk.ends[feet] - planted).max() <= 1e-9 * st.skeleton.height()
    assert statuses == {"converged"}


def test_a_following_goal_moves_with_the_motion_plus_its_offset(state):
    st = state
    hand = bone(st, "rhand")
    E.add_bone(st, hand)
    E.set_follow(st, 0, True)
    st.set_target(st.target + [0.0, 0.0, 1.0])  # an offset of 1 along z
    st.show_frame(200)
    solve(st)
    frame_hand = forward_kinematics(st.skeleton, st.motion.pose(200)).ends[hand]
    assert np.allclose(st.effectors.goals[0][0], frame_hand + [0, 0, 1.0])
    assert np.linalg.norm(st.fk.ends[hand] - frame_hand - [0, 0, 1.0]) < 1e-2


def test_baking_applies_the_effectors_on_every_frame(state):
    st = state
    h = st.skeleton.height()
    E.add_bone(st, bone(st, "lfoot"), "pin")
    E.add_bone(st, bone(st, "rhand"))
    st.effectors.set_root("free")
    goal = st.fk.ends[bone(st, "rhand")].copy()
    inp = BakeInputs.of(st)
    short = type(st.motion)(
        skeleton=st.skeleton, values=st.motion.values[::40].copy(), frame_rate=3.0
    )
    inp = BakeInputs(**{**inp.__dict__, "motion": short})
    baked = bake_motion(inp)
    fk = forward_kinematics(st.skeleton, baked.values)
    foot0 = st.fk.ends[bone(st, "lfoot")]
    assert np.abs(fk.ends[:, bone(st, "lfoot")] - foot0).max() <= 1e-9 * h
    assert np.linalg.norm(fk.ends[:, bone(st, "rhand")] - goal, axis=1).max() < 1e-2


# ------------------------------------------------------------------------ files
def test_the_set_is_saved_beside_the_motion_and_restored_when_it_is_opened(files, state):
    st = state
    E.apply_preset(st, "feet pinned, hands reach")
    E.set_follow(st, 2, True)
    st.effectors.set_root("rotate")
    assert E.save_set(st)
    path = files[1].with_suffix(".effectors.json")
    doc = json.loads(path.read_text())
    assert doc["format"] == "ikviewer-effectors" and doc["root"] == "rotate"
    assert [e["bone"] for e in doc["effectors"]] == ["lfoot", "rfoot", "lhand", "rhand"]
    again = state_from_files(*files)
    assert again.effectors.root == "rotate"
    a, b = st.effectors.items, again.effectors.items
    assert [e.bone for e in a] == [e.bone for e in b]
    assert all(np.allclose(x.position, y.position) for x, y in zip(a, b, strict=True))
    assert all(np.allclose(x.rotation, y.rotation, atol=1e-12) for x, y in zip(a, b, strict=True))
    assert b[2].follow and not b[0].follow


def test_a_saved_orientation_at_a_90_degree_tilt_reloads_exactly(state):
    from ikviewer.app.effectors import EffectorSpec, set_specs
    from ikviewer.core.rotations import axis_rotation

    r = axis_rotation(2, np.radians(30)) @ axis_rotation(1, np.radians(90))
    b = bone(state, "rhand")
    spec = EffectorSpec(b, (0.0, 20.0, 0.0), tuple(r.ravel()), use_orientation=True)
    set_specs(state.effectors, [spec])
    doc = effector_file.to_json(state.effectors, state.skeleton.names)
    assert np.allclose(doc["effectors"][0]["orientation_deg"], [0, 90, 30], atol=1e-9)
    effector_file.from_json(json.loads(json.dumps(doc)), state.effectors, state.skeleton)
    back = np.reshape(state.effectors.items[0].rotation, (3, 3))
    assert np.abs(back - r).max() < 1e-15


def test_opening_the_motion_from_the_window_restores_its_set(files, state):
    from ikviewer.app.document import load_motion_file, load_skeleton_file

    E.apply_preset(state, "pin both feet")
    assert E.save_set(state)
    assert load_skeleton_file(state, files[0]) and len(state.effectors) == 0
    assert load_motion_file(state, files[1])
    assert [state.skeleton.names[e.bone] for e in state.effectors.items] == ["lfoot", "rfoot"]


def test_a_bad_set_file_is_one_error_naming_the_file(files, state):
    path = files[1].with_suffix(".effectors.json")
    path.write_text('{"format": "ikviewer-effectors", "version": 1, "effectors": [{"bone": "x"}]}')
    assert not E.load_set(state)
    assert str(path) in state.error and len(state.effectors) == 0
    path.write_text("not json")
    with pytest.raises(InputError, match="effectors.json"):
        effector_file.load(state.effectors, state.skeleton, path)


# ------------------------------------------------------------------------ scene
def test_each_effector_has_a_ball_coloured_by_its_state(state):
    st = state
    E.apply_preset(st, "feet pinned, hands reach")
    solve(st)
    plain = scene_for(st)
    assert plain.target is None and plain.markers is not None
    from ikviewer.app.effector_scene import STATE_COLORS

    colours = {tuple(np.round(r[8:11], 3)) for r in plain.markers}
    assert tuple(np.round(STATE_COLORS["pinned"], 3)) in colours
    # a goal out of reach: a dashed line from the hand to its ball
    n0 = plain.markers.shape[0]
    st.set_target(st.target + [0.0, 0.0, 3.0 * st.skeleton.height()])
    st.solve_step()
    assert scene_for(st).markers.shape[0] > n0

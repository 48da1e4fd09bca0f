"""The viewer's pure state (no GL): undo/redo, target clamping, chains, playback clock,
bad files keeping the scene, background loads, saving, settings."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import ikviewer
from ikviewer.app import document, solver_settings
from ikviewer.app.chains import default_chain
from ikviewer.app.document import state_from_files
from ikviewer.app.playback import PlaybackClock
from ikviewer.app.scene_view import scene_style
from ikviewer.app.settings import Settings, config_dir
from ikviewer.app.state import AppState


@pytest.fixture()
def state(default_asf):
    return state_from_files(default_asf, default_asf.parent / "default_pose.amc")


@pytest.fixture()
def cmu_state(data_file):
    return state_from_files(data_file("01.asf"), data_file("01_01.amc"))


def finish_jobs(st):
    for job in list(st.jobs):
        job.wait(60)
    st.poll_jobs()


# ------------------------------------------------------------------------ defaults
def test_default_chain_and_reachable_target(state):
    sk = state.skeleton
    assert sk.names[state.start_bone] == "lowerback"
    assert sk.names[state.end_bone] == "rhand"
    lo, hi = state.bounds
    assert np.all(state.target >= lo) and np.all(state.target <= hi)
    solver_settings.set_iterations_per_frame(state, 50)
    assert state.solve_until_done(200) == "converged"
    assert np.linalg.norm(state.end_position - state.target) < state.options.epsilon


def test_default_chain_without_cmu_names():
    from ikviewer.core.asf import parse_asf

    text = """:version 1.10
:name t
:units
  mass 1.0
  length 1.0
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name a
     direction 0 1 0
     length 2
     axis 0 0 0 XYZ
     dof rx ry rz
  end
  begin
     id 2
     name b
     direction 0 1 0
     length 2
     axis 0 0 0 XYZ
     dof rx rz
  end
  begin
     id 3
     name c
     direction 1 0 0
     length 1
     axis 0 0 0 XYZ
     dof rz
  end
:hierarchy
  begin
    root a
    a b
    b c
  end
"""
    sk = parse_asf(text)
    s, e = default_chain(sk)
    assert sk.names[e] == "c" and sk.names[s] == "a"
    st = AppState(sk)
    assert st.end_bone == e


# ---------------------------------------------------------------------- the target
def test_ground_grid_stays_put_while_the_arm_reaches_and_the_shadow_follows_the_root(
    cmu_state,
):
    st = cmu_state
    before = scene_style(st)
    st.set_target(st.end_position + [0.0, 0.2 * st.size, 0.1 * st.size])
    solver_settings.set_iterations_per_frame(st, 50)
    st.solve_until_done(100)
    assert scene_style(st) == before  # the root did not move: nothing in the style did
    st.ik_enabled = False
    st.clock.seek(st.motion.n_frames - 1)  # the walk carries the root forward
    st.update(0.0)
    late = scene_style(st)
    for key in ("bone_radius", "ground_y", "grid_center", "grid_size"):
        assert late[key] == before[key]
    moved = np.hypot(
        late["shadow"][0] - before["shadow"][0], late["shadow"][1] - before["shadow"][1]
    )
    assert moved > 0.1 * st.size
    root = st.fk.starts[0]
    assert late["shadow"][:2] == pytest.approx((root[0], root[2]))
    # the ground is under the lowest foot of the whole take
    assert late["ground_y"] < st.fk.ends[:, 1].min()


def test_target_is_clamped_to_the_bounds(state):
    lo, hi = state.bounds
    state.set_target([1e9, -1e9, 0.0])
    assert state.target[0] == pytest.approx(hi[0])
    assert state.target[1] == pytest.approx(lo[1])
    # the bounds come from the skeleton's size, not a magic number
    assert np.all(hi - lo > state.size) and np.all(hi - lo < 10 * state.size)
    with pytest.raises(ikviewer.InputError):
        state.set_target([np.nan, 0, 0])


def test_undo_redo_of_target_moves_and_pose_edits(state):
    t0, p0 = state.target.copy(), state.pose.copy()
    state.checkpoint()
    state.set_target(t0 + [1.0, 2.0, 3.0])
    t1 = state.target.copy()
    state.solve_until_done(50)
    p1 = state.pose.copy()
    assert not np.allclose(p0, p1)
    state.reset_pose()  # an undoable pose edit
    assert np.allclose(state.pose, p0)
    assert state.undo()  # back to the solved pose
    assert np.allclose(state.pose, p1) and np.allclose(state.target, t1)
    assert state.undo()  # back before the target move
    assert np.allclose(state.target, t0) and np.allclose(state.pose, p0)
    assert not state.undo()
    assert state.redo()
    assert np.allclose(state.target, t1)
    # a new edit clears the redo stack
    state.checkpoint()
    state.set_target(t0)
    assert not state.redo_stack
    assert not state.redo()


def test_checkpoint_coalesces_identical_snapshots(state):
    state.checkpoint()
    state.checkpoint()
    assert len(state.undo_stack) == 1


# --------------------------------------------------------------------------- chains
def test_a_chain_whose_start_is_not_above_the_end_is_accepted(state):
    sk = state.skeleton
    assert state.set_chain("lhand", "rhand")
    assert state.start_bone == sk.bone_index("lhand")
    assert state.end_bone == sk.bone_index("rhand")


def test_a_new_start_keeps_the_end_and_a_new_end_keeps_the_start(state):
    sk = state.skeleton
    assert state.set_start("lhand")
    assert sk.names[state.end_bone] == "rhand" and state.notice is None
    assert state.set_end("rfoot")
    assert sk.names[state.start_bone] == "lhand" and state.notice is None


def test_choosing_the_other_bone_changes_it_and_says_so(state):
    sk = state.skeleton
    assert state.set_start("rhand")  # the end bone itself
    assert sk.names[state.start_bone] == "rhand"
    assert state.end_bone != state.start_bone
    assert f"end bone changed to {sk.names[state.end_bone]}" in state.notice


def test_a_new_chain_puts_the_ball_at_its_end_effector(state):
    assert state.set_chain("lfemur", "ltoes")
    assert np.allclose(state.target, state.end_position)


def test_a_bad_chain_keeps_the_old_one_and_records_the_error(state):
    before = state.chain
    assert not state.set_end("no_such_bone")
    assert state.chain == before and "no_such_bone" in state.error


def test_include_root(state):
    assert state.set_chain("lowerback", "rhand", include_root=True)
    assert state.include_root


def test_pick_sets_start_or_end(state):
    sk = state.skeleton
    state.pick(sk.bone_index("upperback"), "start")
    assert state.start_bone == sk.bone_index("upperback")
    state.pick(sk.bone_index("lwrist"), "end")
    assert state.end_bone == sk.bone_index("lwrist")
    assert not state.pick(None, "end")
    state.pick_mode = "none"
    assert not state.pick(sk.bone_index("head"))


# ------------------------------------------------------------------------- playback
def test_playback_clock_steps_and_loops():
    c = PlaybackClock(10, 10.0)
    assert c.frame == 0 and not c.playing
    assert not c.advance(0.5)  # paused
    c.toggle()
    assert c.advance(0.25) and c.frame == 2
    c.advance(0.8)  # 1.05 s: wraps past the 10 frames of 0.1 s
    assert c.frame == 0 and c.playing
    c.step(-1)
    assert c.frame == 9 and not c.playing
    c.step(1)
    assert c.frame == 0
    c.loop = False
    c.step(-1)
    assert c.frame == 0  # no wrap without loop
    c.seek(8)
    c.toggle()
    c.advance(1.0)
    assert c.frame == 9 and not c.playing  # stops on the last frame
    c.toggle()  # play again from the start
    assert c.frame == 0 and c.playing
    c.speed = 2.0
    c.advance(0.1)
    assert c.frame == 2


def test_playback_with_ik_keeps_reaching(cmu_state):
    st = cmu_state
    assert st.motion.n_frames > 100
    solver_settings.set_iterations_per_frame(st, 100)
    st.set_target(st.end_position + [0.0, 2.0, 3.0])
    st.clock.toggle()
    frames = set()
    for _ in range(12):
        st.update(1 / 30)
        frames.add(st.clock.frame)
        # bones off the chain follow the motion
        lf = st.skeleton.dof_slice("lfemur")
        assert np.allclose(st.pose[lf], st.motion.values[st.clock.frame, lf])
    assert len(frames) >= 10
    assert st.result is not None and st.result.error < 0.05 * st.size


# ---------------------------------------------------------------------------- files
def test_bad_file_keeps_the_scene_and_records_the_error(state, tmp_path):
    sk, pose, target = state.skeleton, state.pose.copy(), state.target.copy()
    bad = tmp_path / "bad.asf"
    bad.write_text(":version 1.10\n:units\n  mass 1.0\n  length oops\n")
    assert not document.load_skeleton_file(state, bad)
    assert state.skeleton is sk and np.array_equal(state.pose, pose)
    assert np.array_equal(state.target, target)
    assert re.match(rf"{re.escape(str(bad))}:\d+: ", state.error)
    bad_amc = tmp_path / "bad.amc"
    bad_amc.write_text(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 zz\n")
    assert not document.load_motion_file(state, bad_amc)
    assert re.match(rf"{re.escape(str(bad_amc))}:\d+: ", state.error)
    assert state.skeleton is sk
    assert not document.open_path(state, tmp_path / "notes.txt")
    assert "not an .asf, .amc or .bvh file" in state.error
    assert not document.open_path(state, tmp_path / "missing.asf")
    assert state.skeleton is sk


def test_unexpected_exception_in_a_load_is_caught(state, monkeypatch, tmp_path):
    import ikviewer.app.document as mod

    def boom(path):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(mod, "load_skeleton", boom)
    sk = state.skeleton
    assert not document.load_skeleton_file(state, tmp_path / "x.asf")
    assert state.skeleton is sk
    assert "unexpected error: RuntimeError: disk on fire" in state.error


def test_background_motion_load_reports_progress_and_applies_the_motion(cmu_state, data_file):
    st = cmu_state
    job = document.load_motion_file(st, data_file("01_01.amc"), background=True)
    assert job.wait(60)
    finish_jobs(st)
    assert st.error is None and st.motion.n_frames > 100 and not st.jobs
    assert job.progress > 0.9


def test_a_bad_motion_loaded_in_the_background_is_reported_and_the_motion_stays(
    cmu_state, tmp_path
):
    st = cmu_state
    bad = tmp_path / "bad.amc"
    bad.write_text(":DEGREES\n1\nroot 0 0 0\n")
    before = st.motion
    document.load_motion_file(st, bad, background=True)
    finish_jobs(st)
    assert st.motion is before
    assert re.match(rf"{re.escape(str(bad))}:\d+: ", st.error)


def test_load_new_skeleton_resets_scene(state, data_file):
    g = state.generation
    assert document.load_skeleton_file(state, data_file("01.asf"))
    assert state.generation == g + 1 and state.motion is None
    assert state.skeleton.names[state.end_bone] == "rhand"
    assert state.error is None


def test_save_pose_and_baked_motion(cmu_state, tmp_path):
    st = cmu_state
    st.motion = ikviewer.Motion(
        skeleton=st.skeleton, values=st.motion.values[:20], frame_rate=st.motion.frame_rate
    )
    st.set_target(st.end_position + [1.0, 1.0, 1.0])
    st.solve_until_done(50)
    out = tmp_path / "pose.amc"
    assert document.save_pose(st, out)
    mo = ikviewer.load_motion(out, st.skeleton)
    assert mo.n_frames == 1 and np.allclose(mo.values[0], st.pose, atol=1e-6)
    out2 = tmp_path / "baked.amc"
    job = document.save_baked_motion(st, out2, background=True)
    finish_jobs(st)
    assert job.done and job.exception is None, job.exception
    baked = ikviewer.load_motion(out2, st.skeleton)
    assert baked.n_frames == 20
    fk = ikviewer.forward_kinematics(st.skeleton, baked.values)
    err = np.linalg.norm(fk.ends[:, st.end_bone] - st.target, axis=1)
    assert np.median(err) < 0.02 * st.size


def test_recent_files_and_settings_in_config_dir(tmp_path, monkeypatch, default_asf):
    monkeypatch.setenv("IKVIEWER_CONFIG_DIR", str(tmp_path / "cfg"))
    assert config_dir() == tmp_path / "cfg"
    s = Settings.load()
    st = state_from_files(default_asf, settings=s)
    assert s.recent_files[0] == str(default_asf.resolve())
    document.load_skeleton_file(st, default_asf)
    assert s.recent_files.count(str(default_asf.resolve())) == 1
    s.window_width = 999
    assert s.save()
    data = json.loads((tmp_path / "cfg" / "settings.json").read_text())
    assert data["window_width"] == 999
    assert Settings.load().window_width == 999
    (tmp_path / "cfg" / "settings.json").write_text("{not json")
    assert Settings.load().window_width == 1280


def test_config_dir_defaults(monkeypatch, tmp_path):
    monkeypatch.delenv("IKVIEWER_CONFIG_DIR", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    assert config_dir() == tmp_path / "ikviewer"
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert config_dir() == tmp_path / "home" / ".config" / "ikviewer"


# --------------------------------------------------------------- resets (bug 3)
def stretched(st):
    """The chain pulled toward a target far out of reach."""
    st.set_target(st.end_position + [3 * st.size, 0.0, 0.0])
    solver_settings.set_iterations_per_frame(st, 100)
    st.solve_until_done(50)
    return st


def test_reset_pose_returns_the_motion_pose_with_the_ball_at_its_end_effector(state):
    st = stretched(state)
    st.reset_pose()
    want = st.motion.pose(st.clock.frame)
    assert np.allclose(st.pose, want)
    assert np.allclose(st.target, st.end_position)


def test_ik_does_not_undo_a_reset_pose(state):
    st = stretched(state)
    st.reset_pose()
    for _ in range(5):
        st.update(0.0)
    assert np.allclose(st.pose, st.motion.pose(st.clock.frame))


def test_reset_target_puts_the_ball_at_the_current_end_effector(state):
    st = stretched(state)
    hand = st.end_position
    st.reset_target()
    assert np.allclose(st.target, hand)
    assert st.solve_until_done(5) == "converged"


# ---------------------------------------------------------------- options (bug 10)
def test_the_viewer_solves_with_the_api_defaults(state):
    from ikviewer.core.options import SolverOptions

    assert state.options == SolverOptions()
    assert solver_settings.preset_name(state) == "default"


def test_a_preset_sets_its_options(state):
    from ikviewer.core.options import PRESETS

    solver_settings.apply_preset(state, "natural")
    assert state.options == PRESETS["natural"]
    assert solver_settings.preset_name(state) == "natural"


def test_one_changed_option_makes_the_preset_custom(state):
    state.set_options(step=0.5)
    assert solver_settings.preset_name(state) == "custom"


def test_iterations_per_frame_caps_each_frame_of_the_solve(state):
    solver_settings.set_iterations_per_frame(state, 1)
    state.set_target(state.end_position + [0.0, 0.3 * state.size, 0.0])
    state.update(0.0)
    assert state.result.iterations <= 1


# ----------------------------------------------------------- playback (bug 11)
def test_playback_duration_is_the_motions(cmu_state):
    mo = cmu_state.motion
    assert cmu_state.clock.duration == mo.duration


# ------------------------------------------------------------------ baking, jobs
def test_a_bake_reads_the_target_as_it_was_when_started(state):
    inputs = document.BakeInputs.of(state)
    before = inputs.target.copy()
    state.set_target(state.target + 1.0)
    assert np.array_equal(inputs.target, before)


def test_a_cancelled_save_writes_nothing(state, tmp_path):
    from ikviewer.app.jobs import Job

    out = tmp_path / "baked.amc"
    inputs = document.BakeInputs.of(state)

    def run(progress):
        ikviewer.save_motion(document.bake_motion(inputs, progress), out)

    job = Job("save", run, lambda _: None, str(out))
    job.cancel()
    job.start().wait(60)
    assert job.done and job.exception is None
    assert not out.exists()


def test_the_viewer_reaches_the_pose_the_api_gives_for_the_same_chain_and_target(state):
    from ikviewer.core.ik import IKSolver
    from ikviewer.core.options import SolverOptions

    start_pose = state.pose.copy()
    target = state.end_position + [0.0, 0.2 * state.size, 0.1 * state.size]
    state.set_target(target)
    solver_settings.set_iterations_per_frame(state, SolverOptions().max_iterations)
    state.solve_until_done(1)
    api = IKSolver(state.skeleton, state.start_bone, state.end_bone).solve(
        start_pose, target, **SolverOptions().solve_kwargs()
    )
    assert np.allclose(state.pose, api.pose)


def test_a_motion_opened_with_effectors_starts_from_its_own_first_frame(data_file):
    """The correction the effectors carried from frame to frame on the motion shown
    before is not put on the new motion's frame 0 (it knotted the body until a step)."""
    from ikviewer.app.document import load_motion_file, state_from_files
    from ikviewer.app.effector_edits import apply_preset

    st = state_from_files(data_file("skeleton.asf"), data_file("walk.amc"))
    apply_preset(st, "pin both feet")
    for f in range(0, 120, 10):  # play: the feet stay pinned, the correction grows
        st.show_frame(f)
        st.solve_until_done(50)
    specs = st.effectors.items
    assert load_motion_file(st, data_file("running.amc"))
    st.solve_until_done(50)
    fresh = state_from_files(data_file("skeleton.asf"), data_file("running.amc"))
    fresh.effectors.items = specs
    fresh.effectors.set_root(st.effectors.root)
    fresh.touch()
    fresh.solve_until_done(50)
    assert np.allclose(st.pose, fresh.pose, atol=1e-6)

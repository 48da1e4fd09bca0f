"""The clip timeline's decisions (frames <-> pixels, hit tests, drags) and the viewer's
clip edit without a window (constraints beside the AMC, editing, the jobs' results)."""

from __future__ import annotations

import numpy as np
import pytest

from ikviewer.app.clip_edit import ClipEditor
from ikviewer.app.document import state_from_files
from ikviewer.app.timeline_geometry import (
    EDGE_PX,
    FrameAxis,
    dragged_key,
    dragged_range,
    hit_bar,
    hit_key,
    ramp_polygon,
    row_at,
)
from ikviewer.app.view import ViewState
from ikviewer.core.clip import Constraint, constraints_path, save_constraints

AXIS = FrameAxis(100.0, 1100.0, 200)  # 5 pixels per frame


# ------------------------------------------------------------------ frames <-> pixels
def test_a_frame_maps_to_its_pixel_span_and_back():
    assert AXIS.x_of(0) == 100.0 and AXIS.x_of(200) == 1100.0
    assert AXIS.frame_at(AXIS.x_of(37) + 2.5) == 37
    assert AXIS.frame_at(AXIS.x_of(38) - 0.01) == 37


def test_pixels_outside_the_axis_give_the_first_or_last_frame():
    assert AXIS.frame_at(0.0) == 0 and AXIS.frame_at(5000.0) == 199


def test_a_mouse_move_is_whole_frames_rounded():
    assert AXIS.frames_moved(12.4) == 2 and AXIS.frames_moved(-13.0) == -3


def test_a_bar_covers_its_frames_inclusive():
    assert AXIS.bar(10, 19) == (150.0, 200.0)


# ------------------------------------------------------------------ hit tests
def test_the_middle_of_a_bar_is_its_body():
    assert hit_bar(AXIS, 10, 19, 175.0) == "body"


def test_near_an_end_of_a_bar_is_that_end_inside_and_outside():
    assert hit_bar(AXIS, 10, 19, 150.0 + EDGE_PX - 1) == "start"
    assert hit_bar(AXIS, 10, 19, 150.0 - EDGE_PX + 1) == "start"
    assert hit_bar(AXIS, 10, 19, 200.0 + 2) == "end"


def test_beside_a_bar_is_no_hit():
    assert hit_bar(AXIS, 10, 19, 150.0 - EDGE_PX - 1) is None
    assert hit_bar(AXIS, 10, 19, 400.0) is None


def test_on_a_one_frame_bar_the_nearer_end_wins():
    assert hit_bar(AXIS, 10, 10, 151.0) == "start"
    assert hit_bar(AXIS, 10, 10, 154.0) == "end"


def test_rows_are_found_by_height_and_none_outside():
    assert row_at(5.0, 0.0, 18.0, 3) == 0 and row_at(40.0, 0.0, 18.0, 3) == 2
    assert row_at(60.0, 0.0, 18.0, 3) is None and row_at(-1.0, 0.0, 18.0, 3) is None


# ------------------------------------------------------------------ drags
def test_dragging_the_body_moves_the_range_and_keeps_its_length():
    assert dragged_range(10, 19, "body", 5, 200) == (15, 24)


def test_dragging_the_body_stops_at_the_clip_ends():
    assert dragged_range(10, 19, "body", -50, 200) == (0, 9)
    assert dragged_range(10, 19, "body", 500, 200) == (190, 199)


def test_dragging_an_end_never_passes_the_other():
    assert dragged_range(10, 19, "start", 30, 200) == (19, 19)
    assert dragged_range(10, 19, "end", -30, 200) == (10, 10)
    assert dragged_range(10, 19, "end", 4, 200) == (10, 23)
    assert dragged_range(10, 19, "start", -40, 200) == (0, 19)


def test_a_keyframe_is_hit_near_the_middle_of_its_frame_the_nearest_wins():
    assert hit_key(AXIS, [10, 12], AXIS.x_of(10.5) + 1) == 0
    assert hit_key(AXIS, [10, 12], AXIS.x_of(11.9)) == 1
    assert hit_key(AXIS, [10, 12], AXIS.x_of(20)) is None


def test_a_dragged_keyframe_stays_in_its_range_and_between_its_neighbours():
    assert dragged_key([10, 20, 30], 1, 25, 0, 100) == 25
    assert dragged_key([10, 20, 30], 1, 40, 0, 100) == 29
    assert dragged_key([10, 20, 30], 1, 5, 0, 100) == 11
    assert dragged_key([10], 0, 500, 0, 50) == 50


def test_the_ramp_slopes_over_the_blends():
    poly = ramp_polygon(AXIS, 10, 19, 4, 2, 0.0, 10.0)
    assert poly == [(130.0, 10.0), (150.0, 0.0), (200.0, 0.0), (210.0, 10.0)]


# ------------------------------------------------------------------ the clip edit
@pytest.fixture()
def walk(data_file, tmp_path):
    """A state on the course walk (173 frames, feet lfoot/ltoes/rfoot/rtoes), its AMC
    copied to ``tmp_path`` (so a constraints file can sit beside it)."""
    amc = tmp_path / "walk.amc"
    amc.write_bytes(data_file("walk.amc").read_bytes())
    return state_from_files(data_file("skeleton.asf"), amc)


def test_opening_a_motion_finds_its_foot_contacts(walk):
    clip = ClipEditor()
    clip.follow(walk)
    assert clip.feet == ("lfoot", "ltoes", "rfoot", "rtoes")
    assert clip.contacts and all(c.bone in clip.feet for c in clip.contacts)


def test_the_constraints_json_beside_the_amc_is_loaded_with_the_motion(walk):
    save_constraints([Constraint("lfoot", 5, 30, "pin", 3, 4)], constraints_path(walk.motion_path))
    walk.set_motion(walk.motion)  # opened again
    clip = ClipEditor()
    clip.follow(walk)
    assert [(c.bone, c.start, c.end, c.blend_in, c.blend_out) for c in clip.constraints] == [
        ("lfoot", 5, 30, 3, 4)
    ]


def test_a_bad_constraints_json_is_reported_and_the_motion_stays(walk):
    constraints_path(walk.motion_path).write_text("{")
    clip = ClipEditor()
    clip.follow(walk)
    assert (
        clip.constraints == []
        and "walk.constraints.json:1" in walk.error
        and walk.motion is not None
    )


def test_added_constraint_starts_at_the_frame_shown_on_the_end_bone(walk):
    clip = ClipEditor()
    clip.follow(walk)
    walk.show_frame(20)
    i = clip.add(walk)
    c = clip.constraints[i]
    assert (c.bone, c.start, c.end) == (walk.skeleton.names[walk.end_bone], 20, 80)
    assert clip.selected == i and clip.stale


def test_a_key_at_the_ball_makes_the_constraint_keyframed_and_grows_its_range(walk):
    clip = ClipEditor()
    clip.follow(walk)
    clip.add(walk)
    walk.show_frame(100)
    walk.set_target(walk.target + [1.0, 0.0, 0.0])
    assert clip.set_key(walk)
    c = clip.constraints[0]
    assert c.hold == "keyframes" and c.end == 100
    assert c.keys[0].frame == 100 and np.allclose(c.keys[0].position, walk.target)


def test_a_key_on_the_selected_effectors_bone_takes_its_goal_and_orientation(walk):
    from ikviewer.app import effector_edits

    clip = ClipEditor()
    clip.follow(walk)
    clip.add(walk)  # on the chain's end bone
    i = effector_edits.add_bone(walk, walk.end_bone)
    es = walk.effectors
    effector_edits.edit(walk, i, use_orientation=True)
    assert clip.set_key(walk)
    position, rotation = es.current.goal()
    key = clip.constraints[0].keys[0]
    assert np.allclose(key.position, position) and np.allclose(key.orientation, rotation)


def test_moving_a_keyframe_keeps_its_position(walk):
    clip = ClipEditor()
    clip.follow(walk)
    clip.add(walk)
    clip.set_key(walk)
    p = clip.constraints[0].keys[0].position.copy()
    clip.set_key_frame(0, 0, 30)
    k = clip.constraints[0].keys[0]
    assert k.frame == 30 and np.array_equal(k.position, p)


def test_deleting_the_selected_constraint_removes_it(walk):
    clip = ClipEditor()
    clip.follow(walk)
    clip.add(walk)
    assert clip.delete() and clip.constraints == [] and clip.selected is None


def test_the_ghost_is_the_source_pose_only_while_an_edit_is_previewed(walk):
    from ikviewer import forward_kinematics

    clip, view = ClipEditor(), ViewState()
    clip.update(walk, view)
    assert view.ghost is None
    clip.preview(walk, walk.motion.values + 0.01)
    walk.show_frame(7)
    clip.update(walk, view)
    fk = forward_kinematics(walk.skeleton, clip.source.values[7])
    assert np.array_equal(view.ghost[1], fk.ends)
    assert np.allclose(walk.motion.values, clip.source.values + 0.01)

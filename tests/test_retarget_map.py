"""The bone map of a retarget: found by name and by topology, saved and loaded as JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core.retarget import (
    auto_map,
    bone_role,
    find_limbs,
    load_map,
    preset_names,
    retarget,
    save_map,
)
from ikviewer.errors import InputError

CMU_BVH = (
    "Hips LHipJoint LeftUpLeg LeftLeg LeftFoot LeftToeBase RHipJoint RightUpLeg RightLeg "
    "RightFoot RightToeBase LowerBack Spine Spine1 Neck Neck1 Head LeftShoulder LeftArm "
    "LeftForeArm LeftHand LeftFingerBase LeftHandIndex1 LThumb RightShoulder RightArm "
    "RightForeArm RightHand RightFingerBase RightHandIndex1 RThumb"
).split()


@pytest.mark.parametrize(
    ("name", "role"),
    [
        ("LeftUpLeg", ("l", "femur")),
        ("mixamorig:RightUpLeg", ("r", "femur")),
        ("mixamorig:LeftForeArm", ("l", "radius")),
        ("thigh.L", ("l", "femur")),
        ("Foot_R", ("r", "foot")),
        ("l_shin", ("l", "tibia")),
        ("RIGHTTOEBASE", ("r", "toes")),
        ("lfemur", ("l", "femur")),
        ("lhand", ("l", "hand")),
        ("LeftHand", ("l", "wrist")),
        ("Hips", (None, "root")),
        ("Spine1", (None, "trunk")),
        ("head", (None, "head")),
    ],
)
def test_bone_roles_from_common_names(name, role):
    assert bone_role(name) == role


def test_cmu_skeletons_map_by_the_preset(data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    for other in ("11.asf", "HDM_dg.asf", "skeleton.asf"):
        tgt = ik.load_skeleton(data_file(other))
        m = auto_map(src, tgt)
        assert m == {n: n for n in src.names}
    assert "cmu" in preset_names()


def _renamed(sk, names, **changes):
    """``sk`` with its bones renamed (breadth-first order) and other fields changed."""
    import dataclasses

    by_old = dict(zip(
        "root lhipjoint lfemur ltibia lfoot ltoes rhipjoint rfemur rtibia rfoot rtoes lowerback "
        "upperback thorax lowerneck upperneck head lclavicle lhumerus lradius lwrist lhand "
        "lfingers lthumb rclavicle rhumerus rradius rwrist rhand rfingers rthumb".split(),
        names, strict=True,
    ))  # fmt: skip
    new = tuple(by_old[n] for n in sk.names)
    return dataclasses.replace(sk, names=new, warnings=[], **changes)


def test_bvh_names_map_by_role_without_a_preset(data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    mixamo = ["mixamorig:" + n for n in CMU_BVH]
    tgt = _renamed(src, mixamo)
    m = auto_map(src, tgt)
    assert m["lfemur"] == "mixamorig:LeftUpLeg"
    assert m["rtibia"] == "mixamorig:RightLeg"
    assert m["lwrist"] == "mixamorig:LeftHand"
    assert m["upperback"] == "mixamorig:Spine"
    assert len(m) == src.n_bones


def test_topology_maps_legs_and_arms_when_names_say_nothing(data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    tgt = _renamed(src, [f"j{i}" for i in range(src.n_bones)])
    limbs = find_limbs(tgt)
    assert [tgt.names[b] for b in limbs.lleg][-3:] == [
        tgt.names[src.bone_index(n)] for n in ("ltibia", "lfoot", "ltoes")
    ]
    m = auto_map(src, tgt)
    for bone in ("lfemur", "ltibia", "rfoot", "lhumerus", "rradius"):
        assert m[bone] == tgt.names[src.bone_index(bone)]


def test_map_saved_and_loaded(tmp_path, data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    tgt = ik.load_skeleton(data_file("11.asf"))
    m = {"lowerback": "thorax", "upperback": "thorax", "lfemur": "lfemur"}
    path = tmp_path / "map.json"
    save_map(m, path, "01.asf", "11.asf")
    doc = json.loads(path.read_text())
    assert doc["format"] == "ikviewer-bonemap" and doc["map"] == m
    assert load_map(path, src, tgt) == m


def test_a_map_naming_a_missing_bone_is_refused(tmp_path, data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    path = tmp_path / "map.json"
    path.write_text(json.dumps({"map": {"lfemur": "LeftUpLeg"}}))
    with pytest.raises(InputError, match="target has no bone 'LeftUpLeg'"):
        load_map(path, src, src)


def test_same_skeleton_returns_the_source_exactly(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    res = retarget(sk, mo, ik.load_skeleton(data_file("01.asf")))
    assert np.abs(res.motion.values - mo.values).max() <= 1e-9
    no_ik = retarget(sk, mo, sk, options=ik.RetargetOptions(ik=False, scale=1.0 + 1e-15))
    assert np.abs(no_ik.motion.values - mo.values).max() <= 1e-9


def test_report_has_exactly_the_documented_keys(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    res = retarget(sk, mo.values[:200], ik.load_skeleton(data_file("11.asf")))
    assert list(res.report) == [
        "frames", "bone_map", "unmapped", "contacts", "slide_before", "slide_after",
        "effector_error", "limit_clamps", "max_dof_step_deg", "seconds",
    ]  # fmt: skip
    json.dumps(res.report)


def test_many_to_one_map_drives_one_spine_bone(data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), src)
    tgt = ik.load_skeleton(data_file("11.asf"))
    m = {n: n for n in src.names if n not in ("upperback", "thorax")}
    m["upperback"] = m["thorax"] = "lowerback"  # three source bones onto one
    res = retarget(src, mo.values[:120], tgt, m, ik.RetargetOptions(ik=False))
    assert set(res.report["unmapped"]) == {"upperback", "thorax"}
    # the target's lowerback turns as the source's thorax (the deepest of the three)
    fs = ik.forward_kinematics(src, mo.values[:120])
    ft = ik.forward_kinematics(tgt, res.motion.values)
    gs = fs.rotations[:, src.bone_index("thorax")]
    gt = ft.rotations[:, tgt.bone_index("lowerback")]
    turn_s = gs @ gs[0].T
    turn_t = gt @ gt[0].T
    assert np.abs(turn_s - turn_t).max() <= 1e-9


def test_in_place_holds_the_root_horizontally(data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), src)
    tgt = ik.load_skeleton(data_file("skeleton.asf"))
    res = retarget(src, mo.values[:240], tgt, options=ik.RetargetOptions(in_place=True))
    root = ik.forward_kinematics(tgt, res.motion.values).starts[:, 0]
    assert np.ptp(root[:, [0, 2]], axis=0).max() <= 1e-9


def test_hands_and_head_can_be_held_where_the_transfer_puts_them(data_file):
    src = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), src)
    tgt = ik.load_skeleton(data_file("11.asf"))
    opts = ik.RetargetOptions(reach=("feet", "hands", "head"))
    res = retarget(src, mo.values[:240], tgt, options=opts)
    plain = retarget(src, mo.values[:240], tgt, options=ik.RetargetOptions(ik=False))
    for bone in ("lhand", "rhand", "head"):
        b = tgt.bone_index(bone)
        got = ik.forward_kinematics(tgt, res.motion.values).ends[:, b]
        want = ik.forward_kinematics(tgt, plain.motion.values).ends[:, b]
        assert np.median(np.linalg.norm(got - want, axis=1)) <= 1e-3 * tgt.height()
    assert max(res.report["slide_after"]) <= 1e-3 * tgt.height()


def test_bad_options_are_refused():
    with pytest.raises(InputError, match="reach must name"):
        ik.RetargetOptions(reach=("tail",))
    with pytest.raises(InputError, match="scale"):
        ik.RetargetOptions(scale=-1.0)

"""Retargeting on real takes: CMU 01 onto 11, HDM05 and the course skeleton, each of those
back onto 01, and onto BVH rigs built from a take (other names, world-aligned rest frames,
legs 20 % longer; a T-pose and an A-pose rest). On each: the source's foot contacts do
not slide, the IK pass adds no pops, limits hold by the policy, limbs point as the
source's do, the root path is scaled by the ratio of hip heights."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

import ikviewer as ik
from ikviewer.core.retarget import RetargetOptions, retarget
from ikviewer.core.rotations import axis_rotation

#: frames of 01_01 used (5 s of the take: walking, turning)
FRAMES = 600
CMU_TO_BVH = dict(
    zip(
        "root root_lfemur root_rfemur lowerback lfemur rfemur upperback ltibia rtibia thorax "
        "lfoot rfoot lowerneck lclavicle rclavicle ltoes rtoes upperneck lhumerus rhumerus head "
        "lradius rradius lwrist rwrist lhand lthumb rhand rthumb lfingers rfingers".split(),
        "Hips LHipJoint RHipJoint LowerBack LeftUpLeg RightUpLeg Spine LeftLeg RightLeg Spine1 "
        "LeftFoot RightFoot Neck LeftShoulder RightShoulder LeftToeBase RightToeBase Neck1 "
        "LeftArm RightArm Head LeftForeArm RightForeArm LeftHand RightHand LeftFingerBase LThumb "
        "RightFingerBase RThumb LeftHandIndex1 RightHandIndex1".split(),
        strict=True,
    ),
    lhipjoint="LHipJoint",
    rhipjoint="RHipJoint",
)
TAKES = {"01.asf": "01_01.amc", "11.asf": "11_01.amc", "HDM_dg.asf": "HDM_dg_06-03_03_120.amc",
         "skeleton.asf": "walk.amc"}  # fmt: skip


def build_rig(data_dir, tmp_dir, pose: str):
    """A BVH rig made from 01.asf: MotionBuilder joint names, the BVH's world-aligned rest
    frames, thighs and shins 20 % longer, arms out (T) or 45 degrees down (A) at rest;
    written to a BVH file and read back."""
    sk = ik.load_skeleton(data_dir / "01.asf")
    path = tmp_dir / f"rig_{pose}.bvh"
    ik.save_bvh(sk, ik.Motion(sk, np.zeros((1, sk.n_dofs))), path, keep_empty_joints=False)
    rig, _ = ik.load_bvh(path)
    lengths, directions = rig.lengths.copy(), rig.directions.copy()
    for name in ("lfemur", "rfemur", "ltibia", "rtibia"):
        lengths[rig.bone_index(name)] *= 1.2
    if pose == "A":
        for side, sign in (("l", -1.0), ("r", 1.0)):
            turn = axis_rotation(2, sign * np.pi / 4)
            for b in ("humerus", "radius", "wrist", "hand", "fingers", "thumb"):
                i = rig.bone_index(side + b)
                directions[i] = turn @ directions[i]
    names = tuple(CMU_TO_BVH.get(n, n) for n in rig.names)
    rig = dataclasses.replace(rig, names=names, lengths=lengths, directions=directions,
                              warnings=[])  # fmt: skip
    ik.save_bvh(rig, ik.Motion(rig, np.zeros((1, rig.n_dofs))), path)
    return ik.load_files(path)[0]


@cache
def _case(data_dir, src_asf: str, target: str):
    src = ik.load_skeleton(data_dir / src_asf)
    mo = ik.load_motion(data_dir / TAKES[src_asf], src)
    values = mo.values[:FRAMES]
    if target.startswith("rig"):
        import tempfile
        from pathlib import Path

        tgt = build_rig(data_dir, Path(tempfile.mkdtemp()), target[-1])
    else:
        tgt = ik.load_skeleton(data_dir / target)
    res = retarget(src, values, tgt)
    plain = retarget(src, values, tgt, res.bone_map, RetargetOptions(ik=False))
    return src, values, tgt, res, plain


PAIRS = [
    ("01.asf", "11.asf"),
    ("01.asf", "HDM_dg.asf"),
    ("01.asf", "skeleton.asf"),
    ("11.asf", "01.asf"),
    ("HDM_dg.asf", "01.asf"),
    ("skeleton.asf", "01.asf"),
    ("01.asf", "rigT"),
    ("01.asf", "rigA"),
]


@pytest.fixture(params=PAIRS, ids=lambda p: f"{p[0][:-4]}->{p[1].removesuffix('.asf')}")
def case(request, data_dir):
    src_asf, target = request.param
    for f in (src_asf, TAKES[src_asf]):
        if not (data_dir / f).is_file():
            pytest.skip(f"{f} not in the data folder")
    return _case(data_dir, *request.param)


def test_source_contacts_do_not_slide_on_the_target(case):
    _src, _values, tgt, res, _plain = case
    assert res.report["contacts"], "the take has foot contacts"
    assert max(res.report["slide_after"]) <= 1e-3 * tgt.height()


def test_the_ik_pass_adds_no_pops(case):
    _src, _values, tgt, res, plain = case
    rot = tgt.rotation_mask
    step = np.degrees(np.abs(np.diff(res.motion.values, axis=0)).max(axis=0))[rot]
    ref = np.degrees(np.abs(np.diff(plain.motion.values, axis=0)).max(axis=0))[rot]
    assert (step <= 1.2 * ref + 0.5 + 1e-9).all()


def test_same_named_dofs_step_no_more_than_the_source(case):
    src, values, tgt, res, plain = case
    if not set(src.dof_names) & set(tgt.dof_names) or src.dof_names != tgt.dof_names:
        pytest.skip("the target's dofs are not the source's")
    s_step = np.degrees(np.abs(np.diff(values, axis=0)).max(axis=0))
    t_step = np.degrees(np.abs(np.diff(res.motion.values, axis=0)).max(axis=0))
    p_step = np.degrees(np.abs(np.diff(plain.motion.values, axis=0)).max(axis=0))
    rot = tgt.rotation_mask
    # where the transfer itself steps as the source (the same axes), so does the result
    same = rot & (p_step <= 1.2 * s_step + 0.5)
    assert (t_step[same] <= 1.2 * s_step[same] + 0.5 + 1e-9).all()


def test_limits_hold_by_the_policy(case):
    _src, _values, tgt, res, plain = case
    lo, hi = tgt.limits[:, 0], tgt.limits[:, 1]

    def beyond(v):
        return np.maximum(lo - v, v - hi).max(axis=0)

    assert (beyond(res.motion.values) <= np.maximum(beyond(plain.motion.values), 0) + 1e-9).all()


def _directions(fk):
    d = fk.ends - fk.starts
    return d / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-12)


def test_limbs_point_as_the_source_does(case):
    src, values, tgt, res, _plain = case
    ds = _directions(ik.forward_kinematics(src, values))
    dt = _directions(ik.forward_kinematics(tgt, res.motion.values))
    counts = {}
    for t in res.bone_map.values():
        counts[t] = counts.get(t, 0) + 1
    pairs = [
        (src.bone_index(s), tgt.bone_index(t))
        for s, t in res.bone_map.items()
        if counts[t] == 1 and src.lengths[src.bone_index(s)] > 0 and s != src.names[0]
        and tgt.lengths[tgt.bone_index(t)] > 0
    ]  # fmt: skip
    si, ti = map(list, zip(*pairs, strict=True))
    cos = np.clip((ds[:, si] * dt[:, ti]).sum(-1), -1, 1)
    assert np.median(np.degrees(np.arccos(cos))) <= 5.0


def test_root_path_is_scaled_by_the_hip_height_ratio(case):
    src, values, tgt, res, _plain = case

    def path(sk, v):
        p = ik.forward_kinematics(sk, v).starts[:, 0][:, [0, 2]]
        return np.linalg.norm(np.diff(p, axis=0), axis=1).sum()

    ratio = path(tgt, res.motion.values) / path(src, values)
    assert abs(ratio / res.scale - 1) <= 0.02

"""A take retargeted onto a BVH rig, as such rigs come: other joint names, the ASF's
axis frames baked into the offsets (so the same rotation has other Euler angles than
the source's). Each frame's angles were chosen near the source's, and so flipped between
the two Euler solutions of the rig's root and upper arms: 01_01 onto a BVH of HDM_dg
stepped 361 degrees in one frame."""

from __future__ import annotations

import re

import numpy as np

import ikviewer as ik
from ikviewer.core.retarget import RetargetOptions, retarget

NAMES = {"lfemur": "LeftUpLeg", "rfemur": "RightUpLeg", "lhumerus": "LeftArm",
         "rhumerus": "RightArm", "lowerback": "Spine", "thorax": "Spine2"}  # fmt: skip


def test_a_take_onto_a_renamed_bvh_rig_steps_no_more_than_its_source(data_file, tmp_path):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    hdm = ik.load_skeleton(data_file("HDM_dg.asf"))
    hdm_mo = ik.load_motion(data_file("HDM_dg_06-03_03_120.amc"), hdm)
    text = ik.format_bvh(hdm, hdm_mo)
    for old, new in NAMES.items():
        text = re.sub(rf"\b{old}\b", new, text)
    rig_path = tmp_path / "rig.bvh"
    rig_path.write_text(text)
    rig = ik.load_bvh(rig_path)[0]
    res = retarget(sk, mo, rig, None, RetargetOptions())
    rot = rig.rotation_mask
    step = np.abs(np.diff(res.motion.values[:, rot], axis=0)).max()
    src = np.abs(np.diff(mo.values[:, sk.rotation_mask], axis=0)).max()
    assert res.report["bone_map"]["lfemur"] == "LeftUpLeg"
    assert step <= 1.2 * src + np.radians(0.5), np.degrees(step)
    assert max(res.report["slide_after"]) <= 1e-9 * rig.height()

"""The robot retarget's report carries the rig retargeting's keys (docs/retargeting.md)
beside its own figures (docs/robots.md), so scripts read both the same way."""

from __future__ import annotations

import ikviewer as ik
from ikviewer.core.robot_io import load_robot
from ikviewer.core.robot_retarget import retarget_to_robot

#: the rig retargeting's report keys (issue 21), each also in a robot's report
RIG_KEYS = {
    "frames", "bone_map", "unmapped", "contacts", "slide_before", "slide_after",
    "effector_error", "limit_clamps", "max_dof_step_deg", "seconds",
}  # fmt: skip


def test_a_robot_report_has_the_rig_reports_keys_with_its_own_figures(data_file, g1_dir):
    src = ik.load_skeleton(data_file("01.asf"))
    take = ik.load_motion(data_file("01_01.amc"), src)
    robot = load_robot(g1_dir / "g1_mocap_29dof.xml")
    rep = retarget_to_robot(src, ik.Motion(src, take.values[:400]), robot).report
    assert RIG_KEYS <= set(rep)
    assert rep["frames"] == 400
    assert len(rep["slide_before"]) == len(rep["slide_after"]) > 0
    # the feet are planted: within 1 mm of still in each pinned run (metres)
    assert max(rep["slide_after"]) < 1e-3
    assert 0 <= rep["effector_error"]["median"] <= rep["effector_error"]["max"] < 0.5
    assert "pelvis" not in rep["unmapped"] and rep["max_dof_step_deg"] > 0

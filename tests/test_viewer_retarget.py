"""File > Retarget onto... in a real window (pytest-xvfb, Mesa GL, the ImGui Test Engine):
a short CMU take put onto 11.asf and onto the Unitree G1, both characters drawn, the bone
map listed and edited by clicks in the view (undone with Ctrl+Z), the target motion and
the map saved and read back; a bad target is a banner and the window keeps running.
Frames are counted, never timed."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402
from helpers import wait_for  # noqa: E402
from imgui_bundle import imgui  # noqa: E402
from test_viewer_saving import short_take  # noqa: E402 - 01_01 cut short, in tmp_path

from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.jobs import Job  # noqa: E402
from ikviewer.app.retarget_state import report_lines  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402
from ikviewer.core.formats import load_files  # noqa: E402
from ikviewer.core.retarget import load_map  # noqa: E402

pytestmark = pytest.mark.usefixtures("config_dir")

G1 = "g1_mocap_29dof.xml"


@pytest.fixture()
def app(data_file, tmp_path):
    st = state_from_files(*short_take(data_file, tmp_path))
    st.ik_enabled = False  # the take as it is (no ball pulling the arm)
    return ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False)


def png(path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB")).astype(int)


def partner_pixels(px) -> int:
    """Pixels of the target's orange bones (red well above blue)."""
    return int(((px[..., 0] - px[..., 2] > 70) & (px[..., 0] > 120)).sum())


def retarget_onto(app, ctx, path) -> bool:
    app.dialog_result("retarget_to", str(path))
    ctx.yield_(2)
    return wait_for(ctx, lambda: app.retarget.outcome is not None and app.state.busy is None)


def screenshot(app, ctx, path):
    app.dialog_result("screenshot", str(path))
    ctx.yield_(3)
    return png(path)


def click_at(ctx, point) -> None:
    ctx.mouse_move_to_pos(point)
    ctx.yield_()
    ctx.mouse_click(0)
    ctx.yield_(2)


def test_a_take_retargeted_onto_11_shows_both_lists_the_map_and_saves(app, data_file, tmp_path):
    def test(app, ctx, out):
        ctx.yield_(3)
        out["done"] = retarget_onto(app, ctx, data_file("11.asf"))
        out["with"] = screenshot(app, ctx, tmp_path / "with.png")
        out["row"] = ctx.item_exists("**/lfemur##map")
        rs = app.retarget
        out["before"] = dict(rs.bone_map)
        # pick in the view: the source's left thigh, then the target's right thigh
        ctx.item_click("**/pick in the view")
        src, tgt = app.state.skeleton, rs.target.skeleton
        fk, b = app.state.fk, src.bone_index("lfemur")
        click_at(ctx, app.screen_position(0.5 * (fk.starts[b] + fk.ends[b])))
        out["selected"] = rs.selected
        p = app.view.partner
        b = tgt.bone_index("rfemur")
        click_at(ctx, app.screen_position(0.5 * (p.starts[b] + p.ends[b])))
        out["edited"] = dict(rs.bone_map)
        wait_for(ctx, lambda: app.state.busy is None and rs.outcome is not None)
        ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
        ctx.yield_(3)
        out["undone"] = dict(rs.bone_map)
        wait_for(ctx, lambda: app.state.busy is None and rs.outcome is not None)
        app.dialog_result("save_retarget", str(tmp_path / "on11.amc"))
        app.dialog_result("save_map", str(tmp_path / "map.json"))
        ctx.yield_(3)
        ctx.item_click("Retarget/#CLOSE")
        ctx.yield_(3)
        out["without"] = screenshot(app, ctx, tmp_path / "without.png")
        out["partner"] = app.view.partner
        out["lines"] = report_lines(rs.outcome.report) if rs.outcome else None
        out["error"] = app.state.error

    out = run(app, test)
    assert out["done"] and out["error"] is None and out["row"]
    # (the ball is orange too: the same in both)
    assert partner_pixels(out["with"]) > partner_pixels(out["without"]) + 1500
    assert out["selected"] == "lfemur"
    assert out["edited"]["lfemur"] == "rfemur" and out["before"]["lfemur"] == "lfemur"
    assert out["undone"] == out["before"]
    assert out["partner"] is None  # closed: the source alone
    sk, mo = load_files(data_file("11.asf"), tmp_path / "on11.amc")
    assert mo.n_frames == 40
    src, _ = load_files(data_file("01.asf"))
    assert load_map(tmp_path / "map.json", src, sk) == out["before"]
    doc = json.loads((tmp_path / "map.json").read_text())
    assert doc["format"] == "ikviewer-bonemap" and doc["target"] == "11.asf"


def test_a_take_retargeted_onto_the_g1_draws_the_robot_and_saves_npz(app, g1_dir, tmp_path):
    def test(app, ctx, out):
        ctx.yield_(3)
        out["without"] = screenshot(app, ctx, tmp_path / "without.png")
        out["done"] = retarget_onto(app, ctx, g1_dir / G1)
        out["with"] = screenshot(app, ctx, tmp_path / "with.png")
        out["meshes"] = app.view.partner.meshes is not None
        out["row"] = ctx.item_exists("**/lfemur##map")
        out["map"] = dict(app.retarget.bone_map)
        # a click on the source's left shin, then on the robot's right knee part
        rs, fk = app.retarget, app.state.fk
        ctx.item_click("**/pick in the view")
        b = app.state.skeleton.bone_index("ltibia")
        click_at(ctx, app.screen_position(0.5 * (fk.starts[b] + fk.ends[b])))
        p, robot = app.view.partner, rs.target.robot
        b = robot.origin_bone(robot.body_index("right_knee_link"))
        click_at(ctx, app.screen_position(0.5 * (p.starts[b] + p.ends[b])))
        out["picked"] = (rs.selected, rs.bone_map.get("ltibia"), rs.target.name_of_bone(b))
        wait_for(ctx, lambda: app.state.busy is None and rs.outcome is not None)
        ctx.item_click("**/overlaid")
        ctx.yield_(2)
        out["layout"] = app.retarget.layout
        app.dialog_result("save_retarget", str(tmp_path / "g1.npz"))
        ctx.yield_(3)
        out["error"] = app.state.error

    out = run(app, test)
    assert out["done"] and out["error"] is None and out["meshes"] and out["row"]
    changed = np.abs(out["with"] - out["without"]).max(axis=2) > 30
    assert changed.sum() > 3000  # the robot's meshes beside the source
    assert out["map"]["lfemur"].startswith("left_hip")
    selected, now, picked = out["picked"]
    assert selected == "ltibia" and now == picked and picked.startswith("right_")
    assert out["layout"] == "overlay"
    with np.load(tmp_path / "g1.npz") as z:
        assert sorted(z.files) == ["dof_pos", "fps", "joint_names", "qpos", "root_pos", "root_quat"]
        assert z["qpos"].shape == (40, 7 + 29) and z["root_quat"].shape == (40, 4)
        assert z["dof_pos"].shape == (40, len(z["joint_names"]))


def test_a_bad_target_is_a_banner_and_the_window_keeps_running(app, tmp_path):
    bad = tmp_path / "broken.asf"
    bad.write_text(":version 1.10\n:root\nnonsense here\n")

    def test(app, ctx, out):
        ctx.yield_(3)
        app.dialog_result("retarget_to", str(bad))
        ctx.yield_(3)
        out["error"] = app.state.error
        out["active"] = app.retarget.active
        start = app.frame
        ctx.yield_(5)
        out["frames"] = app.frame - start

    out = run(app, test)
    assert out["error"] and "broken.asf" in out["error"]
    assert not out["active"] and out["frames"] >= 5


def test_a_long_retarget_runs_as_a_job_that_cancel_stops(data_file, g1_dir, tmp_path, monkeypatch):
    st = state_from_files(*short_take(data_file, tmp_path, frames=2700))
    long_app = ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False)
    # the retarget's progress reports wait until the Cancel click has landed, so the work
    # cannot end before it on a fast machine (and the test needs no clock)
    clicked = threading.Event()
    report = Job.report

    def held_report(job, f, step=None):
        if job.label == "retarget":
            clicked.wait(timeout=60)
        return report(job, f, step)

    monkeypatch.setattr(Job, "report", held_report)

    def test(app, ctx, out):
        ctx.yield_(3)
        app.dialog_result("retarget_to", str(g1_dir / G1))
        ctx.yield_(2)
        job = app.state.busy
        out["label"] = job.label if job else None
        out["shown"] = ctx.item_exists("##progress/Cancel")
        ctx.item_click("##progress/Cancel")
        clicked.set()
        wait_for(ctx, lambda: app.state.busy is None)
        out["outcome"] = app.retarget.outcome
        out["error"] = app.state.error

    out = run(long_app, test)
    assert out["label"] == "retarget" and out["shown"]
    assert out["outcome"] is None and out["error"] is None


@pytest.mark.parametrize("target", ["11.asf", "g1"])
def test_overlaid_the_target_root_follows_the_source_root(data_file, g1_dir, tmp_path, target):
    from ikviewer.app.retarget_state import Placement, default_map, load_target, run_retarget
    from ikviewer.core.fk import forward_kinematics

    st = state_from_files(*short_take(data_file, tmp_path, frames=120))
    t = load_target(g1_dir / G1 if target == "g1" else data_file(target))
    mapping = default_map(st.skeleton, t)
    outcome = run_retarget(st.skeleton, st.motion, t, mapping)
    placed = Placement.of(st, t, outcome.motion, mapping)
    fk = forward_kinematics(t.skeleton, outcome.motion.values)
    root = t.robot.body_frames(fk.rotations, fk.starts)[1][:, 0] if t.robot else fk.starts[:, 0]
    source = forward_kinematics(st.skeleton, st.motion.values).starts[:, 0]
    off = (placed.apply(root, "overlay") - source)[:, [0, 2]]
    assert np.linalg.norm(off, axis=1).max() < 0.02 * st.skeleton.height()
    beside = (placed.apply(root, "side") - source)[:, [0, 2]]
    assert np.linalg.norm(beside, axis=1).min() > 0.5 * st.skeleton.height()


def test_the_report_lines_show_the_figures_of_a_rig_and_of_a_robot():
    rig = {"frames": 10, "bone_map": {"a": "b"}, "unmapped": ["c"], "contacts": [{}],
           "slide_before": [0.5], "slide_after": [1e-11], "seconds": 0.5,
           "effector_error": {"median": 1e-16, "max": 2e-7}, "limit_clamps": 3,
           "max_dof_step_deg": 4.25}  # fmt: skip
    robot = {"frames": 10, "bone_map": {"a": "b"}, "contacts": [], "foot_slide_mm": 3.46,
             "foot_height_mm": 0.06, "median_error_m": 0.003, "first_frame_error_m": 0.0055,
             "limit_violations": 0, "max_joint_step_deg": 9.5, "source_max_step_deg": 44.4,
             "seconds": 2.0}  # fmt: skip
    text = "\n".join(report_lines(rig))
    for shown in ("0.5 -> 1e-11", "limit clamps 3", "4.2 deg", "median 1e-16", "c", "20 frames/s"):
        assert shown in text
    text = "\n".join(report_lines(robot))
    for shown in ("3.46 mm", "violations 0", "9.5 deg (source 44.4)", "3.0 mm", "5 frames/s"):
        assert shown in text


def test_a_row_picked_then_a_target_chosen_in_the_combo_edits_the_map(app, data_file):
    def test(app, ctx, out):
        ctx.yield_(3)
        out["done"] = retarget_onto(app, ctx, data_file("11.asf"))
        ctx.item_click("**/lfemur##map")
        ctx.yield_(2)
        out["selected"] = app.retarget.selected
        ctx.item_click("Retarget/lfemur ->##target")
        ctx.yield_(2)
        ctx.item_click("//##Combo_00/(not mapped)")
        ctx.yield_(2)
        out["unmapped"] = "lfemur" not in app.retarget.bone_map
        wait_for(ctx, lambda: app.state.busy is None and app.retarget.outcome is not None)
        out["report"] = app.retarget.outcome.report
        out["fresh"] = app.retarget.stale
        app.open_path(str(data_file("01_01.amc")))  # another take of the same skeleton
        wait_for(ctx, lambda: app.state.busy is None and app.state.motion.n_frames > 48)
        ctx.yield_(2)
        out["stale"] = app.retarget.stale  # the panel says "the take changed: Retarget again"

    out = run(app, test)
    assert out["done"] and out["selected"] == "lfemur" and out["unmapped"]
    assert "lfemur" in out["report"]["unmapped"]  # the core retargeted with the new map
    assert out["fresh"] is False and out["stale"]


def test_the_target_motion_saves_as_the_command_line_writes_it(data_file, g1_dir, tmp_path):
    from ikviewer.app.retarget_state import load_target, run_retarget, write_target_motion
    from ikviewer.errors import InputError

    st = state_from_files(*short_take(data_file, tmp_path, frames=24))
    robot = load_target(g1_dir / G1)
    outcome = run_retarget(st.skeleton, st.motion, robot, None)
    for suffix in (".csv", ".amc", ".bvh"):
        write_target_motion(robot, outcome.motion, tmp_path / f"g1{suffix}")
    header = (tmp_path / "g1.csv").read_text().splitlines()
    assert header[0].startswith("root_pos_x") and len(header) == 25
    _, amc = load_files(g1_dir / G1, tmp_path / "g1.amc")
    _, bvh = load_files(tmp_path / "g1.bvh")
    assert amc.n_frames == bvh.n_frames == 24
    rig = load_target(data_file("11.asf"))
    with pytest.raises(InputError, match="NPZ and CSV hold a robot's qpos"):
        write_target_motion(rig, outcome.motion, tmp_path / "rig.npz")


def test_the_banner_and_the_map_rows_stay_clear_when_the_retarget_window_opens(app, data_file):
    def test(app, ctx, out):
        ctx.yield_(3)
        out["warning"] = app.state.warning
        out["done"] = retarget_onto(app, ctx, data_file("11.asf"))
        ctx.yield_(3)
        banner, window = ctx.get_window_by_ref("##warning"), ctx.get_window_by_ref("Retarget")
        out["banner_left"] = banner.pos.x
        out["window_right"] = window.pos.x + window.size.x
        out["row_before"] = ctx.item_info("**/lfemur##map").rect_full.min.y
        ctx.item_click("**/lfemur##map")
        ctx.yield_(2)
        out["picked"] = app.retarget.selected
        out["row_after"] = ctx.item_info("**/lfemur##map").rect_full.min.y

    out = run(app, test)
    assert out["warning"] and out["done"]  # the take leaves its limits: the banner shows
    assert out["banner_left"] >= out["window_right"]
    assert out["picked"] == "lfemur"
    assert out["row_after"] == out["row_before"]  # picking a row moves no row

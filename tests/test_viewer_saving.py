"""Saving from the viewer in a real window: the pose, the motion with IK and the edited
clip, each as BVH and as AMC, typed into ImGui's own save dialog (ImFileDialog, the one
used where the system has none), then opened again; the save folder remembered; an AMC
of a skeleton that came from a BVH gets its ASF beside it."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402
from helpers import wait_for  # noqa: E402
from imgui_bundle import imgui  # noqa: E402

from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402
from ikviewer.core.formats import load_files, save_motion_file  # noqa: E402

pytestmark = pytest.mark.usefixtures("config_dir")

#: the save dialogs' item paths (ImFileDialog names its popup "title###action")
FILE_INPUT = "//###{action}/##file_input"


def short_take(data_file, tmp_path, frames: int = 40):
    """The first ``frames`` frames of 01_01 (with 01.asf): saves of it are quick."""
    text = data_file("01_01.amc").read_text(encoding="latin-1").replace("\r\n", "\n")
    head, body = text.split("\n1\n", 1)
    cut = body.index(f"\n{frames + 1}\n")
    amc = tmp_path / "take.amc"
    amc.write_text(head + "\n1\n" + body[:cut] + "\n", encoding="latin-1")
    return data_file("01.asf"), amc


def type_save(app, ctx, action: str, name: str) -> None:
    """Show the save dialog of ``action`` (ImGui's), type ``name`` and press Enter; wait
    for the job it starts."""
    app.dialogs.native = False
    app.do(action)
    ctx.yield_(3)
    ctx.item_input_value(FILE_INPUT.format(action=action), name)
    ctx.yield_(3)
    wait_for(ctx, lambda: app.state.busy is None)
    ctx.yield_(2)


@pytest.fixture()
def take_app(data_file, tmp_path):
    asf, amc = short_take(data_file, tmp_path)
    st = state_from_files(asf, amc)
    return ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False)


def test_pose_motion_and_clip_save_as_the_typed_kind_and_open_again(take_app, tmp_path):
    out_dir = tmp_path / "out"
    out_dir.mkdir()

    def test(app, ctx, out):
        ctx.yield_(3)
        st = app.state
        st.set_target(st.target + [0.0, 0.5, 0.5])
        wait_for(ctx, lambda: st.status != "iterating", 200)
        app.settings.save_folder = str(out_dir)
        for action in ("save_pose", "save_motion"):
            for name in (f"{action}.bvh", f"{action}.amc"):
                type_save(app, ctx, action, name)
        app.do("add_constraint")
        ctx.yield_()
        for name in ("save_clip.bvh", "save_clip.amc"):
            type_save(app, ctx, "save_clip", name)
        out["error"] = st.error
        out["frames"] = st.motion.n_frames

    out = run(take_app, test)
    assert out["error"] is None
    written = sorted(p.name for p in out_dir.iterdir())
    for action in ("save_pose", "save_motion", "save_clip"):
        for ext in ("bvh", "amc"):
            assert f"{action}.{ext}" in written
    assert not [n for n in written if n.count(".") > 1 and not n.endswith(".json")]
    skeleton = take_app.state.skeleton_path
    for action, frames in (("save_pose", 1), ("save_motion", out["frames"]), ("save_clip", 40)):
        bvh_sk, bvh_mo = load_files(out_dir / f"{action}.bvh")
        assert out_dir.joinpath(f"{action}.bvh").read_text().startswith("HIERARCHY")
        _, amc_mo = load_files(skeleton, out_dir / f"{action}.amc")
        assert bvh_mo.n_frames == amc_mo.n_frames == frames
        # the same motion both ways: the AMC written as BVH here reads back as the BVH did
        save_motion_file(amc_mo, tmp_path / "check.bvh")
        _, check = load_files(tmp_path / "check.bvh")
        assert np.allclose(bvh_mo.values, check.values, atol=1e-4)


def test_a_save_dialog_opens_in_the_folder_saved_to_last(take_app, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()

    def test(app, ctx, out):
        ctx.yield_(3)
        app.dialogs.native = False
        app.dialog_result("save_pose", str(elsewhere / "p.amc"))
        ctx.yield_(2)
        app.do("save_motion")
        ctx.yield_(2)
        out["shown_at"] = app.dialogs.showing_at("save_motion")
        ctx.key_press(imgui.Key.escape)

    out = run(take_app, test)
    assert out["shown_at"] == str(elsewhere)


def test_an_amc_saved_from_a_bvh_skeleton_gets_its_asf_beside_it(data_file, tmp_path):

    asf, amc = short_take(data_file, tmp_path)
    _, mo = load_files(asf, amc)
    bvh = tmp_path / "walker.bvh"
    save_motion_file(mo, bvh)
    app = ViewerApp(
        state_from_files(bvh), size=(1280, 720), settings=Settings(), save_settings=False
    )

    def test(app, ctx, out):
        ctx.yield_(3)
        app.dialog_result("save_pose", str(tmp_path / "pose.amc"))
        ctx.yield_(3)
        out["notice"] = app.state.notice

    out = run(app, test)
    assert "pose.asf" in out["notice"]
    sk2, mo2 = load_files(tmp_path / "pose.asf", tmp_path / "pose.amc")
    assert mo2.n_frames == 1 and sk2.n_dofs == app.state.skeleton.n_dofs

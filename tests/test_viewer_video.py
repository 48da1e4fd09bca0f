"""File > Export video in the real window: the clip shown, written as the viewer shows it,
a few frames per window frame with the progress window; checked by decoding the file."""

from __future__ import annotations

import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402

from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402
from ikviewer.render.video import count_frames  # noqa: E402

pytestmark = pytest.mark.usefixtures("config_dir")


@pytest.fixture()
def wave_app(default_asf):
    st = state_from_files(default_asf, default_asf.parent / "wave.amc")
    return ViewerApp(st, size=(640, 360), settings=Settings(), save_settings=False)


def test_file_export_video_writes_every_frame_of_the_clip(wave_app, tmp_path):
    path = tmp_path / "wave.mp4"

    def test(app, ctx, out):
        ctx.yield_(2)
        app.dialogs.native = False
        st = app.state
        st.clock.seek(7)
        ctx.yield_(2)
        ctx.menu_click("##MainMenuBar/File/Export video (MP4 or GIF)...")
        ctx.yield_(2)
        out["dialog"] = app.dialogs.showing_at("export_video") is not None
        app.dialogs.close_all()
        app.dialog_result("export_video", str(path))  # what the dialog hands back
        ctx.yield_(2)
        out["progress_shown"] = ctx.item_exists("//##progress")
        for _ in range(3000):  # bounded: until the export is done
            if st.busy is None:
                break
            ctx.yield_()
        out["busy"] = st.busy is not None
        out["notice"], out["error"] = st.notice, st.error
        out["frame"], out["n_frames"] = st.clock.frame, st.motion.n_frames

    out = run(wave_app, test)
    assert out["dialog"] and out["error"] is None and not out["busy"]
    assert out["progress_shown"]
    assert count_frames(path) == out["n_frames"]
    assert out["notice"] == f"exported {out['n_frames']} frames to {path}"
    assert out["frame"] == 7  # the frame shown before comes back

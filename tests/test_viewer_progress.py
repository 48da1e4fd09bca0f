"""The progress window of a long save in the real window: it follows the bake frame by
frame and says when it writes the file (a 4,917-frame take made by repeating 01_01)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402

import ikviewer as ik  # noqa: E402
from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402
from ikviewer.core.skeleton import Motion  # noqa: E402

pytestmark = pytest.mark.usefixtures("config_dir")
FRAMES = 4917


@pytest.fixture()
def long_app(data_file, tmp_path):
    sk = ik.load_skeleton(data_file("01.asf"))
    mo = ik.load_motion(data_file("01_01.amc"), sk)
    reps = -(-FRAMES // mo.n_frames)
    values = np.concatenate([mo.values] * reps)[:FRAMES]
    long = Motion(
        skeleton=sk,
        values=values,
        frame_numbers=np.arange(1, FRAMES + 1),
        frame_rate=mo.frame_rate,
        angle_unit=mo.angle_unit,
    )
    path = tmp_path / "long_take.amc"
    ik.save_motion(long, path)
    st = state_from_files(data_file("01.asf"), path)
    return ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False)


def test_saving_a_long_motion_with_ik_shows_the_bake_frame_by_frame(long_app, tmp_path):
    out_path = tmp_path / "long_with_ik.bvh"

    def test(app, ctx, out):
        ctx.yield_(3)
        out["frames"] = app.state.motion.n_frames
        app.dialog_result("save_motion", str(out_path))
        seen = []
        for _ in range(20000):
            job = app.state.busy
            if job is None:
                if out_path.is_file() or app.state.error:
                    break
                ctx.yield_()  # the dialog's choice starts the job in a coming frame
                continue
            seen.append((job.progress, job.step))
            ctx.yield_()
        out["seen"] = seen

    out = run(long_app, test)
    assert out["frames"] == FRAMES
    assert out_path.is_file()
    seen = [s for s in out["seen"] if s[1] is not None]
    baking = [(p, s) for p, s in seen if s.startswith("solving frame")]
    assert len({s for _, s in baking}) >= 5  # the frame count moves while it bakes
    assert all(s.endswith(f"of {FRAMES}") and p < 1.0 for p, s in baking)
    writes = [(p, s) for p, s in seen if s.startswith("writing")]
    assert all(p == 1.0 and s == f"writing {out_path.name}" for p, s in writes)

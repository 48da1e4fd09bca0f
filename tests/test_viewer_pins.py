"""Pinned feet in the real window on a take whose limits were tightened (01_01 on a copy
of 01.asf with tighter foot, toe and knee limits): the rows say "pinned" only for a pin
within the solver's epsilon of its goal by FK, else "misses"; with the root fixed the
panel says to free it. Root mode changes mid-clip leave no knot."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")

from helpers import run_in_window as run  # noqa: E402
from test_engine import tight_asf  # noqa: E402

from ikviewer import forward_kinematics  # noqa: E402
from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.effector_edits import apply_preset  # noqa: E402
from ikviewer.app.effector_scene import ball_state  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402

pytestmark = pytest.mark.usefixtures("config_dir")


@pytest.fixture()
def tight_app(data_file, tmp_path):
    asf = tmp_path / "01_tight.asf"
    asf.write_text(tight_asf(data_file("01.asf").read_text()))
    st = state_from_files(asf, data_file("01_01.amc"))
    return ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False)


def rows(st):
    """(state shown, FK distance of the pinned bone's end to its goal) of every row."""
    fk = forward_kinematics(st.skeleton, st.pose)
    es = st.effectors
    return [
        (ball_state(st, i), float(np.linalg.norm(fk.ends[e.bone] - es.goals[i][0])))
        for i, e in enumerate(es.items)
    ]


def test_pins_that_cannot_hold_with_the_root_fixed_say_they_miss(tight_app):
    def test(app, ctx, out):
        st = app.state
        ctx.yield_(3)
        apply_preset(st, "pin both feet")
        st.effectors.set_root("fixed")
        st.touch()
        app.do("play")
        for _ in range(150):  # the walker walks away from the planted feet
            ctx.yield_()
        app.do("play")  # pause; the solve goes on until it converges or gives up
        for _ in range(200):
            ctx.yield_()
            if st.status in ("converged", "unreachable"):
                break
        ctx.yield_(3)
        out["frame"] = st.clock.frame
        out["rows"] = rows(st)
        out["notices"] = st.effectors.notices
        out["eps"] = st.options.epsilon

    out = run(tight_app, test)
    assert out["frame"] > 60
    eps = out["eps"]
    for look, err in out["rows"]:
        assert look == ("pinned" if err <= eps else "misses"), out["rows"]
    assert any(look == "misses" for look, _ in out["rows"]), out["rows"]
    assert any("free the root" in n for n in out["notices"]), out["notices"]

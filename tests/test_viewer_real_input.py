"""The viewer driven by real X events (xdotool through pytest-xvfb's server): what GLFW's
event poll and ImGui's trickled input queue make of quick taps and clicks."""

from __future__ import annotations

import pytest

pytest.importorskip("imgui_bundle")

from imgui_bundle import imgui  # noqa: E402
from xinput import item_centres, need_xdotool, screen_point, xdotool  # noqa: E402

from ikviewer.app.document import state_from_files  # noqa: E402
from ikviewer.app.settings import Settings  # noqa: E402
from ikviewer.app.viewer import ViewerApp  # noqa: E402

pytestmark = pytest.mark.usefixtures("config_dir")


@pytest.fixture()
def make_app(default_asf):
    def make():
        st = state_from_files(default_asf, default_asf.parent / "default_pose.amc")
        return ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False)

    return make


def test_a_quick_ctrl_z_tap_right_after_a_click_on_reset_pose_undoes_it(make_app):
    """Ctrl goes down in one frame; Z goes down and Ctrl comes up before the next (a 12 ms
    tap on a slow frame): ImGui processes both in one frame, where Ctrl reads up."""
    need_xdotool()
    (reset,) = item_centres(make_app, "IK/Reset pose")
    seen = {}

    def script(app, frame):
        st = app.state
        step = seen.setdefault("step", 0)
        if step == 0 and frame == 5:
            st.checkpoint()  # an edit to undo: the ball moved, then Reset pose
            st.set_target(st.target + (0.5, 0.0, 0.0))
            seen["moved"] = st.target.copy()
            xdotool("mousemove", *map(str, screen_point(app, *reset)), "click", "1")
            seen["step"] = 1
        elif step == 1 and len(st.undo_stack) == 2:  # the click reset the pose
            seen["reset"] = st.target.copy()
            xdotool("keydown", "ctrl")
            seen["step"] = 2
        elif step == 2 and imgui.get_io().key_ctrl:
            xdotool("keydown", "--delay", "0", "z", "keyup", "--delay", "0", "ctrl")
            xdotool("keyup", "z")
            seen["step"], seen["at"] = 3, frame
        elif step == 3 and frame > seen["at"] + 20:
            seen["undo"] = len(st.undo_stack)
            seen["target"] = st.target.copy()
            app.quit()

    make_app().run(frames=900, script=script)
    assert seen["step"] == 3, f"stuck at step {seen['step']}"
    assert seen["undo"] == 1  # the reset was undone
    assert seen["target"] == pytest.approx(seen["moved"])
    assert seen["reset"] != pytest.approx(seen["moved"])

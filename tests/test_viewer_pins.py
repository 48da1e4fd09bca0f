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


class StepClock:
    """The window's clock, moved on by the test (frames counted, never timed)."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture()
def tight_app(data_file, tmp_path):
    asf = tmp_path / "01_tight.asf"
    asf.write_text(tight_asf(data_file("01.asf").read_text()))
    st = state_from_files(asf, data_file("01_01.amc"))
    clock = StepClock()
    app = ViewerApp(st, size=(1280, 720), settings=Settings(), save_settings=False, clock=clock)
    app.step_clock = clock
    return app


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
        for _ in range(60):  # 4 frames of the take a window frame: it walks away
            app.step_clock.now += 4.0 / st.clock.frame_rate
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
    assert 200 <= out["frame"] <= 260
    eps = out["eps"]
    for look, err in out["rows"]:
        assert look == ("pinned" if err <= eps else "misses"), out["rows"]
    assert any(look == "misses" for look, _ in out["rows"]), out["rows"]
    assert any("free the root" in n for n in out["notices"]), out["notices"]


def test_freeing_the_root_mid_clip_leaves_no_knot_and_no_wound_angles(tight_app):
    """Pins held with the root fixed while the take walks away, then the root freed at
    a later frame: the pose the window settles on is what a free-root solve from that
    frame's own pose gives, whatever the fixed root did before (its legs stretched toward
    the unreachable pins stayed in the pose: 59 degrees away from that solve at frame
    236), and no rotation is wound."""
    from ikviewer.app import effector_edits as E
    from ikviewer.core.body import solve_body
    from ikviewer.core.rotations import free_turning

    def test(app, ctx, out):
        st = app.state
        ctx.yield_(3)
        apply_preset(st, "pin both feet")
        E.set_root(st, "fixed")
        for f in range(0, 240, 4):  # the walker walks away from the planted feet
            st.show_frame(f)
            ctx.yield_()
        E.set_root(st, "free")
        for _ in range(300):
            ctx.yield_()
            if st.status == "converged":
                break
        out["status"], out["frame"], out["pose"] = st.status, st.shown_frame, st.pose.copy()
        es = st.effectors
        out["effectors"] = [e.core(p, r) for e, (p, r) in zip(es.items, es.goals, strict=True)]
        out["options"] = st.options

    out = run(tight_app, test)
    st = tight_app.state
    sk, frame_pose = st.skeleton, st.motion.pose(out["frame"])
    fresh = solve_body(sk, frame_pose, out["effectors"], root="free", options=out["options"])

    assert out["status"] == "converged"
    assert np.degrees(np.abs(out["pose"] - fresh.pose)[sk.rotation_mask]).max() < 1.0
    turning = free_turning(sk)
    assert np.all(np.abs(out["pose"] - frame_pose)[turning] <= np.pi)


def test_unwound_angles_are_the_same_rotations_within_half_a_turn_of_the_reference(data_file):
    from ikviewer import load_skeleton
    from ikviewer.core.rotations import free_turning, unwound

    sk = load_skeleton(data_file("01.asf"))
    ref = sk.rest_pose()
    q = ref.copy()
    q[3:6] = np.radians([-2586.0, 2466.0, 30.0])  # as a pose saved after a knot was
    u = unwound(q, ref, free_turning(sk))
    assert np.all(np.abs(u - ref)[free_turning(sk)] <= np.pi)
    a, b = forward_kinematics(sk, q), forward_kinematics(sk, u)
    assert np.allclose(a.ends, b.ends, atol=1e-9)

"""Benchmark 3: the viewer window: launch to first frame, and frame times.

    python benchmarks/bench_viewer.py [--quick] [--profile idle|drag|playback]

Needs an X display (e.g. ``Xvfb :91 -screen 0 1280x800x24 &`` then ``DISPLAY=:91``); on
this project's machines that is Mesa llvmpipe (no GPU). Window size 1280x720. Settings and
``imgui.ini`` go to a temporary ``IKVIEWER_CONFIG_DIR``.

1. **Launch to first frame.** ``python -m ikviewer view --size 1280x720`` in a subprocess,
   with a tiny wrapper that prints the wall clock when the runner starts its second frame
   (``pre_new_frame`` with ``frame == 1``: the first frame has been drawn and swapped);
   the parent clocks from just before ``Popen``. One launch first warms numba's cache and
   the OS file cache, then the median of 5 (2 with ``--quick``). Also reported: the whole
   ``ikviewer view --quit-after-frames 1`` run (includes tear-down) and
   ``python -c "import ikviewer"``.
2. **Frame times.** Each case runs in its own subprocess (``ViewerApp.run(frames, script)``);
   the script, called by the runner before each frame, records ``time.perf_counter()``, so a
   frame time is the wall time between two consecutive frames of the runner. The first 30
   frames are dropped. Cases: ``idle`` (default scene, nothing moves); ``drag`` (the
   default scene; ImGui mouse events are injected so the ball is grabbed and then dragged
   along a circle, one step per frame, through the viewer's own mouse-drag code, so the
   target moves and IK solves every frame); ``playback`` (``01.asf`` + ``01_01.amc`` from
   the shared data, playing, IK on); ``effectors_drag`` and ``effectors_playback`` (the same
   take with 4 effectors: both feet pinned, goals on both hands, root free; the right
   hand's ball dragged as in ``drag``, or the motion playing with the effectors held).
   Each case runs twice: as shipped (the panels are
   redrawn ~30 times a second while the mouse is away from them and nothing in them is
   in use) and with View > Panels at full frame rate (redrawn every frame).

Targets: first frame within 1.5 s; median frame <= 8 ms and p99 <= 16.7 ms in every case
(issue 8: 1280x720, llvmpipe, the viewer and Xvfb pinned to one core with taskset -c 1).
``--profile CASE`` runs one case under cProfile and prints the top functions.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import data_dir, fmt, machine, pct, table

SIZE = (1280, 720)
SIZE_ARG = f"{SIZE[0]}x{SIZE[1]}"
WARMUP = 30
FIRST_FRAME_TARGET = 1.5  # s
MEDIAN_TARGET = 8.0  # ms
P99_TARGET = 16.7  # ms (one frame at 60 Hz)

_FIRST_FRAME_CHILD = r"""
import sys, time
from ikviewer.app import viewer
_orig = viewer.ViewerApp.pre_new_frame
def _hook(self):
    if self.frame == 1 and not getattr(self, "_bench_seen", False):
        self._bench_seen = True
        print("BENCH_FIRST_FRAME", repr(time.time()), flush=True)
    _orig(self)
viewer.ViewerApp.pre_new_frame = _hook
from ikviewer.cli import main
sys.exit(main(["view", "--size", "{size}", "--quit-after-frames", "2"]))
""".replace("{size}", SIZE_ARG)


def _env(config: str) -> dict:
    env = dict(os.environ, IKVIEWER_CONFIG_DIR=config)
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


# ------------------------------------------------------------------ launch timing
def first_frame_once(env) -> float:
    t0 = time.time()
    r = subprocess.run(
        [sys.executable, "-c", _FIRST_FRAME_CHILD],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    if r.returncode != 0:
        sys.exit(f"viewer launch failed ({r.returncode}):\n{r.stderr[-3000:]}")
    for line in r.stdout.splitlines():
        if line.startswith("BENCH_FIRST_FRAME"):
            return float(line.split()[1]) - t0
    sys.exit(f"no first-frame line in the child's output:\n{r.stdout}\n{r.stderr[-2000:]}")


def wall_once(cmd, env) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{cmd} failed ({r.returncode}):\n{r.stderr[-3000:]}")
    return dt


def launch_times(repeats: int, env) -> dict:
    view = [
        sys.executable,
        "-m",
        "ikviewer",
        "view",
        "--size",
        SIZE_ARG,
        "--quit-after-frames",
        "1",
    ]
    imp = [sys.executable, "-c", "import ikviewer"]
    first_frame_once(env)  # warm numba's cache and the OS file cache
    wall_once(view, env)
    wall_once(imp, env)
    ff = [first_frame_once(env) for _ in range(repeats)]
    whole = [wall_once(view, env) for _ in range(repeats)]
    imps = [wall_once(imp, env) for _ in range(repeats)]
    return {"first_frame": ff, "view_quit_1": whole, "import": imps}


# ------------------------------------------------------------------- frame cases
CASES = ("idle", "drag", "playback", "effectors_drag", "effectors_playback")


def make_app(case: str):
    from ikviewer.app.document import state_from_files
    from ikviewer.app.settings import Settings
    from ikviewer.app.viewer import ViewerApp

    if case.startswith("effectors"):
        # 4 effectors: both feet pinned, goals on both hands (the selected one is the
        # right hand, whose ball the drag moves), root free
        from ikviewer.app.effector_edits import apply_preset

        d = data_dir()
        st = state_from_files(d / "01.asf", d / "01_01.amc")
        apply_preset(st, "feet pinned, hands reach")
        st.effectors.set_root("free")
        st.clock.loop = True
        st.clock.playing = case == "effectors_playback"
        return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)
    if case == "playback":
        d = data_dir()
        st = state_from_files(d / "01.asf", d / "01_01.amc")
        st.ik_enabled = True
        st.clock.loop = True
        st.clock.playing = True
        return ViewerApp(st, size=SIZE, settings=Settings(), save_settings=False)
    return ViewerApp(size=SIZE, settings=Settings(), save_settings=False)


#: frame-time tier configurations (presenter.Tiers fields switched on); "shipped" is all
TIER_CONFIGS = {
    "none": (),
    "cache_scene": ("cache_scene",),
    "cache_scene+low_res_moving": ("cache_scene", "low_res_moving"),
    "cache_scene+partial_present": ("cache_scene", "partial_present"),
    "cache_scene+partial_present+throttle_panels": (
        "cache_scene",
        "partial_present",
        "throttle_panels",
    ),
    "shipped": (
        "cache_scene",
        "partial_present",
        "throttle_panels",
        "low_res_moving",
    ),
}


#: each tier the shipped viewer could drop (cache_scene is what the others build on)
DROPPABLE = ("partial_present", "throttle_panels", "low_res_moving")
for _t in DROPPABLE:
    TIER_CONFIGS[f"shipped-{_t}"] = tuple(n for n in TIER_CONFIGS["shipped"] if n != _t)


def run_case(case: str, frames: int, full_rate: bool = False, tiers: str | None = None) -> dict:
    """In this process: open the window, run ``frames`` frames, return the stamps.
    ``full_rate``: the panels are redrawn every frame (View > Panels at full frame rate),
    not only ~30 times a second while not in use. ``tiers``: a name of TIER_CONFIGS
    (only those frame-time tricks on)."""
    from imgui_bundle import imgui

    from ikviewer.app.presenter import Tiers

    app = make_app(case)
    if tiers is not None:
        app.tiers = Tiers.none()
        for name in TIER_CONFIGS[tiers]:
            setattr(app.tiers, name, True)
    else:
        app.tiers.throttle_panels = not full_rate
    presented: list[int] = []
    stamps: list[float] = []
    info = {"drag_frames": 0, "solved_frames": 0, "scene_draws": 0}
    grab = {"center": None, "last_target": None}
    radius = 90.0  # px, the circle the mouse follows while dragging
    period = 120  # frames per turn

    def script(app, frame):
        stamps.append(time.perf_counter())
        cache = app.presenter.cache if app.presenter is not None else None
        if cache is not None and frame > WARMUP:
            presented.append(cache.presented_pixels)
        st = app.state
        if case in ("playback", "idle", "effectors_playback"):
            if frame == 1 and case == "idle":  # park the mouse away from the skeleton
                imgui.get_io().add_mouse_pos_event(40.0, float(SIZE[1] - 40))
            return
        io = imgui.get_io()
        if frame == 3:  # hover the ball
            x, y = app.screen_position(st.target)
            grab["center"] = (x - radius, y)  # circle through the ball's start point
            io.add_mouse_pos_event(x, y)
        elif frame == 5:
            io.add_mouse_button_event(0, True)
        elif frame > 6:
            cx, cy = grab["center"]
            a = 2 * math.pi * (frame - 6) / period
            io.add_mouse_pos_event(cx + radius * math.cos(a), cy + radius * math.sin(a))
            if app.view.ball_dragged:
                info["drag_frames"] += 1
        if frame == frames - 1:
            io.add_mouse_button_event(0, False)

    # count the frames in which the solver ran (wrap the state's solve_step)
    orig = app.state.solve_step

    def counted(*a, **k):
        if app.frame >= WARMUP:
            info["solved_frames"] += 1
        return orig(*a, **k)

    app.state.solve_step = counted
    app.run(frames=frames, script=script)
    info["scene_draws"] = app.presenter.scene_draws
    info["panel_draws"] = app.presenter.panel_draws
    info["keeps_back_buffer"] = app.presenter.screen_keeps_content
    info["presented_px_median"] = float(np.median(presented)) if presented else None
    dts = np.diff(np.asarray(stamps))[WARMUP:] * 1000.0
    info["frame_ms"] = dts.tolist()
    info["measured_frames"] = int(dts.size)
    return info


def child_case(case: str, frames: int, env, full_rate: bool = False, tiers=None) -> dict:
    extra = ["--full-rate-panels"] if full_rate else []
    extra += ["--tier-config", tiers] if tiers else []
    r = subprocess.run(
        [sys.executable, __file__, "--child", case, "--frames", str(frames), *extra],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    if r.returncode != 0:
        sys.exit(f"case {case} failed ({r.returncode}):\n{r.stderr[-3000:]}")
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("BENCH_JSON ")][-1]
    return json.loads(line[len("BENCH_JSON ") :])


def breakdown_case(case: str, frames: int) -> None:
    """Median ms per frame spent in the viewer's Python callbacks (panels + input + IK;
    the 3D scene draw; IK alone) vs the whole frame; the rest is the runner's C++ side
    (ImGui render, the GL backend, llvmpipe, buffer swap)."""
    from ikviewer.app.state import AppState
    from ikviewer.app.viewer import ViewerApp

    spent: dict[str, list[float]] = {"show_gui": [], "draw_background": [], "solve_step": []}

    def timed(cls, name):
        orig = getattr(cls, name)

        def wrapper(self, *a, **k):
            t = time.perf_counter()
            try:
                return orig(self, *a, **k)
            finally:
                spent[name].append((time.perf_counter() - t) * 1000.0)

        setattr(cls, name, wrapper)

    timed(ViewerApp, "show_gui")
    timed(ViewerApp, "draw_background")
    timed(AppState, "solve_step")
    info = run_case(case, frames)
    a = np.asarray(info["frame_ms"])
    n = a.size
    print(f"{case}: {n} frames, frame median {np.median(a):.2f} ms")
    for k, v in spent.items():
        v = np.asarray(v[-n:]) if v else np.zeros(1)
        print(f"  {k:18s} median {np.median(v):6.2f} ms  mean {np.mean(v):6.2f} ms")


def profile_case(case: str, frames: int) -> None:
    import cProfile
    import pstats

    breakdown_case(case, frames)
    pr = cProfile.Profile()
    pr.enable()
    info = run_case(case, frames)
    pr.disable()
    a = np.asarray(info["frame_ms"])
    print(f"{case}: {a.size} frames, median {np.median(a):.2f} ms (under cProfile)")
    ps = pstats.Stats(pr).sort_stats("tottime")
    ps.print_stats(25)
    ps.sort_stats("cumulative").print_stats(40)


def tier_table(frames: int, env, repeat: int = 1, leave_one_out: bool = False) -> None:
    """Median / p99 frame time of each case under each tier configuration, and each
    tier's own gain over its prerequisite configuration. With ``repeat`` > 1 the
    configurations run round-robin that many times (so that a change in the machine's
    load spreads over all of them); the median is the median of the runs' medians, the
    p99 that of all frames. ``leave_one_out``: the shipped viewer and the shipped viewer
    without each droppable tier instead (each tier's gain where it is used)."""
    print(machine())
    print(f"DISPLAY={os.environ['DISPLAY']}; window {SIZE[0]}x{SIZE[1]}; {frames} frames")
    print(f"{repeat} round(s) over the configurations\n")
    cases = ("idle", "drag", "playback")
    configs = [t for t in TIER_CONFIGS if leave_one_out == (t.startswith("shipped-"))]
    if leave_one_out:
        configs.insert(0, "shipped")
    runs: dict[tuple[str, str], list[np.ndarray]] = {}
    for _ in range(repeat):
        for t in configs:
            for c in cases:
                ms = np.asarray(child_case(c, frames, env, tiers=t)["frame_ms"])
                runs.setdefault((t, c), []).append(ms)
    med = {k: float(np.median([pct(r, 50) for r in v])) for k, v in runs.items()}
    p99 = {k: pct(np.concatenate(v), 99) for k, v in runs.items()}
    rows = []
    for t in configs:
        rows.append([t] + [f"{med[t, c]:.2f} / {p99[t, c]:.2f}" for c in cases])
    print(table(["tiers on", *(f"{c} median / p99 ms" for c in cases)], rows))
    print()
    if leave_one_out:  # a tier's own gain in the viewer as shipped: the cost of dropping it
        rows = []
        for t in DROPPABLE:
            gains = [med[f"shipped-{t}", c] - med["shipped", c] for c in cases]
            rows.append([f"{t} (shipped vs shipped-{t})"] + [f"{g:+.2f}" for g in gains])
        print(table(["tier", *(f"{c} median gain ms" for c in cases)], rows))
        return
    base = {
        "cache_scene": "none",
        "cache_scene+low_res_moving": "cache_scene",
        "cache_scene+partial_present": "cache_scene",
        "cache_scene+partial_present+throttle_panels": "cache_scene+partial_present",
    }
    rows = []
    for t, b in base.items():
        gains = [med[b, c] - med[t, c] for c in cases]
        rows.append([f"{t} (vs {b})"] + [f"{g:+.2f}" for g in gains])
    print(table(["tier", *(f"{c} median gain ms" for c in cases)], rows))


# --------------------------------------------------------------------------- main
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="short run (~25 s; full ~1 min)")
    ap.add_argument("--frames", type=int, default=None, help="frames per case (default 330)")
    ap.add_argument("--profile", choices=CASES)
    ap.add_argument("--child", choices=CASES, help=argparse.SUPPRESS)
    ap.add_argument("--cases", default=",".join(CASES), help="comma-separated cases to run")
    ap.add_argument("--full-rate-panels", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--tier-config", choices=tuple(TIER_CONFIGS), help=argparse.SUPPRESS)
    ap.add_argument("--repeat", type=int, default=1, help="rounds of --tiers (default 1)")
    ap.add_argument(
        "--tiers",
        action="store_true",
        help="measure each frame-time tier alone (idle, drag, playback per configuration)",
    )
    ap.add_argument(
        "--leave-one-out",
        action="store_true",
        help="with --tiers: the shipped viewer against it without each droppable tier",
    )
    args = ap.parse_args()
    frames = args.frames or (130 if args.quick else 330)
    if not os.environ.get("DISPLAY"):
        sys.exit(
            "no DISPLAY: start an X server, e.g. `Xvfb :91 -screen 0 1280x800x24 &` "
            "and `export DISPLAY=:91`"
        )
    if args.child:
        info = run_case(args.child, frames, args.full_rate_panels, args.tier_config)
        print("BENCH_JSON " + json.dumps(info), flush=True)
        return
    with tempfile.TemporaryDirectory() as cfg:
        os.environ["IKVIEWER_CONFIG_DIR"] = cfg
        env = _env(cfg)
        if args.profile:
            profile_case(args.profile, frames)
            return
        if args.tiers:
            tier_table(frames, env, args.repeat, args.leave_one_out)
            return
        print(machine())
        print(
            f"DISPLAY={os.environ['DISPLAY']}; window {SIZE[0]}x{SIZE[1]}; "
            f"{frames} frames per case, first {WARMUP} dropped\n"
        )
        lt = launch_times(2 if args.quick else 5, env)
        cases = {
            (c, full): child_case(c, frames, env, full)
            for full in (False, True)
            for c in args.cases.split(",")
        }

    rows = []
    ff = statistics.median(lt["first_frame"])
    rows.append(
        [
            "launch -> first frame shown (s)",
            fmt(ff),
            "-",
            "-",
            fmt(max(lt["first_frame"])),
            f"< {FIRST_FRAME_TARGET} s",
            "pass" if ff < FIRST_FRAME_TARGET else "**miss**",
        ]
    )
    rows.append(
        [
            "`ikviewer view --quit-after-frames 1`, whole run (s)",
            fmt(statistics.median(lt["view_quit_1"])),
            "-",
            "-",
            fmt(max(lt["view_quit_1"])),
            "(reference)",
            "-",
        ]
    )
    rows.append(
        [
            '`python -c "import ikviewer"` (s)',
            fmt(statistics.median(lt["import"])),
            "-",
            "-",
            fmt(max(lt["import"])),
            "(reference)",
            "-",
        ]
    )
    labels = {
        "idle": "idle, default scene (ms/frame)",
        "drag": "ball dragged, IK every frame (ms/frame)",
        "playback": "playback 01_01.amc, IK on (ms/frame)",
        "effectors_drag": "01_01.amc paused, 4 effectors, hand ball dragged (ms/frame)",
        "effectors_playback": "playback 01_01.amc, 4 effectors held (ms/frame)",
    }
    for (c, full), info in cases.items():
        a = info["frame_ms"]
        med, p90, p99, mx = pct(a, 50), pct(a, 90), pct(a, 99), float(np.max(a))
        ok = med <= MEDIAN_TARGET and p99 <= P99_TARGET
        rows.append(
            [
                labels[c] + (", panels every frame" if full else ""),
                fmt(med),
                fmt(p90),
                fmt(p99),
                fmt(mx),
                f"median <= {MEDIAN_TARGET:g}, p99 <= {P99_TARGET:g}",
                "pass" if ok else "**miss**",
            ]
        )
    print(table(["measure", "median", "p90", "p99", "max", "target", "result"], rows))
    print()
    for (c, full), info in cases.items():
        px = info["presented_px_median"]
        print(
            f"- {c}{' (panels every frame)' if full else ''}: {info['measured_frames']} "
            f"frames measured; solver ran in {info['solved_frames']} of them; scene drawn "
            f"{info['scene_draws']} times and the panel {info['panel_draws']} times in the "
            f"run; ball held by the drag in {info['drag_frames']} frames; scene pixels put "
            f"on screen per frame, median {px:.0f}; back buffer kept between frames: "
            f"{info['keeps_back_buffer']}"
        )
    print(
        "- launch -> first frame, each run (s): " + ", ".join(f"{x:.3f}" for x in lt["first_frame"])
    )


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()

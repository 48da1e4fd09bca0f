"""Video of a clip as the viewer shows it: ``ikviewer render --video`` and the window's
File > Export video. Each frame of the motion is shown, solved when IK is on (the ball's
chain or the effectors), turned into the viewer's scene (``scene_view.scene_for``),
rendered offscreen and encoded (``render.video.VideoWriter``)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator

from ..errors import IkViewerError, InputError
from .jobs import Job
from .state import AppState
from .view import ViewState


def scenes(
    state: AppState,
    view: ViewState,
    frames: list[int],
    *,
    solve: bool,
    before: Callable[[AppState, ViewState], None] | None = None,
) -> Iterator:
    """The scene of each motion frame in ``frames`` (indices), solved first when
    ``solve``; ``before(state, view)`` runs before each scene is made (the window's ghost).
    The state is left showing the last frame."""
    from . import solver_settings
    from .scene_view import scene_for

    if solve:
        solver_settings.set_iterations_per_frame(state, state.options.max_iterations)
    for f in frames:
        if state.motion is not None:
            state.show_frame(f)
        if solve:
            state.solve_until_done(max_frames=20)
        if before is not None:
            before(state, view)
        yield scene_for(state, view)


class VideoExport:
    """An export in progress: :meth:`step` renders and encodes a few frames (the window
    calls it once a frame, the CLI until it is done). ``render(scene) -> image``."""

    def __init__(self, frames: Iterator, total: int, render: Callable, writer) -> None:
        self.frames, self.total, self.render, self.writer = frames, total, render, writer
        self.done = 0
        self.finished = False

    def step(self, count: int = 1) -> bool:
        """Encode up to ``count`` more frames; True while frames are left. The file is
        complete once this returns False."""
        if self.finished:
            return False
        try:
            for _ in range(count):
                scene = next(self.frames, None)
                if scene is None:
                    self.writer.close()
                    self.finished = True
                    return False
                self.writer.write(self.render(scene))
                self.done += 1
        except BaseException:
            self.cancel()
            raise
        return True

    def cancel(self) -> None:
        """Stop; no file is written."""
        if not self.finished:
            self.finished = True
            self.writer.abort()

    @property
    def fraction(self) -> float:
        return self.done / max(self.total, 1)


# ----------------------------------------------------------------- the command
def video_range(spec: str | None, n_frames: int) -> tuple[int, int]:
    """``--frames A-B`` (0-based, inclusive) of a motion of ``n_frames``; all by default."""
    if spec is None:
        return 0, n_frames - 1
    from ..cli_common import parse_frames as _parse_frames

    picked = _parse_frames(spec, n_frames)
    first, last = picked[0], picked[-1]
    if picked != list(range(first, last + 1)):
        raise InputError(f"--frames: a video takes one range A-B, found {spec!r}")
    return first, last


def render_video(args, size: tuple[int, int]) -> int:
    """``ikviewer render ... --video OUT`` (docs/cli.md)."""
    import time

    import numpy as np

    from ..cli_common import check_output
    from ..core.camera import OrbitCamera
    from ..render import render_offscreen
    from ..render.video import VideoWriter, check_video, default_fps, sample_frames, video_kind
    from .chains import apply_chain
    from .document import state_from_files
    from .effector_edits import load_set
    from .scene_view import framing_points

    check_output(args.video, "--video", (".mp4", ".gif"))
    kind = video_kind(args.video)
    state = state_from_files(args.skeleton, args.motion)
    mo = state.motion
    rate = mo.frame_rate if mo is not None else 30.0
    fps = args.fps if args.fps is not None else default_fps(kind, rate)
    check_video(args.video, size, fps)
    first, last = video_range(args.frames, mo.n_frames if mo is not None else 1)
    frames = sample_frames(first, last, rate, fps)
    if mo is not None:
        state.show_frame(first)
    apply_chain(state, args.start, args.end)
    solve = False
    if args.effectors:
        if not load_set(state, args.effectors):
            raise InputError(state.error or f"{args.effectors}: cannot load the effectors")
        solve = True
    if args.ball or args.target is not None:
        target = state.default_target() if args.target is None else args.target
        t = np.asarray(target, dtype=np.float64)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError(f"--target: expected 3 finite numbers, got {target!r}")
        state.set_target(t, clamp=False)
        solve = True
    view = ViewState(show_target=solve and not args.effectors, show_chain=solve)
    cam = OrbitCamera()
    cam.frame(framing_points(state), aspect=size[0] / size[1])
    t0 = time.perf_counter()
    export = VideoExport(
        scenes(state, view, frames, solve=solve),
        len(frames),
        lambda scene: render_offscreen(scene, cam, size=size),
        VideoWriter(args.video, size, fps),
    )
    _drive(export)
    if state.error and solve:
        raise IkViewerError(state.error)
    print(
        f"wrote {args.video} ({len(frames)} frames, {size[0]}x{size[1]}, {fps:g} frames/s) "
        f"in {time.perf_counter() - t0:.1f} s"
    )
    return 0


def _drive(export: VideoExport) -> None:
    """Run an export to its end, with a progress bar when stderr is a terminal."""
    bar = None
    if sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=export.total, unit="frame", file=sys.stderr, dynamic_ncols=True)
    try:
        while export.step(10):
            if bar is not None:
                bar.update(export.done - bar.n)
    finally:
        if bar is not None:
            bar.close()


# ------------------------------------------------------------------ the window
class WindowExport(Job):
    """File > Export video: a job of the window's queue (its progress window and Cancel
    button) that runs on the GUI thread, a few frames per window frame (GL needs that
    thread), through :func:`step_window_exports`. Playback is paused while it runs; the
    frame shown before comes back at the end."""

    #: seconds of work per window frame, so that the window stays responsive
    BUDGET = 0.03

    def __init__(self, app, path: str) -> None:
        super().__init__("export", lambda progress: None, self._finished, path)
        self.app, self.export, self.target = app, None, None
        self.restore = app.state.clock.frame if app.state.motion is not None else None

    def start(self) -> WindowExport:  # no thread: stepped on the GUI thread
        return self

    def begin(self) -> None:
        """Set up the target and the encoder (raises on a bad name or size)."""
        import copy
        import dataclasses

        from ..render import OffscreenTarget
        from ..render.video import VideoWriter, default_fps, sample_frames, video_kind

        app, st = self.app, self.app.state
        st.clock.playing = False
        w, h = _view_pixels()
        size = (w - w % 2, h - h % 2)
        mo = st.motion
        rate = mo.frame_rate if mo is not None else 30.0
        fps = default_fps(video_kind(self.path), rate)
        frames = sample_frames(0, mo.n_frames - 1 if mo is not None else 0, rate, fps)
        view = dataclasses.replace(app.view, hover_bone=None, hover_ball=False, drag=None)
        camera = copy.deepcopy(app.view.camera)
        writer = VideoWriter(self.path, size, fps)
        self.target = OffscreenTarget(app.ctx, size)

        def ghost(state, v) -> None:
            v.ghost = app.clip.ghost(state)

        def render(scene):
            self.target.render(scene, camera)
            return self.target.read()

        frames_iter = scenes(st, view, frames, solve=st.ik_enabled, before=ghost)
        self.export = VideoExport(frames_iter, len(frames), render, writer)

    def tick(self) -> None:
        """One window frame's share of the work."""
        import time

        if self.done:
            return
        try:
            if self.cancelled:
                if self.export is not None:
                    self.export.cancel()
                self._end()
                return
            if self.export is None:
                self.begin()
            t0 = time.perf_counter()
            while self.export.step(1) and time.perf_counter() - t0 < self.BUDGET:
                pass
            self.progress = self.export.fraction
            if self.export.finished:
                self._end()
        except Exception as exc:  # noqa: BLE001 - shown in the banner by the queue
            self.exception = exc
            self._end()
        finally:
            self.app.ctx.screen.use()

    def _end(self) -> None:
        if self.target is not None:
            self.target.release()
            self.target = None
        if self.restore is not None:
            self.app.state.show_frame(self.restore)
        self.done = True

    def _finished(self, _result) -> None:
        self.app.state.notice = f"exported {self.export.done} frames to {self.path}"


def _view_pixels() -> tuple[int, int]:
    """The window's framebuffer size in pixels (what the 3D view is drawn at)."""
    from imgui_bundle import imgui

    io = imgui.get_io()
    return (
        int(io.display_size.x * io.display_framebuffer_scale.x),
        int(io.display_size.y * io.display_framebuffer_scale.y),
    )


def start_window_export(app, path: str) -> WindowExport:
    """File > Export video chose ``path`` (.mp4 or .gif): queue the export."""
    return app.state.jobs.add(WindowExport(app, path))


def step_window_exports(app) -> None:
    """Once per window frame, on the GUI thread: advance the exports in the queue."""
    for job in list(app.state.jobs):
        if isinstance(job, WindowExport):
            job.tick()

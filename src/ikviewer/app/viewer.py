"""The ikviewer window: imgui-bundle's runner (hello_imgui via ``immapp.run``) with the
moderngl scene drawn as the window background and ImGui panels on top.

``ViewerApp`` holds the lifecycle and the per-frame order of work; the rooms it calls:
input.py (mouse, keys), gizmo.py, panels/ (one function per panel), dialogs.py,
document.py (open, save, bake), presenter.py (the scene on screen), keymap.py.

It is also the test hook: construct it with options, then ``run(frames=N, script=fn)``
calls ``fn(app, frame)`` before each frame (it may inject ImGui input events or call the
app's methods), or ``run_test(fn)`` drives the window with the ImGui Test Engine
(``fn(app, ctx)`` on the engine's test thread). ``clock`` (seconds) may be injected.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import IkViewerError
from . import document
from .actions import action_table
from .clip_edit import ClipEditor
from .files import FileActions, save_window_png
from .layout import frame_in_rect, free_rect, home_in_rect, initial_panel_width
from .presenter import OUT_OF_SIGHT, Tiers, nothing_moves
from .retarget_session import RetargetSession
from .runner import release_current_egl_context, runner_params
from .scene_view import framing_points
from .settings import Settings
from .state import AppState, describe_exception
from .stats import FrameStats
from .view import UiState, ViewState

#: longest frame step the playback clock takes (a stall does not jump the motion)
MAX_DT = 0.25


class ViewerApp:
    """The interactive viewer. ``state`` (an :class:`AppState`) or files to open;
    ``size`` (W, H) of the window (default: remembered); ``settings`` are saved on exit
    with ``save_settings``."""

    def __init__(
        self,
        state: AppState | None = None,
        *,
        skeleton_path=None,
        motion_path=None,
        size: tuple[int, int] | None = None,
        chain: tuple[str, str] | None = None,
        settings: Settings | None = None,
        save_settings: bool = True,
        title: str = "ikviewer",
        quit_after_frames: int | None = None,
        screenshot: str | Path | None = None,
        background_loads: bool = True,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.settings = settings if settings is not None else Settings.load()
        if state is None:
            state = _open_files(skeleton_path, motion_path, self.settings)
        state.settings = self.settings
        self.state = state
        if chain is not None and not state.set_chain(*chain):
            raise IkViewerError(state.error or "bad chain")
        self.size = (
            tuple(size) if size else (self.settings.window_width, self.settings.window_height)
        )
        self.save_settings = save_settings
        self.title = title
        self.quit_after_frames = quit_after_frames
        self.screenshot_path = Path(screenshot) if screenshot else None
        self.background_loads = background_loads
        self.clock = clock
        self.view = ViewState()
        #: the frame-time tricks in use (presenter.py)
        self.tiers = Tiers()
        self.stats = FrameStats()
        self.view_size = (float(self.size[0]), float(self.size[1]))
        self.panel_width = initial_panel_width(self.view_size[0])
        self.playback_height = 0.0
        self.ui = UiState()
        self.frame = 0
        # made in post_init, once there is a GL context
        self.ctx = self.presenter = self.gizmo = self.input = self.window = None
        self.runner_params = None
        self._home_centre = None
        self._generation = -1
        self._reframe, self._framed_rect = 0, None
        self._last_time: float | None = None
        self._script: Callable | None = None
        self._script_error: BaseException | None = None
        self._frames_limit: int | None = None
        self._callbacks = []  # keep glfw callbacks alive
        self.files = FileActions(self)
        self.clip = ClipEditor()  # the clip edit of the open motion (clip_edit.py)
        self.clip.register_undo(state)  # timeline edits are undo steps too
        self.retarget = RetargetSession(state)  # File > Retarget onto... (its map: undo too)
        self.dialogs = self.files.dialogs
        self.actions = action_table(self)

    # ============================================================ actions
    def do(self, action: str) -> None:
        """Do the named action (actions.py)."""
        self.actions[action][0]()

    def action_enabled(self, action: str) -> bool:
        return self.actions[action][1]()

    # the test hooks and menu entries of file actions (files.py)
    def on_glfw_drop(self, _window, paths) -> None:
        """The window's drop callback: files are opened at the start of the next frame."""
        self.files.dropped(paths)

    def dialog_result(self, action: str, path: str) -> None:
        """What a file dialog does with its chosen ``path`` (also the test hook)."""
        self.files.chosen(action, path)

    def open_path(self, path):
        return self.files.open_path(path)

    # ============================================================ running
    def build_runner_params(self):
        self.runner_params = runner_params(self)
        return self.runner_params

    def run(
        self, frames: int | None = None, script: Callable[[ViewerApp, int], None] | None = None
    ) -> int:
        """Open the window and run until closed, or for ``frames`` frames. ``script(app,
        frame)`` runs before each frame (before ImGui reads its input events)."""
        from imgui_bundle import immapp

        self._script = script
        self._frames_limit = frames if frames is not None else self.quit_after_frames
        if self.screenshot_path is not None and self._frames_limit is None:
            self._frames_limit = 20
        rp = self.build_runner_params()
        release_current_egl_context()
        immapp.run(rp, _add_ons())
        if self._script_error is not None:
            raise self._script_error
        if self.screenshot_path is not None:
            save_window_png(self.screenshot_path)
        return 0

    def run_test(self, test: Callable[[ViewerApp, object], None], *, speed: str = "fast") -> None:
        """Drive the window with the ImGui Test Engine: ``test(app, ctx)`` runs on the
        engine's coroutine (ctx: ``imgui.test_engine.TestContext``); the window closes when
        it returns. Raises what the test raised. The panels are drawn every frame (the
        engine finds widgets where they were drawn in the frame it looks at)."""
        from imgui_bundle import imgui
        from imgui_bundle.immapp import testing

        rp = self.build_runner_params()
        release_current_egl_context()
        self._frames_limit = None
        self.tiers.throttle_panels = False
        speeds = {
            "fast": imgui.test_engine.TestRunSpeed.fast,
            "normal": imgui.test_engine.TestRunSpeed.normal,
        }
        testing.run(
            test_function=lambda ctx: test(self, ctx),
            runner_params=rp,
            add_ons_params=_add_ons(),
            run_speed=speeds[speed],
        )
        if self._script_error is not None:
            raise self._script_error

    def quit(self) -> None:
        if self.runner_params is not None:
            self.runner_params.app_shall_exit = True

    # ============================================================ callbacks
    def post_init(self) -> None:
        import moderngl

        from ..render import SceneRenderer
        from .gizmo import Gizmo
        from .input import ViewInput
        from .presenter import Presenter

        self.ctx = moderngl.create_context()
        self.presenter = Presenter(self.ctx, SceneRenderer(self.ctx), self.clock, self.tiers)
        self.gizmo = Gizmo()
        self.input = ViewInput(self)
        try:
            import glfw
            from imgui_bundle.glfw_utils import glfw_window_hello_imgui

            self.window = glfw_window_hello_imgui()
            self._callbacks.append(self.on_glfw_drop)
            glfw.set_drop_callback(self.window, self._callbacks[-1])
        except Exception:  # noqa: BLE001 - drag-and-drop is optional
            self.window = None

    def pre_new_frame(self) -> None:
        if self._script is not None and self._script_error is None:
            try:
                self._script(self, self.frame)
            except BaseException as exc:  # noqa: BLE001 - re-raised after the run
                self._script_error = exc
                self.quit()

    def before_exit(self) -> None:
        for job in self.state.jobs:
            job.cancel()
        self.dialogs.close_all()
        if self.window is not None:
            try:
                import glfw

                w, h = glfw.get_window_size(self.window)
                if w > 0 and h > 0:
                    self.settings.window_width, self.settings.window_height = int(w), int(h)
            except Exception:  # noqa: BLE001
                pass
        if self.save_settings:
            self.settings.save()
        if self.presenter is not None:
            self.presenter.release()
            self.presenter.renderer.release()

    def draw_background(self) -> None:
        """The 3D scene behind ImGui (this runs before the frame's panels are built)."""
        if self.presenter is None:
            return
        try:
            self.presenter.draw(self, self.frame)
        except Exception as exc:  # noqa: BLE001 - keep the window alive
            self.ctx.screen.use()
            self.state.report_error(describe_exception(exc))

    # =============================================================== frame
    def show_gui(self) -> None:
        from imgui_bundle import imgui

        from . import imgui_internals

        t0 = self.clock()
        idled = self.runner_params is not None and self.runner_params.fps_idling.enable_idling
        if self._last_time is not None and not idled:
            self.stats.add(t0 - self._last_time)  # (a frame after an idle wait is not timed)
        dt = 0.0 if self._last_time is None else min(t0 - self._last_time, MAX_DT)
        self._last_time = t0
        io = imgui.get_io()
        self.view_size = (float(io.display_size.x), float(io.display_size.y))
        # a panel that raises half-way is closed properly instead of leaving ImGui with
        # a window never ended
        recovery = imgui_internals.store_recovery()
        try:
            self._frame_work(dt)
        except Exception as exc:  # noqa: BLE001 - the app never dies of a bug in a panel
            imgui_internals.recover(recovery)
            self.state.report_error(describe_exception(exc))
        self.frame += 1
        if self._frames_limit is not None and self.frame >= self._frames_limit:
            self.quit()

    def _frame_work(self, dt: float) -> None:
        """The order of work in one frame."""
        from .input import handle_keys
        from .panels import about, ik_panel, menus, overlays, playback, retarget_panel

        self._follow_generation()
        self.files.run_pending()
        handle_keys(self)
        self.input.update()
        self.gizmo.update(self)
        self.state.update(dt)
        self.clip.update(self.state, self.view)
        self._follow_generation()
        menus.menu_bar(self)
        retarget_panel.retarget_window(self)  # (sets the view's second character)
        live = self.presenter.panels_live
        w, _ = self.view_size

        # a frame that does not redraw the panels builds them out of sight: their pixels
        # from the last redraw stay on screen, ImGui keeps all their state
        self.panel_width = ik_panel.ik_panel(self, w if live else w + OUT_OF_SIGHT)
        off = 0.0 if self.presenter.playback_live else OUT_OF_SIGHT
        right = w - self.panel_width - 8
        self.playback_height = playback.playback_bar(self, 8 + off, right + off)
        self.presenter.panels_drawn()
        overlays.banner(self)
        overlays.progress(self)
        overlays.controls_window(self)
        about.about_window(self)
        overlays.bone_tooltip(self)
        if self.runner_params is not None:
            idle = self.tiers.idle_sleep and nothing_moves(self.state, self.view)
            self.runner_params.fps_idling.enable_idling = idle

    def _follow_generation(self) -> None:
        """A new skeleton or motion: frame it, and again while the free part of the window
        changes over the next frames (the panels' sizes become known)."""
        if self.state.generation != self._generation:
            self._generation = self.state.generation
            self.view.drag = None
            self._reframe, self._framed_rect = 30, None
        if self._reframe:  # the panels' sizes settle over the first frames (the timeline)
            self._reframe -= 1
            if self.free_rect() != self._framed_rect:
                self._framed_rect = self.free_rect()
                self.frame_camera()

    # ================================================================ view
    def free_rect(self):
        """The part of the window the 3D view shows unobstructed (ImGui pixels)."""
        return free_rect(self.view_size, self.panel_width, self.playback_height)

    def frame_camera(self) -> None:
        """Frame the skeleton, the ball, the motion's space (a retarget's target) in the
        free part."""
        pts = framing_points(self.state, self.view)
        self._home_centre = frame_in_rect(self.view.camera, pts, self.view_size, self.free_rect())

    def reset_view(self) -> None:
        """The default 3/4 view of the last framing, centred in the free part."""
        if self._home_centre is None:
            self.frame_camera()
        home_in_rect(self.view.camera, self._home_centre, self.view_size, self.free_rect())

    def screen_position(self, point) -> tuple[float, float]:
        """Pixel position (ImGui coordinates) of a world point."""
        w, h = self.view_size
        px, _ = self.view.camera.project(np.asarray(point, dtype=np.float64), w, h)
        return float(px[0, 0]), float(px[0, 1])

    def build_scene(self):
        from .scene_view import scene_for

        return scene_for(self.state, self.view)


def _add_ons():
    """The imgui-bundle add-ons the window uses (ImPlot: the convergence plots)."""
    from imgui_bundle import immapp

    return immapp.AddOnsParams(with_implot=True)


def _open_files(skeleton_path, motion_path, settings) -> AppState:
    """A state on the given files, else on the default skeleton and pose."""
    if skeleton_path is None:
        from .assets import default_files

        skeleton_path, pose = default_files()
        motion_path = motion_path or pose
    return document.state_from_files(skeleton_path, motion_path, settings=settings)

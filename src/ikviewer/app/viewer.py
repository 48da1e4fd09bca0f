"""The ikviewer window: imgui-bundle's runner (hello_imgui via ``immapp.run``) with the
moderngl scene drawn as the window background and ImGui panels on top.

``ViewerApp`` is also the test hook: construct it with options, then
``run(frames=N, script=fn)`` calls ``fn(app, frame)`` before each frame (it may inject
ImGui input events or call the app's methods), or ``run_test(fn)`` drives the window with
the ImGui Test Engine (``fn(app, ctx)`` on the engine's test thread).

Input (mouse, keys) is read from ImGui's IO each frame, so a panel under the mouse keeps
it (a hovered window or an active widget) and the 3D view gets the rest.
"""

from __future__ import annotations

import math
import shutil
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.camera import OrbitCamera, screen_to_ndc
from ..core.picking import closest_point_on_axis, drag_plane_point, pick_bone, ray_sphere
from ..errors import IkViewerError
from .settings import Settings
from .state import METHOD_LABELS, METHODS, AppState, describe_exception

CONSTRAINTS = ("free", "view", "x", "y", "z")
CONSTRAINT_LABELS = {
    "free": "camera plane",
    "view": "view axis (depth)",
    "x": "world X",
    "y": "world Y",
    "z": "world Z",
}
_AXES = {
    "x": np.array([1.0, 0.0, 0.0]),
    "y": np.array([0.0, 1.0, 0.0]),
    "z": np.array([0.0, 0.0, 1.0]),
}
PANEL_WIDTH = 370
#: ImGui windows that never cover the scene: the panel (its area is not the scene's),
#: ImGuizmo's input window (it draws through the background list: _gizmo_rect) and
#: ImGui's implicit debug window
_NOT_OVER_SCENE = ("IK", "gizmo", "Debug##Default")
#: opaque windows over the scene: they cover their own rectangle again every frame, so
#: the scene need not be put back under them
_OPAQUE = ("Playback",)
#: the windows the viewer always shows (any other one stops the panels' throttling)
_KNOWN_WINDOWS = (*_NOT_OVER_SCENE, *_OPAQUE, "##MainMenuBar")
#: how often the panels are redrawn while not in use (see ViewerApp._panels_due)
PANEL_REFRESH_HZ = 30.0
#: x offset that puts a window out of sight for a frame
OUT_OF_SIGHT = 100_000.0
#: three distinct marker colours for the back-buffer check (8-bit RGB)
_PROBE_COLOURS = ((23, 51, 97), (97, 23, 51), (51, 97, 23))
STATUS_COLORS = {
    "converged": (0.35, 0.9, 0.45, 1.0),
    "unreachable": (1.0, 0.45, 0.35, 1.0),
    "iterating": (1.0, 0.85, 0.3, 1.0),
    "off": (0.7, 0.7, 0.7, 1.0),
    "idle": (0.7, 0.7, 0.7, 1.0),
}


@dataclass
class _Drag:
    kind: str  # "ball" | "orbit" | "pan"
    button: int
    last: tuple[float, float]
    mode: str = ""
    anchor_target: np.ndarray | None = None
    anchor_mouse: tuple[float, float] = (0.0, 0.0)
    ref: np.ndarray | None = None  # free: grab offset; axis: foot point at the anchor
    normal: np.ndarray | None = None


def release_current_egl_context() -> None:
    """Un-bind an EGL context current on this thread (an offscreen render done earlier in
    the process): with libglvnd, a thread holding a current EGL context cannot make the
    window's GLX context current (X error BadAccess in X_GLXMakeCurrent). An offscreen
    context stays valid; make it current again (``with ctx:``) before using it."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("EGL")
    if not name:
        return
    try:
        egl = ctypes.CDLL(name)
        egl.eglGetCurrentContext.restype = ctypes.c_void_p
        egl.eglGetCurrentDisplay.restype = ctypes.c_void_p
        egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
        if egl.eglGetCurrentContext():
            egl.eglMakeCurrent(egl.eglGetCurrentDisplay(), None, None, None)
    except (OSError, AttributeError):
        return


class ViewerApp:
    """The interactive viewer. ``state`` (an :class:`AppState`) or files to open;
    ``size`` (W, H) of the window (default: remembered); ``config`` saves settings."""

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
    ) -> None:
        self.settings = settings if settings is not None else Settings.load()
        if state is None:
            if skeleton_path is None:
                from .assets import default_files

                skeleton_path, pose = default_files()
                motion_path = motion_path or pose
            state = AppState.from_files(skeleton_path, motion_path, settings=self.settings)
        state.settings = self.settings
        self.state = state
        if chain is not None:
            if not state.set_chain(*chain):
                raise IkViewerError(state.error or "bad chain")
            state.target = state.default_target()
        self.size = (
            tuple(size) if size else (self.settings.window_width, self.settings.window_height)
        )
        self.save_settings = save_settings
        self.title = title
        self.quit_after_frames = quit_after_frames
        self.screenshot_path = Path(screenshot) if screenshot else None
        self.background_loads = background_loads
        self.camera = OrbitCamera()
        self.constraint = "free"
        self.show_grid = True
        #: ImGuizmo's translate arrows on the target ball
        self.show_gizmo = True
        self._gizmo_active = False
        self._gizmo_using = False
        #: where the gizmo was drawn last frame: (x0, y0, x1, y1) framebuffer pixels,
        #: origin bottom-left; "all" while it is dragged (it then draws labels too)
        self._gizmo_rect: tuple | str | None = None
        #: back-buffer check: marker colours written, one per frame (see _probe_screen)
        self._probe: list[tuple[int, int, int]] = []
        self.screen_keeps_content: bool | None = None  # None: not known yet
        #: redraw the panels at PANEL_REFRESH_HZ only, while nothing in them is in use
        #: and the screen keeps its pixels (View > Panels at full frame rate turns it off)
        self.throttle_panels = True
        self._panels_live = True  # the panels are drawn this frame
        self._playback_live = True
        self._panels_time = -1.0
        self.panel_draws = 0  # frames in which the panel was drawn (for tests)
        self._playback_height = 0.0
        self._fb_size = (0, 0)
        #: (name, (x, y), (w, h)) of the ImGui windows drawn last frame, ImGui pixels
        self._windows: list[tuple[str, tuple[float, float], tuple[float, float]]] = []
        self.frame = 0
        self.frame_times: deque[float] = deque(maxlen=3000)
        self.work_times: deque[float] = deque(maxlen=3000)
        self.hover_bone: int | None = None
        self.hover_ball = False
        self.drag: _Drag | None = None
        self.view_size = (float(self.size[0]), float(self.size[1]))
        self.ctx = None
        self.renderer = None
        self.cache_scene = True
        self._panel_rgb = (0.06, 0.06, 0.06)
        self.panel_width = float(PANEL_WIDTH)
        self.scene_draws = 0
        self._view_cache = None
        #: resolution factor of the scene while it changes every frame (1: always full)
        self.interactive_scale = 0.5
        self.window = None
        self.runner_params = None
        self._generation = -1
        self._last_time: float | None = None
        self._script: Callable | None = None
        self._script_error: BaseException | None = None
        self._frames_limit: int | None = None
        self._dropped: list[str] = []
        self._actions: list[tuple[str, str]] = []
        self._filters = {"start": "", "end": ""}
        self._pending_dialog: str | None = None
        self._show_controls = False
        self._callbacks = []  # keep glfw callbacks alive
        self.gui_error: str | None = None
        #: open and save through the system's file dialog (zenity or kdialog on Linux,
        #: the platform's own elsewhere) when there is one, ImGui's ImFileDialog otherwise
        self.native_dialogs = native_dialogs_available()
        self._native: dict[str, object] = {}  # system dialogs still open, by action

    # ================================================================= running
    def build_runner_params(self):
        from imgui_bundle import hello_imgui

        rp = hello_imgui.RunnerParams()
        rp.app_window_params.window_title = self.title
        rp.app_window_params.window_geometry.size = (int(self.size[0]), int(self.size[1]))
        rp.app_window_params.restore_previous_geometry = False
        rp.imgui_window_params.default_imgui_window_type = (
            hello_imgui.DefaultImGuiWindowType.no_default_window
        )
        rp.renderer_backend_options.open_gl_options.anti_aliasing_samples = 0
        rp.fps_idling.enable_idling = False
        rp.fps_idling.vsync_to_monitor = False
        ini = self.settings.usable_imgui_ini()  # a bad or odd file is set aside
        if self.settings.notices:
            self.state.report_error(self.settings.banner(self.state.error))
        try:
            if ini is None:
                raise OSError("no usable imgui.ini")
            ini.parent.mkdir(parents=True, exist_ok=True)
            rp.ini_folder_type = hello_imgui.IniFolderType.absolute_path
            rp.ini_filename = str(ini)
            rp.ini_filename_use_app_window_title = False
        except OSError:
            rp.ini_disable = True
        cb = rp.callbacks
        cb.post_init = self._post_init
        cb.pre_new_frame = self._pre_new_frame
        cb.show_gui = self._show_gui
        cb.custom_background = self._draw_background
        cb.before_exit = self._before_exit
        self.runner_params = rp
        return rp

    def _add_ons(self):
        from imgui_bundle import immapp

        return immapp.AddOnsParams(with_implot=True)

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
        immapp.run(rp, self._add_ons())
        if self._script_error is not None:
            raise self._script_error
        if self.screenshot_path is not None:
            self._save_final_screenshot(self.screenshot_path)
        return 0

    def run_test(self, test: Callable[[ViewerApp, object], None], *, speed: str = "fast") -> None:
        """Drive the window with the ImGui Test Engine: ``test(app, ctx)`` runs on the
        engine's coroutine (ctx: ``imgui.test_engine.TestContext``); the window closes when
        it returns. Raises what the test raised."""
        from imgui_bundle import imgui
        from imgui_bundle.immapp import testing

        rp = self.build_runner_params()
        release_current_egl_context()
        self._frames_limit = None
        # the engine finds widgets by where they were drawn in the frame it looks at
        self.throttle_panels = False
        speeds = {
            "fast": imgui.test_engine.TestRunSpeed.fast,
            "normal": imgui.test_engine.TestRunSpeed.normal,
        }
        testing.run(
            test_function=lambda ctx: test(self, ctx),
            runner_params=rp,
            add_ons_params=self._add_ons(),
            run_speed=speeds[speed],
        )
        if self._script_error is not None:
            raise self._script_error

    def quit(self) -> None:
        if self.runner_params is not None:
            self.runner_params.app_shall_exit = True

    # ============================================================ callbacks
    def _post_init(self) -> None:
        import moderngl

        from ..render import SceneRenderer

        self.ctx = moderngl.create_context()
        self.renderer = SceneRenderer(self.ctx)
        self._panel_colour_as_clear_colour()
        try:
            import glfw
            from imgui_bundle.glfw_utils import glfw_window_hello_imgui

            self.window = glfw_window_hello_imgui()
            self._callbacks.append(self.on_glfw_drop)
            glfw.set_drop_callback(self.window, self._callbacks[-1])
        except Exception as exc:  # noqa: BLE001 - drag-and-drop is optional
            self.state.log.append(f"drag-and-drop unavailable: {exc}")

    def _panel_colour_as_clear_colour(self) -> None:
        """The theme's window colour, opaque: the panel's area is filled with it every
        frame, and the panel itself draws no background."""
        from imgui_bundle import imgui

        c = imgui.get_style().color_(imgui.Col_.window_bg)
        self._panel_rgb = (float(c.x), float(c.y), float(c.z))

    def _pre_new_frame(self) -> None:
        if self._script is not None and self._script_error is None:
            try:
                self._script(self, self.frame)
            except BaseException as exc:  # noqa: BLE001 - re-raised after the run
                self._script_error = exc
                self.quit()

    def _before_exit(self) -> None:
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
        if self._view_cache is not None:
            self._view_cache.release()
            self._view_cache = None
        if self.renderer is not None:
            self.renderer.release()
            self.renderer = None

    # ============================================================ the scene
    def build_scene(self):
        from ..render import Scene

        st = self.state
        fk = st.fk
        colors = {}
        if self.hover_ball or (self.drag is not None and self.drag.kind == "ball"):
            colors["target"] = (1.0, 0.72, 0.35)
        return Scene.from_positions(
            fk.starts,
            fk.ends,
            chain=st.chain,
            end_effector=st.end_bone,
            target=st.target,
            hovered=self.hover_bone,
            show_grid=self.show_grid,
            colors=colors,
            **st.scene_style(),
        )

    def _view_key(self) -> tuple:
        """What of the scene key changes the whole picture (the rest only moves content)."""
        c, st = self.camera, self.state
        return (
            c.pivot.tobytes(),
            c.distance,
            c.yaw,
            c.pitch,
            c.fov_y,
            self.show_grid,
            st.generation,
            st.layout,
        )

    def _scene_key(self, w: int, h: int, view: tuple) -> tuple:
        """Everything the picture depends on: the window size, ``view`` (the
        :meth:`_view_key`) and the content drawn in it."""
        st = self.state
        return (
            w,
            h,
            view,
            st.pose.tobytes(),
            st.target.tobytes(),
            st.chain,
            st.end_bone,
            self.hover_bone,
            self.hover_ball,
            self.drag is not None and self.drag.kind,
        )

    def _draw_background(self) -> None:
        """Draw the 3D scene behind ImGui (this runs before the frame's panels are built),
        through the cached view: only what changed is drawn and, when the window keeps its
        back buffer, put on screen (render/cached.py). Also decides whether this frame
        redraws the panels, and clears the IK panel's area when it does."""
        if self.renderer is None:
            return
        from imgui_bundle import imgui

        io = imgui.get_io()
        sx, sy = io.display_framebuffer_scale.x, io.display_framebuffer_scale.y
        w, h = int(io.display_size.x * sx), int(io.display_size.y * sy)
        if w <= 0 or h <= 0:
            return
        ctx = self.ctx
        try:
            if not self.cache_scene:
                self.renderer.render(self.build_scene(), self.camera, viewport=(0, 0, w, h))
                return
            if self._view_cache is None:
                from ..render.cached import CachedSceneView

                self._view_cache = CachedSceneView(ctx, self.renderer, self.interactive_scale)
            before = self._view_cache.draws
            covered = int(round(self.panel_width * sx))
            self._windows = _last_frame_windows()
            self._panels_live = self._panels_due() or (w, h) != self._fb_size
            self._fb_size = (w, h)  # a new size is a new back buffer: everything again
            if covered and self._panels_live:
                # the panel's background, which it does not draw itself: a clear of its
                # area costs ~0.6 ms a frame on llvmpipe, a blended fill ~1.3 ms
                ctx.screen.use()
                ctx.screen.clear(*self._panel_rgb, 1.0, viewport=(w - covered, 0, covered, h))
            cache = self._view_cache
            self._probe_screen(ctx, w, h, before_draw=True)
            over = self._covered_rects(w, h, sx, sy)
            if over is None:
                cache.repaint_all()  # a modal dims everything: the whole view this frame
            view = self._view_key()
            cache.draw(
                self._scene_key(w, h, view),
                self.build_scene,
                self.camera,
                (w, h),
                visible_width=w - covered if covered else None,
                view_key=view,
                covered=over or (),
            )
            self._probe_screen(ctx, w, h, before_draw=False)
            self._playback_live = self._panels_live or self._scene_under_playback(
                cache.presented_rects, h, sx, sy
            )
            self.scene_draws += cache.draws - before
            ctx.screen.use()
            ctx.viewport = (0, 0, w, h)
        except Exception as exc:  # noqa: BLE001 - keep the window alive
            ctx.screen.use()
            self._report_gui_error(exc)

    def _panels_due(self) -> bool:
        """Whether this frame redraws the panels (the IK panel and the playback bar).
        They are redrawn PANEL_REFRESH_HZ times a second while the mouse is elsewhere and
        nothing in them is in use, every frame otherwise; the 3D view is drawn every
        frame. Numbers changing faster than that cannot be read anyway, and on software
        GL the panel's text costs more than the scene's changes."""
        from imgui_bundle import imgui

        if not (self.throttle_panels and self.screen_keeps_content) or self.panel_width <= 0:
            return True  # (a collapsed panel is a title bar over the scene: drawn always)
        if self._view_cache is None or not self._view_cache.screen_valid:
            return True
        if time.perf_counter() - self._panels_time >= 1.0 / PANEL_REFRESH_HZ:
            return True
        io = imgui.get_io()
        if io.want_text_input or imgui.is_any_item_active():
            return True
        if imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id):
            return True
        if self.drag is None and any(imgui.is_mouse_down(b) for b in range(3)):
            return True  # a press that is not a 3D drag may be on a panel
        w, h = self.view_size
        mx, my = float(io.mouse_pos.x), float(io.mouse_pos.y)
        if mx >= w - self.panel_width - 8 or my >= h - self._playback_height - 16:
            return True  # over (or next to) a panel: live, hover and all
        # any other window (a dialog, the controls, a tooltip) may lie over a panel
        return any(name not in _KNOWN_WINDOWS for name, _, _ in self._windows)

    def _scene_under_playback(self, rects, h: int, sx: float, sy: float) -> bool:
        """Whether this frame put scene pixels where the playback bar is (it must then
        be drawn again over them)."""
        if self.state.motion is None or self._playback_height <= 0:
            return False
        top = (self._playback_height + 16) * sy  # framebuffer rows from the bottom
        return any(r[1] < top for r in rects)

    def _covered_rects(self, w: int, h: int, sx: float, sy: float) -> list | None:
        """Framebuffer rectangles (origin bottom-left) that GUI windows and the gizmo
        drew over the scene in the last frame: the scene goes back on screen there before
        they draw again (their pixels blend over what is below). None: the whole view (a
        modal popup or the window switcher dims all of it)."""
        from imgui_bundle import imgui

        if imgui.internal.get_top_most_popup_modal() is not None:
            return None
        g = imgui.get_current_context()
        if g.nav_windowing_target is not None or self._gizmo_rect == "all":
            return None
        rects = []
        for name, (px0, py0), (pw, ph) in self._windows:
            if name in _OPAQUE:
                continue
            if name in _NOT_OVER_SCENE and not (name == "IK" and self.panel_width <= 0):
                continue  # (collapsed, the panel is a title bar over the scene)
            x0, y0 = px0 * sx, py0 * sy
            x1, y1 = x0 + pw * sx, y0 + ph * sy
            rects.append(
                (
                    int(math.floor(x0)) - 2,
                    int(math.floor(h - y1)) - 2,
                    int(math.ceil(x1)) + 2,
                    int(math.ceil(h - y0)) + 2,
                )
            )
        if self._gizmo_rect is not None:
            rects.append(self._gizmo_rect)
        # a strip along the panel's edge: ImGui draws a little past a window's rectangle
        # there (the resize border's highlight, keyboard-navigation frames)
        px = int(math.floor(w - self.panel_width * sx))
        if self.panel_width > 0:
            rects.append((px - 6, 0, px, h))
        return rects

    def _probe_screen(self, ctx, w: int, h: int, before_draw: bool) -> None:
        """Find out whether the window keeps its back buffer between frames (software
        GL under X does: a swap copies it out). Over three frames a marker pixel of a new
        colour is written at the bottom-left corner after the scene, and read back before
        the next frame draws anything; only if every marker is still there may the scene
        view put just the changed parts on screen. Drivers that flip or discard buffers
        show an older frame's marker or none."""
        if self.screen_keeps_content is not None or self.frame < 2:
            return
        screen = ctx.screen
        if before_draw:
            if self._probe:
                screen.use()
                got = tuple(screen.read(viewport=(0, 0, 1, 1), components=3))
                if any(abs(a - b) > 1 for a, b in zip(got, self._probe[-1], strict=True)):
                    self.screen_keeps_content = False
                elif len(self._probe) == 3:
                    self.screen_keeps_content = True
                    self._view_cache.screen_keeps_content = True
                    self._view_cache.repaint_all()  # over the marker
            return
        if self.screen_keeps_content is None:
            marker = _PROBE_COLOURS[len(self._probe)]
            self._probe.append(marker)
            screen.use()
            screen.clear(*(c / 255.0 for c in marker), 1.0, viewport=(0, 0, 1, 1))

    def set_interactive_scale(self, scale: float) -> None:
        """Resolution factor of the 3D view while it changes every frame (1: full)."""
        self.interactive_scale = float(scale)
        if self._view_cache is not None:
            self._view_cache.interactive_scale = self.interactive_scale
            self._view_cache.invalidate()

    def frame_camera(self) -> None:
        """Frame the skeleton (its current pose and the ball)."""
        self.camera.frame(self.state.scene_points(), aspect=self._aspect())

    def _aspect(self) -> float:
        w, h = self.view_size
        return w / h if w > 0 and h > 0 else 16 / 9

    # =============================================================== frame
    def _show_gui(self) -> None:
        from imgui_bundle import imgui

        t0 = time.perf_counter()
        if self._last_time is not None:
            self.frame_times.append(t0 - self._last_time)
        dt = 0.0 if self._last_time is None else min(t0 - self._last_time, 0.25)
        self._last_time = t0
        io = imgui.get_io()
        self.view_size = (float(io.display_size.x), float(io.display_size.y))
        st = self.state
        # what ImGui's stacks look like now: a panel that raises half-way through is
        # closed properly below instead of leaving ImGui with a window never ended
        recovery = imgui.internal.ErrorRecoveryState()
        imgui.internal.error_recovery_store_state(recovery)
        try:
            if st.generation != self._generation:
                self._generation = st.generation
                self.drag = None
                self.frame_camera()
            while self._dropped:
                self.open_path(self._dropped.pop(0))
            while self._actions:
                self._run_dialog_action(*self._actions.pop(0))
            self._handle_keys()
            self._handle_mouse()
            self._gizmo()
            st.update(dt)
            if st.generation != self._generation:
                self._generation = st.generation
                self.frame_camera()
            self._menu_bar()
            self._panel()
            self._playback_panel()
            if self._panels_live:
                self._panels_time = t0
                self.panel_draws += 1
            self._banner()
            self._progress()
            self._dialogs()
            self._controls_window()
        except Exception as exc:  # noqa: BLE001 - the app never dies of a bug in a panel
            self._recover_imgui(recovery)
            self._report_gui_error(exc)
        self.work_times.append(time.perf_counter() - t0)
        self.frame += 1
        if self._frames_limit is not None and self.frame >= self._frames_limit:
            self.quit()

    @staticmethod
    def _recover_imgui(recovery) -> None:
        """End the windows, popups and pushes a failed panel left open (ImGui's own
        error recovery, with its asserts off while it runs)."""
        from imgui_bundle import imgui

        io = imgui.get_io()
        was = io.config_error_recovery_enable_assert
        io.config_error_recovery_enable_assert = False
        try:
            imgui.internal.error_recovery_try_to_recover_state(recovery)
        finally:
            io.config_error_recovery_enable_assert = was

    def _report_gui_error(self, exc: BaseException) -> None:
        self.gui_error = "".join(traceback.format_exception(exc))
        self.state.report_error(describe_exception(exc))

    # ================================================================ files
    def on_glfw_drop(self, _window, paths) -> None:
        """The window's drop callback: files are opened at the start of the next frame."""
        self._dropped.extend(str(p) for p in paths)

    def open_path(self, path: str | Path):
        """Open a file as if dropped on the window or chosen in the dialog."""
        return self.state.open_path(path, background=self.background_loads)

    def save_view_png(self, path: str | Path) -> bool:
        """Render the 3D view (no panels) at the window's size into a PNG."""
        from ..render import OffscreenTarget, save_png

        try:
            from imgui_bundle import imgui

            io = imgui.get_io()
            w = int(io.display_size.x * io.display_framebuffer_scale.x)
            h = int(io.display_size.y * io.display_framebuffer_scale.y)
            target = OffscreenTarget(self.ctx, (w, h))
            target.render(self.build_scene(), self.camera)
            save_png(target.read(), path)
            target.renderer.release()
            target.fbo.release()
            self.ctx.screen.use()
        except Exception as exc:  # noqa: BLE001
            self.state.report_error(describe_exception(exc, path))
            return False
        self.state.log.append(f"saved screenshot to {path}")
        return True

    def _save_final_screenshot(self, path: Path) -> None:
        from imgui_bundle import hello_imgui

        from ..render import save_png

        img = np.asarray(hello_imgui.final_app_window_screenshot())
        if img.ndim == 3 and img.shape[2] == 4:
            img = img[:, :, :3]
        save_png(np.ascontiguousarray(img, dtype=np.uint8), path)

    # ================================================================ input
    def _ray(self, mx: float, my: float):
        w, h = self.view_size
        nx, ny = screen_to_ndc(mx, my, w, h)
        return self.camera.ray(nx, ny, aspect=w / h)

    def ball_radius(self) -> float:
        from ..render.scene import TARGET_SCALE

        return TARGET_SCALE * self.build_scene().radius()

    def screen_position(self, point) -> tuple[float, float]:
        """Pixel position (ImGui coordinates) of a world point."""
        w, h = self.view_size
        px, _ = self.camera.project(np.asarray(point, dtype=np.float64), w, h)
        return float(px[0, 0]), float(px[0, 1])

    def _hit_ball(self, origin, direction) -> float | None:
        return ray_sphere(origin, direction, self.state.target, 1.35 * self.ball_radius())

    def _hit_bone(self, origin, direction) -> int | None:
        fk = self.state.fk
        r = 1.4 * self.build_scene().radius()
        return pick_bone(origin, direction, fk.starts, fk.ends, r)

    def _current_mode(self) -> str:
        from imgui_bundle import imgui

        io = imgui.get_io()
        if io.key_shift:
            return "view"
        for name, key in (("x", imgui.Key.x), ("y", imgui.Key.y), ("z", imgui.Key.z)):
            if imgui.is_key_down(key) and not io.key_ctrl:
                return name
        return self.constraint

    def _anchor(self, d: _Drag, mouse: tuple[float, float], mode: str) -> None:
        """(Re)start the ball drag's reference at the current target and mouse."""
        st = self.state
        d.mode = mode
        d.anchor_target = st.target.copy()
        d.anchor_mouse = mouse
        _, _, fwd = self.camera.basis()
        d.normal = fwd
        o, r = self._ray(*mouse)
        if mode == "free":
            p = drag_plane_point(o, r, d.anchor_target, fwd)
            d.ref = (p - d.anchor_target) if p is not None else np.zeros(3)
        elif mode in _AXES:
            d.ref = closest_point_on_axis(o, r, d.anchor_target, _AXES[mode])
        else:
            d.ref = None

    def _drag_ball(self, d: _Drag, mouse: tuple[float, float]) -> None:
        mode = self._current_mode()
        if mode != d.mode:
            self._anchor(d, mouse, mode)
            return
        o, r = self._ray(*mouse)
        if mode == "free":
            p = drag_plane_point(o, r, d.anchor_target, d.normal)
            if p is None:
                return
            new = p - d.ref
        elif mode in _AXES:
            q = closest_point_on_axis(o, r, d.anchor_target, _AXES[mode])
            new = d.anchor_target + (q - d.ref)
        else:  # along the line of sight through the ball: mouse up pushes it away
            to_ball = d.anchor_target - self.camera.eye
            dist = float(np.linalg.norm(to_ball))
            upp = 2.0 * max(dist, 1e-9) * math.tan(self.camera.fov_y / 2) / self.view_size[1]
            step = -(mouse[1] - d.anchor_mouse[1]) * upp * 2.0
            new = d.anchor_target + to_ball / max(dist, 1e-12) * step
        self.state.set_target(new)

    def _gizmo(self) -> None:
        """ImGuizmo's translate arrows on the ball (View > Translate gizmo): drag an arrow
        to move the target along that world axis, a plane square to move it in that plane.
        The ball itself stays the viewer's own drag, with its Shift and X/Y/Z modifiers:
        the gizmo takes the mouse only over the parts of its arrows and squares that stick
        out of the ball."""
        from imgui_bundle import imgui, imguizmo

        gz = imguizmo.im_guizmo
        self._gizmo_rect = None
        if not self.show_gizmo or self.drag is not None:
            self._gizmo_active = False
            return
        w, h = self.view_size
        if w <= 0 or h <= 0:
            return
        gz.begin_frame()
        gz.set_drawlist(imgui.get_background_draw_list())
        gz.set_rect(0.0, 0.0, w, h)
        gz.set_orthographic(False)
        gz.enable(True)
        aspect = self._aspect()
        view = gz.Matrix16(self.camera.view_matrix().T.ravel().tolist())
        proj = gz.Matrix16(self.camera.projection_matrix(aspect).T.ravel().tolist())
        model = np.eye(4)
        model[:3, 3] = self.state.target
        obj = gz.Matrix16(model.T.ravel().tolist())
        was_using = self._gizmo_using
        changed = gz.manipulate(view, proj, gz.OPERATION.translate, gz.MODE.world, obj)
        self._gizmo_using = gz.is_using()
        if self._gizmo_using and not was_using:
            self.state.checkpoint()  # one undo step per gizmo drag, taken before it moves
        if changed:
            self.state.set_target(np.asarray(obj.values[12:15], dtype=np.float64))
        op = gz.OPERATION
        self._gizmo_active = self._gizmo_using or any(
            gz.is_over(o) for o in (op.translate_x, op.translate_y, op.translate_z)
        )
        self._gizmo_rect = "all" if self._gizmo_using else self._gizmo_bounds()

    def _gizmo_bounds(self) -> tuple | None:
        """Framebuffer rectangle around the gizmo's arrows and planes (ImGuizmo's arrows
        reach about 0.1 of the view's height from the ball), with room to spare."""
        from imgui_bundle import imgui

        w, h = self.view_size
        x, y = self.screen_position(self.state.target)
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        io = imgui.get_io()
        sx, sy = io.display_framebuffer_scale.x, io.display_framebuffer_scale.y
        r = 0.14 * h + 16.0
        fh = h * sy
        return (
            int(math.floor((x - r) * sx)),
            int(math.floor(fh - (y + r) * sy)),
            int(math.ceil((x + r) * sx)),
            int(math.ceil(fh - (y - r) * sy)),
        )

    def _handle_mouse(self) -> None:
        from imgui_bundle import imgui

        io = imgui.get_io()
        st = self.state
        mx, my = float(io.mouse_pos.x), float(io.mouse_pos.y)
        valid = math.isfinite(mx) and math.isfinite(my) and abs(mx) < 1e8 and abs(my) < 1e8
        w, h = self.view_size
        if w <= 0 or h <= 0:
            return
        d = self.drag
        if d is not None:
            if not imgui.is_mouse_down(d.button):
                self.drag = None
            elif valid:
                dx, dy = mx - d.last[0], my - d.last[1]
                if d.kind == "ball":
                    if dx or dy or self._current_mode() != d.mode:
                        self._drag_ball(d, (mx, my))
                elif d.kind == "orbit":
                    self.camera.orbit(dx, dy)
                elif d.kind == "pan":
                    self.camera.pan(dx, dy, h)
                d.last = (mx, my)
            return
        self.hover_ball, self.hover_bone = False, None
        # a window under the mouse (or a widget being dragged) keeps it; io's
        # want_capture_mouse alone would also count ImGuizmo's claim on it
        panel = imgui.is_window_hovered(imgui.HoveredFlags_.any_window) or (
            imgui.is_any_item_active()
        )
        if (io.want_capture_mouse and panel) or not valid:
            return
        o, r = self._ray(mx, my)
        t_ball = self._hit_ball(o, r)
        if self._gizmo_active and t_ball is None:
            return  # over a gizmo arrow or square: the gizmo has the mouse
        bone = self._hit_bone(o, r)
        self.hover_ball = t_ball is not None
        self.hover_bone = None if self.hover_ball else bone
        if io.mouse_wheel:
            self.camera.zoom(float(io.mouse_wheel), screen_to_ndc(mx, my, w, h), aspect=w / h)
        if imgui.is_mouse_clicked(0):
            role = "start" if io.key_ctrl else "end" if io.key_alt else st.pick_mode
            if t_ball is not None and not (io.key_ctrl or io.key_alt):
                st.checkpoint()
                self.drag = _Drag("ball", 0, (mx, my))
                self._anchor(self.drag, (mx, my), self._current_mode())
            elif bone is not None and role in ("start", "end"):
                st.pick(bone, role)
            else:
                self.drag = _Drag("orbit", 0, (mx, my))
        elif imgui.is_mouse_clicked(1):
            self.drag = _Drag("pan", 1, (mx, my))
        elif imgui.is_mouse_clicked(2):
            self.drag = _Drag("pan", 2, (mx, my))

    def _handle_keys(self) -> None:
        from imgui_bundle import imgui

        io = imgui.get_io()
        if io.want_text_input:
            return
        st = self.state
        ctrl, shift = io.key_ctrl, io.key_shift
        pressed = imgui.is_key_pressed
        if ctrl and pressed(imgui.Key.z, False):
            st.redo() if shift else st.undo()
        elif ctrl and pressed(imgui.Key.y, False):
            st.redo()
        elif ctrl and pressed(imgui.Key.o, False):
            self._open_dialog("open")
        elif ctrl and pressed(imgui.Key.s, False):
            self._open_dialog("save_motion" if shift and st.motion is not None else "save_pose")
        if ctrl or io.want_capture_keyboard and imgui.is_any_item_active():
            return
        if pressed(imgui.Key.f, False):
            self.frame_camera()
        if pressed(imgui.Key.home, False) or pressed(imgui.Key.r, False):
            self.camera.reset()
        if pressed(imgui.Key.f12, False):
            self._open_dialog("screenshot")
        if st.motion is not None and st.motion.n_frames > 1:
            if pressed(imgui.Key.space, False):
                st.clock.toggle()
            if pressed(imgui.Key.right_arrow, True):
                st.clock.step(1)
            if pressed(imgui.Key.left_arrow, True):
                st.clock.step(-1)
        if pressed(imgui.Key.escape, False):
            st.clear_error()

    # =============================================================== panels
    def _menu_bar(self) -> None:
        from imgui_bundle import imgui

        st = self.state
        if not imgui.begin_main_menu_bar():
            return
        if imgui.begin_menu("File"):
            if imgui.menu_item_simple("Open skeleton or motion...", "Ctrl+O"):
                self._open_dialog("open")
            if imgui.begin_menu("Recent files", bool(self.settings.recent_files)):
                for p in list(self.settings.recent_files):
                    if imgui.menu_item_simple(p):
                        self.open_path(p)
                imgui.end_menu()
            imgui.separator()
            if imgui.menu_item_simple("Save pose as AMC...", "Ctrl+S"):
                self._open_dialog("save_pose")
            if imgui.menu_item_simple(
                "Save motion with IK as AMC...", "Ctrl+Shift+S", enabled=st.motion is not None
            ):
                self._open_dialog("save_motion")
            if imgui.menu_item_simple("Save screenshot (PNG)...", "F12"):
                self._open_dialog("screenshot")
            imgui.separator()
            changed, native = imgui.menu_item(
                "System file dialogs",
                "",
                self.native_dialogs,
                enabled=native_dialogs_available(),
            )
            if changed:
                self.native_dialogs = native
            if imgui.menu_item_simple("Quit"):
                self.quit()
            imgui.end_menu()
        if imgui.begin_menu("Edit"):
            if imgui.menu_item_simple("Undo", "Ctrl+Z", enabled=bool(st.undo_stack)):
                st.undo()
            if imgui.menu_item_simple("Redo", "Ctrl+Shift+Z", enabled=bool(st.redo_stack)):
                st.redo()
            imgui.separator()
            if imgui.menu_item_simple("Reset pose"):
                st.reset_pose()
            if imgui.menu_item_simple("Reset target"):
                st.reset_target()
            imgui.end_menu()
        if imgui.begin_menu("View"):
            if imgui.menu_item_simple("Frame skeleton", "F"):
                self.frame_camera()
            if imgui.menu_item_simple("Reset view", "Home"):
                self.camera.reset()
            _, self.show_grid = imgui.menu_item("Ground grid", "", self.show_grid)
            _, self.show_gizmo = imgui.menu_item("Translate gizmo", "", self.show_gizmo)
            changed, full_rate = imgui.menu_item(
                "Panels at full frame rate", "", not self.throttle_panels
            )
            if changed:
                self.throttle_panels = not full_rate
            if imgui.begin_menu("Resolution while moving"):
                for scale, label in ((1.0, "full"), (0.5, "half (default)"), (0.35, "a third")):
                    if imgui.menu_item(label, "", self.interactive_scale == scale)[0]:
                        self.set_interactive_scale(scale)
                imgui.end_menu()
            imgui.end_menu()
        if imgui.begin_menu("Help"):
            if imgui.menu_item_simple("Controls"):
                self._show_controls = True
            imgui.end_menu()
        name = Path(st.skeleton_path).name if st.skeleton_path else "skeleton"
        if st.motion_path:
            name += f"  +  {Path(st.motion_path).name}"
        imgui.text_disabled(f"   {name}")
        imgui.end_main_menu_bar()

    def _bone_combo(self, label: str, key: str, current: int) -> int | None:
        """A combo of bone names with a filter field; returns the chosen index or None."""
        from imgui_bundle import imgui

        names = self.state.skeleton.names
        chosen = None
        if imgui.begin_combo(label, names[current], imgui.ComboFlags_.height_large):
            if imgui.is_window_appearing():
                self._filters[key] = ""
                imgui.set_keyboard_focus_here()
            _, self._filters[key] = imgui.input_text_with_hint(
                "##filter", "type to filter", self._filters[key]
            )
            f = self._filters[key].strip().lower()
            for i, n in enumerate(names):
                if f and f not in n.lower():
                    continue
                if imgui.selectable(n, i == current)[0]:
                    chosen = i
            imgui.end_combo()
        return chosen

    def _panel(self) -> None:
        from imgui_bundle import imgui, implot

        st, p = self.state, self.state.params
        w, h = self.view_size
        # docked to the right edge; its width is the user's (remembered in the ini)
        # opaque and flush with the window's right edge: the 3D view is not drawn under it
        # a frame that does not redraw the panel builds it out of sight: its pixels from
        # the last redraw stay on screen, ImGui keeps all its state
        x = w if self._panels_live else w + OUT_OF_SIGHT
        imgui.set_next_window_pos((x, 20), imgui.Cond_.always, (1.0, 0.0))
        imgui.set_next_window_size((PANEL_WIDTH, h - 20), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size_constraints((260, h - 20), (max(260, w * 0.6), h - 20))
        # opaque, but it draws no background: the scene is not drawn under it and its
        # area is cleared to the panel's colour in _draw_background
        imgui.set_next_window_bg_alpha(0.0 if self.cache_scene else 1.0)
        expanded, _ = imgui.begin("IK", None, imgui.WindowFlags_.no_move)
        self.panel_width = imgui.get_window_width() if expanded else 0.0
        if not expanded:
            imgui.end()
            return
        imgui.push_item_width(-110)

        imgui.separator_text("Status")
        imgui.text("status:")
        imgui.same_line()
        imgui.text_colored(STATUS_COLORS.get(st.status, (1, 1, 1, 1)), st.status)
        res = st.result
        if res is not None:
            imgui.same_line()
            imgui.text(f"  {max(len(st.history) - 1, 0)} iterations ({res.iterations} last frame)")
            imgui.text(f"error: {res.error:.3e}   epsilon: {p.epsilon:.1e}")
        ee = st.end_position
        imgui.text(f"end effector: {ee[0]:.2f} {ee[1]:.2f} {ee[2]:.2f}")
        if implot.begin_plot("##convergence", (-1, 120), implot.Flags_.no_legend):
            implot.setup_axes("", "error", implot.AxisFlags_.auto_fit, implot.AxisFlags_.auto_fit)
            implot.setup_axis_scale(implot.ImAxis_.y1, implot.Scale_.log10)
            if st.history:
                ys = np.maximum(np.asarray(st.history, dtype=np.float64), 1e-12)
                implot.plot_line("error", np.arange(ys.size, dtype=np.float64), ys)
            implot.end_plot()
        ft = self.frame_stats()
        if ft:
            imgui.text_disabled(
                f"frame {ft['median_ms']:.1f} ms median, {ft['p99_ms']:.1f} ms p99, "
                f"{ft['fps']:.0f} fps"
            )
        imgui.separator_text("Target")
        lo, hi = st.bounds
        for k, axis in enumerate("xyz"):
            changed, v = imgui.slider_float(
                f"target {axis}", float(st.target[k]), float(lo[k]), float(hi[k]), "%.2f"
            )
            if imgui.is_item_activated():
                st.checkpoint()
            if changed:
                t = st.target.copy()
                t[k] = v
                st.set_target(t)
        idx = CONSTRAINTS.index(self.constraint)
        changed, idx = imgui.combo("drag moves", idx, [CONSTRAINT_LABELS[c] for c in CONSTRAINTS])
        if changed:
            self.constraint = CONSTRAINTS[idx]
        if imgui.button("Reset target"):
            st.reset_target()
        imgui.same_line()
        if imgui.button("Reset pose"):
            st.reset_pose()
        imgui.same_line()
        imgui.begin_disabled(not st.undo_stack)
        if imgui.button("Undo"):
            st.undo()
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(not st.redo_stack)
        if imgui.button("Redo"):
            st.redo()
        imgui.end_disabled()

        imgui.separator_text("Chain")
        s = self._bone_combo("start bone", "start", st.start_bone)
        if s is not None:
            st.set_start(s)
        e = self._bone_combo("end bone", "end", st.end_bone)
        if e is not None:
            st.set_end(e)
        changed, inc = imgui.checkbox("include root", st.include_root)
        if changed:
            st.set_chain(st.start_bone, st.end_bone, include_root=inc)
        imgui.same_line()
        changed, stiff = imgui.checkbox("stiff trunk", st.weights == "natural")
        if changed:
            st.set_weights("natural" if stiff else "uniform")
        if imgui.is_item_hovered():
            imgui.set_tooltip(
                "Natural weights: trunk, neck and clavicles move 10x less readily than the\n"
                "limbs. Off: the plain minimum-norm pseudo-inverse of the homework."
            )
        imgui.text("click a bone sets:")
        for mode, label in (("none", "nothing"), ("start", "start"), ("end", "end")):
            imgui.same_line()
            if imgui.radio_button(label, st.pick_mode == mode):
                st.pick_mode = mode
        imgui.text_disabled(f"{len(st.chain)} bones; Ctrl+click: start, Alt+click: end")

        imgui.separator_text("Solver")
        changed, on = imgui.checkbox("IK on", st.ik_enabled)
        if changed:
            st.ik_enabled = on
            st.touch()
        changed, v = imgui.slider_float("step", p.step, 0.01, 1.0, "%.2f")
        if changed:
            st.set_params(step=v)
        eps_lo, eps_hi = 1e-7 * st.size, 1e-1 * st.size
        changed, v = imgui.slider_float(
            "epsilon", p.epsilon, eps_lo, eps_hi, "%.2e", imgui.SliderFlags_.logarithmic
        )
        if changed:
            st.set_params(epsilon=v)
        changed, v = imgui.slider_int("iterations/frame", p.iterations_per_frame, 1, 200)
        if changed:
            st.set_params(iterations_per_frame=v)
        imgui.text("method")
        for m in METHODS:
            imgui.same_line()
            if imgui.radio_button(METHOD_LABELS[m], p.method == m):
                st.set_params(method=m)
        imgui.begin_disabled(p.method != "dls")
        changed, v = imgui.slider_float(
            "damping", p.damping, 1e-4, 10.0, "%.4f", imgui.SliderFlags_.logarithmic
        )
        if changed:
            st.set_params(damping=v)
        imgui.end_disabled()
        changed, v = imgui.checkbox("joint limits", p.use_limits)
        if changed:
            st.set_params(use_limits=v)

        imgui.pop_item_width()
        imgui.end()

    def _playback_panel(self) -> None:
        from imgui_bundle import imgui

        st = self.state
        mo = st.motion
        if mo is None or mo.n_frames <= 1:
            self._playback_height = 0.0
            return
        c = st.clock
        w, h = self.view_size
        x = 8 if self._playback_live else 8 + OUT_OF_SIGHT
        imgui.set_next_window_pos((x, h - 8), imgui.Cond_.always, (0.0, 1.0))
        imgui.set_next_window_size((max(w - self.panel_width - 24, 300), 0), imgui.Cond_.always)
        # opaque, title bar included (the theme's are translucent): see _OPAQUE
        imgui.set_next_window_bg_alpha(1.0)
        style = imgui.get_style()
        for col in (imgui.Col_.title_bg, imgui.Col_.title_bg_active, imgui.Col_.title_bg_collapsed):
            v = style.color_(col)
            imgui.push_style_color(col, (v.x, v.y, v.z, 1.0))
        expanded, _ = imgui.begin("Playback", None, imgui.WindowFlags_.no_move)
        self._playback_height = imgui.get_window_height()
        if expanded:
            if imgui.button("Pause" if c.playing else "Play", (60, 0)):
                c.toggle()
            imgui.same_line()
            if imgui.arrow_button("##prev", imgui.Dir.left):
                c.step(-1)
            imgui.same_line()
            if imgui.arrow_button("##next", imgui.Dir.right):
                c.step(1)
            imgui.same_line()
            imgui.push_item_width(-1)
            changed, f = imgui.slider_int(
                "##frame", c.frame, 0, mo.n_frames - 1, f"frame %d / {mo.n_frames - 1}"
            )
            imgui.pop_item_width()
            if changed:
                c.seek(f)
            imgui.push_item_width(110)
            changed, v = imgui.slider_float(
                "speed", c.speed, 0.05, 4.0, "%.2fx", imgui.SliderFlags_.logarithmic
            )
            if changed:
                c.speed = v
            imgui.same_line()
            _, c.loop = imgui.checkbox("loop", c.loop)
            imgui.same_line()
            changed, v = imgui.input_float("fps", c.frame_rate, 0, 0, "%.1f")
            if changed and v > 0:
                t = c.frame
                c.frame_rate = float(v)
                c.seek(t)
            imgui.pop_item_width()
            imgui.same_line()
            imgui.text(f"{c.time:.2f} / {c.duration:.2f} s")
        imgui.end()
        imgui.pop_style_color(3)

    def _banner(self) -> None:
        from imgui_bundle import imgui

        st = self.state
        if not st.error:
            return
        w, _ = self.view_size
        free = max(w - self.panel_width - 16, 300)
        width = min(free - 24, 900)
        imgui.set_next_window_pos(((free - width) / 2, 34))
        imgui.set_next_window_size((width, 0))
        imgui.push_style_color(imgui.Col_.window_bg, (0.55, 0.08, 0.08, 0.95))
        imgui.push_style_color(imgui.Col_.border, (1.0, 0.4, 0.4, 1.0))
        flags = (
            imgui.WindowFlags_.no_title_bar
            | imgui.WindowFlags_.no_resize
            | imgui.WindowFlags_.no_move
            | imgui.WindowFlags_.no_saved_settings
            | imgui.WindowFlags_.no_collapse
        )
        imgui.begin("##error", None, flags)
        imgui.push_text_wrap_pos(width - 90)
        imgui.text_wrapped(st.error)
        imgui.pop_text_wrap_pos()
        imgui.same_line(width - 80)
        if imgui.button("Dismiss"):
            st.clear_error()
        imgui.end()
        imgui.pop_style_color(2)

    def _progress(self) -> None:
        from imgui_bundle import imgui

        job = self.state.busy
        if job is None:
            return
        w, h = self.view_size
        imgui.set_next_window_pos((w / 2, h / 2), 0, (0.5, 0.5))
        imgui.set_next_window_size((420, 0))
        flags = (
            imgui.WindowFlags_.no_title_bar
            | imgui.WindowFlags_.no_resize
            | imgui.WindowFlags_.no_saved_settings
        )
        imgui.begin("##progress", None, flags)
        verb = "Loading" if job.label == "load" else "Saving"
        imgui.text(f"{verb} {Path(job.path).name if job.path else ''} ...")
        imgui.progress_bar(job.progress, (-1, 0), f"{100 * job.progress:.0f} %")
        imgui.end()

    # ============================================================== dialogs
    _DIALOGS = {
        "open": ("Open skeleton or motion", "Mocap files (*.asf *.amc){.asf,.amc},.*", False),
        "save_pose": ("Save pose as AMC", "AMC motion (*.amc){.amc}", True),
        "save_motion": ("Save motion with IK as AMC", "AMC motion (*.amc){.amc}", True),
        "screenshot": ("Save screenshot", "PNG image (*.png){.png}", True),
    }

    #: the same filters for the system dialogs (portable-file-dialogs: name, patterns)
    _NATIVE_FILTERS = {
        "open": ["Mocap files (.asf .amc)", "*.asf *.amc", "All files", "*"],
        "save_pose": ["AMC motion", "*.amc"],
        "save_motion": ["AMC motion", "*.amc"],
        "screenshot": ["PNG image", "*.png"],
    }

    def _open_dialog(self, key: str) -> None:
        title, filt, save = self._DIALOGS[key]
        start = ""
        for p in (self.state.motion_path, self.state.skeleton_path):
            if p:
                start = str(Path(p).resolve().parent)
                break
        if self.native_dialogs and key not in self._native and native_dialogs_available():
            try:
                from imgui_bundle import portable_file_dialogs as pfd

                kind = pfd.save_file if save else pfd.open_file
                self._native[key] = kind(title, start, self._NATIVE_FILTERS[key])
                return
            except Exception as exc:  # noqa: BLE001 - fall back to ImGui's dialog
                self.state.log.append(f"system file dialog failed, using ImGui's: {exc}")
        try:
            from imgui_bundle import im_file_dialog as ifd

            dlg = ifd.FileDialog.instance()
            if save:
                dlg.save(key, title, filt, start)
            else:
                dlg.open(key, title, filt, False, start)
        except Exception as exc:  # noqa: BLE001
            self.state.report_error(f"file dialog unavailable: {exc}")

    def _dialogs(self) -> None:
        from imgui_bundle import im_file_dialog as ifd

        # system dialogs run in their own process: polled without waiting
        for key, native in list(self._native.items()):
            if native.ready(0):
                del self._native[key]
                got = native.result()
                path = got[0] if isinstance(got, list) and got else got
                if isinstance(path, str) and path:
                    self.dialog_result(key, path)

        dlg = ifd.FileDialog.instance()
        for key in self._DIALOGS:
            if dlg.is_done(key):
                path = dlg.get_result().path() if dlg.has_result() else None
                dlg.close()
                if path:
                    self.dialog_result(key, path)

    def dialog_result(self, key: str, path: str) -> None:
        """What a file dialog does with its chosen ``path`` (also the test hook); done at
        the start of the next frame, on the GUI thread (GL calls need it)."""
        self._actions.append((key, path))

    def _run_dialog_action(self, key: str, path: str) -> None:
        st = self.state
        if key == "open":
            self.open_path(path)
        elif key == "save_pose":
            st.save_pose(_with_suffix(path, ".amc"))
        elif key == "save_motion":
            st.save_baked_motion(_with_suffix(path, ".amc"), background=True)
        elif key == "screenshot":
            self.save_view_png(_with_suffix(path, ".png"))

    def _controls_window(self) -> None:
        from imgui_bundle import imgui

        if not self._show_controls:
            return
        imgui.set_next_window_size((520, 0), imgui.Cond_.first_use_ever)
        _, self._show_controls = imgui.begin("Controls", True)
        for k, v in CONTROLS:
            imgui.text(k)
            imgui.same_line(190)
            imgui.text_disabled(v)
        imgui.end()

    # ================================================================ stats
    def frame_stats(self, last: int = 240) -> dict[str, float] | None:
        """Median / p99 frame period (ms) and fps over the last ``last`` frames."""
        if len(self.frame_times) < 3:
            return None
        a = np.asarray(list(self.frame_times)[-last:]) * 1000.0
        med = float(np.median(a))
        return {
            "median_ms": med,
            "p99_ms": float(np.percentile(a, 99)),
            "fps": 1000.0 / med if med > 0 else 0.0,
        }


def _last_frame_windows() -> list[tuple[str, tuple[float, float], tuple[float, float]]]:
    """(name, (x, y), (w, h)) of every ImGui window drawn in the last frame (the
    background is drawn after NewFrame, when ``was_active`` tells exactly that)."""
    from imgui_bundle import imgui

    wins = imgui.get_current_context().windows
    out = []
    for i in range(wins.size()):
        win = wins[i]
        if win.was_active:
            out.append((win.name, (win.pos.x, win.pos.y), (win.size.x, win.size.y)))
    return out


def native_dialogs_available() -> bool:
    """Whether portable-file-dialogs has a system dialog to show: on Linux it runs
    zenity, kdialog, matedialog or qarma, so one of them must be installed."""
    if sys.platform in ("win32", "darwin"):
        return True
    return any(shutil.which(p) for p in ("zenity", "kdialog", "matedialog", "qarma"))


def _with_suffix(path: str, suffix: str) -> str:
    return path if Path(path).suffix.lower() == suffix else path + suffix


CONTROLS = (
    ("Left drag on the ball", "move the target in the plane facing the camera"),
    ("  + Shift", "move it along the view axis (toward / away)"),
    ("  + hold X / Y / Z", "move it along one world axis"),
    ("Left drag elsewhere", "orbit the camera"),
    ("Right or middle drag", "pan"),
    ("Wheel", "zoom toward the cursor"),
    ("Ctrl+click a bone", "set the chain's start bone"),
    ("Alt+click a bone", "set the chain's end bone"),
    ("F / Home (R)", "frame the skeleton / reset the view"),
    ("Space", "play / pause"),
    ("Left / Right", "previous / next frame"),
    ("Ctrl+Z / Ctrl+Shift+Z", "undo / redo (Ctrl+Y redoes too)"),
    ("Ctrl+O", "open an ASF or AMC file"),
    ("Ctrl+S / Ctrl+Shift+S", "save the pose / the motion with IK"),
    ("F12", "save a screenshot of the view"),
    ("Esc", "dismiss the error banner"),
    ("Drop a file", "open a dropped .asf or .amc"),
)

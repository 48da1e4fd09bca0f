"""Putting the 3D scene on screen behind the panels, with the frame-time tiers that can
be switched one by one (``Tiers``):

- ``cache_scene``: the scene is drawn into a cached texture, redrawn only where it changed
  (render/cached.py); off: the whole scene is rendered every frame;
- ``partial_present``: only changed rectangles are put on screen, when a start-up probe
  finds that the window keeps its back buffer (software GL under X does; GL does not
  promise it); off: the whole cached image is put on screen every frame;
- ``throttle_panels``: with the mouse away and nothing in use, the panels are redrawn
  ``PANEL_REFRESH_HZ`` times a second (their pixels stay on screen in between; needs
  ``partial_present``);
- ``low_res_moving``: while the view changes every frame it is drawn at
  ``interactive_scale`` of the resolution (needs ``cache_scene``);
- ``idle_sleep``: hello_imgui's idling (a few frames a second, and a frame at once on
  input) while nothing moves: no IK to run, no playback, no drag, no job (see
  :func:`nothing_moves`). Off unless the ``view`` command turns it on: scripted runs and
  the benchmark count frames.

The decisions (is a panel redraw due, which rectangles did the GUI cover) are pure
functions of what ImGui reported last frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from imgui_bundle import imgui

from . import imgui_internals
from .scene_view import scene_key, view_key

#: how often the panels are redrawn while not in use (see panels_due)
PANEL_REFRESH_HZ = 30.0
#: ImGui windows that never cover the scene: the panel (its area is not the scene's),
#: ImGuizmo's input window (it draws through the background list) and the debug window
NOT_OVER_SCENE = ("IK", imgui_internals.GIZMO_WINDOW, imgui_internals.DEBUG_WINDOW)
#: opaque windows over the scene: they cover their rectangle again every frame
OPAQUE = ("Playback",)
#: the windows the viewer always shows (any other one stops the panels' throttling)
KNOWN_WINDOWS = (*NOT_OVER_SCENE, *OPAQUE, imgui_internals.MENU_BAR_WINDOW)
#: x offset that puts a window out of sight for a frame (its pixels stay on screen)
OUT_OF_SIGHT = 100_000.0
#: three distinct marker colours for the back-buffer check (8-bit RGB)
PROBE_COLOURS = ((23, 51, 97), (97, 23, 51), (51, 97, 23))

Window = tuple[str, tuple[float, float], tuple[float, float]]


@dataclass
class Tiers:
    """Which frame-time tricks are on (all, as shipped)."""

    cache_scene: bool = True
    partial_present: bool = True
    throttle_panels: bool = True
    low_res_moving: bool = True
    idle_sleep: bool = False

    @classmethod
    def none(cls) -> Tiers:
        """Every trick off: the scene drawn whole every frame."""
        return cls(False, False, False, False, False)


def nothing_moves(state, view) -> bool:
    """Whether the next frame would look like this one unless the user does something:
    the solve is done (or off), no playback, no drag, no background job."""
    solving = state.ik_enabled and state.dirty
    return not (solving or state.clock.playing or view.drag is not None or state.jobs)


@dataclass(frozen=True)
class UiFacts:
    """What ImGui says about the GUI now, for :func:`panels_due` (ImGui pixels)."""

    typing_or_active: bool = False
    popup_open: bool = False
    button_down_off_3d: bool = False
    mouse: tuple[float, float] = (0.0, 0.0)
    other_windows: bool = False


def panels_due(
    facts: UiFacts,
    *,
    now: float,
    last_draw: float,
    size: tuple[float, float],
    panel_width: float,
    playback_height: float,
    hz: float = PANEL_REFRESH_HZ,
) -> bool:
    """Whether this frame redraws the panels: always while one is in use or the mouse is
    over or next to one or another window is up, else ``hz`` times a second."""
    if panel_width <= 0:
        return True  # a collapsed panel is a title bar over the scene: drawn always
    if now - last_draw >= 1.0 / hz:
        return True
    if facts.typing_or_active or facts.popup_open or facts.button_down_off_3d:
        return True
    w, h = size
    mx, my = facts.mouse
    if mx >= w - panel_width - 8 or my >= h - playback_height - 16:
        return True
    return facts.other_windows


def covered_rects(
    windows: list[Window],
    fb_height: int,
    scale: tuple[float, float],
    panel_width: float,
    extra: tuple | None = None,
) -> list[tuple[int, int, int, int]]:
    """Framebuffer rectangles (origin bottom-left) that GUI windows drew over the scene
    in the last frame (their pixels blend over what is below, so the scene goes back
    there first), plus ``extra`` (the gizmo's) and a strip along the panel's edge."""
    sx, sy = scale
    h = fb_height
    rects = []
    for name, (px0, py0), (pw, ph) in windows:
        if name in OPAQUE or (name in NOT_OVER_SCENE and not (name == "IK" and panel_width <= 0)):
            continue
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
    if extra is not None:
        rects.append(extra)
    return rects


def ui_facts(dragging_3d: bool) -> UiFacts:
    """Collect :class:`UiFacts` from ImGui now."""
    io = imgui.get_io()
    windows = imgui_internals.last_frame_windows()
    return UiFacts(
        typing_or_active=io.want_text_input or imgui.is_any_item_active(),
        popup_open=imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id),
        button_down_off_3d=not dragging_3d and any(imgui.is_mouse_down(b) for b in range(3)),
        mouse=(float(io.mouse_pos.x), float(io.mouse_pos.y)),
        other_windows=any(n not in KNOWN_WINDOWS for n, _, _ in windows),
    )


class Presenter:
    """Draws the scene behind ImGui each frame and decides whether the panels are
    redrawn (``panels_live``). ``clock()`` gives seconds (injected by tests)."""

    def __init__(self, ctx, renderer, clock: Callable[[], float], tiers: Tiers) -> None:
        self.ctx = ctx
        self.renderer = renderer
        self.clock = clock
        self.tiers = tiers
        self.interactive_scale = 0.5
        self.panel_rgb = _panel_colour()
        self.panels_live = True
        self.playback_live = True
        self.panel_draws = 0
        self.scene_draws = 0
        self.screen_keeps_content: bool | None = None  # None: not probed yet
        self._probe: list[tuple[int, int, int]] = []
        self._last_panels = -1.0
        self._fb_size = (0, 0)
        self._cache = None

    # the View menu's switches
    @property
    def throttle_panels(self) -> bool:
        return self.tiers.throttle_panels

    @throttle_panels.setter
    def throttle_panels(self, on: bool) -> None:
        self.tiers.throttle_panels = bool(on)

    @property
    def clears_panel(self) -> bool:
        """The panel's area is cleared here (the panel then draws no background)."""
        return self.tiers.cache_scene

    @property
    def cache(self):
        return self._cache

    def set_interactive_scale(self, scale: float) -> None:
        self.interactive_scale = float(scale)
        if self._cache is not None:
            self._cache.interactive_scale = self.interactive_scale
            self._cache.invalidate()

    def panels_drawn(self) -> None:
        """The panels were drawn this frame (call after building them)."""
        if self.panels_live:
            self._last_panels = self.clock()
            self.panel_draws += 1

    def draw(self, app, frame: int) -> None:
        """Draw ``app``'s scene for this frame (before its panels are built)."""
        io = imgui.get_io()
        sx, sy = io.display_framebuffer_scale.x, io.display_framebuffer_scale.y
        w, h = int(io.display_size.x * sx), int(io.display_size.y * sy)
        if w <= 0 or h <= 0:
            return
        if not self.tiers.cache_scene:
            self.panels_live = self.playback_live = True
            self.renderer.render(app.build_scene(), app.view.camera, viewport=(0, 0, w, h))
            self.scene_draws += 1
            return
        self._draw_cached(app, frame, (w, h), (sx, sy))
        self.ctx.screen.use()
        self.ctx.viewport = (0, 0, w, h)

    def _draw_cached(self, app, frame: int, fb: tuple[int, int], scale) -> None:
        from ..render.cached import CachedSceneView

        ctx, (w, h) = self.ctx, fb
        if self._cache is None:
            self._cache = CachedSceneView(ctx, self.renderer, self.interactive_scale)
        cache = self._cache
        cache.interactive_scale = self.interactive_scale if self.tiers.low_res_moving else 1.0
        before = cache.draws
        keeps = bool(self.screen_keeps_content) and self.tiers.partial_present
        cache.screen_keeps_content = keeps
        throttle = self.tiers.throttle_panels and keeps and cache.screen_valid
        facts = ui_facts(app.view.drag is not None)
        self.panels_live = (
            not throttle
            or fb != self._fb_size
            or panels_due(
                facts,
                now=self.clock(),
                last_draw=self._last_panels,
                size=app.view_size,
                panel_width=app.panel_width,
                playback_height=app.playback_height,
            )
        )
        self._fb_size = fb  # a new size is a new back buffer: everything again
        covered = int(round(app.panel_width * scale[0]))
        if covered and self.panels_live:
            # the panel's background, which it does not draw itself
            ctx.screen.use()
            ctx.screen.clear(*self.panel_rgb, 1.0, viewport=(w - covered, 0, covered, h))
        self._probe_before(frame)
        over = self._covered(app, h, scale)
        if over is None:
            cache.repaint_all()  # a modal dims everything: the whole view this frame
        cache.draw(
            scene_key(app.state, app.view, (w, h)),
            app.build_scene,
            app.view.camera,
            (w, h),
            visible_width=w - covered if covered else None,
            view_key=view_key(app.state, app.view),
            covered=over or (),
        )
        self._probe_after(frame)
        top = (app.playback_height + 16) * scale[1]
        self.playback_live = self.panels_live or any(r[1] < top for r in cache.presented_rects)
        self.scene_draws += cache.draws - before

    def _covered(self, app, h: int, scale) -> list | None:
        if imgui_internals.whole_view_dimmed() or app.gizmo.rect == "all":
            return None
        rects = covered_rects(
            imgui_internals.last_frame_windows(), h, scale, app.panel_width, app.gizmo.rect
        )
        px = int(math.floor((app.view_size[0] - app.panel_width) * scale[0]))
        if app.panel_width > 0:
            rects.append((px - 6, 0, px, h))  # ImGui draws a little past the panel's edge
        return rects

    def _probe_before(self, frame: int) -> None:
        """Does the window keep its back buffer? Over three frames a marker pixel of a
        new colour is written at the bottom-left corner after the scene and read back
        before the next frame draws; only if every marker is still there may just the
        changed parts go on screen. Drivers that flip or discard show another or none."""
        if not self.tiers.partial_present or self.screen_keeps_content is not None:
            return
        if frame < 2 or not self._probe:
            return
        screen = self.ctx.screen
        screen.use()
        got = tuple(screen.read(viewport=(0, 0, 1, 1), components=3))
        if any(abs(a - b) > 1 for a, b in zip(got, self._probe[-1], strict=True)):
            self.screen_keeps_content = False
        elif len(self._probe) == len(PROBE_COLOURS):
            self.screen_keeps_content = True
            self._cache.repaint_all()  # over the marker

    def _probe_after(self, frame: int) -> None:
        if not self.tiers.partial_present or self.screen_keeps_content is not None:
            return
        if frame < 2:
            return
        marker = PROBE_COLOURS[len(self._probe)]
        self._probe.append(marker)
        self.ctx.screen.use()
        self.ctx.screen.clear(*(c / 255.0 for c in marker), 1.0, viewport=(0, 0, 1, 1))

    def release(self) -> None:
        if self._cache is not None:
            self._cache.release()
            self._cache = None


def _panel_colour() -> tuple[float, float, float]:
    """The theme's window colour, opaque: the panel's area is filled with it."""
    c = imgui.get_style().color_(imgui.Col_.window_bg)
    return (float(c.x), float(c.y), float(c.z))

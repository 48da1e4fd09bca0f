"""A cached, resolution-adaptive scene image for a window.

On llvmpipe every pixel costs, so the window does not redraw an unchanged scene: it keeps
the last image in a texture and puts it on screen with one full-screen triangle (cheaper
there than a framebuffer blit). Only the part of the window an opaque panel leaves
visible is drawn at all, and a full-resolution image goes on screen unfiltered (nearest
texel: the same pixels, at two thirds of the cost of bilinear filtering there).

What changes from one frame to the next decides the work:

- **the view** (camera, window size, grid layout): the whole image is drawn again. While
  that happens every frame (orbiting) it is drawn at ``interactive_scale`` of the
  resolution and filtered up; once the view holds still for a frame it is drawn once more
  at full resolution.
- **only the content** (a pose, the ball; the camera still, as while dragging the ball or
  playing a motion): the image is redrawn at full resolution inside the screen rectangle
  that held the content before and holds it now, and nothing else.
- **nothing**: nothing is drawn.

When the window keeps its back buffer between frames (``screen_keeps_content``: software
GL under X does; the viewer checks at start-up), only the rectangles that changed are put
on screen, plus those a GUI window covered in the previous frame (its pixels must be
restored before it draws itself again over them).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import moderngl
import numpy as np

from ..core.camera import OrbitCamera
from .renderer import SceneRenderer
from .resources import load_program
from .scene import Scene

#: a (x0, y0, x1, y1) rectangle in framebuffer pixels, origin bottom-left, x1/y1 exclusive
Rect = tuple[int, int, int, int]

#: above this fraction of the visible area a content change redraws the whole image
PARTIAL_MAX_FRACTION = 0.45
#: up to this fraction a change of the full-resolution image is redrawn at full
#: resolution (a highlight, one nudge); above it the view drops to low resolution
FULL_PARTIAL_MAX_FRACTION = 0.04
#: pixels added around projected content (anti-aliased edges, rounding)
MARGIN_PX = 4


def screen_rect(
    camera: OrbitCamera, centres: np.ndarray, radii: np.ndarray, size: tuple[int, int]
) -> Rect | None:
    """The framebuffer rectangle (origin bottom-left) covering spheres (N, 3) of radii
    (N,) (file units) seen by ``camera`` in a ``size`` = (W, H) view, clipped to it; None
    when a sphere reaches behind the near plane (then nothing safe can be said) or there
    is nothing to cover."""
    w, h = size
    if centres.shape[0] == 0:
        return None
    px, depth = camera.project(centres, w, h)
    if not np.all(depth - radii > camera.near) or not np.all(np.isfinite(px)):
        return None
    scale = h / (2.0 * math.tan(camera.fov_y / 2.0))
    rpx = radii * scale / (depth - radii) + MARGIN_PX
    x0 = float(np.min(px[:, 0] - rpx))
    x1 = float(np.max(px[:, 0] + rpx))
    top = float(np.min(px[:, 1] - rpx))
    bottom = float(np.max(px[:, 1] + rpx))
    rect = (
        max(0, int(math.floor(x0))),
        max(0, int(math.floor(h - bottom))),
        min(w, int(math.ceil(x1))),
        min(h, int(math.ceil(h - top))),
    )
    return rect if rect[0] < rect[2] and rect[1] < rect[3] else (0, 0, 0, 0)


def union(a: Rect | None, b: Rect | None) -> Rect | None:
    if a is None or a[0] >= a[2] or a[1] >= a[3]:
        return b
    if b is None or b[0] >= b[2] or b[1] >= b[3]:
        return a
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def clip(r: Rect, width: int, height: int) -> Rect:
    x0, y0 = max(0, r[0]), max(0, r[1])
    x1, y1 = min(width, r[2]), min(height, r[3])
    return (x0, y0, max(x0, x1), max(y0, y1))


def area(r: Rect | None) -> int:
    return 0 if r is None else max(0, r[2] - r[0]) * max(0, r[3] - r[1])


class CachedSceneView:
    """Draws a scene behind a window's GUI through a cache (see the module docstring)."""

    def __init__(
        self, ctx: moderngl.Context, renderer: SceneRenderer, interactive_scale: float = 0.5
    ) -> None:
        self.ctx = ctx
        self.renderer = renderer
        self.interactive_scale = float(interactive_scale)
        #: the screen holds what was put on it last frame (set by the window's owner)
        self.screen_keeps_content = False
        self.program = load_program(ctx, "present.vert", "present.frag")
        self.vao = ctx.vertex_array(self.program, [])
        self._targets: dict[tuple[int, int], tuple[moderngl.Texture, moderngl.Framebuffer]] = {}
        self._key = None
        self._view_key = None
        self._shown: tuple[int, int] | None = None
        self._full: tuple[int, int] | None = None
        self._items: np.ndarray | None = None  # the shown image's content items
        self._screen_valid = False  # the screen shows the cached image (where visible)
        self.draws = 0
        self.low_draws = 0
        self.partial_draws = 0
        #: rectangles and pixels put on screen by the last draw()
        self.presented_rects: list[Rect] = []
        self.presented_pixels = 0

    def _target(self, size: tuple[int, int]):
        t = self._targets.get(size)
        if t is None:
            tex = self.ctx.texture(size, 4)
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            if self._full is not None and size == self._full:
                # texels map 1:1 onto pixels: nearest gives the same image, cheaper
                tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.repeat_x = tex.repeat_y = False
            fbo = self.ctx.framebuffer(
                color_attachments=[tex], depth_attachment=self.ctx.depth_renderbuffer(size)
            )
            t = self._targets[size] = (tex, fbo)
        return t

    def draw(
        self,
        key,
        build_scene: Callable[[], Scene],
        camera: OrbitCamera,
        size: tuple[int, int],
        destination: moderngl.Framebuffer | None = None,
        visible_width: int | None = None,
        view_key=None,
        covered: Sequence[Rect] = (),
    ) -> None:
        """Put the scene on ``destination`` (default: the screen) at ``size`` = (W, H)
        pixels. ``key`` is any value that changes when the picture does; ``build_scene()``
        makes the :class:`Scene` only when a draw is needed. ``visible_width``: only the
        left part of that width is put on screen (an opaque panel covers the rest).

        ``view_key``: the part of ``key`` that changes the whole picture (camera, size);
        when only the rest of ``key`` changes, just the content's rectangle is redrawn
        (None: every change redraws everything). ``covered``: rectangles (x0, y0, x1,
        y1), origin bottom-left, that GUI windows drew over the scene in the last frame.
        """
        w, h = size
        full = self._full = (w, h)
        vis = int(visible_width) if visible_width is not None and 0 < visible_width < w else w
        s = self.interactive_scale
        low = (max(1, int(w * s)), max(1, int(h * s)))
        self._drop_targets_but(full, low)
        whole = (0, 0, vis, h)
        drawn: Rect | None = None  # what changed in the shown image (screen pixels)
        if key != self._key or self._shown != full:
            view = (view_key, w, h, vis) if view_key is not None else None
            drawn = self._update(key, build_scene(), camera, view, (full, low, vis))
        if self.screen_keeps_content and self._screen_valid and drawn != whole:
            rects = [clip(r, vis, h) for r in covered]
            if drawn is not None:
                rects.append(drawn)
            rects = [r for r in rects if area(r) > 0]
        else:
            rects = [whole]
        self.presented_rects = _merge(rects)
        self.presented_pixels = self.present(destination, size, self.presented_rects)
        self._screen_valid = True

    def _drop_targets_but(self, *sizes) -> None:
        for old in [k for k in self._targets if k not in sizes]:
            tex, fbo = self._targets.pop(old)  # the window was resized
            fbo.release()
            tex.release()
            if self._shown == old:
                self._shown = None

    def _update(self, key, scene: Scene, camera: OrbitCamera, view, sizes) -> Rect | None:
        """Bring the cached image up to date with ``scene``; the screen rectangle that
        changed (None: nothing visible did)."""
        full, low, vis = sizes
        w, h = full
        changed = key != self._key
        layout = (view, self.renderer.layout_key(scene)) if view is not None else None
        items = self.renderer.content_items(scene) if layout is not None else None
        view_changed = layout is None or layout != self._view_key
        rect = None  # screen rectangle of the changed content, when it can be told
        if changed and not view_changed and self._items is not None:
            rect = self._changed_rect(self._items, items, camera, full)
            rect = clip(rect, vis, h) if rect is not None else None
        big = rect is not None and area(rect) > PARTIAL_MAX_FRACTION * vis * h
        if rect is not None and area(rect) == 0:
            drawn = None  # nothing visible changed (e.g. the pose of a hidden bone)
        elif rect is not None and not big and self._shown == low and low != full:
            # content moving under a still camera: redraw its part of the low image
            drawn = self._redraw_low(scene, camera, rect, full, low, vis)
        elif rect is not None and area(rect) <= FULL_PARTIAL_MAX_FRACTION * vis * h:
            # a small change (a highlight, a nudge of the ball): at full resolution
            _, fbo = self._target(full)
            x0, y0, x1, y1 = rect
            self.renderer.render(
                scene, camera, (0, 0, w, h), fbo, region=(x0, y0, x1 - x0, y1 - y0)
            )
            self.partial_draws += 1
            drawn = rect
        else:
            drawn = self._redraw_all(scene, camera, changed and self._key is not None, sizes)
        self.draws += 1
        self._key = key
        self._view_key = layout
        self._items = items
        return drawn

    def _redraw_all(self, scene: Scene, camera: OrbitCamera, moving: bool, sizes) -> Rect:
        """The whole visible image again: at low resolution while it changes every frame
        (an orbit, a drag, playback), once more at full resolution when it holds still."""
        full, low, vis = sizes
        want = low if (self.interactive_scale < 1.0 and moving) else full
        _, fbo = self._target(want)
        cols = min(want[0], int(vis * want[0] / full[0]) + 2)
        # the part under the panel is never shown: not drawn either
        self.renderer.render(
            scene,
            camera,
            viewport=(0, 0, *want),
            framebuffer=fbo,
            region=(0, 0, cols, want[1]) if cols < want[0] else None,
        )
        self._shown = want
        self.low_draws += want != full
        return (0, 0, vis, full[1])

    def present(
        self,
        destination: moderngl.Framebuffer | None,
        size: tuple[int, int],
        rects: Sequence[Rect] | None = None,
    ) -> int:
        """Put the cached image on ``destination`` (default: the screen) of ``size`` =
        (W, H) pixels, inside ``rects`` (default: everywhere; :meth:`draw` passes them
        merged). Returns the pixels put."""
        w, h = size
        if self._shown is None:
            return 0
        tex, _ = self._target(self._shown)
        ctx = self.ctx
        (destination if destination is not None else ctx.screen).use()
        ctx.viewport = (0, 0, w, h)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        tex.use(0)
        self.program["u_image"].value = 0
        n = 0
        for x0, y0, x1, y1 in rects if rects is not None else [(0, 0, w, h)]:
            ctx.scissor = (x0, y0, x1 - x0, y1 - y0)
            self.vao.render(moderngl.TRIANGLES, vertices=3)
            n += (x1 - x0) * (y1 - y0)
        ctx.scissor = None
        return n

    def _redraw_low(self, scene: Scene, camera: OrbitCamera, rect: Rect, full, low, vis) -> Rect:
        """Redraw the low-resolution image where the screen rectangle ``rect`` changed;
        returns the screen rectangle whose (filtered) pixels that touches."""
        (w, h), (lw, lh) = full, low
        fx, fy = lw / w, lh / h
        # one texel more on each side: bilinear filtering reads neighbours
        lx0 = max(0, int(math.floor(rect[0] * fx)) - 1)
        ly0 = max(0, int(math.floor(rect[1] * fy)) - 1)
        lx1 = min(lw, int(math.ceil(rect[2] * fx)) + 1)
        ly1 = min(lh, int(math.ceil(rect[3] * fy)) + 1)
        _, fbo = self._target(low)
        self.renderer.render(
            scene, camera, (0, 0, lw, lh), fbo, region=(lx0, ly0, lx1 - lx0, ly1 - ly0)
        )
        self.partial_draws += 1
        self.low_draws += 1
        return clip(
            (
                int(math.floor(lx0 / fx)) - 1,
                int(math.floor(ly0 / fy)) - 1,
                int(math.ceil(lx1 / fx)) + 1,
                int(math.ceil(ly1 / fy)) + 1,
            ),
            vis,
            h,
        )

    @staticmethod
    def _changed_rect(old: np.ndarray, new: np.ndarray, camera: OrbitCamera, size) -> Rect | None:
        """Screen rectangle of the content items (rows of ``SceneRenderer.content_items``)
        that differ between ``old`` and ``new``, where they were and where they are;
        (0, 0, 0, 0) when none differ, None when that cannot be told."""
        if old.shape != new.shape:
            return None
        diff = np.any(old != new, axis=1)
        if not diff.any():
            return (0, 0, 0, 0)
        rows = np.concatenate([old[diff], new[diff]])
        centres = np.concatenate([rows[:, 0:3], rows[:, 3:6]])
        radii = np.concatenate([rows[:, 6], rows[:, 6]])
        return screen_rect(camera, centres, radii, size)

    @property
    def screen_valid(self) -> bool:
        """The screen shows the cached image (where visible) as of the last draw."""
        return self._screen_valid

    def repaint_all(self) -> None:
        """Put the whole view on screen at the next draw (the screen was drawn over)."""
        self._screen_valid = False

    def invalidate(self) -> None:
        """Forget the cached image (the next draw renders and shows everything)."""
        self._key = None
        self._view_key = None
        self._shown = None
        self._items = None
        self._screen_valid = False

    def release(self) -> None:
        for tex, fbo in self._targets.values():
            fbo.release()
            tex.release()
        self._targets.clear()
        self.vao.release()
        self.program.release()


def _merge(rects: list[Rect]) -> list[Rect]:
    """Overlapping rectangles merged into their bounding box where that adds few pixels
    (fewer draws); others, such as a thin strip across a wide one, stay apart (a pixel
    put on screen twice costs little, a bounding box of the whole view a lot)."""
    out: list[Rect] = []
    for r in rects:
        merged = True
        while merged:
            merged = False
            for i, o in enumerate(out):
                if r[0] < o[2] and o[0] < r[2] and r[1] < o[3] and o[1] < r[3]:
                    u = union(r, o)
                    if area(u) <= 1.25 * (area(r) + area(o)):
                        out.pop(i)
                        r = u
                        merged = True
                        break
        out.append(r)
    return out

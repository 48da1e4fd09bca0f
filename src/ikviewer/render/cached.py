"""A cached, resolution-adaptive scene image for a window.

On llvmpipe every pixel costs, so the window does not redraw an unchanged scene: it keeps
the last image in a texture and puts it on screen with one full-screen triangle (cheaper
there than a framebuffer blit). While the scene changes every frame (a drag, playback)
it is drawn at ``interactive_scale`` of the window's resolution and filtered up; once it
holds still for a frame it is drawn once more at full resolution. A full-resolution image
is put on screen unfiltered (nearest texel: the same pixels, at two thirds of the cost of
bilinear filtering there), and only the part of the window an opaque panel leaves visible
is drawn at all.
"""

from __future__ import annotations

import moderngl

from ..core.camera import OrbitCamera
from .renderer import SceneRenderer
from .resources import load_program
from .scene import Scene


class CachedSceneView:
    """Draws a scene behind a window's GUI through a cache (see the module docstring)."""

    def __init__(
        self, ctx: moderngl.Context, renderer: SceneRenderer, interactive_scale: float = 0.5
    ) -> None:
        self.ctx = ctx
        self.renderer = renderer
        self.interactive_scale = float(interactive_scale)
        self.program = load_program(ctx, "present.vert", "present.frag")
        self.vao = ctx.vertex_array(self.program, [])
        self._targets: dict[tuple[int, int], tuple[moderngl.Texture, moderngl.Framebuffer]] = {}
        self._key = None
        self._shown: tuple[int, int] | None = None
        self._full: tuple[int, int] | None = None
        self.draws = 0
        self.low_draws = 0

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
        build_scene,
        camera: OrbitCamera,
        size: tuple[int, int],
        destination: moderngl.Framebuffer | None = None,
        visible_width: int | None = None,
    ) -> None:
        """Put the scene on ``destination`` (default: the screen) at ``size`` = (W, H)
        pixels. ``key`` is any value that changes when the picture does; ``build_scene()``
        makes the :class:`Scene` only when a draw is needed. ``visible_width``: only the
        left part of that width is put on screen (an opaque panel covers the rest)."""
        w, h = size
        full = self._full = (w, h)
        s = self.interactive_scale
        low = (max(1, int(w * s)), max(1, int(h * s)))
        for old in [k for k in self._targets if k not in (full, low)]:
            tex, fbo = self._targets.pop(old)  # the window was resized
            fbo.release()
            tex.release()
            if self._shown == old:
                self._shown = None
        changed = key != self._key
        if changed:
            want = low if (s < 1.0 and self._key is not None) else full
        else:
            want = full
        if changed or self._shown != want:
            scene: Scene = build_scene()
            tex, fbo = self._target(want)
            if visible_width is not None and 0 < visible_width < w:
                # the part under the panel is never shown: not drawn either
                cols = min(want[0], int(visible_width * want[0] / w) + 2)
                fbo.scissor = (0, 0, cols, want[1])
            try:
                self.renderer.render(scene, camera, viewport=(0, 0, *want), framebuffer=fbo)
            finally:
                fbo.scissor = None
            self._key = key
            self._shown = want
            self.draws += 1
            self.low_draws += want != full
        tex, _ = self._target(self._shown)
        ctx = self.ctx
        (destination if destination is not None else ctx.screen).use()
        ctx.viewport = (0, 0, w, h)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        tex.use(0)
        self.program["u_image"].value = 0
        if visible_width is not None and 0 < visible_width < w:
            ctx.scissor = (0, 0, int(visible_width), h)
        self.vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.scissor = None

    def invalidate(self) -> None:
        """Forget the cached image (the next draw renders at full resolution)."""
        self._key = None
        self._shown = None

    def release(self) -> None:
        for tex, fbo in self._targets.values():
            fbo.release()
            tex.release()
        self._targets.clear()
        self.vao.release()
        self.program.release()

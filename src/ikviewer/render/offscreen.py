"""Offscreen rendering on a standalone EGL context (no window, no X) and PNG output."""

from __future__ import annotations

import io
from pathlib import Path

import moderngl
import numpy as np

from ..core.camera import OrbitCamera
from ..core.files import write_atomic
from ..errors import IkViewerError, InputError
from .renderer import SceneRenderer
from .scene import Scene

_CTX: moderngl.Context | None = None
_TARGETS: dict[tuple[int, int, int], OffscreenTarget] = {}


def egl_context() -> moderngl.Context:
    """The process-wide standalone EGL context (GL 3.3 core), created on first use."""
    global _CTX
    if _CTX is None:
        try:
            _CTX = moderngl.create_standalone_context(backend="egl", require=330)
        except Exception as exc:  # glcontext raises plain Exceptions
            raise IkViewerError(f"cannot create an EGL OpenGL context: {exc}") from exc
    else:
        # current on this thread again, even after a window's GL context was used here
        # (kept current: no matching __exit__, which would un-bind it)
        _CTX.__enter__()
    return _CTX


class OffscreenTarget:
    """A renderer drawing into its own colour + depth framebuffer of ``size`` = (W, H)
    pixels; ``samples`` > 0 renders multisampled and resolves on :meth:`read`."""

    def __init__(
        self, ctx: moderngl.Context, size: tuple[int, int] = (1280, 720), samples: int = 0
    ) -> None:
        w, h = int(size[0]), int(size[1])
        if w <= 0 or h <= 0:
            raise InputError(f"size must be positive, got {size!r}")
        self.ctx, self.size, self.samples = ctx, (w, h), int(samples)
        self.renderer = SceneRenderer(ctx)
        self.fbo = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer((w, h), 4, samples=self.samples)],
            depth_attachment=ctx.depth_renderbuffer((w, h), samples=self.samples),
        )
        self.resolve = None
        if self.samples:
            self.resolve = ctx.framebuffer(color_attachments=[ctx.renderbuffer((w, h), 4)])

    def render(self, scene: Scene, camera: OrbitCamera) -> None:
        """Draw one frame (no readback)."""
        self.renderer.render(scene, camera, viewport=(0, 0, *self.size), framebuffer=self.fbo)

    def release(self) -> None:
        """Free the framebuffers and the renderer's GL objects."""
        self.renderer.release()
        self.fbo.release()
        if self.resolve is not None:
            self.resolve.release()

    def read(self) -> np.ndarray:
        """The last frame as (H, W, 3) uint8 sRGB, row 0 at the top."""
        src = self.fbo
        if self.resolve is not None:
            self.ctx.copy_framebuffer(self.resolve, self.fbo)
            src = self.resolve
        w, h = self.size
        data = src.read(viewport=(0, 0, w, h), components=3, alignment=1)
        return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3)[::-1].copy()


def render_offscreen(
    scene: Scene, camera: OrbitCamera, size: tuple[int, int] = (1280, 720), samples: int = 0
) -> np.ndarray:
    """Render ``scene`` seen by ``camera`` into an (H, W, 3) uint8 array (row 0 at the
    top), ``size`` = (W, H) pixels, on the cached EGL context."""
    ctx = egl_context()
    key = (int(size[0]), int(size[1]), int(samples))
    target = _TARGETS.get(key)
    if target is None:
        target = _TARGETS[key] = OffscreenTarget(ctx, key[:2], key[2])
    target.render(scene, camera)
    return target.read()


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an (H, W, 3) or (H, W, 4) uint8 image as PNG; returns the path."""
    from PIL import Image

    arr = np.asarray(image)
    if arr.dtype != np.uint8 or arr.ndim != 3 or arr.shape[2] not in (3, 4):
        raise InputError(f"image must be (H, W, 3|4) uint8, got {arr.shape} {arr.dtype}")
    path = Path(path)
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG")
    write_atomic(path, buf.getvalue())  # no half-written PNG; the folder must exist
    return path

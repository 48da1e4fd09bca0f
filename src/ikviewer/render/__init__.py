"""moderngl rendering of the IK scene: :class:`SceneRenderer` for any context (a window's
or offscreen), :func:`render_offscreen` / :func:`save_png` for images without a display."""

from .offscreen import OffscreenTarget, egl_context, render_offscreen, save_png
from .renderer import SceneRenderer
from .resources import load_program, load_shader, shader_dir
from .scene import DEFAULT_COLORS, Scene

__all__ = [
    "DEFAULT_COLORS",
    "OffscreenTarget",
    "Scene",
    "SceneRenderer",
    "egl_context",
    "load_program",
    "load_shader",
    "render_offscreen",
    "save_png",
    "shader_dir",
]

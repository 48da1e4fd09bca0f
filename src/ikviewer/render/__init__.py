"""moderngl rendering of the IK scene: :class:`SceneRenderer` for any context (a window's
or offscreen), :func:`render_offscreen` / :func:`save_png` for images without a display.

The names are loaded on first use, so ``ikviewer.render.scene`` (the GL-free scene
description) imports without moderngl.
"""

from __future__ import annotations

import importlib

_WHERE = {
    "OffscreenTarget": "offscreen",
    "egl_context": "offscreen",
    "render_offscreen": "offscreen",
    "save_png": "offscreen",
    "SceneRenderer": "renderer",
    "load_program": "resources",
    "load_shader": "resources",
    "shader_dir": "resources",
    "DEFAULT_COLORS": "scene",
    "Scene": "scene",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    globals()[name] = value
    return value

"""Where the GLSL shaders are: one lookup for wheel and editable installs."""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

from ..errors import IkViewerError


def shader_dir() -> Path:
    """The directory holding the ``*.vert`` / ``*.frag`` files.

    Looked up in order: ``ikviewer/_data/shaders`` inside the installed package (wheels
    copy the repository's ``shaders/`` there), then the repository's top-level
    ``shaders/`` folder (editable installs and source checkouts).
    """
    import ikviewer

    candidates = [
        Path(ikviewer.__file__).resolve().parent / "_data" / "shaders",
        Path(__file__).resolve().parents[3] / "shaders",
    ]
    for c in candidates:
        if (c / "lighting.glsl").is_file():
            return c
    raise IkViewerError(
        "GLSL shaders not found; looked in: " + ", ".join(str(c) for c in candidates)
    )


_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.MULTILINE)


@cache
def load_shader(name: str) -> str:
    """Source text of shader file ``name`` (e.g. ``"impostor.frag"``), with each
    ``#include "file"`` line replaced by that file's text (recursively)."""
    path = shader_dir() / name
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise IkViewerError(f"cannot read shader {path}: {exc}") from exc
    return _INCLUDE.sub(lambda m: load_shader(m.group(1)), text)


def load_program(ctx, vertex: str, fragment: str):
    """A ``moderngl.Program`` from two shader files of :func:`shader_dir`; a compile
    error is raised as :class:`IkViewerError` naming the files."""
    try:
        return ctx.program(vertex_shader=load_shader(vertex), fragment_shader=load_shader(fragment))
    except Exception as exc:  # moderngl.Error
        raise IkViewerError(f"shader program {vertex} + {fragment} failed: {exc}") from exc

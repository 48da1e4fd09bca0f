"""Reading the viewer's own config files so that no file there can stop or stall it.

A config file that is not a small regular text file (a FIFO, a folder, a link to
``/dev/zero``, megabytes of repeated sections, JSON nested 100,000 deep) is renamed
aside to ``NAME.bad`` (``NAME.bad-2``, ... when taken) and the viewer starts on its
defaults, with a one-line notice the window shows.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

from ..core.lexer import read_bytes

#: the largest settings.json read (the real one is a few hundred bytes)
MAX_SETTINGS_BYTES = 64 * 1024
#: the largest imgui.ini used (a real one is a few kB; ImGui takes minutes on megabytes)
MAX_IMGUI_INI_BYTES = 256 * 1024
#: the most ``[section]`` headers an imgui.ini may hold, none twice
MAX_IMGUI_INI_SECTIONS = 500


class BadConfig(Exception):
    """A config file that must be set aside; the message says what is wrong."""


def read_small_text(path: Path, limit: int) -> str | None:
    """The text of ``path`` (UTF-8), or None when there is no such file. Raises
    BadConfig for anything else than a regular file of at most ``limit`` bytes, never
    blocking (the package's one reader, ``core.lexer.read_bytes``)."""
    try:
        data = read_bytes(path, limit)
    except FileNotFoundError:
        return None
    except OSError as exc:
        if exc.errno == errno.ENOENT:
            return None
        why = _WHY.get(exc.errno) or (
            f"is {exc.strerror}" if exc.errno == errno.EFBIG else f"cannot be read ({exc})"
        )
        raise BadConfig(why) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise BadConfig("is not UTF-8 text") from None


_WHY = {errno.EISDIR: "is a folder", errno.EINVAL: "is not a regular file"}


def set_aside(path: Path, why: str) -> str:
    """Rename ``path`` to ``NAME.bad`` (or ``.bad-2``...); returns the notice for the
    window. Where it cannot be renamed, the notice says the file is ignored."""
    for n in range(1, 100):
        dest = path.with_name(path.name + (".bad" if n == 1 else f".bad-{n}"))
        if os.path.lexists(dest):
            continue
        try:
            os.rename(path, dest)
        except OSError:
            break
        return f"{path.name} {why}: set aside as {dest.name}; defaults used"
    return f"{path.name} {why}: ignored; defaults used"


def check_imgui_ini(path: Path) -> tuple[bool, str | None]:
    """(usable, notice): whether ImGui may read and write ``path``, and the notice when
    a bad file was set aside (a missing file is fine: ImGui creates it)."""
    try:
        text = read_small_text(path, MAX_IMGUI_INI_BYTES)
    except BadConfig as exc:
        notice = set_aside(path, str(exc))
        return not os.path.lexists(path), notice
    if text is None:
        return True, None
    headers = [line.strip() for line in text.splitlines() if line.startswith("[")]
    why = None
    if len(headers) > MAX_IMGUI_INI_SECTIONS:
        why = f"has {len(headers)} sections"
    elif len(set(headers)) != len(headers):
        why = "repeats a section"
    if why is None:
        return True, None
    notice = set_aside(path, why)
    return not os.path.lexists(path), notice

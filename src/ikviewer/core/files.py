"""Atomic file writes: a failed save never destroys the old file."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..errors import IkViewerError


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8, LF) to ``path`` through a temporary file in the same folder,
    then rename it over the target. Raises IkViewerError naming the file on failure."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise IkViewerError(f"{path}: cannot write: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise IkViewerError(f"{path}: cannot write: {exc.strerror or exc}") from None
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise

"""The package's error types.

Every error ikviewer raises on purpose derives from :class:`IkViewerError`, so a
caller can catch one type. Parse errors carry the file, the 1-based line number and
a message saying what was expected and what was found; ``str(err)`` prints them as
``file:line: message``.
"""

from __future__ import annotations

from pathlib import Path


class IkViewerError(Exception):
    """Base class of every error ikviewer raises on purpose."""


class ParseError(IkViewerError):
    """A file could not be read. ``path`` and ``line`` (1-based, or None) locate it."""

    def __init__(self, message: str, path: str | Path | None = None, line: int | None = None):
        self.message = message
        self.path = str(path) if path is not None else None
        self.line = line
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = self.path or "<input>"
        if self.line is not None:
            where = f"{where}:{self.line}"
        return f"{where}: {self.message}"


class AsfError(ParseError):
    """A bad ASF skeleton file."""


class AmcError(ParseError):
    """A bad AMC motion file."""


class BvhError(ParseError):
    """A bad BVH motion-capture file."""


class InputError(IkViewerError, ValueError):
    """A bad argument given to the API (an unknown bone, a NaN target, a wrong shape...)."""


class ConstraintsError(ParseError):
    """A bad constraints JSON file (``docs/clip-editing.md``); the message names the field."""


class Cancelled(IkViewerError):
    """A long operation was stopped because its progress callback returned False."""


class RobotError(ParseError):
    """A bad robot description (MJCF or URDF) or mesh; the message names the element."""

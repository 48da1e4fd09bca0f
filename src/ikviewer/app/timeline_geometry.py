"""The clip timeline's decisions as pure functions (no ImGui): frames <-> pixels, which
bar and which part of it the mouse is on, what a drag does to a constraint's range.

Pixels are ImGui's (x right); frame ``f`` covers ``[x_of(f), x_of(f + 1))``, so a bar
over frames ``start..end`` (inclusive) runs from ``x_of(start)`` to ``x_of(end + 1)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: how near (pixels) to a bar's end the mouse must be to resize instead of move it
EDGE_PX = 5.0
#: what part of a bar the mouse is on ("key": one of its keyframes)
PARTS = ("start", "end", "body", "key")


@dataclass(frozen=True)
class Drag:
    """A drag on the timeline: constraint ``index``, the ``part`` pressed, the mouse x at
    the press, the range then, and for a ``"key"`` drag the keyframe's index and frame;
    ``base``: the constraint at the press, ``before``: the undo snapshot then."""

    index: int
    part: str
    x0: float
    start: int
    end: int
    key: int | None = None
    key_frame: int = 0
    base: object = None
    before: object = None


@dataclass(frozen=True)
class FrameAxis:
    """The timeline's horizontal axis: ``n_frames`` frames over pixels ``x0..x1``."""

    x0: float
    x1: float
    n_frames: int

    @property
    def pixels_per_frame(self) -> float:
        return max(self.x1 - self.x0, 1e-9) / max(self.n_frames, 1)

    def x_of(self, frame: float) -> float:
        """Left edge (pixels) of ``frame`` (any real frame number; ``n_frames`` is the
        right end)."""
        return self.x0 + frame * self.pixels_per_frame

    def frame_at(self, x: float) -> int:
        """The frame under pixel ``x`` (clamped to ``0..n_frames - 1``)."""
        f = math.floor((x - self.x0) / self.pixels_per_frame)
        return int(min(max(f, 0), max(self.n_frames - 1, 0)))

    def frames_moved(self, dx: float) -> int:
        """Whole frames a mouse move of ``dx`` pixels stands for (rounded)."""
        return int(round(dx / self.pixels_per_frame))

    def bar(self, start: int, end: int) -> tuple[float, float]:
        """(left, right) pixels of a bar over frames ``start..end`` inclusive."""
        return self.x_of(start), self.x_of(end + 1)


def hit_bar(axis: FrameAxis, start: int, end: int, x: float, edge: float = EDGE_PX) -> str | None:
    """Which part of the bar over ``start..end`` pixel ``x`` is on: ``"start"`` or
    ``"end"`` within ``edge`` pixels of that end (the nearer, on a narrow bar), else
    ``"body"`` inside it, None outside. (The row is the caller's test.)"""
    left, right = axis.bar(start, end)
    if x < left - edge or x > right + edge:
        return None
    d_left, d_right = abs(x - left), abs(x - right)
    if min(d_left, d_right) <= edge:
        return "start" if d_left < d_right else "end"
    return "body" if left <= x <= right else None


def row_at(y: float, top: float, row_height: float, n_rows: int) -> int | None:
    """The row (0 at the top) under pixel ``y``, None outside the ``n_rows`` rows."""
    if row_height <= 0 or y < top:
        return None
    r = int((y - top) // row_height)
    return r if r < n_rows else None


def shown_rows(n_rows: int, first: int, visible: int) -> range:
    """The rows a timeline ``visible`` rows tall shows when scrolled to ``first``: always
    a full window of rows when there are that many (``first`` is clamped)."""
    first = max(0, min(first, n_rows - visible))
    return range(first, min(n_rows, first + visible))


def dragged_range(start: int, end: int, part: str, frames: int, n_frames: int) -> tuple[int, int]:
    """The range ``start..end`` after dragging ``part`` by ``frames`` (whole frames): the
    body moves the range (its length kept, inside ``0..n_frames - 1``); an end moves only
    that end, never past the other (a range is at least one frame)."""
    last = max(n_frames - 1, 0)
    if part == "body":
        shift = min(max(frames, -start), last - end)
        return start + shift, end + shift
    if part == "start":
        return min(max(start + frames, 0), end), end
    if part == "end":
        return start, max(min(end + frames, last), start)
    raise ValueError(f"part must be one of {', '.join(PARTS)}, got {part!r}")


def ramp_polygon(
    axis: FrameAxis, start: int, end: int, blend_in: int, blend_out: int, y0: float, y1: float
) -> list[tuple[float, float]]:
    """The outline of a constraint's weight on the timeline (a trapezoid): full height
    (``y0`` top) over ``start..end``, sloping to the bottom (``y1``) over the blends."""
    left, right = axis.bar(start, end)
    return [
        (axis.x_of(start - blend_in), y1),
        (left, y0),
        (right, y0),
        (axis.x_of(end + 1 + blend_out), y1),
    ]


def hit_key(axis: FrameAxis, key_frames, x: float, edge: float = EDGE_PX) -> int | None:
    """Index of the keyframe (drawn at the middle of its frame) within ``edge`` pixels
    of ``x``, the nearest one; None when there is none."""
    best, best_d = None, edge
    for i, f in enumerate(key_frames):
        d = abs(axis.x_of(f + 0.5) - x)
        if d <= best_d:
            best, best_d = i, d
    return best


def dragged_key(key_frames, i: int, frame: int, start: int, end: int) -> int:
    """Where keyframe ``i`` of ``key_frames`` (sorted) goes when dragged to ``frame``:
    inside the range ``start..end`` and between its neighbours (keys keep their order
    and never share a frame)."""
    lo = max(start, key_frames[i - 1] + 1) if i > 0 else start
    hi = min(end, key_frames[i + 1] - 1) if i + 1 < len(key_frames) else end
    return int(min(max(frame, lo), hi))

"""Foot contacts: when a foot or toe bone's end point rests on the ground.

For each bone, the point is its end point (``fk.ends``); the up axis is world Y (the ASF
convention). ``H`` is the skeleton's rest height (:meth:`Skeleton.height`). The clip's
ground for a point is the 5th percentile of its height over the clip (the level it
comes down to when planted; a point's own offset above the floor, like the ankle's,
cancels out). A contact starts on a frame where the point is at most ``height_on * H``
above that ground and moves at most ``speed_on * H`` per second, and lasts while it
stays below ``height_off * H`` and ``speed_off * H`` per second (hysteresis: on and off
thresholds differ, so noise at a threshold does not flicker). Contacts shorter than
``min_duration`` seconds are dropped; gaps shorter than ``max_gap`` seconds between two
contacts of one bone are closed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ..skeleton import Skeleton

#: the bones whose contacts ``cleanup feet`` looks for by default
DEFAULT_FEET = ("lfoot", "ltoes", "rfoot", "rtoes")


@dataclass(frozen=True)
class ContactThresholds:
    """Contact detection thresholds; heights in skeleton heights, speeds in skeleton
    heights per second, durations in seconds (see the module docstring)."""

    height_on: float = 0.02
    height_off: float = 0.03
    speed_on: float = 0.15
    speed_off: float = 0.25
    min_duration: float = 0.1
    max_gap: float = 0.05
    ground_percentile: float = 5.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) or v < 0:
                raise InputError(f"contact threshold {f.name} must be a number >= 0, got {v!r}")
        if self.height_off < self.height_on or self.speed_off < self.speed_on:
            raise InputError("the 'off' thresholds must not be below the 'on' thresholds")
        if self.ground_percentile > 100:
            raise InputError("ground_percentile must be in [0, 100]")


@dataclass(frozen=True)
class Contact:
    """One contact: ``bone`` name, frames ``start..end`` (0-based, inclusive)."""

    bone: str
    start: int
    end: int

    @property
    def n_frames(self) -> int:
        return self.end - self.start + 1

    def as_dict(self) -> dict:
        return {"bone": self.bone, "start": self.start, "end": self.end}


def default_feet(skeleton: Skeleton) -> tuple[str, ...]:
    """The bones of :data:`DEFAULT_FEET` this skeleton has (names as in the file)."""
    out = []
    for name in DEFAULT_FEET:
        try:
            out.append(skeleton.names[skeleton.bone_index(name)])
        except InputError:
            continue
    return tuple(out)


def point_speed(points: np.ndarray, frame_rate: float) -> np.ndarray:
    """(F,) speed of (F, 3) points, length units per second (central differences)."""
    if points.shape[0] < 2:
        return np.zeros(points.shape[0])
    return np.linalg.norm(np.gradient(points, axis=0), axis=1) * frame_rate


def contact_signals(
    skeleton: Skeleton,
    ends: np.ndarray,
    bone: str,
    frame_rate: float,
    thresholds: ContactThresholds | None = None,
):
    """(height above the clip's ground, speed) of ``bone``'s end point, each (F,), in
    skeleton heights and skeleton heights per second (``ends``: (F, B, 3) FK end points)."""
    t = thresholds or ContactThresholds()
    h = max(skeleton.height(), 1e-12)
    p = ends[:, skeleton.bone_index(bone)]
    y = p[:, 1]
    ground = percentile(y, t.ground_percentile)
    return (y - ground) / h, point_speed(p, frame_rate) / h


def percentile(values: np.ndarray, q: float) -> float:
    """``np.percentile(values, q)`` of (F,) values, its default linear method to the same
    bits, NaN if any value is NaN or there are none; without importing ``numpy.ma``,
    which ``np.percentile`` does (10-13 ms of a one-shot ``edit``)."""
    n = values.shape[0]
    if n == 0 or np.isnan(values).any():
        return math.nan
    x = (n - 1) * (q / 100.0)
    # numpy's steps: partition at the first, last and neighbouring places (the same
    # places, so that equal values such as 0.0 and -0.0 land where numpy puts them),
    # "index -1" twice past the end, then its two-sided interpolation
    lo = -1 if x >= n - 1 else int(math.floor(x))
    hi = -1 if lo == -1 else lo + 1
    part = np.partition(values, sorted({0, -1, lo, hi}))  # np.unique would import numpy.ma
    a, b, t = part[lo], part[hi], x - lo
    d = b - a
    return float(b - d * (1.0 - t)) if t >= 0.5 else float(a + d * t)


def detect_contacts(
    skeleton: Skeleton,
    ends: np.ndarray,
    bones: Sequence[str],
    frame_rate: float,
    thresholds: ContactThresholds | None = None,
) -> list[Contact]:
    """Contacts of every bone in ``bones``, sorted by bone order then start frame.
    ``ends``: (F, B, 3) FK end points of the clip."""
    t = thresholds or ContactThresholds()
    out: list[Contact] = []
    for name in bones:
        name = skeleton.names[skeleton.bone_index(name)]
        height, speed = contact_signals(skeleton, ends, name, frame_rate, t)
        on = _hysteresis(height, speed, t)
        runs = _runs(on)
        runs = _close_gaps(runs, int(round(t.max_gap * frame_rate)))
        keep = int(np.ceil(t.min_duration * frame_rate))
        out.extend(Contact(name, a, b) for a, b in runs if b - a + 1 >= max(keep, 1))
    return out


def _hysteresis(height: np.ndarray, speed: np.ndarray, t: ContactThresholds) -> np.ndarray:
    start_ok = (height <= t.height_on) & (speed <= t.speed_on)
    stay_ok = (height <= t.height_off) & (speed <= t.speed_off)
    on = np.zeros(height.size, dtype=bool)
    state = False
    for f in range(height.size):
        state = bool(stay_ok[f]) if state else bool(start_ok[f])
        on[f] = state
    return on


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    m = np.concatenate([[False], mask, [False]]).astype(np.int8)
    d = np.diff(m)
    starts = np.nonzero(d == 1)[0]
    ends = np.nonzero(d == -1)[0] - 1
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def _close_gaps(runs: list[tuple[int, int]], gap: int) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    for a, b in runs:
        if out and a - out[-1][1] - 1 <= gap:
            out[-1] = (out[-1][0], b)
        else:
            out.append((a, b))
    return out


def contact_slide(ends: np.ndarray, skeleton: Skeleton, contacts: Sequence[Contact]) -> list[float]:
    """Per contact, the largest distance of the bone's end point from its mean position
    over the contact's frames (file length units). ``ends``: (F, B, 3)."""
    out = []
    for c in contacts:
        p = ends[c.start : c.end + 1, skeleton.bone_index(c.bone)]
        out.append(float(np.linalg.norm(p - p.mean(axis=0), axis=1).max()))
    return out

"""Constraints over time: what a bone must hold over a frame range, and how strongly.

A :class:`Constraint` names a bone, ``kind`` (``"pin"``: must be met; ``"goal"``: met as
far as the pins allow), an inclusive 0-based frame range ``start..end``, blend lengths
in frames, and what it holds (``hold``):

- ``"fixed"``: one world position of the bone's end point (and, with ``orient``, one
  world orientation of the bone); ``None`` means where the source motion has the bone at
  ``start``;
- ``"keyframes"``: :class:`Key` s (frame, position, optional orientation), interpolated
  smoothly (Catmull-Rom positions, eased slerp orientations), held constant before the
  first and after the last key;
- ``"follow"``: the source motion's own path plus ``offset`` (the orientation follows).

The weight :func:`constraint_weights` is 1 over the range and ramps to 0 over
``blend_in`` frames before it and ``blend_out`` frames after it (smoothstep, so the
change starts and ends with zero slope). Positions are file length units; orientations
are (3, 3) world rotation matrices (the bone's ``G``, see ``docs/conventions.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ..rotations import exp_rotation, log_rotation

KINDS = ("pin", "goal")
HOLDS = ("fixed", "keyframes", "follow")


@dataclass(frozen=True)
class Key:
    """A keyframe: ``frame`` (0-based), ``position`` (3,) and optional ``orientation`` (3, 3)."""

    frame: int
    position: np.ndarray
    orientation: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vec3(self.position, "key position"))
        if self.orientation is not None:
            object.__setattr__(self, "orientation", _rot(self.orientation, "key orientation"))


@dataclass(frozen=True)
class Constraint:
    """One constraint; see the module docstring. ``end`` is inclusive."""

    bone: str
    start: int
    end: int
    kind: str = "pin"
    blend_in: int = 0
    blend_out: int = 0
    hold: str = "fixed"
    orient: bool = False
    position: np.ndarray | None = None
    orientation: np.ndarray | None = None
    keys: tuple[Key, ...] = ()
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError(
                f"constraint kind must be one of {', '.join(KINDS)}, got {self.kind!r}"
            )
        if self.hold not in HOLDS:
            raise InputError(f"hold must be one of {', '.join(HOLDS)}, got {self.hold!r}")
        for name in ("start", "end", "blend_in", "blend_out"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 0:
                raise InputError(f"{name} must be an integer >= 0, got {v!r}")
        if self.end < self.start:
            raise InputError(f"end ({self.end}) must not be before start ({self.start})")
        if self.position is not None:
            object.__setattr__(self, "position", _vec3(self.position, "position"))
        if self.orientation is not None:
            object.__setattr__(self, "orientation", _rot(self.orientation, "orientation"))
        object.__setattr__(self, "offset", _vec3(self.offset, "offset"))
        keys = tuple(sorted(self.keys, key=lambda k: k.frame))
        object.__setattr__(self, "keys", keys)
        if self.hold == "keyframes" and not keys:
            raise InputError("a 'keyframes' constraint needs at least one key")
        if len({k.frame for k in keys}) != len(keys):
            raise InputError("two keys on the same frame")

    @property
    def first(self) -> int:
        """First frame with a weight above 0."""
        return max(0, self.start - self.blend_in)

    def last(self, n_frames: int) -> int:
        """Last frame with a weight above 0 in a clip of ``n_frames``."""
        return min(n_frames - 1, self.end + self.blend_out)

    @property
    def holds_orientation(self) -> bool:
        if self.hold == "keyframes":
            return all(k.orientation is not None for k in self.keys)
        return self.orient or self.orientation is not None


def smoothstep(t: np.ndarray) -> np.ndarray:
    """3 t^2 - 2 t^3 on [0, 1] (0 below, 1 above): zero slope at both ends."""
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def constraint_weights(c: Constraint, n_frames: int) -> np.ndarray:
    """(F,) weight of ``c`` at every frame: 1 over start..end, smoothstep ramps over the
    blends (the frame just outside a blend is the first with weight 0), 0 elsewhere."""
    f = np.arange(n_frames, dtype=np.float64)
    w = np.zeros(n_frames)
    inside = (f >= c.start) & (f <= c.end)
    w[inside] = 1.0
    if c.blend_in:
        m = (f < c.start) & (f >= c.start - c.blend_in)
        w[m] = smoothstep((f[m] - (c.start - c.blend_in - 1)) / (c.blend_in + 1))
    if c.blend_out:
        m = (f > c.end) & (f <= c.end + c.blend_out)
        w[m] = smoothstep(((c.end + c.blend_out + 1) - f[m]) / (c.blend_out + 1))
    return w


def held_track(c: Constraint, src_pos: np.ndarray, src_rot: np.ndarray):
    """What ``c`` holds at every frame at full weight.

    ``src_pos`` (F, 3) and ``src_rot`` (F, 3, 3) are the source motion's end point and
    world rotation of the bone. Returns positions (F, 3) and rotations (F, 3, 3)."""
    n = src_pos.shape[0]
    s = min(c.start, n - 1)
    if c.hold == "fixed":
        p = c.position if c.position is not None else src_pos[s]
        r = c.orientation if c.orientation is not None else src_rot[s]
        return np.broadcast_to(p, (n, 3)), np.broadcast_to(r, (n, 3, 3))
    if c.hold == "follow":
        return src_pos + c.offset, src_rot
    frames = np.arange(n, dtype=np.float64)
    pos = catmull_rom([k.frame for k in c.keys], np.stack([k.position for k in c.keys]), frames)
    if c.holds_orientation:
        rot = slerp_keys([k.frame for k in c.keys], [k.orientation for k in c.keys], frames)
    else:
        rot = src_rot
    return pos, rot


def catmull_rom(key_frames, key_values: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """(N, 3) Catmull-Rom interpolation (C1) of (K, 3) values at ``key_frames``; constant
    before the first key and after the last."""
    kf = np.asarray(key_frames, dtype=np.float64)
    kv = np.asarray(key_values, dtype=np.float64)
    if kf.size == 1:
        return np.broadcast_to(kv[0], (frames.size, 3)).copy()
    x = np.clip(frames, kf[0], kf[-1])
    i = np.clip(np.searchsorted(kf, x, side="right") - 1, 0, kf.size - 2)
    h = kf[i + 1] - kf[i]
    t = ((x - kf[i]) / h)[:, None]
    # tangents: finite differences over the neighbours (one-sided at the ends), per frame
    slope = np.diff(kv, axis=0) / np.diff(kf)[:, None]
    tan = np.empty_like(kv)
    tan[0], tan[-1] = slope[0], slope[-1]
    tan[1:-1] = (kv[2:] - kv[:-2]) / (kf[2:] - kf[:-2])[:, None]
    t2, t3 = t * t, t * t * t
    return (
        (2 * t3 - 3 * t2 + 1) * kv[i]
        + (t3 - 2 * t2 + t) * h[:, None] * tan[i]
        + (-2 * t3 + 3 * t2) * kv[i + 1]
        + (t3 - t2) * h[:, None] * tan[i + 1]
    )


def slerp_keys(key_frames, key_rots, frames: np.ndarray) -> np.ndarray:
    """(N, 3, 3): between neighbouring keys, the rotation turns about one axis with an
    eased (smoothstep) parameter, so it starts and stops at every key without a jolt."""
    kf = np.asarray(key_frames, dtype=np.float64)
    kr = np.stack(key_rots)
    if kf.size == 1:
        return np.broadcast_to(kr[0], (frames.size, 3, 3)).copy()
    x = np.clip(frames, kf[0], kf[-1])
    i = np.clip(np.searchsorted(kf, x, side="right") - 1, 0, kf.size - 2)
    t = smoothstep((x - kf[i]) / (kf[i + 1] - kf[i]))
    rel = log_rotation(kr[i + 1] @ np.swapaxes(kr[i], -1, -2))
    return exp_rotation(rel * t[:, None]) @ kr[i]


def _vec3(v, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise InputError(f"{name} must be 3 finite numbers, got {np.asarray(v).tolist()}")
    return a


def _rot(m, name: str) -> np.ndarray:
    a = np.asarray(m, dtype=np.float64)
    if (
        a.shape != (3, 3)
        or not np.isfinite(a).all()
        or not np.allclose(a @ a.T, np.eye(3), atol=1e-6)
    ):
        raise InputError(f"{name} must be a (3, 3) rotation matrix")
    return a

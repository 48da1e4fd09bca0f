"""What a full-body solve takes and returns: :class:`Effector`, :class:`EffectorResult`,
:class:`BodyResult`. Positions in file length units, angles in radians, rotations as
(3, 3) world matrices ``G`` (the frame the bone's dofs rotate in)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .rotations import euler_matrix, nearest_rotation
from .solver_constants import MAX_COORDINATE, MAX_WEIGHT

#: the two priorities an effector can have
KINDS: tuple[str, ...] = ("pin", "goal")


@dataclass(frozen=True, eq=False)
class Effector:
    """One bone the solve should place.

    - ``bone``: name (case-insensitive) or index; the point placed is its end point
    - ``position``: (3,) goal for that point, file length units, or ``None``
    - ``orientation``: goal for the bone's world rotation ``G``: a (3, 3) rotation matrix,
      or three angles (rx, ry, rz) in radians meaning ``Rz(rz) @ Ry(ry) @ Rx(rx)``; or
      ``None``
    - ``kind``: ``"pin"`` (held exactly, first priority) or ``"goal"`` (reached as well as
      the pins allow). A pin with neither position nor orientation holds both at their
      start-pose values; a goal needs at least one
    - ``position_weight``, ``orientation_weight``: in [1e-6, 1e6], how much this effector's position
      error (per file unit) and orientation error (per radian x one tenth of the
      skeleton's height) count against the others of its priority

    Checked on construction (InputError); afterwards ``position`` is a (3,) float64 array
    or ``None`` and ``orientation`` a (3, 3) float64 rotation or ``None``.
    """

    bone: str | int
    position: object = None
    orientation: object = None
    kind: str = "goal"
    position_weight: float = 1.0
    orientation_weight: float = 1.0

    def __post_init__(self) -> None:
        what = f"effector on bone {self.bone!r}"
        object.__setattr__(self, "bone", check_bone(self.bone, what))
        if self.kind not in KINDS:
            raise InputError(f"{what}: kind must be 'pin' or 'goal', got {self.kind!r}")
        if self.kind == "goal" and self.position is None and self.orientation is None:
            raise InputError(f"{what}: a goal needs a position or an orientation")
        if self.position is not None:
            object.__setattr__(self, "position", check_position(self.position, what))
        if self.orientation is not None:
            r = check_orientation(self.orientation, f"{what}: orientation")
            object.__setattr__(self, "orientation", r)
        w = check_weight(self.position_weight, f"{what}: position_weight")
        object.__setattr__(self, "position_weight", w)
        w = check_weight(self.orientation_weight, f"{what}: orientation_weight")
        object.__setattr__(self, "orientation_weight", w)

    @classmethod
    def pin(cls, bone: str | int, position=None, orientation=None) -> Effector:
        """A pin (held exactly); with no position and orientation it holds both where
        they are in the start pose."""
        return cls(bone, position, orientation, kind="pin")


@dataclass(eq=False, slots=True)
class EffectorResult:
    """One effector after a solve.

    - ``bone``: the bone's name; ``kind``: ``"pin"`` or ``"goal"``
    - ``target``: (3,) the position goal (a pin's start-pose value), or ``None``
    - ``target_orientation``: (3, 3) the orientation goal, or ``None``
    - ``position``: (3,) the bone's end point now; ``rotation``: (3, 3) its ``G`` now
    - ``error``: distance to ``target`` (file units; 0.0 without a position goal)
    - ``orientation_error``: angle of ``R_goal R^T`` in radians, or ``None``
    - ``status``: ``"converged"`` (within epsilon and angle_epsilon), else the solve's
      ``"unreachable"`` or ``"max_iterations"``
    """

    bone: str
    kind: str
    target: np.ndarray | None
    target_orientation: np.ndarray | None
    position: np.ndarray
    rotation: np.ndarray
    error: float
    orientation_error: float | None
    status: str


class BodyResult:
    """What :func:`~ikviewer.core.body.solve_body` returns.

    - ``pose``: (D,) float64 radians, within the limits of every dof that moved
    - ``status``: ``"converged"`` (every effector converged), ``"unreachable"`` (no step
      improves any more: the closest pose found, pins held) or ``"max_iterations"``
      (the budget ran out while still improving)
    - ``iterations``: accepted steps
    - ``iterations_done``: every iteration the solve ran, with those of the retries it
      did not keep (its work: the solve's time is about this x the cost of one)
    - ``error``: the weighted error of all effectors (sqrt of the sum of squares)
    - ``history``: (iterations + 1,) that error before each step and after the last
    - ``effectors``: one :class:`EffectorResult` per effector, in the order given (made
      when first read: ``effectors`` may be a function that returns them)
    - ``root``: the root mode the solve ran with; ``notices``: sentences for the user
      (pins that miss, and by how much; with the root fixed, that freeing it may help)
    """

    __slots__ = (
        "pose", "status", "iterations", "error", "history", "_effectors", "root",
        "iterations_done",
    )  # fmt: skip

    def __init__(
        self, pose, status, iterations, error, history, effectors, root="fixed", done=None
    ):
        self.pose: np.ndarray = pose
        self.status: str = status
        self.iterations: int = iterations
        self.iterations_done: int = iterations if done is None else done
        self.error: float = error
        self.history: np.ndarray = history
        self._effectors = effectors
        self.root: str = root

    @property
    def notices(self) -> tuple[str, ...]:
        missed = [e for e in self.effectors if e.kind == "pin" and e.status != "converged"]
        out = []
        for e in missed:
            how = f"{e.error:.3g} units" if e.target is not None else ""
            if e.orientation_error is not None and e.orientation_error > 0:
                deg = math.degrees(e.orientation_error)
                how = f"{how} and {deg:.3g} degrees" if how else f"{deg:.3g} degrees"
            out.append(f"pin on {e.bone} misses by {how}")
        if missed and self.root == "fixed":
            out.append(
                "the pins cannot all hold with the root fixed: free the root to let the hips move"
            )
        return tuple(out)

    @property
    def effectors(self) -> tuple[EffectorResult, ...]:
        e = self._effectors
        if callable(e):
            e = self._effectors = e()
        return e

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    def __repr__(self) -> str:
        return (
            f"BodyResult(status={self.status!r}, iterations={self.iterations}, "
            f"error={self.error!r}, effectors={list(self.effectors)!r})"
        )


def check_position(value, what: str) -> np.ndarray:
    """(3,) float64 from ``value``; InputError unless 3 finite numbers within
    +-MAX_COORDINATE."""
    p = as_point(value, what)
    check_point(p, what)
    return p


def as_point(value, what: str) -> np.ndarray:
    """A new (3,) float64 array of ``value``; InputError unless it is 3 numbers."""
    try:
        p = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be 3 numbers (x, y, z), got {value!r}") from None
    if p.shape != (3,):
        raise InputError(f"{what} must be 3 numbers (x, y, z), got shape {p.shape}")
    return p


def check_point(p: np.ndarray, what: str) -> None:
    """InputError unless the (3,) ``p`` is finite and within +-MAX_COORDINATE."""
    if not np.isfinite(p).all():
        raise InputError(f"{what} must be finite, got {p.tolist()}")
    if np.abs(p).max() > MAX_COORDINATE:
        raise InputError(
            f"{what} coordinates must be within +-{MAX_COORDINATE:g} file units, got {p.tolist()}"
        )


def check_orientation(value, what: str) -> np.ndarray:
    """(3, 3) rotation from a matrix (made exactly orthonormal) or three angles (rx, ry,
    rz) radians, ``Rz @ Ry @ Rx``; InputError for anything else."""
    try:
        r = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a 3x3 rotation or 3 angles, got {value!r}") from None
    if not np.isfinite(r).all():
        raise InputError(f"{what} must be finite, got {r.tolist()}")
    if r.shape == (3,):
        return euler_matrix("xyz", r)
    if r.shape != (3, 3):
        raise InputError(f"{what} must be a 3x3 rotation or 3 angles, got shape {r.shape}")
    (a, b, c), (d, e, f), (g, h, i) = r.tolist()
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    dev = float(np.abs(r.T @ r - np.eye(3)).max())
    if dev > 1e-6 or det <= 0:
        raise InputError(f"{what} is not a rotation matrix (orthonormal, determinant +1)")
    return nearest_rotation(r) if dev > 1e-14 else r


def check_weight(value, what: str) -> float:
    """``value`` as a float; InputError unless within [1 / MAX_WEIGHT, MAX_WEIGHT] (the
    range whose squares the solve's arithmetic carries with room to spare)."""
    try:
        w = float(value)
    except (TypeError, ValueError, OverflowError):
        w = math.nan
    if not (1.0 / MAX_WEIGHT <= w <= MAX_WEIGHT):
        raise InputError(
            f"{what} must be a number in [{1.0 / MAX_WEIGHT:g}, {MAX_WEIGHT:g}], got {value!r}"
        )
    return w


def check_bone(value, what: str) -> str | int:
    """A bone given by name (str) or index (an integer, not a bool): returned as str or
    int, so that the same bone always looks the same; InputError for anything else."""
    if isinstance(value, str):
        return value
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    raise InputError(f"{what}: bone must be a name or an index, got {type(value).__name__}")

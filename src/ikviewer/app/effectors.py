"""The viewer's effector set (pure python + numpy, no GL, no ImGui): which bones are
placed, how (pin or goal, position and/or orientation, weights), whether each goal stays
in the world or follows the motion, which one is selected; the root mode and the posture
pull of the solve. Edits are methods of :class:`EffectorSet`; the state takes an undo
snapshot (:meth:`EffectorSet.snapshot`) before each.

Units: positions in file length units (world), rotations as (3, 3) world matrices ``G``
(the frame the bone's dofs rotate in) stored as 9 floats row-major; files use degrees
(``effector_file.py``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..core.body import ROOT_MODES
from ..core.effectors import Effector
from ..core.rotations import nearest_rotation
from ..errors import InputError

#: where the posture pull draws the dofs the effectors leave free
POSTURES: tuple[str, ...] = ("off", "motion", "rest")
POSTURE_LABELS = {"off": "none", "motion": "the motion's frame", "rest": "the rest pose"}
Vec = tuple[float, float, float]
Rot = tuple[float, ...]  # 9 floats, row-major


def _vec(v) -> Vec:
    return tuple(float(x) for x in np.asarray(v, dtype=np.float64).reshape(3))


def _rot(r) -> Rot:
    return tuple(float(x) for x in np.asarray(r, dtype=np.float64).reshape(9))


def rot_matrix(r: Rot) -> np.ndarray:
    """(3, 3) float64 from 9 row-major floats."""
    return np.asarray(r, dtype=np.float64).reshape(3, 3)


@dataclass(frozen=True)
class EffectorSpec:
    """One effector of the viewer (immutable: an edit makes a new one).

    - ``bone``: bone index; the point placed is its end point
    - ``kind``: ``"pin"`` (held exactly) or ``"goal"`` (reached as well as the pins allow)
    - ``use_position`` / ``use_orientation``: which goals are on (a pin holds both)
    - ``position``: (3) world goal, file units; ``rotation``: 9 floats, world goal ``G``
    - ``position_weight``, ``orientation_weight``: > 0, as in :class:`core.effectors.Effector`
    - ``follow``: the goal moves with the bone in the played frame plus ``offset`` (3,
      world, file units) and ``rotation_offset`` (``G_goal = G_frame @ R``); off: it
      stays where it is in the world
    - ``hidden``: its ball is not drawn (it still takes part in the solve)
    """

    bone: int
    position: Vec
    rotation: Rot
    kind: str = "goal"
    use_position: bool = True
    use_orientation: bool = False
    position_weight: float = 1.0
    orientation_weight: float = 1.0
    follow: bool = False
    offset: Vec = (0.0, 0.0, 0.0)
    rotation_offset: Rot = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    hidden: bool = False

    def __post_init__(self) -> None:
        if self.kind not in ("pin", "goal"):
            raise InputError(f"effector kind must be 'pin' or 'goal', got {self.kind!r}")
        for name in ("position_weight", "orientation_weight"):
            w = getattr(self, name)
            if not (np.isfinite(w) and w > 0):
                raise InputError(f"{name} must be a number > 0, got {w!r}")
        if self.kind == "goal" and not (self.use_position or self.use_orientation):
            raise InputError("a goal needs its position or its orientation on")

    def goal(self, frame_end=None, frame_rot=None) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation (3, 3)): the goal now; ``frame_end`` (3,) and
        ``frame_rot`` (3, 3) are the bone's end point and ``G`` in the played frame
        (used when ``follow``)."""
        if self.follow and frame_end is not None:
            p = np.asarray(frame_end, dtype=np.float64) + np.asarray(self.offset)
            r = np.asarray(frame_rot, dtype=np.float64) @ rot_matrix(self.rotation_offset)
            return p, r
        return np.asarray(self.position, dtype=np.float64), rot_matrix(self.rotation)

    def core(self, position, rotation) -> Effector:
        """The solver's :class:`Effector` for goals ``position`` (3,), ``rotation`` (3, 3)."""
        pin = self.kind == "pin"
        return Effector(
            int(self.bone),
            position if (pin or self.use_position) else None,
            rotation if (pin or self.use_orientation) else None,
            kind=self.kind,
            position_weight=self.position_weight,
            orientation_weight=self.orientation_weight,
        )


@dataclass(frozen=True)
class SetSnapshot:
    """What an undo step restores of an :class:`EffectorSet`."""

    items: tuple[EffectorSpec, ...]
    selected: int | None
    root: str
    posture: str
    posture_weight: float


class EffectorSet:
    """The effectors of a state, with the selection, the root mode and the posture pull.

    - ``items``: tuple of :class:`EffectorSpec`, each bone at most once
    - ``selected``: index into ``items`` or None
    - ``root``: one of ``core.body.ROOT_MODES``
    - ``posture``: one of :data:`POSTURES`; ``posture_weight`` in [0, 1]: the share of
      the way from the pose toward the posture reference the free dofs are pulled
    """

    def __init__(self) -> None:
        self.items: tuple[EffectorSpec, ...] = ()
        self.selected: int | None = None
        self.root = "fixed"
        self.posture = "off"
        self.posture_weight = 0.5
        #: of the last solve (None after an edit): core EffectorResults, in order, and
        #: the goals [(position (3,), rotation (3, 3))] it used
        self.results = None
        self.goals = None
        #: the last solve's sentences for the user (``BodyResult.notices``: pins that
        #: miss and by how much, and with the root fixed that freeing it may help)
        self.notices: tuple[str, ...] = ()
        #: (frame, (D,) solved pose - that frame's pose): where playback's next frame
        #: starts from (None after an edit)
        self.carry = None
        #: (iteration, (error of each effector, ...)) at the end of each frame's share
        self.trace: list[tuple[int, tuple[float, ...]]] = []
        #: the effector whose ball the mouse is over (the window sets it), or None
        self.hovered: int | None = None
        #: the gizmo turns the selected effector's orientation goal (else it moves the
        #: goal), about the bone's own axes (``gizmo_local``) or the world's
        self.gizmo_rotate = False
        self.gizmo_local = False

    def __len__(self) -> int:
        return len(self.items)

    def __bool__(self) -> bool:
        return bool(self.items)

    # ------------------------------------------------------------- snapshots
    def snapshot(self) -> SetSnapshot:
        return SetSnapshot(self.items, self.selected, self.root, self.posture, self.posture_weight)

    def restore(self, snap: SetSnapshot) -> None:
        self.items, self.selected = snap.items, snap.selected
        self.root, self.posture, self.posture_weight = snap.root, snap.posture, snap.posture_weight

    def clear(self) -> None:
        self.items, self.selected, self.hovered = (), None, None

    # ---------------------------------------------------------------- lookup
    def index_of(self, bone: int) -> int | None:
        return next((i for i, e in enumerate(self.items) if e.bone == int(bone)), None)

    @property
    def current(self) -> EffectorSpec | None:
        return None if self.selected is None else self.items[self.selected]

    # ----------------------------------------------------------------- edits
    def add(self, spec: EffectorSpec) -> int:
        """Add ``spec`` (replacing the effector on the same bone) and select it."""
        i = self.index_of(spec.bone)
        items = list(self.items)
        if i is None:
            items.append(spec)
            i = len(items) - 1
        else:
            items[i] = spec
        self.items, self.selected = tuple(items), i
        return i

    def remove(self, i: int) -> None:
        items = list(self.items)
        del items[i]
        self.items = tuple(items)
        if self.selected is not None:
            if self.selected == i:
                self.selected = min(i, len(items) - 1) if items else None
            elif self.selected > i:
                self.selected -= 1

    def edit(self, i: int, **changes) -> EffectorSpec:
        """Replace fields of effector ``i`` (checked as on construction)."""
        items = list(self.items)
        items[i] = dataclasses.replace(items[i], **changes)
        self.items = tuple(items)
        return items[i]

    def select(self, i: int | None) -> None:
        self.selected = None if i is None or not 0 <= i < len(self.items) else int(i)

    def set_root(self, root: str) -> None:
        if root not in ROOT_MODES:
            raise InputError(f"root must be one of {', '.join(ROOT_MODES)}, got {root!r}")
        self.root = root

    def set_posture(self, posture: str, weight: float | None = None) -> None:
        if posture not in POSTURES:
            raise InputError(f"posture must be one of {', '.join(POSTURES)}, got {posture!r}")
        self.posture = posture
        if weight is not None:
            self.posture_weight = float(min(max(weight, 0.0), 1.0))


def spec_at(bone: int, end, rot, kind: str = "goal", **fields) -> EffectorSpec:
    """An effector on ``bone`` whose goals are where the bone is now: end point ``end``
    (3,), rotation ``rot`` (3, 3). A pin holds both."""
    if kind == "pin":
        fields = {"use_position": True, "use_orientation": True, **fields}
    return EffectorSpec(int(bone), _vec(end), _rot(rot), kind=kind, **fields)


def moved(spec: EffectorSpec, position, frame_end=None) -> dict:
    """The fields that put ``spec``'s position goal at ``position`` (3,) (its offset
    when it follows the motion, whose frame has the bone's end at ``frame_end``)."""
    p = _vec(position)
    if spec.follow and frame_end is not None:
        return {"position": p, "offset": _vec(np.asarray(p) - np.asarray(frame_end))}
    return {"position": p}


def turned(spec: EffectorSpec, rotation, frame_rot=None) -> dict:
    """The fields that make ``spec``'s orientation goal ``rotation`` (3, 3)."""
    r = nearest_rotation(rotation)
    out = {"rotation": _rot(r)}
    if spec.follow and frame_rot is not None:
        out["rotation_offset"] = _rot(np.asarray(frame_rot).T @ r)
    return out


def followed(spec: EffectorSpec, on: bool, frame_end=None, frame_rot=None) -> dict:
    """The fields for following the motion (``on``) or staying in the world: the goal
    stays where it is now either way (the offsets are taken from the played frame)."""
    p, r = spec.goal(frame_end, frame_rot)
    out = {"follow": bool(on), "position": _vec(p), "rotation": _rot(r)}
    if on and frame_end is not None:
        out["offset"] = _vec(p - np.asarray(frame_end))
        out["rotation_offset"] = _rot(np.asarray(frame_rot).T @ r)
    return out


def feet(names) -> list[int]:
    """Indices of the feet: bones named like ``lfoot``/``rfoot`` (CMU), ``LeftFoot``,
    else none."""
    low = [n.lower() for n in names]
    return [i for i, n in enumerate(low) if n in ("lfoot", "rfoot", "leftfoot", "rightfoot")]


def hands(names) -> list[int]:
    low = [n.lower() for n in names]
    return [i for i, n in enumerate(low) if n in ("lhand", "rhand", "lefthand", "righthand")]


def set_specs(es: EffectorSet, specs: list[EffectorSpec]) -> None:
    """Replace the whole set (selection: the last one)."""
    es.items = tuple(specs)
    es.selected = len(specs) - 1 if specs else None

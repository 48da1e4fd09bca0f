"""``retarget``: a take from one skeleton put onto another (``docs/retargeting.md``).

1. The bone map (:mod:`.bonemap`; found automatically unless given).
2. The transfer (:mod:`.rest`, :mod:`.transfer`): every mapped bone's world rotation
   follows its source bone's, through the rest-pose alignment; the root's path is
   scaled by the ratio of hip heights (target / source), and the floor kept: the lowest
   point of the feet in their contacts lands on the source's floor height.
3. The IK pass (:mod:`.ikpass`): the feet reach the scaled source positions (the hands
   and head, with ``reach``, where the transfer puts them), the source's foot contacts
   are pinned exactly, within the target's limits (widened to what the transfer does),
   with a velocity limit.
4. The report (:class:`RetargetResult.report`, keys as ``docs/retargeting.md`` lists).

A retarget onto the source's own skeleton with the identity map returns the source
values unchanged (nothing to adapt; ``ikviewer edit --cleanup-feet`` cleans its feet).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ..clip.contacts import Contact, contact_slide, default_feet, detect_contacts
from ..defaults import DEFAULT_FRAME_RATE
from ..fk import forward_kinematics
from ..skeleton import Motion, Skeleton
from .bonemap import auto_map, check_map
from .ikpass import HAND_WEIGHT, blended_goals, ik_pass
from .rest import pairs
from .topology import Limbs, find_limbs, hip_height
from .transfer import lowest_point, root_path, set_root_position, transfer_rotations

#: the report's keys, in order (scripts read them)
REPORT_KEYS = (
    "frames", "bone_map", "unmapped", "contacts", "slide_before", "slide_after",
    "effector_error", "limit_clamps", "max_dof_step_deg", "seconds",
)  # fmt: skip


#: the effectors the IK pass may place
REACH = ("feet", "hands", "head")


@dataclass(frozen=True)
class RetargetOptions:
    """How a retarget runs.

    - ``ik``: run the IK pass (feet, hands, head; contacts pinned)
    - ``in_place``: hold the root horizontally where the first frame has it (the goals
      then follow the source around its own root; contacts are not pinned)
    - ``scale``: the root path's scale; ``None`` = the ratio of hip heights
    - ``frame_rate``: of the take, when the motion does not say (frames per second)
    - ``reach``: what the IK pass places besides the pinned contacts: any of ``"feet"``
      (the feet out of contact at the scaled source positions), ``"hands"``, ``"head"``
      (held in the world where the transfer puts them while the legs and the hips move).
      The default is the feet only: the posture (the transferred frame) already keeps
      the arms and the head as the source has them, moving with the hips, where world
      goals for them would compete with the feet's
    """

    ik: bool = True
    in_place: bool = False
    scale: float | None = None
    frame_rate: float | None = None
    reach: tuple[str, ...] = ("feet",)

    def __post_init__(self) -> None:
        bad = [r for r in self.reach if r not in REACH]
        if bad:
            raise InputError(f"reach must name some of {', '.join(REACH)}, got {bad[0]!r}")
        if self.scale is not None and not (np.isfinite(self.scale) and self.scale > 0):
            raise InputError(f"scale must be a number > 0, got {self.scale!r}")


@dataclass
class RetargetResult:
    """What :func:`retarget` returns: the target ``motion`` and the ``report`` (a dict
    with the keys :data:`REPORT_KEYS`), plus the contacts on the target and the scale."""

    motion: Motion
    report: dict
    contacts: list[Contact] = field(default_factory=list)
    scale: float = 1.0
    bone_map: dict[str, str] = field(default_factory=dict)
    #: seconds per phase: "map", "contacts", "transfer", "ik" (wall clock)
    timings: dict[str, float] = field(default_factory=dict)
    #: the same phases in the calling thread's CPU seconds
    cpu_timings: dict[str, float] = field(default_factory=dict)


def same_skeleton(a: Skeleton, b: Skeleton) -> bool:
    """True when ``a`` and ``b`` have the same bones, dofs, rest pose and axes."""
    if a is b:
        return True
    return (
        tuple(n.lower() for n in a.names) == tuple(n.lower() for n in b.names)
        and a.dofs == b.dofs
        and np.array_equal(a.parents, b.parents)
        and np.allclose(a.directions, b.directions, atol=1e-12)
        and np.allclose(a.lengths, b.lengths, atol=1e-12)
        and np.allclose(a.frames, b.frames, atol=1e-12)
        and np.allclose(a.root_frame, b.root_frame, atol=1e-12)
        and np.allclose(a.root_position, b.root_position, atol=1e-12)
    )


def retarget(
    source_skeleton: Skeleton,
    source_motion: Motion | np.ndarray,
    target_skeleton: Skeleton,
    bone_map: dict[str, str] | None = None,
    options: RetargetOptions | None = None,
    progress: Callable[[float], object] | None = None,
) -> RetargetResult:
    """The take ``source_motion`` (a :class:`Motion` or (F, Ds) values) of
    ``source_skeleton`` put onto ``target_skeleton``; ``bone_map`` {source bone: target
    bone} (default :func:`~.bonemap.auto_map`); ``progress(fraction)`` during the IK
    pass (it may raise to stop the retarget: the viewer's Cancel). Raises InputError for a
    map naming missing bones or a skeleton without legs."""
    clock = _Clock()
    o = options or RetargetOptions()
    src, tgt = source_skeleton, target_skeleton
    rate = o.frame_rate or getattr(source_motion, "frame_rate", None) or DEFAULT_FRAME_RATE
    values = source_motion.values if isinstance(source_motion, Motion) else source_motion
    values = np.ascontiguousarray(src.check_pose(values), dtype=np.float64).reshape(-1, src.n_dofs)
    if not np.isfinite(values).all():
        raise InputError("the source motion holds NaN or infinite values")
    mapping = auto_map(src, tgt) if bone_map is None else check_map(src, tgt, bone_map)
    if not mapping:
        raise InputError("the bone map is empty: no source bone drives a target bone")
    ls, lt = find_limbs(src), find_limbs(tgt)
    scale = o.scale or hip_height(tgt, lt) / hip_height(src, ls)
    clock.lap("map")
    fk_s = forward_kinematics(src, values)
    contacts_s = _source_contacts(src, fk_s, ls, mapping, rate)
    contacts_t = [Contact(mapping[c.bone], c.start, c.end) for c in contacts_s]
    clock.lap("contacts")
    identity = same_skeleton(src, tgt) and all(s.lower() == t.lower() for s, t in mapping.items())
    if identity and len(mapping) == src.n_bones and o.scale in (None, 1.0) and not o.in_place:
        out = values.copy()
        before = after = contact_slide(fk_s.ends, src, contacts_t)
        clamps, goal_err = 0, np.zeros(1)
    else:
        out = transfer_rotations(src, values, fk_s, tgt, pairs(src, tgt, mapping))
        floor = _floor(src, fk_s.ends, contacts_s, ls)
        set_root_position(tgt, out, root_path(fk_s.starts[:, 0], scale, floor, o.in_place))
        _keep_floor(tgt, out, contacts_t, lt, floor)
        fk_t = forward_kinematics(tgt, out)
        before = contact_slide(fk_t.ends, tgt, contacts_t)
        clamps, goal_err = 0, np.zeros(1)
        clock.lap("transfer")
        if o.ik:
            goals = _goals(src, tgt, fk_s, fk_t, ls, lt, mapping, contacts_t, scale, rate, o)
            out, clamps, goal_err, fk_t = _ik(tgt, out, goals, o, progress)
            clock.lap("ik")
        after = contact_slide(fk_t.ends, tgt, contacts_t)
    report = _report(tgt, out, mapping, contacts_t, before, after, goal_err, clamps)
    report["seconds"] = clock.total()
    res = RetargetResult(Motion(tgt, out, frame_rate=rate), report, contacts_t, float(scale))
    res.bone_map, res.timings, res.cpu_timings = dict(mapping), clock.laps, clock.cpu_laps
    return res


def _ik(tgt: Skeleton, out: np.ndarray, goals, o: RetargetOptions, progress=None):
    """The IK pass on the transferred values ``out``: (values, limit clamps, the placed
    effectors' distances to their goals, FK of the result)."""
    bones, goals, held, weights = goals
    res = ik_pass(tgt, out, bones, goals, held, weights, progress=progress)
    if o.in_place:  # the hips stay where the transfer holds them horizontally
        xz = [d for d in range(*tgt.dof_slice(0).indices(tgt.n_dofs)) if tgt.dof_kind[d] in (3, 5)]
        res.values[:, xz] = out[:, xz]
    fk_t = forward_kinematics(tgt, res.values)
    placed = held | (weights[None, :] > 0)
    err = np.linalg.norm(fk_t.ends[:, bones] - goals, axis=-1)[placed]
    return res.values, res.limit_clamps, err if err.size else np.zeros(1), fk_t


class _Clock:
    """Seconds per phase (``laps``: map, contacts, transfer, ik; ``cpu_laps``: the same in
    thread CPU time) and in all."""

    def __init__(self) -> None:
        self.t0 = self.last = time.perf_counter()
        self.cpu_last = time.thread_time()
        self.laps: dict[str, float] = {}
        self.cpu_laps: dict[str, float] = {}

    def lap(self, name: str) -> None:
        now, cpu = time.perf_counter(), time.thread_time()
        self.laps[name] = now - self.last
        self.cpu_laps[name] = cpu - self.cpu_last
        self.last, self.cpu_last = now, cpu

    def total(self) -> float:
        return time.perf_counter() - self.t0


def _report(tgt, out, mapping, contacts_t, before, after, goal_err, clamps) -> dict:
    """The report (keys :data:`REPORT_KEYS`; ``seconds`` filled in by the caller)."""
    h = max(tgt.height(), 1e-12)
    steps = np.abs(np.diff(out[:, tgt.rotation_mask], axis=0))
    mapped = set(mapping.values())
    return {
        "frames": int(out.shape[0]),
        "bone_map": dict(mapping),
        "unmapped": [n for n in tgt.names if n not in mapped],
        "contacts": [c.as_dict() for c in contacts_t],
        "slide_before": [float(x) for x in before],
        "slide_after": [float(x) for x in after],
        "effector_error": {
            "median": float(np.median(goal_err) / h),
            "max": float(goal_err.max() / h),
        },
        "limit_clamps": int(clamps),
        "max_dof_step_deg": float(np.degrees(steps.max())) if steps.size else 0.0,
        "seconds": 0.0,
    }


def _source_contacts(src, fk_s, ls: Limbs, mapping, rate) -> list[Contact]:
    """The source's foot contacts on bones the map sends somewhere."""
    feet = default_feet(src) or tuple(src.names[b] for b in ls.feet)
    feet = tuple(f for f in feet if f in mapping)
    return detect_contacts(src, fk_s.ends, feet, rate) if feet else []


def _floor(src: Skeleton, ends: np.ndarray, contacts, ls: Limbs) -> float:
    """The source's floor: the lowest foot point in its contacts (without contacts, the
    lowest point of its feet over the take)."""
    low = lowest_point(ends, src, contacts)
    return float(ends[:, list(ls.feet), 1].min()) if low is None else low


def _keep_floor(tgt, values, contacts_t, lt: Limbs, floor: float) -> None:
    """Shift the root vertically so the target's lowest foot point in its contacts sits
    at ``floor``."""
    fk = forward_kinematics(tgt, values)
    low = _floor(tgt, fk.ends, contacts_t, lt)
    sl = tgt.dof_slice(0)
    for d in range(sl.start, sl.stop):
        if tgt.dof_kind[d] == 4:  # ty
            values[:, d] += floor - low


def _chain_length(sk: Skeleton, bones) -> float:
    return float(sum(sk.lengths[b] for b in bones))


def _goals(src, tgt, fk_s, fk_t, ls, lt, mapping, contacts_t, scale, rate, o):
    """Effector bones (E,), goals (F, E, 3), held (F, E) and weights (E,) of the IK pass:
    feet (the contact bones) at the target root plus the source's offset from its root
    times ``scale``; each hand and the head at its target limb's base plus the source's
    offset from its limb's base times the ratio of the limbs' lengths."""
    inv: dict[int, list[int]] = {}
    for s, t in mapping.items():
        inv.setdefault(tgt.bone_index(t), []).append(src.bone_index(s))
    deepest = {t: max(v, key=lambda b: len(src.ancestors(b))) for t, v in inv.items()}
    n = fk_s.ends.shape[0]
    bones, goals, weights = [], [], []
    root_s, root_t = fk_s.starts[:, 0], fk_t.starts[:, 0]
    for t in dict.fromkeys(tgt.bone_index(c.bone) for c in contacts_t):
        bones.append(t)
        goals.append(root_t + scale * (fk_s.ends[:, deepest[t]] - root_s))
        weights.append(1.0 if "feet" in o.reach else 0.0)  # 0: placed only when pinned
    limbs = [(lt.larm, "hands"), (lt.rarm, "hands"), (lt.trunk, "head")]
    for chain_t in (c for c, what in limbs if what in o.reach):
        t = _effector_of(tgt, chain_t, deepest)
        if t is None or t in bones:
            continue
        # where the transfer puts it: the source's limb directions on the target's limb
        # lengths (the source's offset from the limb's base, scaled bone by bone)
        goals.append(fk_t.ends[:, t].copy())
        bones.append(t)
        weights.append(HAND_WEIGHT)
    if not bones:
        return [], np.zeros((n, 0, 3)), np.zeros((n, 0), bool), np.zeros(0)
    goals = np.stack(goals, axis=1)
    held = np.zeros((n, len(bones)), dtype=bool)
    _toes_on_feet(tgt, bones, goals, held)
    if not o.in_place:
        for k, b in enumerate(bones):
            pins = goals[:, k].copy()
            for c in (c for c in contacts_t if tgt.bone_index(c.bone) == b):
                held[c.start : c.end + 1, k] = True
                pins[c.start : c.end + 1] = _pin_position(tgt, goals, bones, held, c, k)
            goals[:, k] = blended_goals(goals[:, k], pins, held[:, k], rate)[0]
        _toes_on_feet(tgt, bones, goals, held)
    return bones, goals, held, np.array(weights)


def _toes_on_feet(tgt, bones, goals, held) -> None:
    """Put each toe's goal one toe length from its foot's (where the toe is not held)."""
    for k, b in enumerate(bones):
        par = int(tgt.parents[b])
        if par in bones[:k]:
            j = bones.index(par)
            d = goals[:, k] - goals[:, j]
            norm = np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
            free = ~held[:, k]
            goals[free, k] = (goals[:, j] + d / norm * tgt.lengths[b])[free]


def _effector_of(tgt: Skeleton, chain, deepest) -> int | None:
    """The last mapped bone of ``chain`` that has children (the hand, not a finger), or
    the chain's last mapped bone."""
    mapped = [b for b in chain if b in deepest and tgt.lengths[b] > 0]
    inner = [b for b in mapped if tgt.children[b]]
    return (inner or mapped or [None])[-1] if chain else None


def _pin_position(tgt, goals, bones, held, c: Contact, k: int) -> np.ndarray:
    """Where contact ``c`` holds effector ``k``: the mean of its goal over the contact,
    at the target bone's length from its parent's pin where the parent (a foot) is held
    too on the contact's middle frame (the two pins must agree)."""
    sl = slice(c.start, c.end + 1)
    pos = goals[sl, k].mean(axis=0)
    b = bones[k]
    par = int(tgt.parents[b])
    mid = (c.start + c.end) // 2
    if par in bones:
        j = bones.index(par)
        if j < k and held[mid, j]:
            centre = goals[mid, j]
            d = pos - centre
            norm = float(np.linalg.norm(d))
            if norm > 0:
                pos = centre + d / norm * float(tgt.lengths[b])
    return pos

"""The full-body solve of a state's effectors (``state.effectors``, app/effectors.py):
the goals of the frame shown, one frame's share of the solve, the undoable edits the
panel, the keys and the mouse make, and the bake of a motion with the effectors applied.

Every edit takes an undo snapshot first (``state.checkpoint()``) and restarts the solve
(``state.touch()``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.body import solve_body
from ..core.effectors import BodyResult
from ..core.fk import FKResult, forward_kinematics
from ..core.options import SolverOptions
from ..core.skeleton import Motion, Skeleton
from .effector_scene import ball_centres
from .effectors import (
    EffectorSet,
    EffectorSpec,
    feet,
    followed,
    hands,
    moved,
    set_specs,
    spec_at,
    turned,
)

#: the per-effector error trace keeps this many points
MAX_TRACE = 2000


# ------------------------------------------------------------------- goals
def frame_fk(state) -> FKResult:
    """FK of the motion's pose in the frame shown (the rest pose without a motion): what
    following effectors and the "motion" posture refer to."""
    mo = state.motion
    pose = mo.pose(state.shown_frame) if mo is not None else state.skeleton.rest_pose()
    return forward_kinematics(state.skeleton, pose)


def goals_of(items, fk: FKResult | None) -> list[tuple[np.ndarray, np.ndarray]]:
    """(position (3,), rotation (3, 3)) goal of each effector; ``fk`` of the played
    frame (None: no motion, followers stay where they are)."""
    out = []
    for e in items:
        if e.follow and fk is not None:
            out.append(e.goal(fk.ends[e.bone], fk.rotations[e.bone]))
        else:
            out.append(e.goal())
    return out


def posture_of(es: EffectorSet, skeleton: Skeleton, pose, reference) -> np.ndarray | None:
    """The posture reference the solver gets: ``posture_weight`` of the way from ``pose``
    toward ``reference`` (None when the pull is off or its weight 0)."""
    if es.posture == "off" or es.posture_weight <= 0 or reference is None:
        return None
    q = np.asarray(pose, dtype=np.float64)
    return q + es.posture_weight * (np.asarray(reference, dtype=np.float64) - q)


def _reference(state):
    es = state.effectors
    if es.posture == "rest" or state.motion is None:
        return state.skeleton.rest_pose()
    return state.motion.pose(state.shown_frame)


def _following(state) -> bool:
    return state.motion is not None and any(e.follow for e in state.effectors.items)


def solve(state, options: SolverOptions) -> BodyResult:
    """One frame's share (``options.max_iterations``) of the full-body solve from the
    pose shown; records the per-effector results and error trace on the set, and puts
    the state's target on the selected effector's goal."""
    es = state.effectors
    fk = frame_fk(state) if _following(state) else None
    goals = goals_of(es.items, fk)
    effs = [e.core(p, r) for e, (p, r) in zip(es.items, goals, strict=True)]
    pose, options = _start(state, options)
    posture = posture_of(es, state.skeleton, pose, _reference(state))
    res = solve_body(state.skeleton, pose, effs, root=es.root, options=options, posture=posture)
    if state.motion is not None:
        es.carry = (state.shown_frame, res.pose - state.motion.pose(state.shown_frame))
    es.results = res.effectors
    es.goals = goals
    if not state.history:
        es.trace = []
    start = len(state.history) - (1 if state.history else 0)
    es.trace.append((start + res.iterations, tuple(r.error for r in res.effectors)))
    del es.trace[:-MAX_TRACE]
    _sync_target(state)
    return res


def _start(state, options: SolverOptions) -> tuple[np.ndarray, SolverOptions]:
    """The start pose and budget of this frame's share. A new frame of the motion (the
    pose shown is that frame's) starts from it plus the correction the effectors needed
    in the frame solved last, with the whole solve's budget (``state.options``), so that
    pins stay exact while the motion moves the bones away from them."""
    es, mo = state.effectors, state.motion
    carry = getattr(es, "carry", None)
    if mo is None or carry is None or carry[0] == state.shown_frame:
        return state.pose, options
    frame_pose = mo.pose(state.shown_frame)
    if not np.array_equal(state.pose, frame_pose):
        return state.pose, options
    budget = max(options.max_iterations, state.options.max_iterations)
    return frame_pose + carry[1], options.replace(max_iterations=budget)


def _sync_target(state) -> None:
    es = state.effectors
    e = es.current
    if e is None:
        return
    state.target = ball_centres(state)[es.selected]


# ------------------------------------------------------------------- edits
def _edit(state) -> None:
    """Before an edit: one undo step."""
    state.checkpoint()


def _done(state) -> None:
    es = state.effectors
    es.results, es.goals, es.carry = None, None, None
    _sync_target(state)
    state.touch()


def add_bone(state, bone: int, kind: str = "goal") -> int:
    """An effector on ``bone`` with its goals where the bone is now (a pin holds it
    there); an effector already on the bone is selected (and made ``kind``). Undoable."""
    es = state.effectors
    _edit(state)
    i = es.index_of(bone)
    if i is None:
        fk = state.fk
        i = es.add(spec_at(bone, fk.ends[bone], fk.rotations[bone], kind))
    else:
        es.select(i)
        if es.items[i].kind != kind:
            es.edit(i, kind=kind)
    _done(state)
    return i


def toggle_pin(state, bone: int | None = None) -> bool:
    """``bone`` (default: the selected effector's) becomes a pin held where it is now, or
    a pin becomes a goal again. Undoable; False when there is nothing to pin."""
    es = state.effectors
    if bone is None:
        if es.current is None:
            return False
        bone = es.current.bone
    i = es.index_of(bone)
    if i is None:
        add_bone(state, bone, "pin")
        return True
    e = es.items[i]
    _edit(state)
    es.select(i)
    if e.kind == "pin":
        es.edit(i, kind="goal", use_position=True, use_orientation=False)
    else:
        fk = state.fk
        where = {**moved(e, fk.ends[bone]), **turned(e, fk.rotations[bone])}
        es.edit(i, kind="pin", use_position=True, use_orientation=True, **where)
    _done(state)
    return True


def remove(state, i: int | None = None) -> bool:
    """Remove effector ``i`` (default: the selected one). Undoable."""
    es = state.effectors
    i = es.selected if i is None else i
    if i is None or not 0 <= i < len(es.items):
        return False
    _edit(state)
    es.remove(i)
    if not es.items:
        state.target = state.clamp_target(state.end_position)
    _done(state)
    return True


def edit(state, i: int, **changes) -> None:
    """Change fields of effector ``i`` (an :class:`EffectorSpec`'s). Undoable."""
    _edit(state)
    state.effectors.edit(i, **changes)
    _done(state)


def select(state, i: int | None) -> None:
    """Select effector ``i`` (not an undo step; the solve goes on)."""
    state.effectors.select(i)
    _sync_target(state)


def set_follow(state, i: int, on: bool) -> None:
    """Effector ``i`` follows the motion (its goal keeps its offset from the bone in the
    played frame) or stays in the world. Undoable."""
    es = state.effectors
    fk = frame_fk(state) if state.motion is not None else None
    e = es.items[i]
    ends = (fk.ends[e.bone], fk.rotations[e.bone]) if fk is not None else (None, None)
    edit(state, i, **followed(e, on, *ends))


def move_selected(state, position) -> None:
    """The selected effector's position goal to ``position`` (3,) (a drag: the caller
    took the undo step when the drag began)."""
    es = state.effectors
    e = es.current
    if e is None:
        return
    end = frame_fk(state).ends[e.bone] if (e.follow and state.motion is not None) else None
    changes = moved(e, position, end)
    if e.kind == "goal":
        changes["use_position"] = True
    es.edit(es.selected, **changes)
    es.goals = None


def turn_selected(state, rotation) -> None:
    """The selected effector's orientation goal to ``rotation`` (3, 3) and on (a gizmo
    drag: the caller took the undo step)."""
    es = state.effectors
    e = es.current
    if e is None:
        return
    rot = frame_fk(state).rotations[e.bone] if (e.follow and state.motion is not None) else None
    es.edit(es.selected, use_orientation=True, **turned(e, rotation, rot))
    es.goals = None
    state.touch()


def selected_rotation(state) -> np.ndarray | None:
    """(3, 3) the selected effector's orientation goal now (its bone's rotation when the
    goal is off), or None."""
    es = state.effectors
    e = es.current
    if e is None:
        return None
    if e.use_orientation or e.kind == "pin":
        goals = getattr(es, "goals", None)
        if goals is not None and len(goals) == len(es.items):
            return goals[es.selected][1]
        return e.goal()[1]
    return state.fk.rotations[e.bone]


def goals_to_pose(state) -> None:
    """Every goal to where its bone is in the pose shown (a follower: no offset); part of
    the caller's undo step (Reset pose)."""
    es, fk = state.effectors, state.fk
    for i, e in enumerate(es.items):
        where = {**moved(e, fk.ends[e.bone]), **turned(e, fk.rotations[e.bone])}
        if e.follow:
            where.update(offset=(0.0, 0.0, 0.0), rotation_offset=_IDENTITY)
        es.edit(i, **where)
    _done(state)


_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


# ----------------------------------------------------------------- presets
PRESETS = ("pin both feet", "feet pinned, hands reach", "clear all")


def apply_preset(state, name: str) -> bool:
    """One of :data:`PRESETS` (the feet presets also free the root). Undoable; False
    when the skeleton has no such bones."""
    sk, fk = state.skeleton, state.fk
    if name == "clear all":
        _edit(state)
        set_specs(state.effectors, [])
        state.target = state.clamp_target(state.end_position)
        _done(state)
        return True
    ft = feet(sk.names)
    bones = ft + (hands(sk.names) if name == "feet pinned, hands reach" else [])
    if not ft:
        state.notice = "no bones named like lfoot/rfoot in this skeleton"
        return False
    _edit(state)
    specs = [spec_at(b, fk.ends[b], fk.rotations[b], "pin" if b in ft else "goal") for b in bones]
    set_specs(state.effectors, specs)
    state.effectors.set_root("free")  # pinned feet mean nothing while the hips hold still
    _done(state)
    return True


def from_cli(state, effectors, root: str | None) -> None:
    """Set the state's effectors from ``core.effectors.Effector`` objects (as
    ``cli_solve.effectors_from_args`` makes them); pins and goals without a position or
    orientation take it from the pose shown."""
    es, fk, sk = state.effectors, state.fk, state.skeleton
    specs = []
    for e in effectors:
        b = sk.bone_index(e.bone)
        p = e.position if e.position is not None else fk.ends[b]
        r = e.orientation if e.orientation is not None else fk.rotations[b]
        use_p = e.kind == "pin" or e.position is not None
        use_r = e.kind == "pin" or e.orientation is not None
        spec = spec_at(b, p, r, e.kind, use_position=use_p, use_orientation=use_r)
        specs.append(spec)
    set_specs(es, specs)
    if root is not None:
        es.set_root(root)
    _done(state)


# -------------------------------------------------------------------- bake
@dataclass(frozen=True)
class BodyBake:
    """What a bake with effectors reads, copied on the GUI thread."""

    items: tuple[EffectorSpec, ...]
    root: str
    posture: str
    posture_weight: float

    @classmethod
    def of(cls, es: EffectorSet) -> BodyBake | None:
        if not es.items:
            return None
        return cls(es.items, es.root, es.posture, es.posture_weight)


def bake(
    body: BodyBake,
    skeleton: Skeleton,
    motion: Motion,
    options: SolverOptions,
    progress: Callable[[float], None] | None = None,
) -> np.ndarray:
    """(frames, D) the motion with the effectors applied on every frame: each frame
    starts from the motion's pose plus the correction of the frame before (as in
    playback); followers take their goals from that frame."""
    es = EffectorSet()
    es.posture, es.posture_weight = body.posture, body.posture_weight
    out = motion.values.copy()
    follow = any(e.follow for e in body.items)
    carry = np.zeros(skeleton.n_dofs)
    for f in range(motion.n_frames):
        if progress is not None and f % 16 == 0:
            progress(f / motion.n_frames)
        q = motion.values[f]
        fk = forward_kinematics(skeleton, q) if follow else None
        goals = goals_of(body.items, fk)
        effs = [e.core(p, r) for e, (p, r) in zip(body.items, goals, strict=True)]
        ref = skeleton.rest_pose() if body.posture == "rest" else q
        start = q + carry  # as in playback: the last frame's correction carried on
        posture = posture_of(es, skeleton, start, ref)
        res = solve_body(skeleton, start, effs, root=body.root, options=options, posture=posture)
        out[f] = res.pose
        carry = res.pose - q
    return out


# ------------------------------------------------------------------- files
def save_set(state, path=None) -> bool:
    """Save the set beside the motion (else the skeleton), or to ``path``."""
    from . import effector_file

    path = path or effector_file.path_beside(state.motion_path, state.skeleton_path)
    if path is None:
        state.report_error("no file to save the effectors beside: open a motion first")
        return False
    try:
        effector_file.save(state.effectors, state.skeleton, path)
    except OSError as exc:
        state.report_error(f"{path}: cannot save the effectors: {exc}")
        return False
    state.notice = f"saved the effectors to {path}"
    return True


def load_set(state, path=None) -> bool:
    """Load the set kept beside the motion (else the skeleton), or ``path``. Undoable."""
    from . import effector_file
    from .state import describe_exception

    path = path or effector_file.path_beside(state.motion_path, state.skeleton_path)
    if path is None or not Path(path).is_file():
        state.report_error(f"no effector set at {path}")
        return False
    _edit(state)
    try:
        effector_file.load(state.effectors, state.skeleton, path)
    except Exception as exc:  # noqa: BLE001 - shown in the banner
        state.report_error(describe_exception(exc, path))
        return False
    _done(state)
    state.notice = f"loaded the effectors from {path}"
    return True


def restore_beside(state) -> None:
    """After a motion was opened: its effector set, when one was saved beside it."""
    from . import effector_file

    path = effector_file.path_beside(state.motion_path, state.skeleton_path)
    if path is not None and path.is_file():
        load_set(state, path)
        state.history_of_edits.clear()

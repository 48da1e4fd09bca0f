"""The undoable edits of a state's effectors that the panel, the keys, the mouse and the
command line make (add, pin, remove, edit, follow, drag, turn, presets), and the set's
file beside the motion.

Every edit takes an undo snapshot first (``state.checkpoint()``) and restarts the solve
(``state.touch()``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import IkViewerError
from .effector_solve import frame_fk, sync_target
from .effectors import feet, followed, hands, moved, set_specs, spec_at, turned


# ------------------------------------------------------------------- edits
def _edit(state) -> None:
    """Before an edit: one undo step."""
    state.checkpoint()


def _done(state) -> None:
    es = state.effectors
    es.results, es.goals, es.carry = None, None, None
    sync_target(state)
    state.touch()


def set_root(state, root: str) -> None:
    """The root's mode (``core.body.ROOT_MODES``), one undo step. With a motion, the
    solve starts again from the frame's own pose, without the correction carried from
    the frames before: one made with the other mode (legs stretched toward pins the
    fixed hips kept out of reach) stayed in the pose as a knot."""
    _edit(state)
    state.effectors.set_root(root)
    if state.motion is not None:
        state.show_frame(state.shown_frame)
    _done(state)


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
    sync_target(state)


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
    except (OSError, IkViewerError) as exc:  # the old file is kept
        state.report_error(f"cannot save the effectors: {exc}")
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

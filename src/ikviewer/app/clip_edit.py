"""The viewer's clip edit (no GL, no ImGui): the constraints of the open motion, its
detected foot contacts, the edited motion previewed against the source, and the jobs
that clean up the feet, solve the constraints and bake + save (``core.clip`` does the
work; this file snapshots its inputs on the GUI thread and applies its results).

While an edit is previewed, ``state.motion`` is the edited motion (playback, the IK and
"Save motion" see it) and :attr:`ClipEditor.source` the motion as opened; the ghost is
the source's pose of the frame shown.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..core.clip import (
    Constraint,
    Key,
    constraints_path,
    default_feet,
    detect_contacts,
    edit_clip,
    load_constraints,
    save_constraints,
)
from ..core.fk import forward_kinematics
from ..core.skeleton import Motion
from .jobs import Job, frames_progress, writing
from .saving import saved_line, write_motion
from .solver_settings import set_ik_enabled
from .state import AppState, describe_exception

#: what the panel says when showing an edit turned live IK off
IK_OFF_NOTICE = "live IK turned off to show the edited clip (IK on: solve on top of it again)"
#: a new constraint's length and blends, seconds
NEW_LENGTH = 0.5
NEW_BLEND = 0.1


def _with_values(motion: Motion, values: np.ndarray) -> Motion:
    return dataclasses.replace(motion, values=values, warnings=[], path=None)


class ClipEditor:
    """The clip edit of the state's motion; :meth:`follow` once per frame.

    - ``constraints``: list of :class:`~ikviewer.core.clip.Constraint` (frames 0-based)
    - ``contacts``: the source's detected foot contacts (``Contact``), per foot
    - ``edited``: (F, D) the edited motion's values, or None (no edit previewed)
    - ``stale``: the constraints changed since ``edited`` was solved
    - ``selected``: index into ``constraints`` or None
    - ``show_ghost``: draw the source's pose beside the edit
    """

    def __init__(self) -> None:
        self.generation = -1
        self.source: Motion | None = None
        self.constraints: list[Constraint] = []
        self.contacts: list = []
        self.feet: tuple[str, ...] = ()
        self.edited: np.ndarray | None = None
        self.stale = False
        self.selected: int | None = None
        self.show_ghost = True
        #: the clip edit the jobs call (``core.clip.edit_clip``, as ``ikviewer edit`` does;
        #: a test may wrap it)
        self.solve_fn = edit_clip
        #: the timeline drag in progress (a ``timeline_geometry.Drag``), or None
        self.drag = None
        self._ghost: tuple[int, tuple] | None = None

    # ------------------------------------------------------------------- undo
    def undo_value(self) -> ClipUndo:
        """The constraints as an undo step holds them (``AppState.undo_parts``)."""
        return ClipUndo(self.generation, tuple(self.constraints), self.selected)

    def undo_put(self, value: ClipUndo) -> None:
        """Bring back constraints an undo step held (only on the motion they were of)."""
        if value.generation != self.generation:
            return
        self.constraints, self.selected = list(value.constraints), value.selected
        self.drag, self.stale = None, True

    def register_undo(self, state: AppState) -> None:
        """Make the constraints part of ``state``'s undo steps."""
        state.undo_parts.append((self.undo_value, self.undo_put))

    # ---------------------------------------------------------------- opening
    def update(self, state: AppState, view) -> None:
        """Once per frame: :meth:`follow` the state; the view's ghost (``view.ghost``)."""
        self.follow(state)
        view.ghost = self.ghost(state)

    def follow(self, state: AppState) -> None:
        """A newly opened motion: detect its contacts, load the constraints JSON beside it."""
        if state.generation == self.generation:
            return
        self.generation = state.generation
        self.source, self.edited, self.selected, self._ghost = state.motion, None, None, None
        self.constraints, self.contacts, self.stale, self.drag = [], [], False, None
        mo = state.motion
        if mo is None or mo.n_frames < 2:
            return
        sk = state.skeleton
        self.feet = default_feet(sk)
        if self.feet:
            ends = forward_kinematics(sk, mo.values).ends
            self.contacts = detect_contacts(sk, ends, self.feet, mo.frame_rate)
        path = state.motion_path
        editable = path and Path(path).suffix.lower() in (".amc", ".bvh")
        if editable and constraints_path(path).is_file():
            try:
                self.constraints = load_constraints(constraints_path(path), sk)
            except Exception as exc:  # noqa: BLE001 - shown in the window
                state.report_error(describe_exception(exc, constraints_path(path)))

    @property
    def n_frames(self) -> int:
        return self.source.n_frames if self.source is not None else 0

    # ---------------------------------------------------------------- editing
    def add(self, state: AppState) -> int | None:
        """A pin on the chain's end bone from the frame shown (:data:`NEW_LENGTH` long,
        :data:`NEW_BLEND` blends); returns its index (selected)."""
        n = self.n_frames
        if n < 2:
            return None
        rate = self.source.frame_rate
        f = state.clock.frame
        end = min(n - 1, f + max(1, int(round(NEW_LENGTH * rate))))
        blend = max(1, int(round(NEW_BLEND * rate)))
        bone = state.skeleton.names[state.end_bone]
        state.checkpoint()
        self.constraints.append(Constraint(bone, f, end, "pin", blend, blend))
        self.selected = len(self.constraints) - 1
        self.stale = True
        return self.selected

    def set_range(self, index: int, start: int, end: int, base: Constraint | None = None) -> None:
        """New frames ``start..end`` for constraint ``index``, from ``base`` (the
        constraint as it was when a drag began; default: as it is). A range of the same
        length moves its keyframes with it; a resized one drops the keys outside it (a
        keyframed constraint keeps at least its nearest key)."""
        c = self.constraints[index]
        b = c if base is None else base
        if (start, end) == (c.start, c.end):
            return
        if end - start == b.end - b.start:  # moved: every key goes with the bar
            keys = tuple(dataclasses.replace(k, frame=k.frame + start - b.start) for k in b.keys)
        else:
            keys = tuple(k for k in b.keys if start <= k.frame <= end)
        if b.hold == "keyframes" and not keys:
            mid = (start + end) / 2
            k = min(b.keys, key=lambda k: abs(k.frame - mid))
            keys = (dataclasses.replace(k, frame=min(max(k.frame, start), end)),)
        self.constraints[index] = dataclasses.replace(b, start=start, end=end, keys=keys)
        self.stale = True

    def set_key_frame(self, index: int, key: int, frame: int) -> None:
        """Move keyframe ``key`` of constraint ``index`` to ``frame`` (its position kept)."""
        c = self.constraints[index]
        if c.keys[key].frame == frame:
            return
        keys = list(c.keys)
        keys[key] = dataclasses.replace(keys[key], frame=frame)
        self.constraints[index] = dataclasses.replace(c, keys=tuple(keys))
        self.stale = True

    def delete(self, state: AppState | None = None, index: int | None = None) -> bool:
        """Remove constraint ``index`` (default: the selected one); one undo step of
        ``state``."""
        i = self.selected if index is None else index
        if i is None or not (0 <= i < len(self.constraints)):
            return False
        if state is not None:
            state.checkpoint()
        del self.constraints[i]
        self.selected = None
        self.stale = True
        return True

    def set_key(self, state: AppState) -> bool:
        """A keyframe at the frame shown on the selected constraint (made keyframed, its
        range grown to the frame if needed): at the goal of the selected effector when it is
        on the constraint's bone (with its orientation when that is on), else at the IK
        target's position, file units."""
        i = self.selected
        if i is None or not (0 <= i < len(self.constraints)):
            state.notice = "select a constraint on the timeline first"
            return False
        c, f = self.constraints[i], state.clock.frame
        keys = [k for k in c.keys if k.frame != f] if c.hold == "keyframes" else []
        keys.append(_key_here(state, c.bone, f))
        state.checkpoint()
        self.constraints[i] = dataclasses.replace(
            c, start=min(c.start, f), end=max(c.end, f), hold="keyframes", keys=tuple(keys)
        )
        self.stale = True
        return True

    # ---------------------------------------------------------------- preview
    def preview(self, state: AppState, values: np.ndarray | None) -> None:
        """Show ``values`` (the edit; None: the source) in the window from the frame shown."""
        if self.source is None:
            return
        self.edited = values
        state.motion = self.source if values is None else _with_values(self.source, values)
        state.show_frame(state.clock.frame)
        if values is not None and state.ik_enabled:
            # live IK would pull the chain to the ball on every frame, hiding the edit
            set_ik_enabled(state, False)
            state.notice = IK_OFF_NOTICE

    def ghost(self, state: AppState):
        """(starts, ends) (B, 3) of the source's pose at the frame shown while an edit is
        previewed and the ghost is on, else None."""
        if self.edited is None or not self.show_ghost or self.source is None:
            return None
        f = min(state.clock.frame, self.n_frames - 1)
        if self._ghost is None or self._ghost[0] != f:
            fk = forward_kinematics(state.skeleton, self.source.values[f])
            self._ghost = (f, (fk.starts, fk.ends))
        return self._ghost[1]

    # ------------------------------------------------------------------- jobs
    def _inputs(self, state: AppState):
        """What a job reads, copied now (on the GUI thread)."""
        if self.source is None or self.n_frames < 2:
            raise ValueError("no motion to edit")
        return state.skeleton, self.source.values.copy(), list(self.constraints), state.options

    def cleanup(self, state: AppState) -> Job | None:
        """Clean up the feet in a job: the contact pins replace the constraints (the
        others are kept) and the result is previewed."""
        if not self.feet:
            state.report_error("clean up feet: this skeleton has no lfoot/ltoes/rfoot/rtoes")
            return None
        sk, src, _, opts = self._inputs(state)
        rate, feet, contacts = self.source.frame_rate, self.feet, set(self.contacts)

        def done(result) -> None:
            state.checkpoint()
            kept = [c for c in self.constraints if not _is_contact_pin(c, contacts)]
            self.constraints = kept + list(result.constraints)
            self.selected, self.stale = None, False
            self.preview(state, result.values)
            after = max(result.slide_after, default=0.0)
            before = max(result.slide_before, default=0.0)
            line = f"feet cleaned up: largest slide {before:.3g} -> {after:.3g}"
            state.notice = line if state.notice != IK_OFF_NOTICE else f"{line}; {IK_OFF_NOTICE}"

        def run(progress):
            return self.solve_fn(
                sk, src, rate, cleanup=True, feet=feet, options=opts, progress=progress
            )

        return state.jobs.add(Job("cleanup", run, done))

    def solve(self, state: AppState) -> Job:
        """Solve the constraints in a job and preview the edit."""
        sk, src, cons, opts = self._inputs(state)
        rate = self.source.frame_rate

        def done(values) -> None:
            self.stale = False
            self.preview(state, values)

        def run(progress):
            return self.solve_fn(sk, src, rate, cons, options=opts, progress=progress).values

        return state.jobs.add(Job("solve", run, done))

    def save(self, state: AppState, path: str | Path) -> Job:
        """Bake (solve the constraints) in a job, then write the motion at ``path`` (AMC
        or BVH by its suffix, ``saving.write_motion``) and the constraints JSON beside it;
        a cancelled bake writes nothing."""
        sk, src, cons, opts = self._inputs(state)
        source, skeleton_path = self.source, state.skeleton_path

        def run(progress):
            rate = source.frame_rate
            frames = frames_progress(progress, len(src))
            edit = (
                self.solve_fn(sk, src, rate, cons, options=opts, progress=frames) if cons else None
            )
            values = edit.values if edit is not None else src
            writing(progress, path)
            asf = write_motion(_with_values(source, values), path, skeleton_path)
            save_constraints(cons, constraints_path(path), motion=Path(path).name)
            return values, asf

        def done(result) -> None:
            values, asf = result
            self.stale = False
            self.preview(state, values)
            line = saved_line("the edited motion", path, asf) + ", constraints beside it"
            state.notice = line if state.notice != IK_OFF_NOTICE else f"{line}; {IK_OFF_NOTICE}"

        return state.jobs.add(Job("bake", run, done, str(path)))


@dataclasses.dataclass(frozen=True, eq=False)
class ClipUndo:
    """The clip edit in an undo step: its constraints (immutable, replaced on each
    edit, so an unchanged one is the same object), the selection, the motion's
    generation they belong to."""

    generation: int
    constraints: tuple
    selected: int | None

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, ClipUndo)
            and (self.generation, self.selected) == (other.generation, other.selected)
            and len(self.constraints) == len(other.constraints)
            and all(a is b for a, b in zip(self.constraints, other.constraints, strict=True))
        )

    __hash__ = None


def _is_contact_pin(c: Constraint, contacts: set) -> bool:
    """Whether ``c`` is the pin an earlier clean-up made of a detected contact."""
    return c.kind == "pin" and any(
        (o.bone, o.start, o.end) == (c.bone, c.start, c.end) for o in contacts
    )


def _key_here(state: AppState, bone: str, frame: int) -> Key:
    e = state.effectors.current
    if e is None or state.skeleton.names[e.bone].lower() != bone.lower():
        return Key(frame, state.target.copy())
    position, rotation = e.goal()
    return Key(frame, position.copy(), rotation if e.use_orientation else None)

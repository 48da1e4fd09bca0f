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
from ..core.formats import save_motion_file
from ..core.skeleton import Motion
from .jobs import Job
from .state import AppState, describe_exception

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
        if path and Path(path).suffix.lower() == ".amc" and constraints_path(path).is_file():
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
        self.constraints.append(Constraint(bone, f, end, "pin", blend, blend))
        self.selected = len(self.constraints) - 1
        self.stale = True
        return self.selected

    def set_range(self, index: int, start: int, end: int) -> None:
        """New frames ``start..end`` for constraint ``index``; keys outside it are dropped
        (a keyframed constraint keeps at least its nearest key)."""
        c = self.constraints[index]
        if (start, end) == (c.start, c.end):
            return
        keys = tuple(k for k in c.keys if start <= k.frame <= end)
        if c.hold == "keyframes" and not keys:
            mid = (start + end) / 2
            k = min(c.keys, key=lambda k: abs(k.frame - mid))
            keys = (dataclasses.replace(k, frame=min(max(k.frame, start), end)),)
        self.constraints[index] = dataclasses.replace(c, start=start, end=end, keys=keys)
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

    def delete(self, index: int | None = None) -> bool:
        """Remove constraint ``index`` (default: the selected one)."""
        i = self.selected if index is None else index
        if i is None or not (0 <= i < len(self.constraints)):
            return False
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
            kept = [c for c in self.constraints if not _is_contact_pin(c, contacts)]
            self.constraints = kept + list(result.constraints)
            self.selected, self.stale = None, False
            self.preview(state, result.values)
            after = max(result.slide_after, default=0.0)
            before = max(result.slide_before, default=0.0)
            state.notice = f"feet cleaned up: largest slide {before:.3g} -> {after:.3g}"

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
        """Bake (solve the constraints) in a job, then write the AMC at ``path`` and the
        constraints JSON beside it; a cancelled bake writes nothing."""
        sk, src, cons, opts = self._inputs(state)
        source = self.source

        def run(progress):
            rate = source.frame_rate
            edit = (
                self.solve_fn(sk, src, rate, cons, options=opts, progress=progress)
                if cons
                else None
            )
            values = edit.values if edit is not None else src
            save_motion_file(_with_values(source, values), path)
            save_constraints(cons, constraints_path(path), motion=Path(path).name)
            return values

        def done(values) -> None:
            self.stale = False
            self.preview(state, values)
            state.notice = f"saved the edited motion to {path} (constraints beside it)"

        return state.jobs.add(Job("bake", run, done, str(path)))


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

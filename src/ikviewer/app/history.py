"""Undo and redo of (pose, target) snapshots."""

from __future__ import annotations

import numpy as np

MAX_UNDO = 200

Snapshot = tuple  # (pose (D,), target (3,), ...) arrays and comparable values


class UndoHistory:
    """Two stacks of (pose (D,), target (3,), ...) snapshots, at most ``MAX_UNDO``
    deep (the state adds its effector set's snapshot)."""

    def __init__(self) -> None:
        self.undo_stack: list[Snapshot] = []
        self.redo_stack: list[Snapshot] = []

    def clear(self) -> None:
        self.undo_stack.clear()
        self.redo_stack.clear()

    def checkpoint(self, snap: Snapshot) -> None:
        """Remember ``snap`` before an edit (the same as the last one is not repeated);
        a new edit clears the redo stack."""
        if self.undo_stack and _same(self.undo_stack[-1], snap):
            return
        self.undo_stack.append(snap)
        del self.undo_stack[:-MAX_UNDO]
        self.redo_stack.clear()

    def undo(self, now: Snapshot) -> Snapshot | None:
        """The snapshot to go back to (``now`` goes on the redo stack), None if none."""
        if not self.undo_stack:
            return None
        self.redo_stack.append(now)
        return self.undo_stack.pop()

    def redo(self, now: Snapshot) -> Snapshot | None:
        if not self.redo_stack:
            return None
        self.undo_stack.append(now)
        return self.redo_stack.pop()


def _same(a: Snapshot, b: Snapshot) -> bool:
    return len(a) == len(b) and all(
        np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y
        for x, y in zip(a, b, strict=True)
    )


def snapshot_of(state) -> Snapshot:
    """An :class:`~ikviewer.app.state.AppState`'s undo step: pose, target, effector set,
    then the value of each of its ``undo_parts`` (``(get, put)`` pairs: the window's clip
    edit registers its constraints; ``get()`` gives a comparable value)."""
    parts = tuple(get() for get, _ in state.undo_parts)
    return (state.pose.copy(), state.target.copy(), state.effectors.snapshot(), *parts)


def restore_into(state, snap: Snapshot | None) -> bool:
    """Bring ``state`` back to ``snap`` (:func:`snapshot_of`); False when there is none."""
    if snap is None:
        return False
    pose, target, effectors, *parts = snap
    for (_, put), value in zip(state.undo_parts, parts, strict=False):
        put(value)
    if pose.shape == state.pose.shape:
        state._set_pose(pose)
    state.target = state.clamp_target(target)
    state.effectors.restore(effectors)
    state.effectors.results = state.effectors.goals = state.effectors.carry = None
    state.touch()
    return True

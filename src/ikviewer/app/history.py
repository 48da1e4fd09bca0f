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

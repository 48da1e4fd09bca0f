"""Choosing chains on a skeleton: the default chain, a chain's reach, leaves below a bone."""

from __future__ import annotations

import numpy as np

from ..core.skeleton import Skeleton
from ..errors import InputError

#: chains tried in order for the default selection: (start, end)
PREFERRED_CHAINS = (("lowerback", "rhand"), ("lowerback", "rfingers"), ("lowerback", "rwrist"))


def default_chain(sk: Skeleton) -> tuple[int, int]:
    """(start, end) bone indices: lowerback -> rhand when the skeleton has them, else
    the longest path from a child of the root to a leaf."""
    for s, e in PREFERRED_CHAINS:
        try:
            si, ei = sk.bone_index(s), sk.bone_index(e)
        except InputError:
            continue
        if si in sk.ancestors(ei)[1:]:
            return si, ei
    if sk.n_bones < 2:
        raise InputError("the skeleton has no bone besides the root: nothing to solve")
    depth = np.zeros(sk.n_bones, dtype=np.int64)
    reach = np.zeros(sk.n_bones)
    for i in range(1, sk.n_bones):
        depth[i] = depth[sk.parents[i]] + 1
        reach[i] = reach[sk.parents[i]] + sk.lengths[i]
    leaves = [i for i in range(1, sk.n_bones) if not sk.children[i]]
    end = max(leaves, key=lambda i: (depth[i], reach[i]))
    anc = sk.ancestors(end)
    start = anc[-2] if len(anc) >= 3 else 0  # the root's child on the path
    if start == end:
        start = 0
    return start, end


def chain_reach(sk: Skeleton, start: int, end: int) -> float:
    """Sum of the bone lengths from ``end`` up to ``start`` or the root (file units)."""
    total = 0.0
    for i in sk.ancestors(end):
        total += float(sk.lengths[i])
        if i == start:
            break
    return total


def deepest_leaf(sk: Skeleton, bone: int) -> int:
    """The leaf below ``bone`` farthest down (most bones, then longest); ``bone`` itself
    when it has no child."""
    best, best_key = bone, (0, 0.0)
    stack = [(bone, 0, 0.0)]
    while stack:
        i, d, r = stack.pop()
        if (d, r) > best_key:
            best, best_key = i, (d, r)
        for c in sk.children[i]:
            stack.append((c, d + 1, r + float(sk.lengths[c])))
    return best


def other_bone_for(sk: Skeleton, bone: int, role: str) -> int:
    """When ``bone`` is chosen as ``role`` ("start" or "end") and the other end of the
    chain is that same bone, the bone that takes the other role: the deepest leaf below
    a start, the parent of an end (or a leaf elsewhere when it is the root)."""
    if role == "start":
        leaf = deepest_leaf(sk, bone)
        if leaf != bone:
            return leaf
        return int(sk.parents[bone]) if bone != 0 else default_chain(sk)[1]
    return int(sk.parents[bone]) if bone != 0 else default_chain(sk)[1]


def chain_for_choice(
    sk: Skeleton, bone: int, role: str, start: int, end: int
) -> tuple[int, int, int | None]:
    """The chain after ``bone`` is chosen as ``role`` ("start" or "end") of the chain
    ``start -> end``: ``(start, end, changed)`` where ``changed`` is the other bone when
    it had to change too (it was ``bone`` itself), else None."""
    other = end if role == "start" else start
    changed = None
    if other == bone:
        other = changed = other_bone_for(sk, bone, role)
    return (bone, other, changed) if role == "start" else (other, bone, changed)


def reach_point(sk: Skeleton, fk, start: int, end: int) -> np.ndarray:
    """A point the chain reaches with a gentle move (3,): from the end effector, 30% of
    the chain's reach forward and up (the root's +Z, the CMU front, and +Y)."""
    reach = chain_reach(sk, start, end)
    rot = fk.rotations[0] if sk.n_bones else np.eye(3)
    d = rot @ np.array([0.0, 0.0, 1.0]) + 0.6 * (rot @ np.array([0.0, 1.0, 0.0]))
    return fk.ends[end] + 0.3 * reach * d / np.linalg.norm(d)


def apply_chain(state, start: str | None, end: str | None) -> None:
    """``--start`` / ``--end`` of ``view``, ``render``: set the state's chain (either end
    alone keeps the other), InputError when the bones make no chain."""
    if start is None and end is None:
        return
    sk = state.skeleton
    s = sk.bone_index(start) if start is not None else None
    e = sk.bone_index(end) if end is not None else None
    ok = (
        state.set_chain(s, e)
        if s is not None and e is not None
        else state.set_start(s)
        if s is not None
        else state.set_end(e)
    )
    if not ok:
        raise InputError(state.error or "bad chain")
    state.clear_error()
    state.set_target(state.default_target())

"""Rest-pose alignment: how a source bone's rotation becomes a target bone's.

Rest world rotation of bone i: ``G0_i = O @ C_i`` (the root: ``O``). At frame f a source
bone has turned by ``D(f) = G_s(f) @ G0_s^-1`` in the world. For a mapped pair the
alignment ``A`` is the smallest rotation taking the target bone's rest direction onto the
source's (for several source bones on one target bone: the direction from the first one's
start to the last one's end), so a target in a T-pose follows an A-pose take and bones
whose local axes differ do not twist. The target bone's world rotation is then
``G_t(f) = D(f) @ A @ G0_t``: its direction is the source bone's direction at that frame,
its twist the source's twist about it. The local rotation that gives it is
``M_t = C_t^-1 @ C_p @ G_p^-1 @ G_t`` on the parent ``G_p`` the target actually reached,
expressed in the bone's dofs (``_kernel.decompose``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..fk import rest_positions
from ..skeleton import Skeleton


@dataclass(frozen=True)
class Pair:
    """A target bone and what drives it: ``source`` the (deepest) source bone index,
    ``align`` (3, 3) the rest alignment ``A``."""

    target: int
    source: int
    align: np.ndarray


def rest_rotations(sk: Skeleton) -> np.ndarray:
    """(B, 3, 3) rest world rotations ``O @ C_i`` (the root's: ``O``)."""
    return sk.root_frame[None] @ sk.frames


def smallest_rotation(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(3, 3) the smallest rotation taking direction ``u`` onto ``v`` (identity when either
    is zero; a half turn about an axis normal to ``u`` when they are opposite)."""
    nu, nv = float(np.linalg.norm(u)), float(np.linalg.norm(v))
    if nu < 1e-12 or nv < 1e-12:
        return np.eye(3)
    a, b = u / nu, v / nv
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        n = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
        n /= np.linalg.norm(n)
        return 2.0 * np.outer(n, n) - np.eye(3)
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * (kx @ kx)


def pairs(source: Skeleton, target: Skeleton, mapping: dict[str, str]) -> list[Pair]:
    """One :class:`Pair` per mapped target bone, in the target's (breadth-first) order."""
    s_start, s_end = rest_positions(source)
    t_start, t_end = rest_positions(target)
    groups: dict[int, list[int]] = {}
    for s, t in mapping.items():
        groups.setdefault(target.bone_index(t), []).append(source.bone_index(s))
    out = []
    for t in sorted(groups):
        srcs = sorted(groups[t])  # breadth-first: the first is nearest the root
        deep = max(srcs, key=lambda b: len(source.ancestors(b)))
        first = min(srcs, key=lambda b: len(source.ancestors(b)))
        if t == 0:
            align = np.eye(3)
        else:
            align = smallest_rotation(t_end[t] - t_start[t], s_end[deep] - s_start[first])
        out.append(Pair(t, deep, align))
    return out

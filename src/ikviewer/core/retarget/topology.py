"""A skeleton's limbs found from its shape in the rest pose, names aside.

World Y is up and the character faces +Z, so its left is +X (the ASF convention, and
CMU's). The head is the leaf bone ending highest; the trunk is the path from the root to
it. The legs are the two leaf chains ending lowest, one on each side of the root, well
below it; the arms are the remaining leaf chains reaching furthest to each side. A limb
runs from where its path leaves the trunk to its leaf.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ..fk import rest_positions
from ..skeleton import Skeleton

#: a leg's end lies at least this fraction of the skeleton's height below the root
LEG_DROP = 0.25


@dataclass(frozen=True)
class Limbs:
    """Bone indices of each limb, from the trunk outward (the root not included)."""

    lleg: tuple[int, ...]
    rleg: tuple[int, ...]
    larm: tuple[int, ...]
    rarm: tuple[int, ...]
    trunk: tuple[int, ...]

    @property
    def feet(self) -> tuple[int, ...]:
        """The last two bones with a length of each leg (foot and toes), left then right."""
        return self.lleg[-2:] + self.rleg[-2:]


def _path(sk: Skeleton, leaf: int) -> list[int]:
    return [b for b in reversed(sk.ancestors(leaf)) if b != 0]


def find_limbs(sk: Skeleton) -> Limbs:
    """The limbs of ``sk`` (see the module docstring); InputError when two legs are not
    found."""
    starts, ends = rest_positions(sk)
    h = max(sk.height(), 1e-9)
    leaves = [b for b in range(1, sk.n_bones) if not sk.children[b]]
    if not leaves:
        raise InputError("the target has no bones below its root: no legs found")
    root = ends[0]
    head = max(leaves, key=lambda b: ends[b, 1])
    trunk = _path(sk, head)
    low = [b for b in leaves if ends[b, 1] < root[1] - LEG_DROP * h and b != head]
    left = [b for b in low if ends[b, 0] > root[0]]
    right = [b for b in low if ends[b, 0] < root[0]]
    if not left or not right:
        name = sk.path or sk.name or "the skeleton"
        raise InputError(
            f"{name}: no legs found (two chains from the root ending low, one on each side)"
        )
    ll = min(left, key=lambda b: ends[b, 1])
    rl = min(right, key=lambda b: ends[b, 1])

    def branch(leaf):
        return tuple(b for b in _path(sk, leaf) if b not in trunk)

    lleg, rleg = branch(ll), branch(rl)
    taken = set(trunk) | set(lleg) | set(rleg)
    rest = [b for b in leaves if b not in taken and not set(_path(sk, b)) & (set(lleg) | set(rleg))]
    arms = [b for b in rest if ends[b, 1] > root[1]]
    larm = branch(max(arms, key=lambda b: ends[b, 0])) if arms else ()
    rarm = branch(min(arms, key=lambda b: ends[b, 0])) if arms else ()
    if larm == rarm:
        larm, rarm = (larm, ()) if arms and ends[arms[0], 0] > root[0] else ((), rarm)
    return Limbs(lleg, rleg, larm, rarm, tuple(trunk))


def hip_height(sk: Skeleton, limbs: Limbs) -> float:
    """Rest-pose height of the hip joints above the lowest point of the legs (the mean of
    both legs), file units: the hip is where the first bone of a leg with rotation dofs
    starts."""
    starts, ends = rest_positions(sk)
    out = []
    for leg in (limbs.lleg, limbs.rleg):
        hip = next((b for b in leg if (sk.dof_kind[sk.dof_slice(b)] < 3).any()), leg[0])
        low = min(float(ends[b, 1]) for b in leg)
        out.append(float(starts[hip, 1]) - low)
    value = float(np.mean(out))
    if not value > 0:
        raise InputError("the legs do not reach below the hips in the rest pose")
    return value

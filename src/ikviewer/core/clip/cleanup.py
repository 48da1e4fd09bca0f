"""Foot-skate cleanup (after Kovar, Schreiner & Gleicher 2002).

Every detected contact becomes a ``pin`` constraint on its bone's end point at one
position, the mean of the source's positions over the contact. Positions only, as Kovar
et al. pin footplants: the foot's end point and, while the toes are down, the toes' end
point fix the foot on the floor, and the foot's roll stays with the source (the posture);
a held mean orientation on top could not always be met beside them by a straight leg,
and a missed pin slides. The edges blend over ``blend`` seconds (at least one frame) on each side,
so the change fades in before the foot lands and out after it lifts; between two
contacts of one bone closer than that, the blends share the gap (one fades out as the
other fades in). The clip solve
then meets the pins on every contact frame (moving the legs' dofs and the root's
translation) and leaves every frame outside the contacts plus blends as it was.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..fk import forward_kinematics
from ..skeleton import Skeleton
from .constraints import Constraint
from .contacts import Contact
from .solve import ClipEdit

#: default blend length on each side of a contact, seconds
BLEND_SECONDS = 0.2
#: the root's translation may move where a pin needs it (hip height); without it, a
#: planted foot out of the leg's reach is missed and the knee snaps straight
MOVE_ROOT = True


@dataclass
class Cleanup:
    """What :func:`cleanup_feet` returns: the edit, the contacts found, the constraints
    made from them, and each contact's slide before and after (file length units)."""

    edit: ClipEdit
    contacts: list[Contact]
    constraints: list[Constraint]
    slide_before: list[float]
    slide_after: list[float]

    @property
    def values(self) -> np.ndarray:
        return self.edit.values


def contact_constraints(
    skeleton: Skeleton,
    source: np.ndarray,
    contacts: Sequence[Contact],
    frame_rate: float,
    blend: float = BLEND_SECONDS,
    fk=None,
) -> list[Constraint]:
    """One fixed pin per contact (see the module docstring). ``source``: (F, D)."""
    fk = fk if fk is not None else forward_kinematics(skeleton, source)
    frames = max(1, int(round(blend * frame_rate)))
    out: list[Constraint] = []
    held: dict[int, tuple[int, np.ndarray]] = {}  # contact index -> (bone, pinned end point)
    for n, c in enumerate(contacts):
        b = skeleton.bone_index(c.bone)
        sl = slice(c.start, c.end + 1)
        pos = fk.ends[sl, b].mean(axis=0)
        parent = _overlapping_parent(skeleton, contacts, n)
        if parent is not None and parent in held:
            # the pins must agree: this end point sits one bone length from its parent's
            centre = held[parent][1]
            d = pos - centre
            norm = float(np.linalg.norm(d))
            if norm > 0:
                pos = centre + d / norm * float(
                    np.linalg.norm(fk.ends[c.start, b] - fk.starts[c.start, b])
                )
        held[n] = (b, pos)
        before = [o.end for o in contacts if o.bone == c.bone and o.end < c.start]
        after = [o.start for o in contacts if o.bone == c.bone and o.start > c.end]
        # a blend reaches no further than the bone's neighbouring contact: in the gap
        # between two, one fades out while the other fades in (weights summing to 1)
        bin_ = min([frames] + [c.start - e - 1 for e in before])
        bout = min([frames] + [s - c.end - 1 for s in after])
        out.append(
            Constraint(
                c.bone, c.start, c.end, "pin", max(bin_, 0), max(bout, 0), "fixed", False, pos
            )
        )
    return out


def _overlapping_parent(skeleton: Skeleton, contacts: Sequence[Contact], n: int) -> int | None:
    """Index of the contact of ``contacts[n]``'s parent bone that overlaps it most."""
    c = contacts[n]
    parent = int(skeleton.parents[skeleton.bone_index(c.bone)])
    best, best_overlap = None, 0
    for i, o in enumerate(contacts):
        if i != n and skeleton.bone_index(o.bone) == parent:
            overlap = min(c.end, o.end) - max(c.start, o.start) + 1
            if overlap > best_overlap:
                best, best_overlap = i, overlap
    return best


def max_dof_steps(values: np.ndarray) -> np.ndarray:
    """(D,) largest frame-to-frame change of each dof of (F, D) values (radians or length
    units)."""
    if values.shape[0] < 2:
        return np.zeros(values.shape[1])
    return np.abs(np.diff(values, axis=0)).max(axis=0)

"""How far a motion leaves its skeleton's joint limits: the frames and dofs outside them
and the largest excess. A motion read onto the wrong skeleton, or a take beyond its own
limits, shows at once (an AMC header's ``#!OML:ASF`` name is no check: CMU's own files
name other skeletons)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .skeleton import Motion

#: values within this of a limit count as inside it (the rounding of the files' decimals):
#: radians for rotations, file units for translations
TOLERANCE = 1e-5


@dataclass(frozen=True)
class LimitExcess:
    """``frames`` of ``n_frames`` have a dof outside its limits; ``dofs``: how many
    dofs are outside in some frame; the largest rotation excess ``largest`` (radians,
    0 when only translations are outside) at dof ``dof`` ("bone.rx") in ``frame``
    (0-based)."""

    frames: int
    n_frames: int
    dofs: int
    largest: float
    dof: str
    frame: int
    #: how many dofs have a finite limit (0: nothing to check, e.g. a BVH skeleton)
    limited: int = 1

    @property
    def outside(self) -> bool:
        return self.frames > 0

    def line(self) -> str:
        """One line for a user: ``N of M frames outside the joint limits (K dofs);
        largest excess X deg (bone.rz, frame F)``, or that the motion is within them."""
        if not self.limited:
            return "none to check (the skeleton has no joint limits)"
        if not self.outside:
            every = "the frame" if self.n_frames == 1 else f"all {self.n_frames} frames"
            return f"{every} within the skeleton's joint limits"
        fs = "" if self.n_frames == 1 else "s"
        ds = "" if self.dofs == 1 else "s"
        out = (
            f"{self.frames} of {self.n_frames} frame{fs} outside the skeleton's joint "
            f"limits ({self.dofs} dof{ds})"
        )
        if self.largest > 0:
            deg = math.degrees(self.largest)
            out += f"; largest excess {deg:.1f} deg ({self.dof}, frame {self.frame})"
        return out


def limit_excess(motion: Motion) -> LimitExcess:
    """The :class:`LimitExcess` of ``motion`` against ``motion.skeleton``'s limits
    (values (F, D), limits (D, 2); unlimited dofs never count)."""
    sk = motion.skeleton
    v = np.asarray(motion.values, dtype=np.float64)
    lo, hi = sk.limits[:, 0], sk.limits[:, 1]
    with np.errstate(invalid="ignore"):
        excess = np.maximum(lo - v, v - hi)  # (F, D), > 0 outside
    excess = np.where(np.isfinite(excess), excess, 0.0)
    out = excess > TOLERANCE
    rotation = np.array([t[0] == "r" for i in range(sk.n_bones) for t in sk.dofs[i]], dtype=bool)
    rot = np.where(out & rotation[None, :], excess, 0.0)
    if rot.size and rot.max() > 0:
        f, d = np.unravel_index(int(np.argmax(rot)), rot.shape)
        largest, dof, frame = float(rot[f, d]), sk.dof_names[d], int(f)
    else:
        largest, dof, frame = 0.0, "", 0
    limited = int((np.isfinite(lo) | np.isfinite(hi)).sum())
    n_out, n_dofs = int(out.any(axis=1).sum()), int(out.any(axis=0).sum())
    return LimitExcess(n_out, int(v.shape[0]), n_dofs, largest, dof, frame, limited)


def further_beyond(skeleton, source: np.ndarray, edited: np.ndarray) -> float:
    """The most any rotation dof of ``edited`` (F, D) goes further beyond one of its
    limits than it does anywhere in ``source`` (F, D): radians, 0 when no dof does. The
    limits policy (docs/ik.md) keeps this 0 in every solve."""
    rot = skeleton.rotation_mask
    lo, hi = skeleton.limits[rot, 0], skeleton.limits[rot, 1]
    source = np.asarray(source, float)[:, rot]
    edited = np.asarray(edited, float)[:, rot]

    def worst(v):
        with np.errstate(invalid="ignore"):
            e = np.maximum(lo - v, v - hi).max(axis=0, initial=-np.inf)
        return np.where(np.isfinite(e), e, -np.inf)

    extra = worst(edited) - np.maximum(worst(source), 0.0)
    extra = extra[np.isfinite(extra)]
    return float(max(extra.max(initial=0.0), 0.0))


def excess_doc(ex: LimitExcess) -> dict:
    """The JSON form of a :class:`LimitExcess` for reports (degrees)."""
    return {
        "frames_outside": ex.frames,
        "dofs_outside": ex.dofs,
        "largest_excess_deg": round(math.degrees(ex.largest), 6),
        "largest_at": {"dof": ex.dof, "frame": ex.frame} if ex.largest > 0 else None,
    }

"""The IK pass of a retarget: the transferred take corrected frame by frame with the clip
solve's compiled frame loop (:class:`~ikviewer.core.clip.goals.GoalSolver`, the one IK
engine; the root translates, its rotation follows the transfer).

- Goals: the feet, hands and head at the scaled source positions (``goals``, file units
  of the target). Frames in a source foot contact hold that foot as a *pin*, exactly, at
  one position per contact; around a contact the goal runs into and out of that
  position over :data:`BLEND_SECONDS`, so the foot lands where it will stay.
- The posture pulled toward is the transferred frame (limbs keep the source's
  directions where the goals leave them free); the start is the previous frame's
  solution moved by the transfer's change since then.
- Limits and the velocity limit are the clip solve's (one policy with the rest of the
  package's editing: :func:`~ikviewer.core.limits.take_limits`, each dof as far as
  its ASF limits or as far as the transferred take itself goes, whichever is wider; and
  :func:`~ikviewer.core.limits.velocity_limits`, a dof moves between two frames at
  most a little more than the transfer's own largest step of that dof). Both are hard
  bounds inside every frame's solve, pins included: a contact's first frame cannot pop.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from ..clip.constraints import smoothstep
from ..clip.goals import GoalSolver
from ..limits import take_limits
from ..options import SolverOptions
from ..skeleton import Skeleton

#: how long a foot's goal takes to run into and out of a contact, seconds
BLEND_SECONDS = 0.2
#: a hand's or the head's goal counts this much against a free foot's
HAND_WEIGHT = 0.3


def blended_goals(goals: np.ndarray, pins: np.ndarray, held: np.ndarray, rate: float):
    """One effector's goal (F, 3): ``pins`` (F, 3) where ``held`` (F,) bool, elsewhere
    ``goals`` (F, 3) moved toward the nearest contact's pin, smoothly, within the blend;
    and the (F,) bool mask of the blend's frames."""
    n = goals.shape[0]
    blend = max(1, int(round(BLEND_SECONDS * rate)))
    out = goals.copy()
    out[held] = pins[held]
    if not held.any():
        return out, np.zeros(n, dtype=bool)
    idx = np.arange(n)
    on = np.nonzero(held)[0]
    # the nearest held frame before and after each frame
    prev = np.maximum.accumulate(np.where(held, idx, -1))
    nxt = np.minimum.accumulate(np.where(held, idx, n)[::-1])[::-1]
    acc, wsum = np.zeros((n, 3)), np.zeros(n)
    for near, ok in ((prev, prev >= 0), (nxt, nxt < n)):
        d = np.abs(idx - np.where(ok, near, 0))
        w = np.where(ok & ~held, 1.0 - smoothstep(np.minimum(d / (blend + 1.0), 1.0)), 0.0)
        k = np.clip(near, on[0], on[-1])
        acc += w[:, None] * (pins[k] - goals[k])
        wsum += w
    free = ~held & (wsum > 0)
    scale = np.where(wsum > 1.0, 1.0 / np.maximum(wsum, 1e-12), 1.0)
    out[free] += (acc * scale[:, None])[free]
    return out, free


@dataclasses.dataclass
class PassResult:
    """What :func:`ik_pass` returns: the values (F, D) and the counts the report needs."""

    values: np.ndarray
    limit_clamps: int
    iterations: int


def pass_options(target: Skeleton) -> SolverOptions:
    """The per-frame solve of the IK pass: converged to 1e-5 x the target's height."""
    return SolverOptions(
        epsilon=1e-5 * max(target.height(), 1e-9), max_iterations=30, angle_epsilon=1e-4
    )


def ik_pass(
    target: Skeleton,
    transferred: np.ndarray,
    bones: list[int],
    goals: np.ndarray,
    held: np.ndarray,
    weights: np.ndarray,
    options: SolverOptions | None = None,
    progress: Callable[[float], object] | None = None,
) -> PassResult:
    """Solve every frame (see the module docstring). ``bones`` (E,) effector bones,
    ``goals`` (F, E, 3) their goals (pins where ``held`` (F, E) is True), ``weights`` (E,)
    position weights of the goals (0: the effector is placed only where it is held);
    ``progress(fraction)`` is called every ``CLIP_CHUNK`` frames (it may raise to stop:
    the viewer's Cancel; returning False stops with :class:`~ikviewer.errors.Cancelled`)."""
    out = np.array(transferred, dtype=np.float64, copy=True)
    n = out.shape[0]
    if not len(bones) or n == 0:
        return PassResult(out, 0, 0)
    solver = GoalSolver(target, bones, move_root=True, options=options or pass_options(target))
    wp = np.where(held, 1.0, np.broadcast_to(np.asarray(weights, float), held.shape))
    e = len(bones)
    gr = np.broadcast_to(np.eye(3), (n, e, 3, 3))
    disp, _err, iters = solver.solve_frames(
        out, np.arange(n), goals, gr, wp, np.zeros((n, e)), pins=held, progress=progress
    )
    cols = solver.columns
    out[:, cols] += disp
    lo, hi = take_limits(target, transferred, cols, False)
    at = (np.isfinite(target.limits[cols, 0]) & (np.abs(out[:, cols] - lo) < 1e-9)) | (
        np.isfinite(target.limits[cols, 1]) & (np.abs(out[:, cols] - hi) < 1e-9)
    )
    moved = np.abs(disp) > 1e-9
    return PassResult(out, int((at & moved).sum()), iters)

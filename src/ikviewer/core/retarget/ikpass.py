"""The IK pass of a retarget: the transferred take corrected frame by frame with the
full-body solver (:class:`~ikviewer.core.body.BodySolver`, root free, strict priorities).

- Goals: the feet, hands and head at the scaled source positions (``goals``, file units
  of the target). Frames in a source foot contact hold that foot as a *pin*, exactly, at
  one position per contact; around a contact the goal runs into and out of that
  position over :data:`BLEND_SECONDS`, so the foot lands where it will stay.
- The posture pulled toward is the transferred frame (limbs keep the source's
  directions where the goals leave them free); the start is the previous frame's
  solution moved by the transfer's change since then.
- Limits (one policy with the rest of the package's editing): each target dof may go as
  far as its ASF limits or as far as the transferred take itself goes, whichever is
  wider; the solver never takes it beyond that.
- Velocity limit: a dof other than the root's moves between two frames at most ``1.2 x``
  the transfer's own largest step of that dof ``+ 0.5 degree`` (or ``1e-3 x`` height for
  translations); a solution that would jump further is clamped there, on frames
  without pins (the pins come first). The root's angles are free:
  near a gimbal pose its Euler angles jump as the source's own do, while the body barely
  turns.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from ..body import BodySolver
from ..clip.cleanup import max_dof_steps
from ..clip.constraints import smoothstep
from ..effectors import Effector
from ..options import SolverOptions
from ..skeleton import Skeleton

#: how long a foot's goal takes to run into and out of a contact, seconds
BLEND_SECONDS = 0.2
#: a hand's or the head's goal counts this much against a free foot's
HAND_WEIGHT = 0.3
#: how readily the root moves against the other dofs (small: the pelvis keeps the
#: source's turn, the legs and the hips' height do the reaching)
ROOT_WEIGHT = 0.05
#: the velocity limit: this times the transfer's largest step of a dof, plus the margin
STEP_FACTOR = 1.2
STEP_MARGIN = math.radians(0.5)
#: the margin for translation dofs, in target heights
STEP_MARGIN_LENGTH = 1e-3
#: ``progress(fraction)`` is called every this many frames
PROGRESS_EVERY = 32


def frames_with_progress(n: int, progress: Callable[[float], object] | None = None):
    """``range(n)``, calling ``progress(f / n)`` every :data:`PROGRESS_EVERY` frames (it
    may raise to stop the loop: the viewer's Cancel)."""
    for f in range(n):
        if progress is not None and f % PROGRESS_EVERY == 0:
            progress(f / n)
        yield f


def policy_limits(sk: Skeleton, values: np.ndarray) -> np.ndarray:
    """(D, 2) the ASF limits widened to what ``values`` (F, D) itself does."""
    lim = sk.limits.copy()
    lim[:, 0] = np.minimum(lim[:, 0], values.min(axis=0))
    lim[:, 1] = np.maximum(lim[:, 1], values.max(axis=0))
    return lim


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


def _misses(res) -> tuple[float, float]:
    """(largest pin error, weighted goal error) of a solve, to compare two."""
    pins = [e.error for e in res.effectors if e.kind == "pin"]
    return (max(pins, default=0.0), res.error)


@dataclasses.dataclass
class PassResult:
    """What :func:`ik_pass` returns: the values (F, D) and the counts the report needs."""

    values: np.ndarray
    limit_clamps: int
    velocity_clamps: int
    iterations: int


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
    ``progress`` as in :func:`frames_with_progress`."""
    lim = policy_limits(target, transferred)
    sk = dataclasses.replace(target, limits=lim, warnings=[])
    h = max(target.height(), 1e-9)
    o = options or SolverOptions(epsilon=1e-5 * h, max_iterations=30, angle_epsilon=1e-4)
    solver = BodySolver(sk, root="free", weights={sk.names[0]: ROOT_WEIGHT})
    vmax = STEP_FACTOR * max_dof_steps(transferred)
    vmax += np.where(target.rotation_mask, STEP_MARGIN, STEP_MARGIN_LENGTH * h)
    vmax[target.dof_slice(0)] = np.inf  # the root's angles turn as the source's do
    out = np.empty_like(transferred)
    names = [sk.names[b] for b in bones]
    prev = None
    clamps = iters = 0
    pins: list = [None] * len(names)
    for f in frames_with_progress(transferred.shape[0], progress):
        start = transferred[f] if prev is None else prev + (transferred[f] - transferred[f - 1])
        start = np.clip(start, lim[:, 0], lim[:, 1])
        effs = []
        for k, n in enumerate(names):
            if held[f, k]:  # one pin object for the whole contact (its goal holds still)
                if f == 0 or not held[f - 1, k] or pins[k] is None:
                    pins[k] = Effector.pin(n, goals[f, k])
                effs.append(pins[k])
            elif weights[k] > 0:
                effs.append(Effector(n, goals[f, k], position_weight=weights[k]))
        res = solver.solve(start, effs, o, posture=transferred[f])
        iters += res.iterations
        if prev is not None and held[f].any() and _misses(res)[0] > 1e-9 * h:
            # a warm start across a fast turn can stall: try from the transfer itself
            again = solver.solve(np.clip(transferred[f], lim[:, 0], lim[:, 1]), effs, o,
                                 posture=transferred[f])  # fmt: skip
            iters += again.iterations
            if _misses(again) < _misses(res):
                res = again
        q = res.pose
        if prev is not None:
            step = q - prev
            over = np.abs(step) > vmax
            if over.any() and not held[f].any():  # the pins come first
                clamps += int(over.sum())
                q = prev + np.clip(step, -vmax, vmax)
        out[f] = q
        prev = q
    lo, hi = np.isfinite(target.limits[:, 0]), np.isfinite(target.limits[:, 1])
    at = (lo & (np.abs(out - lim[:, 0]) < 1e-9)) | (hi & (np.abs(out - lim[:, 1]) < 1e-9))
    moved = np.abs(out - transferred) > 1e-9
    return PassResult(out, int((at & moved).sum()), clamps, iters)

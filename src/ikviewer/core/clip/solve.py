"""Solving a clip: constraints over time -> an edited motion (pure: arrays in, arrays out).

1. Every constraint's weight ramp (``constraint_weights``) and held track (``held_track``).
2. Every frame inside some constraint's range is solved, in order, each from the
   previous frame's solution (its change against the source carried onto this frame), by
   :class:`~ikviewer.core.clip.goals.GoalSolver`: the goals are what the constraints in
   range hold (the mean, where two on one bone overlap; blends of a bone's other
   constraints do not pull inside one of its ranges), pins at weight 1 and goals at
   :data:`GOAL_WEIGHT`. The solve keeps every dof the goals leave free at the source.
3. The displacement map (Lee & Shin 1999; the blending of Kovar et al. 2002): per dof,
   ``edited = source + d(f)``. Inside a range of a constraint the dof serves, ``d`` is
   the solve's change. Between ranges (and before the first, after the last), ``d`` runs
   smoothly from the change at the range edge on the left to the one on the right
   (smoothstep), times the envelope ``min(1, sum of the weights of the constraints the
   dof serves)``: the change fades in and out with the blends, never pops, and outside
   the ranges plus blends (envelope 0) the motion is the source, bit for bit. Only the
   dofs of the constrained bones' ancestors (not the root's rotation) and, for pins, the
   root's translation ever change.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..fk import forward_kinematics
from ..limits import take_limits
from ..options import SolverOptions
from ..rotations import exp_rotation, log_rotation
from ..skeleton import Skeleton
from ..solver_constants import GOAL_WEIGHT
from .constraints import (
    Constraint,
    constraint_weights,
    held_track,
    smoothstep,
)
from .goals import GoalSolver


@dataclass
class ClipEdit:
    """What :func:`solve_clip` returns.

    - ``values``: (F, D) the edited motion (radians, file length units)
    - ``weights``: (C, F) each constraint's weight per frame (for a timeline)
    - ``columns``: (K,) int64 the dofs that may have changed
    - ``error``: (F,) largest position error of the goals after the solve (file units;
      0 where nothing was solved)
    - ``iterations``: solver steps over the clip
    """

    values: np.ndarray
    weights: np.ndarray
    columns: np.ndarray
    error: np.ndarray
    iterations: int


def solve_clip(
    skeleton: Skeleton,
    source,
    constraints: Sequence[Constraint],
    options: SolverOptions | None = None,
    move_root: bool = True,
    progress=None,
    fk=None,
) -> ClipEdit:
    """The edited motion of ``source`` (F, D) under ``constraints``; see the module doc.

    ``progress(fraction) -> bool | None``, if given, is called as the solve goes (for a
    progress bar); returning False stops it (:class:`~ikviewer.errors.Cancelled`).
    ``fk``: the source's :func:`~ikviewer.core.fk.forward_kinematics` if the caller has
    it (else it is computed)."""
    sk = skeleton
    src = np.ascontiguousarray(sk.check_pose(source), dtype=np.float64).reshape(-1, sk.n_dofs)
    n = src.shape[0]
    cons = list(constraints)
    for c in cons:
        sk.bone_index(c.bone)
    weights = np.stack([constraint_weights(c, n) for c in cons]) if cons else np.zeros((0, n))
    if not cons or not weights.any():
        return ClipEdit(src.copy(), weights, np.zeros(0, np.int64), np.zeros(n), 0)
    bones = sorted({sk.bone_index(c.bone) for c in cons})
    any_pin = any(c.kind == "pin" for c in cons)
    solver = GoalSolver(sk, bones, move_root=move_root and any_pin, options=options)
    fk = fk if fk is not None else forward_kinematics(sk, src)
    full = weights >= 1.0
    gp, gr, wp, wr, bw, held = _goal_tracks(sk, cons, weights, bones, fk)
    frames = np.nonzero(full.any(axis=0))[0]
    # a pin holds where one of the bone's pin constraints is in range (a goal's weight is
    # GOAL_WEIGHT); between two ranges the blend of what they hold is a goal, not a pin
    pins = held[frames] & (wp[frames] >= 1.0)
    disp, err, steps = solver.solve_frames(
        src, frames, gp[frames], gr[frames], wp[frames], wr[frames], bw[frames], progress, pins
    )
    d = np.zeros((n, solver.columns.size))
    d[frames] = disp
    d = _displacement_map(sk, cons, weights, full, solver.columns, d)
    out = src.copy()
    out[:, solver.columns] += d
    if solver.options.use_limits:
        # the blends, too, stay within the take's ranges (the solved frames already do)
        lo, hi = take_limits(sk, src, solver.columns, solver.options.strict_limits)
        moved = out[:, solver.columns]
        out[:, solver.columns] = np.where(d != 0.0, np.clip(moved, lo, hi), moved)
    error = np.zeros(n)
    error[frames] = err[:, 0]
    return ClipEdit(out, weights, solver.columns.copy(), error, steps)


def _goal_tracks(sk: Skeleton, cons, weights, bones, fk):
    """Per frame and effector bone: goal position (F, E, 3) and orientation (F, E, 3, 3)
    (the weighted mean of what its constraints hold), their weights (F, E) (pin 1, goal
    :data:`GOAL_WEIGHT`, 0 where none acts), the blend weight ``min(1, sum w_c)`` and
    whether one of its constraints is in range (F, E) bool."""
    n, e = weights.shape[1], len(bones)
    gp = fk.ends[:, bones].copy()
    gr = fk.rotations[:, bones].copy()
    wp, wr, bw = np.zeros((n, e)), np.zeros((n, e)), np.zeros((n, e))
    held = np.zeros((n, e), dtype=bool)
    for k, b in enumerate(bones):
        sp, sr = fk.ends[:, b], fk.rotations[:, b]
        sum_p, acc_p = np.zeros(n), np.zeros((n, 3))
        sum_r, acc_r = np.zeros(n), np.zeros((n, 3))
        mine = [i for i, c in enumerate(cons) if sk.bone_index(c.bone) == b]
        # where one of the bone's constraints is in range, its blending ones do not pull
        held_here = (weights[mine] >= 1.0).any(axis=0)
        held[:, k] = held_here
        for i in mine:
            c = cons[i]
            w = np.where(held_here & (weights[i] < 1.0), 0.0, weights[i])
            m = w > 0
            hp, hr = held_track(c, sp, sr)
            sum_p += w
            acc_p[m] += w[m, None] * hp[m]
            strength = 1.0 if c.kind == "pin" else GOAL_WEIGHT
            wp[m, k] = np.maximum(wp[m, k], strength)
            if c.holds_orientation:
                sum_r += w
                acc_r[m] += w[m, None] * log_rotation(hr[m] @ np.swapaxes(sr[m], -1, -2))
                wr[m, k] = np.maximum(wr[m, k], strength)
        on = sum_p > 0
        gp[on, k] = acc_p[on] / sum_p[on, None]
        bw[:, k] = np.minimum(1.0, sum_p)
        on = sum_r > 0
        gr[on, k] = exp_rotation(acc_r[on] / sum_r[on, None]) @ sr[on]
    return gp, gr, wp, wr, bw, held


def _serves(sk: Skeleton, cons, columns) -> np.ndarray:
    """(C, K) bool: constraint c may change dof column k (its bone's ancestors; the root's
    translation only for pins)."""
    bone_of = sk.dof_bone[columns]
    out = np.zeros((len(cons), columns.size), dtype=bool)
    for i, c in enumerate(cons):
        anc = set(sk.ancestors(c.bone))
        out[i] = [int(b) in anc and (b != 0 or c.kind == "pin") for b in bone_of]
    return out


def _displacement_map(sk, cons, weights, full, columns, d) -> np.ndarray:
    """(F, K) change per frame and dof column; see the module docstring, step 3.
    ``d``: the solve's change on the frames in range (0 elsewhere)."""
    serves = _serves(sk, cons, columns)
    n = weights.shape[1]
    out = d.copy()
    for k in range(columns.size):
        mine = serves[:, k]
        if not mine.any():
            continue
        in_range = full[mine].any(axis=0)
        envelope = np.minimum(1.0, weights[mine].sum(axis=0))
        for a, b in _false_runs(in_range):
            left = d[a - 1, k] if a > 0 and in_range[a - 1] else None
            right = d[b + 1, k] if b + 1 < n and in_range[b + 1] else None
            if left is None and right is None:
                out[a : b + 1, k] = 0.0
                continue
            left = right if left is None else left
            right = left if right is None else right
            u = smoothstep((np.arange(a, b + 1) - a + 1.0) / (b - a + 2.0))
            out[a : b + 1, k] = envelope[a : b + 1] * ((1.0 - u) * left + u * right)
    return out


def _false_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive (first, last) index pairs of the runs where ``mask`` is False."""
    m = np.concatenate([[True], mask, [True]]).astype(np.int8)
    dm = np.diff(m)
    return list(
        zip(np.nonzero(dm == -1)[0].tolist(), (np.nonzero(dm == 1)[0] - 1).tolist(), strict=True)
    )

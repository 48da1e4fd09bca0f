"""The full-body solve of a state's effectors (``state.effectors``, app/effectors.py):
the goals of the frame shown, one frame's share of the solve (with the warm start of
playback), and the bake of a motion with the effectors applied. The edits are in
``effector_edits.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..core.body import solve_body
from ..core.clip.bake import BakeEffector, bake_effectors, posture_pull
from ..core.effectors import BodyResult
from ..core.fk import FKResult, forward_kinematics
from ..core.options import SolverOptions
from ..core.rotations import free_turning, unwound
from ..core.skeleton import Motion, Skeleton
from .effector_scene import ball_centres
from .effectors import EffectorSet, EffectorSpec, rot_matrix

#: the per-effector error trace keeps this many points
MAX_TRACE = 2000


# ------------------------------------------------------------------- goals
def frame_fk(state) -> FKResult:
    """FK of the motion's pose in the frame shown (the rest pose without a motion): what
    following effectors and the "motion" posture refer to."""
    mo = state.motion
    pose = mo.pose(state.shown_frame) if mo is not None else state.skeleton.rest_pose()
    return forward_kinematics(state.skeleton, pose)


def goals_of(items, fk: FKResult | None) -> list[tuple[np.ndarray, np.ndarray]]:
    """(position (3,), rotation (3, 3)) goal of each effector; ``fk`` of the played
    frame (None: no motion, followers stay where they are)."""
    out = []
    for e in items:
        if e.follow and fk is not None:
            out.append(e.goal(fk.ends[e.bone], fk.rotations[e.bone]))
        else:
            out.append(e.goal())
    return out


def posture_of(es: EffectorSet, skeleton: Skeleton, pose, reference) -> np.ndarray | None:
    """The posture reference the solver gets: ``posture_weight`` of the way from ``pose``
    toward ``reference`` (None when the pull is off or its weight 0)."""
    return None if es.posture == "off" else posture_pull(pose, reference, es.posture_weight)


def _reference(state):
    es = state.effectors
    if es.posture == "rest" or state.motion is None:
        return state.skeleton.rest_pose()
    return state.motion.pose(state.shown_frame)


def _following(state) -> bool:
    return state.motion is not None and any(e.follow for e in state.effectors.items)


def solve(state, options: SolverOptions) -> BodyResult:
    """One frame's share (``options.max_iterations``) of the full-body solve from the
    pose shown; records the per-effector results and error trace on the set, and puts
    the state's target on the selected effector's goal."""
    es = state.effectors
    fk = frame_fk(state) if _following(state) else None
    goals = goals_of(es.items, fk)
    effs = [e.core(p, r) for e, (p, r) in zip(es.items, goals, strict=True)]
    pose, options = _start(state, options)
    posture = posture_of(es, state.skeleton, pose, _reference(state))
    res = solve_body(state.skeleton, pose, effs, root=es.root, options=options, posture=posture)
    res.pose = unwound(res.pose, pose, free_turning(state.skeleton))  # never winds
    if state.motion is not None:
        es.carry = (state.shown_frame, res.pose - state.motion.pose(state.shown_frame))
    es.results = res.effectors
    es.notices = res.notices
    es.goals = goals
    if not state.history:
        es.trace = []
    start = len(state.history) - (1 if state.history else 0)
    es.trace.append((start + res.iterations, tuple(r.error for r in res.effectors)))
    del es.trace[:-MAX_TRACE]
    sync_target(state)
    return res


def _start(state, options: SolverOptions) -> tuple[np.ndarray, SolverOptions]:
    """The start pose and budget of this frame's share. A new frame of the motion (the
    pose shown is that frame's) starts from it plus the correction the effectors needed
    in the frame solved last, with the whole solve's budget (``state.options``), so that
    pins stay exact while the motion moves the bones away from them."""
    es, mo = state.effectors, state.motion
    carry = getattr(es, "carry", None)
    if mo is None or carry is None or carry[0] == state.shown_frame:
        return state.pose, options
    frame_pose = mo.pose(state.shown_frame)
    if not np.array_equal(state.pose, frame_pose):
        return state.pose, options
    budget = max(options.max_iterations, state.options.max_iterations)
    return frame_pose + carry[1], options.replace(max_iterations=budget)


def sync_target(state) -> None:
    es = state.effectors
    e = es.current
    if e is None:
        return
    state.target = ball_centres(state)[es.selected]


# -------------------------------------------------------------------- bake
@dataclass(frozen=True)
class BodyBake:
    """What a bake with effectors reads, copied on the GUI thread."""

    items: tuple[EffectorSpec, ...]
    root: str
    posture: str
    posture_weight: float

    @classmethod
    def of(cls, es: EffectorSet) -> BodyBake | None:
        if not es.items:
            return None
        return cls(es.items, es.root, es.posture, es.posture_weight)


def bake(
    body: BodyBake,
    skeleton: Skeleton,
    motion: Motion,
    options: SolverOptions,
    progress: Callable[[float], None] | None = None,
) -> np.ndarray:
    """(frames, D) the motion with the effectors applied on every frame
    (``core.clip.bake.bake_effectors``: each frame starts from the motion's pose plus the
    correction of the frame before, as in playback; followers take their goals from
    that frame)."""
    effs = [
        BakeEffector(e.core(*e.goal()), e.follow, e.offset, rot_matrix(e.rotation_offset))
        for e in body.items
    ]
    return bake_effectors(
        skeleton,
        motion.values,
        effs,
        root=body.root,
        posture=body.posture,
        posture_weight=body.posture_weight,
        options=options,
        progress=progress,
    )

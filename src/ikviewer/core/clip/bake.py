"""Baking IK into a whole motion: effectors (or one chain and its target) solved on every
frame, each frame warm-started as in the viewer's playback.

The viewer's "Save baked motion" calls these (``app/document.py``), so a bake in the
window is this function on the same inputs. Shapes: ``source`` (F, D), radians and file
length units; the result has the same shape.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..body import solve_body
from ..effectors import Effector
from ..fk import FKResult, forward_kinematics
from ..ik import IKSolver
from ..options import SolverOptions
from ..rotations import free_turning, unwound
from ..skeleton import Skeleton

#: ``progress(fraction)`` is called every this many frames
PROGRESS_EVERY = 16

#: the posture pulls of a bake: none, toward the rest pose, toward the source frame
POSTURES = ("off", "rest", "motion")


@dataclass(frozen=True)
class BakeEffector:
    """An effector over frames: ``effector`` holds its goal in the world, unless
    ``follow``: then its goal moves with the bone in each source frame, at the bone's end
    point plus ``offset`` (3,) (world, file units) and orientation ``G_frame @
    rotation_offset`` (3, 3) (only the goals ``effector`` has are set)."""

    effector: Effector
    follow: bool = False
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_offset: np.ndarray | None = None

    def at(self, skeleton: Skeleton, fk: FKResult | None) -> Effector:
        """The solver's effector in a frame of FK ``fk`` (None: the world goal)."""
        e = self.effector
        if not self.follow or fk is None:
            return e
        b = skeleton.bone_index(e.bone)
        pos = None if e.position is None else fk.ends[b] + np.asarray(self.offset)
        rot = None
        if e.orientation is not None:
            off = np.eye(3) if self.rotation_offset is None else self.rotation_offset
            rot = fk.rotations[b] @ off
        return dataclasses.replace(e, position=pos, orientation=rot)


def posture_pull(start, reference, weight: float) -> np.ndarray | None:
    """The posture reference a solve gets: ``weight`` of the way from the pose ``start``
    (D,) toward ``reference`` (D,); None when ``weight <= 0`` or there is no reference."""
    if weight <= 0 or reference is None:
        return None
    q = np.asarray(start, dtype=np.float64)
    return q + weight * (np.asarray(reference, dtype=np.float64) - q)


def bake_effectors(
    skeleton: Skeleton,
    source,
    effectors: Sequence[BakeEffector],
    *,
    root: str = "fixed",
    posture: str = "off",
    posture_weight: float = 0.0,
    options: SolverOptions | None = None,
    progress: Callable[[float], object] | None = None,
) -> np.ndarray:
    """(F, D) ``source`` with the effectors solved (``solve_body``) on every frame. Each
    frame starts from its source pose plus the correction of the frame before (as in
    playback); the posture pull (``posture`` one of :data:`POSTURES`) is toward the rest
    pose or the source frame. ``progress(fraction)`` every :data:`PROGRESS_EVERY` frames
    (it may raise to stop the bake)."""
    src = np.asarray(skeleton.check_pose(source), dtype=np.float64).reshape(-1, skeleton.n_dofs)
    out = src.copy()
    follow = any(e.follow for e in effectors)
    rest = skeleton.rest_pose()
    carry = np.zeros(skeleton.n_dofs)
    n = src.shape[0]
    for f in range(n):
        if progress is not None and f % PROGRESS_EVERY == 0:
            progress(f / n)
        q = src[f]
        fk = forward_kinematics(skeleton, q) if follow else None
        effs = [e.at(skeleton, fk) for e in effectors]
        start = q + carry
        ref = None if posture == "off" else rest if posture == "rest" else q
        pull = posture_pull(start, ref, posture_weight)
        res = solve_body(skeleton, start, effs, root=root, options=options, posture=pull)
        out[f] = unwound(res.pose, start, free_turning(skeleton))  # never winds
        carry = out[f] - q
    return out


def bake_chain(
    skeleton: Skeleton,
    source,
    start: int | str,
    end: int | str,
    target,
    *,
    include_root: bool = False,
    options: SolverOptions | None = None,
    progress: Callable[[float], object] | None = None,
) -> np.ndarray:
    """(F, D) ``source`` with the chain ``start``..``end`` solved toward ``target`` (3,)
    (file units) on every frame, each from its source pose. ``progress`` as in
    :func:`bake_effectors`."""
    options = options if options is not None else SolverOptions()
    src = np.asarray(skeleton.check_pose(source), dtype=np.float64).reshape(-1, skeleton.n_dofs)
    solver = IKSolver(skeleton, start, end, include_root=include_root)
    solver.set_weights(options.weights)
    kw = options.solve_kwargs()
    out = src.copy()
    n = src.shape[0]
    for f in range(n):
        if progress is not None and f % PROGRESS_EVERY == 0:
            progress(f / n)
        out[f] = solver.solve(src[f], target, **kw).pose
    return out

"""Jacobian IK (placeholder interface; the real solver lands next)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .fk import forward_kinematics
from .skeleton import Skeleton


@dataclass
class IKResult:
    """pose (D,) radians; status 'converged' | 'unreachable' | 'max_iterations';
    error in file length units; history (iterations + 1,) error before each iteration
    and after the last; end_position (3,)."""

    pose: np.ndarray
    status: str
    iterations: int
    error: float
    end_position: np.ndarray
    history: np.ndarray = field(default_factory=lambda: np.zeros(0))


class IKSolver:
    """Solver for one chain of one skeleton; set-up is cached, call :meth:`solve`
    every frame."""

    def __init__(self, skeleton: Skeleton, start: str | int, end: str | int,
                 include_root: bool = False):
        self.skeleton = skeleton
        self.start = skeleton.bone_index(start)
        self.end = skeleton.bone_index(end)
        self.include_root = include_root
        self.chain = tuple(skeleton.ancestors(self.end))

    @property
    def chain_names(self) -> tuple[str, ...]:
        return tuple(self.skeleton.names[i] for i in self.chain)

    def solve(self, pose, target, *, step: float = 1.0, epsilon: float = 1e-3,
              max_iterations: int = 100, method: str = "pinv", damping: float = 0.1,
              use_limits: bool = True) -> IKResult:
        pose = np.array(pose, dtype=np.float64)
        fk = forward_kinematics(self.skeleton, pose)
        p = fk.ends[self.end]
        err = float(np.linalg.norm(np.asarray(target) - p))
        return IKResult(pose, "max_iterations", 0, err, p.copy(), np.array([err]))


def solve_ik(skeleton: Skeleton, pose, start, end, target, **kw) -> IKResult:
    """One-shot solve; see :meth:`IKSolver.solve` for the keyword arguments."""
    return IKSolver(skeleton, start, end, include_root=kw.pop("include_root", False)).solve(
        pose, target, **kw)

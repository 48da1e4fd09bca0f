"""The per-frame solver the clip solve is written against: "reach these effector goals
from this start pose", through the one IK engine (``core/_body_kernel.py``; the frame
loop is ``_frames.py``).

:class:`GoalSolver` moves only the rotation dofs of the effector bones' ancestors (not
the root's rotation) and, with ``move_root``, the root's translation; the effector is
each bone's end point (position goal) and the bone's world rotation (orientation goal).
Every field of the :class:`~ikviewer.core.options.SolverOptions` means what it means in
the full-body solve: ``epsilon`` and ``angle_epsilon`` end a frame's solve, ``method``,
``damping``, ``step``, ``max_angle``, ``priorities`` and ``weights`` shape its steps
(``max_iterations`` is a per-frame budget, at most 512), ``use_limits`` keeps each dof
within the take's range (see :func:`take_limits`). The source frame is the posture
reference: the dofs the goals leave free stay at the source.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...errors import Cancelled, InputError
from .. import _aot
from ..engine_params import K as BK
from ..engine_params import engine_params
from ..fk import kernel_data
from ..ik import dof_weights
from ..limits import take_limits, velocity_limits
from ..options import SolverOptions
from ..skeleton import Skeleton
from ..solver_constants import (
    CLIP_CHUNK,
    ORIENTATION_LENGTH,
    ROOT_WEIGHT,
)


class GoalSolver:
    """Per-frame solve of position (and orientation) goals on ``effectors`` (bone names)."""

    def __init__(
        self,
        skeleton: Skeleton,
        effectors: Sequence[str | int],
        move_root: bool = True,
        options: SolverOptions | None = None,
    ):
        sk = skeleton
        self.skeleton = sk
        self.effectors = tuple(sk.bone_index(b) for b in effectors)
        if not self.effectors:
            raise InputError("a goal solve needs at least one effector bone")
        if 0 in self.effectors:
            raise InputError("the root cannot be an effector (its end point is its start)")
        o = options or SolverOptions()
        if not isinstance(o, SolverOptions):
            raise InputError(f"options must be a SolverOptions, got {type(o).__name__}")
        self.options = o
        bones = sorted({a for b in self.effectors for a in sk.ancestors(b)})
        cols = [
            d
            for b in bones
            if b != 0
            for d in range(int(sk.dof_start[b]), int(sk.dof_start[b] + sk.dof_count[b]))
            if sk.dof_kind[d] < 3
        ]
        height = max(sk.height(), 1e-9)
        sw = list(np.sqrt(dof_weights(sk, np.array(cols, dtype=np.int64), o.weights)))
        if move_root:
            root_t = [d for d in range(int(sk.dof_count[0])) if 3 <= sk.dof_kind[d] <= 5]
            cols = root_t + cols
            sw = [ROOT_WEIGHT * height / 2] * len(root_t) + sw
        #: (K,) int64, the dofs this solver may change (pose vector indices)
        self.columns = np.array(cols, dtype=np.int64)
        col_of_dof = np.full(sk.n_dofs, -1, dtype=np.int64)
        col_of_dof[self.columns] = np.arange(self.columns.size)
        anc = np.zeros((len(self.effectors), sk.n_bones), dtype=np.uint8)
        for k, b in enumerate(self.effectors):
            anc[k, sk.ancestors(b)] = 1
        ip, fp, kind = kernel_data(sk)
        self._lay = (
            ip, fp, kind, self.columns, col_of_dof, np.array(sw, dtype=np.float64), anc,
            ORIENTATION_LENGTH * height, np.array(self.effectors, dtype=np.int64),
        )  # fmt: skip
        self._prm = engine_params(o, height, True)
        # the velocity limit needs the limits applied; without use_limits they are infinite
        self._prm[BK.Q_LIMITS] = 1.0

    @property
    def n_effectors(self) -> int:
        return len(self.effectors)

    def solve(
        self, start, positions, orientations=None, position_weights=None, orientation_weights=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """One frame. ``start`` (D,) radians; ``positions`` (E, 3) file units;
        ``orientations`` (E, 3, 3) or None; weights (E,) (0 = that goal is off; default 1
        for positions, 0 for orientations). Returns the pose (D,) and the errors (2,):
        largest position error (file units) and orientation error (radians)."""
        src = self.skeleton.check_pose(start)[None, :].copy()
        gp, gr, wp, wr = self._goals(
            positions, orientations, position_weights, orientation_weights, 1
        )
        disp, err, _ = self.solve_frames(src, np.zeros(1, dtype=np.int64), gp, gr, wp, wr)
        out = src[0].copy()
        out[self.columns] += disp[0]
        return out, err[0]

    def solve_frames(
        self, source: np.ndarray, frames: np.ndarray, gp, gr, wp, wr, bw=None, progress=None,
        pins=None,
    ):  # fmt: skip
        """Frames ``frames`` (N,) of ``source`` (F, D) in order, each starting from the
        previous frame's change when it is the frame just before. Goals: ``gp`` (N, E, 3),
        ``gr`` (N, E, 3, 3), weights ``wp``, ``wr`` (N, E); ``bw`` (N, E) blend weights
        (default 1: every goal held fully; a goal at ``b`` in (0, 1) is reached ``b`` of
        the way from where the full goals leave it); ``pins`` (N, E) bool: the goals held
        as pins (first priority; default none). Limits: the take's (:func:`take_limits`)
        and the velocity limit (:func:`velocity_limits`). Returns the displacement (N, K)
        over :attr:`columns`, the errors (N, 2) and the solver steps taken. ``progress``,
        if given, is called with the fraction done after every :data:`CLIP_CHUNK` frames;
        when it returns False the solve stops and raises :class:`~ikviewer.errors.Cancelled`."""
        n = frames.shape[0]
        disp = np.zeros((n, self.columns.size))
        err = np.zeros((n, 2))
        bw = np.ones(np.shape(wp)) if bw is None else bw
        pins = np.zeros(np.shape(wp), dtype=bool) if pins is None else pins
        src = np.ascontiguousarray(source, dtype=np.float64)
        if self.options.use_limits:
            lo, hi = take_limits(self.skeleton, src, self.columns, self.options.strict_limits)
        else:
            lo, hi = np.full(self.columns.size, -np.inf), np.full(self.columns.size, np.inf)
        vmax = velocity_limits(self.skeleton, src, self.columns)
        goals = tuple(np.ascontiguousarray(x, dtype=np.float64) for x in (gp, gr, wp, wr, bw))
        goals = (*goals, np.ascontiguousarray(pins, dtype=np.bool_))
        fr = np.ascontiguousarray(frames, dtype=np.int64)
        steps = 0
        step = n if progress is None else CLIP_CHUNK
        for n0 in range(0, n, max(step, 1)):
            n1 = min(n, n0 + step)
            args = (src, fr, self._lay, lo, hi, vmax, goals, self._prm, disp, err, n0, n1)
            steps += _solve_frames(args)(*args)
            if progress is not None and progress(n1 / n) is False:
                raise Cancelled(f"stopped after {n1} of {n} frames")
        return disp, err, int(steps)

    def _goals(self, positions, orientations, wpos, wori, n):
        e = self.n_effectors
        gp = np.asarray(positions, dtype=np.float64).reshape(n, e, 3)
        if not np.isfinite(gp).all():
            raise InputError("goal positions must be finite")
        if orientations is None:
            gr = np.broadcast_to(np.eye(3), (n, e, 3, 3)).copy()
            wori = np.zeros((n, e)) if wori is None else wori
        else:
            gr = np.asarray(orientations, dtype=np.float64).reshape(n, e, 3, 3)
        wp = np.ones((n, e)) if wpos is None else np.asarray(wpos, float).reshape(n, e)
        wr = np.ones((n, e)) if wori is None else np.asarray(wori, float).reshape(n, e)
        return gp, gr, wp, wr


def _solve_frames(args):
    """The frame loop ``_frames.solve_frames`` for ``args``: the ahead-of-time one when
    the cache holds it for their types (no numba loaded), else numba's."""
    aot = _aot.entry("solve_frames", args)
    if aot is not None:
        return aot
    from ..warmup import announce_if_cold
    from ._frames import solve_frames

    announce_if_cold()
    return solve_frames

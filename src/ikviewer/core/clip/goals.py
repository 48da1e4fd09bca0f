"""The per-frame solver the clip solve is written against: "reach these effector goals
from this start pose".

:class:`GoalSolver` moves only the rotation dofs of the effector bones' ancestors (not
the root's rotation) and, with ``move_root``, the root's translation; the effector is
each bone's end point (position goal) and the bone's world rotation (orientation goal).
A solve is weighted, damped Gauss-Newton (``core/clip/_kernel.py``) stopped when every
active position error is below ``options.epsilon`` (file length units) and every
orientation error below 1e-3 radians, or after ``options.max_iterations`` steps; no dof
turns by more than ``options.max_angle`` radians in one step. Joint limits are not
applied: a clip's own poses often leave them, and clamping would jump.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...errors import Cancelled, InputError
from ..fk import kernel_data
from ..options import SolverOptions
from ..skeleton import Skeleton
from . import _kernel as K

#: root translation moves this readily, relative to a rotation moving an effector by a
#: skeleton height / 2 per radian (small: hip height changes only where the legs need it)
ROOT_WEIGHT = 0.1
#: how strongly an orientation goal pulls: one radian of its error weighs like this many
#: skeleton heights of position error
ORIENTATION_SCALE = 0.01
#: frames solved between two calls of a progress callback
CHUNK = 256
#: the orientation error below which a goal counts as met, radians (when the options
#: have no ``angle_epsilon``)
ORIENTATION_EPSILON = 1e-3
#: ``lam`` of the pull toward the source pose, times the skeleton height: small enough that
#: the goals' error it leaves is ~1e-5 heights, large enough to keep free dofs at the source
DAMPING = 3e-3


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
        self.options = options or SolverOptions()
        bones = sorted({a for b in self.effectors for a in sk.ancestors(b)})
        pos = {b: j for j, b in enumerate(bones)}
        self._bones = np.array(bones, dtype=np.int64)
        self._par = np.array([pos.get(int(sk.parents[b]), -1) for b in bones], dtype=np.int64)
        self._eff = np.array([pos[b] for b in self.effectors], dtype=np.int64)
        cols = [
            d
            for b in bones
            if b != 0
            for d in range(int(sk.dof_start[b]), int(sk.dof_start[b] + sk.dof_count[b]))
            if sk.dof_kind[d] < 3
        ]
        height = max(sk.height(), 1e-9)
        sw = [1.0] * len(cols)
        if move_root:
            root_t = [d for d in range(int(sk.dof_count[0])) if 3 <= sk.dof_kind[d] <= 5]
            cols = root_t + cols
            sw = [ROOT_WEIGHT * height / 2] * len(root_t) + sw
        #: (K,) int64, the dofs this solver may change (pose vector indices)
        self.columns = np.array(cols, dtype=np.int64)
        self._sw = np.array(sw, dtype=np.float64)
        # which sub-tree bones and effectors each dof moves (its bone and those below it)
        below = [set(b2 for b2 in bones if b in sk.ancestors(b2)) for b in range(sk.n_bones)]
        owner = sk.dof_bone[self.columns]
        self._moves = np.array([[b in below[int(o)] for b in bones] for o in owner], dtype=np.bool_)
        self._reaches = np.array(
            [[e in below[int(o)] for e in self.effectors] for o in owner], dtype=np.bool_
        )
        self._ip, self._fp, self._kind = kernel_data(sk)
        o = self.options
        prm = np.zeros(K.N_PARAMS)
        prm[K.P_TOL] = o.epsilon
        # SolverOptions.angle_epsilon where the options have it (the full-body IK's field)
        prm[K.P_TOL_ORI] = getattr(o, "angle_epsilon", ORIENTATION_EPSILON)
        prm[K.P_MAXIT] = o.max_iterations
        prm[K.P_DAMP] = DAMPING * height
        prm[K.P_MAXSTEP] = min(o.max_angle, 1e6)
        prm[K.P_ORI_SCALE] = ORIENTATION_SCALE * height
        self._prm = prm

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
        self, source: np.ndarray, frames: np.ndarray, gp, gr, wp, wr, bw=None, progress=None
    ):
        """Frames ``frames`` (N,) of ``source`` (F, D) in order, each starting from the
        previous frame's change when it is the frame just before. Goals: ``gp`` (N, E, 3),
        ``gr`` (N, E, 3, 3), weights ``wp``, ``wr`` (N, E); ``bw`` (N, E) blend weights
        (default 1: every goal held fully; a goal at ``b`` in (0, 1) is reached ``b`` of
        the way from where the full goals leave it). Returns the displacement (N, K) over
        :attr:`columns`, the errors (N, 2) and the solver steps taken. ``progress``, if
        given, is called with the fraction done after every :data:`CHUNK` frames; when it
        returns False the solve stops and raises :class:`~ikviewer.errors.Cancelled`."""
        n = frames.shape[0]
        disp = np.zeros((n, self.columns.size))
        err = np.zeros((n, 2))
        bw = np.ones(np.shape(wp)) if bw is None else bw
        dofs = (self.columns, self._sw, self._moves, self._reaches)
        tree = (self._bones, self._par, self._ip, self._fp, self._kind, self._eff)
        goals = [np.ascontiguousarray(x, dtype=np.float64) for x in (gp, gr, wp, wr, bw)]
        src = np.ascontiguousarray(source, dtype=np.float64)
        fr = np.ascontiguousarray(frames, dtype=np.int64)
        steps = 0
        step = n if progress is None else CHUNK
        for n0 in range(0, n, max(step, 1)):
            n1 = min(n, n0 + step)
            steps += K.solve_frames(src, fr, dofs, tree, *goals, self._prm, disp, err, n0, n1)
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

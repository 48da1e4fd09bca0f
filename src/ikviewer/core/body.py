"""Full-body inverse kinematics: several effectors, pins held exactly, orientation goals,
strict priorities, a posture pull, hard joint limits (``docs/ik.md`` explains the method).

Which dofs move: the rotations of every bone on the paths from the effectors up to the
root, plus the root's rotations (``root="rotate"``) and translations (``root="free"``);
translation and length dofs of other bones never. The compiled loop is in
``_body_kernel.py``; this module checks and packs what it is given.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Sequence
from functools import partial

import numpy as np

from ..errors import InputError
from . import _body_kernel as K
from .effectors import BodyResult, Effector, EffectorResult
from .engine_params import engine_params
from .fk import kernel_data
from .ik import _entry_point, dof_weights
from .limits.joint import widen
from .options import SolverOptions
from .skeleton import Skeleton
from .solver_constants import (
    HISTORY_CHUNK,
    ORIENTATION_LENGTH,
    RETRY_CALLS,
    STALL,
)

#: the root modes: the root holds still, may rotate, or may rotate and translate
ROOT_MODES: tuple[str, ...] = ("fixed", "rotate", "free")
_STATUS = ("converged", "unreachable", "max_iterations")
_DEFAULT = SolverOptions()
#: what an effector without a position (orientation) goal puts in the kernel's goal arrays
_NO_POSITION = np.zeros(3)
_NO_ORIENTATION = np.zeros((3, 3))


class BodySolver:
    """The full-body solver for one skeleton, root mode and set of dof weights.

    Set-up that depends only on these is done here; :meth:`solve` takes the effectors
    (any number, any bones) and keeps the set-up of the last set of effector bones.
    """

    def __init__(
        self,
        skeleton: Skeleton,
        root: str = "fixed",
        weights: str | dict[str, float] | None = None,
    ):
        if root not in ROOT_MODES:
            raise InputError(f"root must be one of {', '.join(ROOT_MODES)}, got {root!r}")
        self.skeleton = skeleton
        self.root = root
        self.weights = weights
        self.height = max(float(skeleton.height()), 1e-9)
        self._ip, self._fp, self._kind = kernel_data(skeleton)
        self._body = K.Body(self._ip, self._fp, self._kind)  # the kernel's skeleton record
        self._layout_key: tuple | None = None
        self._bone_of: dict = {}
        self._prm_key: tuple | None = None
        self._rw_key: tuple | None = None
        self._no_posture = np.zeros(skeleton.n_dofs)
        self._rest = np.asarray(skeleton.rest_pose(), dtype=np.float64)

    def columns_for(self, bones: Sequence[int]) -> np.ndarray:
        """(K,) int64 pose indices of the dofs that move for effectors on ``bones``."""
        sk = self.skeleton
        moving = sorted({b for bone in bones for b in sk.ancestors(bone) if b != 0})
        cols = []
        if self.root != "fixed" and sk.dof_count[0]:
            for d in range(int(sk.dof_start[0]), int(sk.dof_start[0] + sk.dof_count[0])):
                if sk.dof_kind[d] < 3 or (self.root == "free" and sk.dof_kind[d] < 6):
                    cols.append(d)
        for b in moving:
            start = int(sk.dof_start[b])
            cols += [d for d in range(start, start + int(sk.dof_count[b])) if sk.dof_kind[d] < 3]
        return np.array(cols, dtype=np.int64)

    def _layout(self, bones: tuple[int, ...], flags: tuple[int, ...], bare: int):
        """Index arrays for these effector bones and goal kinds (cached for the last);
        ``bare``: bit k set for a pin k that holds its start-pose values."""
        key = (bones, flags, bare)
        if key == self._layout_key:
            return self._lay
        sk = self.skeleton
        cols = self.columns_for(bones)
        col_of_dof = np.full(sk.n_dofs, -1, dtype=np.int64)
        col_of_dof[cols] = np.arange(cols.size)
        anc = np.zeros((len(bones), sk.n_bones), dtype=np.uint8)
        for k, b in enumerate(bones):
            anc[k, sk.ancestors(b)] = 1
        rows = np.cumsum([0] + [3 * ((f & 1) + (f >> 1)) for f in flags]).astype(np.int64)
        sw = np.sqrt(dof_weights(sk, cols, self.weights))
        lo = np.ascontiguousarray(sk.limits[cols, 0])
        hi = np.ascontiguousarray(sk.limits[cols, 1])
        eb = np.array(bones, dtype=np.int64)
        ef = np.array(flags, dtype=np.int64)
        # bits 2, 3: the kernel takes a pin's position / orientation from the start pose
        ef0 = ef | np.array([12 * (bare >> k & 1) for k in range(len(flags))], dtype=np.int64)
        # rows as a list (offsets of each effector's rows and their count) and as the
        # kernel's (E,) first rows
        er = rows[:-1]
        self._lay = (cols, col_of_dof, anc, rows.tolist(), er, sw, lo, hi, eb, ef0, ef)
        self._layout_key = key
        return self._lay

    def solve(
        self,
        pose,
        effectors: Sequence[Effector],
        options: SolverOptions | None = None,
        *,
        posture=None,
        **overrides,
    ) -> BodyResult:
        """Move the body so the effectors reach their goals, pins first.

        - ``pose``: (D,) start pose, radians (not modified)
        - ``effectors``: a sequence of :class:`Effector`; each bone at most once
        - ``options``: :class:`SolverOptions` (``epsilon`` for positions, ``angle_epsilon``
          for orientations, ``priorities``, ``method``, limits, budget ...);
          ``overrides`` change single fields
        - ``posture``: (D,) reference pose or ``None``: at the lowest priority, dofs the
          effectors do not need are pulled toward it
        """
        sk = self.skeleton
        plain = type(options) is SolverOptions and not overrides
        o = options if plain else _options(options, overrides)
        q = np.array(sk.check_pose(pose), dtype=np.float64)
        if q.ndim != 1:
            raise InputError(f"pose must have shape ({sk.n_dofs},), got {q.shape}")
        qref = self._no_posture
        if posture is not None:
            qref = np.array(sk.check_pose(posture), dtype=np.float64)
            if qref.shape != (sk.n_dofs,) or not np.isfinite(qref).all():
                raise InputError(f"posture must be a finite pose of shape ({sk.n_dofs},)")
        order, bones, flags, bare, npins, tp, tr, weights = self._pack(effectors)
        cols, col_of_dof, anc, rows, er, sw, lo, hi, eb, ef, ef1 = self._layout(bones, flags, bare)
        if o.use_limits and not o.strict_limits:
            # one limits policy (docs/ik.md): no dof goes further beyond a limit than the
            # start pose does (a real take's pose often is beyond its own ASF limits)
            lo, hi = widen(lo, hi, q[cols])
        rw = self._row_weights(flags, weights, rows)
        m1 = rows[npins]
        prm = self._params(o, posture is not None)
        dofs = K.Dofs(cols, col_of_dof, lo, hi, sw)
        task = K.Tasks(eb, ef, er, rw, tp, tr, anc, npins, m1, qref)
        start = q.copy()
        status, it, err, ends, rots, perr, rerr, history = self._run(q, dofs, task, prm, ef1, o)
        done = it
        if status == K.STATUS_UNREACHABLE:
            ref = qref if posture is not None else self._rest
            res = (err, ends, rots, perr, rerr, history)
            problem = (dofs, task, flags)
            status, it, q, res, more = self._retry(start, q, it, res, problem, prm, ef1, o, ref)
            err, ends, rots, perr, rerr, history = res
            done += more
        word = _STATUS[status]
        results = partial(
            _effector_results, sk.names, order, bones, flags, npins, tp, tr, ends, rots, perr,
            rerr, o.epsilon, o.angle_epsilon, word,
        )  # fmt: skip
        return BodyResult(q, word, it, float(err), history, results, self.root, done)

    def _retry(self, start, q, it, res, problem, prm, ef1, o, ref):
        """Before saying unreachable: once more from the reference ``ref`` (the posture,
        else the rest pose), kept only when it holds the pins as well and lowers the error
        by more than the STALL fraction; then on from the pose kept until a call from it
        returns it or nothing better (a fixed point: the result solved again stays put).
        The retry and the calls on from there take one budget of iterations each (so a
        solve does at most three budgets' work); calls still improving when theirs or
        RETRY_CALLS runs out end ``max_iterations``. Returns (status, iterations, pose,
        (error, ends, rotations, position errors, orientation errors, history), iterations
        run here in all). ``problem`` = (dofs, task) as :meth:`_run` takes them, and the
        effectors' flags."""
        dofs, task, flags = problem
        cols, npins = dofs.cols, task.npins
        task2 = task._replace(ef=ef1)
        budget = o.max_iterations
        q2 = start
        q2[cols] = ref[cols]
        again = self._run(q2, dofs, task2, prm, ef1, o, budget)
        ran = again[1]
        held = _pin_error(res[3], res[4], flags, npins, self.height)
        status = K.STATUS_UNREACHABLE
        if (
            again[2] < res[0] * (1.0 - STALL)
            and _pin_error(again[5], again[6], flags, npins, self.height) <= held + 1e-12
        ):
            q = q2
            status, n, *rest = again
            res, it = tuple(rest), it + n
        for _ in range(RETRY_CALLS):
            if status != K.STATUS_UNREACHABLE:
                break
            if budget <= 0:  # still improving when this budget ran out
                status = K.STATUS_MAX_ITERATIONS
                break
            # on from the pose kept until a call from it returns it (or nothing better)
            q3 = q.copy()
            more = self._run(q3, dofs, task2, prm, ef1, o, budget)
            spent = more[1] >= budget  # the budget ran out before the call could tell
            budget -= more[1]
            ran += more[1]
            if np.array_equal(q3, q) or not more[2] < res[0]:
                if spent:
                    status = K.STATUS_MAX_ITERATIONS
                break
            q = q3
            status, n, *rest = more
            res, it = tuple(rest), it + n
        else:
            if status == K.STATUS_UNREACHABLE:  # still improving after RETRY_CALLS calls
                status = K.STATUS_MAX_ITERATIONS
        return status, it, q, res, ran

    def _run(self, q, dofs, task, prm, ef1, o, budget=None):
        """The engine on q (in place) in chunks of HISTORY_CHUNK iterations: (status,
        iterations, error, ends, rotations, position errors, orientation errors, history).
        ``dofs``, ``task``: the kernel's ``Dofs`` and ``Tasks`` records; ``ef1`` the flags
        after the first call (bare pins' goals taken)."""
        hist_parts, it = [], 0
        body = self._body
        budget = o.max_iterations if budget is None else budget
        while True:
            chunk = min(budget - it, HISTORY_CHUNK)
            prm[K.Q_MAXIT] = chunk
            hist = np.empty(chunk + 1)
            status, n, err, ends, rots, perr, rerr = _call((q, body, dofs, task, prm, hist))
            if status == K.STATUS_NOT_FINITE:
                raise InputError("pose holds NaN or infinite values")
            it += n
            last = status != K.STATUS_MAX_ITERATIONS or it >= budget or n == 0
            if not hist_parts and last:
                history = hist[: n + 1]  # the usual case: one call did it all
                break
            hist_parts.append(hist[: n + 1] if not hist_parts else hist[1 : n + 1])
            task = task._replace(ef=ef1)  # pins keep the goals the first call took
            if last:
                history = np.concatenate(hist_parts)
                break
        return status, it, err, ends, rots, perr, rerr, history

    def _pack(self, effectors):
        """Effectors checked and packed, pins first: (order, bones, flags, bare, npins,
        tp, tr, weights) with order the given index of each, flags bit 0 a position and
        bit 1 an orientation goal, bare bit k set for a pin k that holds its start-pose
        position and orientation, tp (E, 3)
        and tr (E, 3, 3) the goals (unset where there is none), weights (wp, wo, wp, ...)."""
        pins, goals = [], []
        for i, e in enumerate(effectors):
            if type(e) is not Effector and not isinstance(e, Effector):
                raise InputError(f"effectors must be Effector objects, got {type(e).__name__}")
            (pins if e.kind == "pin" else goals).append(i)
        order = pins + goals
        n, npins, index = len(order), len(pins), self._bone_of
        bones, flags, weights, bare, ps, rs = [], [], [], 0, [], []
        for k, i in enumerate(order):
            e = effectors[i]
            b = index.get(e.bone)
            if b is None:
                b = index[e.bone] = self.skeleton.bone_index(e.bone)
            bones.append(b)
            p, r = e.position, e.orientation
            ps.append(_NO_POSITION if p is None else p)
            rs.append(_NO_ORIENTATION if r is None else r)
            f = (p is not None) | (r is not None) << 1
            if not f:  # a bare pin: it holds both where they are in the start pose
                f = 3
                bare |= 1 << k
            flags.append(f)
            weights += (e.position_weight, e.orientation_weight)
        if len(set(bones)) != n:
            b = next(b for b in bones if bones.count(b) > 1)
            first, second = sorted(order[k] + 1 for k, x in enumerate(bones) if x == b)[:2]
            raise InputError(
                f"bone {self.skeleton.names[b]!r} is given twice (effectors {first} and {second})"
            )
        tp = np.array(ps, dtype=np.float64).reshape(n, 3)
        tr = np.array(rs, dtype=np.float64).reshape(n, 3, 3)
        return order, tuple(bones), tuple(flags), bare, npins, tp, tr, tuple(weights)

    def _row_weights(self, flags, weights, rows) -> np.ndarray:
        """(M,) the task rows' weights (cached for the last flags and weights)."""
        key = (flags, weights)
        if key != self._rw_key:
            rw = np.empty(int(rows[-1]))
            olen = ORIENTATION_LENGTH * self.height
            for k, f in enumerate(flags):
                wp, wo = weights[2 * k], weights[2 * k + 1]
                r = int(rows[k])
                if f & 1:
                    rw[r : r + 3] = wp
                    r += 3
                if f & 2:
                    rw[r : r + 3] = wo * olen
            self._rw, self._rw_key = rw, key
        return self._rw

    def _params(self, o: SolverOptions, posture: bool) -> np.ndarray:
        """The kernel's parameter vector (a fresh copy of the one cached for the last
        options)."""
        key = (o, posture)
        if self._prm_key is None or self._prm_key[0] is not o or self._prm_key[1] != posture:
            self._prm = self._pack_params(o, posture)
            self._prm_key = key
        return self._prm.copy()

    def _pack_params(self, o: SolverOptions, posture: bool) -> np.ndarray:
        return engine_params(o, self.height, posture)

    def jacobian(self, pose, effectors: Sequence[Effector]) -> np.ndarray:
        """(M, K) float64: d(task)/d(dof) at ``pose`` for the effectors in the order given,
        unweighted: 3 position rows (file units per radian or per unit of root
        translation) then 3 orientation rows (radians per radian) per effector, as it has
        goals; columns are :meth:`columns_for` the effectors' bones."""
        sk = self.skeleton
        q = np.array(sk.check_pose(pose), dtype=np.float64)
        bones, flags = [], []
        for e in effectors:
            bones.append(sk.bone_index(e.bone))
            flags.append(_flags(e))
        lay = self._layout(tuple(bones), tuple(flags), 0)
        cols, col_of_dof, anc, rows, er, _sw, _lo, _hi, eb, _ef0, ef = lay
        m = rows[-1]
        nb_ = sk.n_bones
        a, g = np.zeros((nb_, 3, 3)), np.zeros((nb_, 3, 3))
        s, e = np.zeros((nb_, 3)), np.zeros((nb_, 3))
        cs = np.zeros((sk.n_dofs, 2))
        K.fk_all(q, self._ip, self._fp, self._kind, a, g, s, e, np.zeros((3, 3)), cs)
        jac = np.zeros((m, cols.size))
        K.body_jacobian(
            cs, a, s, e, self._ip, self._kind, col_of_dof, eb, ef, er, np.ones(m), anc,
            np.ones(cols.size), jac, np.zeros((3, 3)),
        )  # fmt: skip
        return jac


def _pin_error(perr, rerr, flags, npins, height) -> float:
    """The pins' largest error, orientations counted as ORIENTATION_LENGTH x height."""
    worst = 0.0
    for k in range(npins):
        if flags[k] & 1:
            worst = max(worst, float(perr[k]))
        if flags[k] & 2:
            worst = max(worst, float(rerr[k]) * ORIENTATION_LENGTH * height)
    return worst


def _effector_results(
    names, order, bones, flags, npins, tp, tr, ends, rots, perr, rerr, eps, aeps, word
) -> tuple[EffectorResult, ...]:
    """The per-effector results of a solve, in the order the effectors were given."""
    out: list = [None] * len(order)
    pe_, re_ = perr.tolist(), rerr.tolist()
    for k, i in enumerate(order):
        f, b, pe, re = flags[k], bones[k], pe_[k], re_[k]
        ok = (not f & 1 or pe < eps) and (not f & 2 or re < aeps)
        out[i] = EffectorResult(
            names[b], "pin" if k < npins else "goal", tp[k] if f & 1 else None,
            tr[k] if f & 2 else None, ends[b], rots[b], pe if f & 1 else 0.0,
            re if f & 2 else None, "converged" if ok else word,
        )  # fmt: skip
    return tuple(out)


def _options(options, overrides) -> SolverOptions:
    base = _DEFAULT if options is None else options
    if not isinstance(base, SolverOptions):
        raise InputError(f"options must be a SolverOptions, got {type(base).__name__}")
    try:
        return base.replace(**overrides) if overrides else base
    except TypeError:
        raise InputError(f"unknown solve option(s): {', '.join(sorted(overrides))}") from None


def _flags(e: Effector) -> int:
    """bit 0: a position goal, bit 1: an orientation goal (a bare pin holds both)."""
    if not isinstance(e, Effector):
        raise InputError(f"effectors must be Effector objects, got {type(e).__name__}")
    f = (e.position is not None) | (e.orientation is not None) << 1
    return int(f) if f else 3


_ENTRY: list = []


def _call(args):
    """body_solve(*args), skipping numba's type dispatch once the compiled version for
    these argument types is known (their types never change)."""
    if _ENTRY:
        return _ENTRY[0](*args)
    res = K.body_solve(*args)
    _ENTRY.append(_entry_point(args, K.body_solve))
    return res


_CACHE = threading.local()


def solve_body(
    skeleton: Skeleton,
    pose,
    effectors: Sequence[Effector],
    *,
    root: str = "fixed",
    weights: str | dict[str, float] | None = None,
    options: SolverOptions | None = None,
    posture=None,
    **overrides,
) -> BodyResult:
    """The one full-body entry point: ``BodySolver(skeleton, root, weights).solve(pose,
    effectors, options, posture=posture, **overrides)``, with the solver kept per
    skeleton, root mode, weights and thread. ``weights`` defaults to ``options.weights``.
    """
    w = weights if weights is not None else (options.weights if options else "uniform")
    key = (root, w if isinstance(w, str) else None)
    if key[1] is None:
        return BodySolver(skeleton, root, w).solve(
            pose, effectors, options, posture=posture, **overrides
        )
    per = getattr(_CACHE, "solvers", None)
    if per is None:
        per = _CACHE.solvers = weakref.WeakKeyDictionary()
    solvers = per.setdefault(skeleton, {})
    solver = solvers.get(key)
    if solver is None:
        solver = solvers[key] = BodySolver(skeleton, root, w)
    return solver.solve(pose, effectors, options, posture=posture, **overrides)

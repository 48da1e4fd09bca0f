"""Jacobian inverse kinematics for a chain of an Acclaim skeleton.

The loop (``docs/ik.md`` explains it): FK, error ``e = target - p``; stop when
``|e| < epsilon``; Jacobian ``J`` (3 x K, one column per rotational dof of the chain,
``a_k x (p - r_k)`` with ``a_k`` the world axis of that rotation at its place in the
bone's Euler sequence); solve ``J dq = e`` in the least-squares, minimum-norm sense
(SVD pseudo-inverse with a singular-value cut-off, or damped least squares);
``q += step * dq``, clamped into the joint limits; repeat.

Two safeguards make it calm where the homework's loop flails: a step that does not
reduce the error is halved (down to 1/1024, then the solve stops as ``unreachable``
at the closest pose found), and a dof that hits a limit leaves the Jacobian for the
rest of the solve so the other dofs take up the slack.

Everything is in the skeleton's units: target and error in file length units, poses
in radians.
"""

from __future__ import annotations

import math
import threading
import weakref

import numpy as np

from ..errors import InputError
from ._interpreted import interpreted, interpreted_call, kernels
from .effectors import as_point, check_point
from .fk import kernel_data
from .options import SolverOptions
from .skeleton import Skeleton
from .solver_constants import HISTORY_CHUNK, NATURAL_TRUNK_WEIGHT, SIGMA0

# the constants and the packing are plain Python: taken from the interpreted copy while
# numba is not loaded (the compiled module is the same source)
_K = kernels("_ik_kernel")
MAX_COORDINATE, pack_chain = _K.MAX_COORDINATE, _K.pack_chain
METHOD_PINV, METHOD_DLS, METHOD_DLS_ADAPTIVE = _K.METHOD_PINV, _K.METHOD_DLS, _K.METHOD_DLS_ADAPTIVE
STATUS_CONVERGED, STATUS_UNREACHABLE = _K.STATUS_CONVERGED, _K.STATUS_UNREACHABLE
STATUS_MAX_ITERATIONS = _K.STATUS_MAX_ITERATIONS
P_STEP, P_EPS, P_DAMP, P_CUTOFF = _K.P_STEP, _K.P_EPS, _K.P_DAMP, _K.P_CUTOFF
P_METHOD, P_MAXIT, P_LIMITS, P_SIGMA0 = _K.P_METHOD, _K.P_MAXIT, _K.P_LIMITS, _K.P_SIGMA0
P_HEIGHT, P_TOP, P_REACH, P_MAXANG = _K.P_HEIGHT, _K.P_TOP, _K.P_REACH, _K.P_MAXANG

METHODS = {"pinv": METHOD_PINV, "dls": METHOD_DLS, "dls-adaptive": METHOD_DLS_ADAPTIVE}
DEFAULT_OPTIONS = SolverOptions()
_OVERRIDABLE = frozenset(DEFAULT_OPTIONS.solve_kwargs())
_STATUS = ("converged", "unreachable", "max_iterations")  # by status code
_F64 = np.dtype(np.float64)
_S3, _S8 = (3,), (8,)  # shape and strides of a contiguous (3,) float64 target


class IKResult:
    """What a solve returns.

    - ``pose``: (D,) float64, the whole pose (radians), within the limits of every dof
      the solver moved (when limits are on)
    - ``status``: ``"converged"`` (error < epsilon), ``"unreachable"`` (no step reduces
      the error any more: the target is out of reach or out of the limits; the pose is
      the closest one found) or ``"max_iterations"`` (still improving when the budget ran out)
    - ``iterations``: accepted steps taken
    - ``error``: final ``|target - end point|``, file length units
    - ``end_position``: (3,) float64, the end bone's end point, file length units
    - ``history``: (iterations + 1,) float64, the error before each step and after the last
    """

    __slots__ = ("pose", "status", "iterations", "error", "_out")

    def __init__(self, pose: np.ndarray, status: str, iterations: int, error: float, out):
        self.pose = pose
        self.status = status
        self.iterations = iterations
        self.error = error
        # (3 + n,) the end position, then the error history (views are made on access)
        self._out = out

    @property
    def end_position(self) -> np.ndarray:
        return self._out[:3]

    @property
    def history(self) -> np.ndarray:
        return self._out[3 : 4 + self.iterations]

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    def __repr__(self) -> str:
        return (
            f"IKResult(status={self.status!r}, iterations={self.iterations}, "
            f"error={self.error:.3g}, end_position={self.end_position.tolist()})"
        )


def _as_pose(pose, n_dofs: int) -> np.ndarray:
    """A new float64 (D,) copy of ``pose``, or InputError."""
    q = np.array(pose, dtype=np.float64)
    if q.shape != (n_dofs,):
        raise InputError(f"pose must have shape ({n_dofs},), got {q.shape}")
    return q


def _chain_bones(sk: Skeleton, start: int, end: int) -> tuple[list[int], list[int]]:
    """(the chain from ``end`` to ``start``, the bones a solve of it may move: ``end``'s
    ancestors up to ``start``, or up to the bone the two paths to the root share)."""
    up = sk.ancestors(end)
    start_up = sk.ancestors(start)
    if start in up:
        moving = up[: up.index(start) + 1]
        return list(moving), moving
    common = next(b for b in up if b in start_up)
    moving = up[: up.index(common) + 1]
    down = start_up[: start_up.index(common)]
    return list(moving) + list(reversed(down)), moving


class IKSolver:
    """The solver for one chain of one skeleton.

    The chain runs from ``end`` up through its ancestors to ``start`` (both included).
    When ``start`` is not an ancestor of ``end``, it runs from ``end`` up to their
    common ancestor and down to ``start``; only the bones above ``end`` can move its end
    point, so the bones on the way down to ``start`` are part of the chain (drawn as
    such) but hold still. The root's rotations take part only with ``include_root``;
    translation and length dofs never do. Set-up that depends only on the skeleton and
    chain is done once here; call :meth:`solve` every frame.
    """

    def __init__(
        self,
        skeleton: Skeleton,
        start: str | int,
        end: str | int,
        include_root: bool = False,
        weights: str | dict[str, float] | None = None,
    ):
        sk = skeleton
        self.skeleton = sk
        self.start = sk.bone_index(start)
        self.end = sk.bone_index(end)
        if self.start == self.end:
            raise InputError(
                f"start and end bone are the same ({sk.names[self.end]!r}); "
                "a chain needs two different bones"
            )
        self.include_root = bool(include_root)
        up = sk.ancestors(self.end)
        chain, moving = _chain_bones(sk, self.start, self.end)
        self.chain: tuple[int, ...] = tuple(chain)
        self.moving: tuple[int, ...] = tuple(b for b in moving if b != 0 or self.include_root)
        cols = [
            d
            for b in sorted(self.moving)
            for d in range(int(sk.dof_start[b]), int(sk.dof_start[b] + sk.dof_count[b]))
            if sk.dof_kind[d] < 3
        ]
        self.columns = np.array(cols, dtype=np.int64)
        self._col_of_dof = np.full(sk.n_dofs, -1, dtype=np.int64)
        self._col_of_dof[self.columns] = np.arange(len(cols))
        self._path = np.array(list(reversed(up)), dtype=np.int64)
        self._lo = np.ascontiguousarray(sk.limits[self.columns, 0])
        self._hi = np.ascontiguousarray(sk.limits[self.columns, 1])
        self._packed = kernel_data(sk)
        #: the skeleton's height: the unit of ``damping`` (a fraction of it)
        self.height = max(float(sk.height()), 1e-9)
        self.reach = float(
            sum(sk.lengths[b] for b in up[: up.index(self.moving[-1]) + 1]) if self.moving else 0.0
        )
        # path position of the top moving bone: its joint stays fixed during a solve
        self._top = int(np.nonzero(self._path == self.moving[-1])[0][0]) if self.moving else 0
        ip, fp, kind = self._packed
        self._iw, self._fw, self._params, self._sqrt_weights = pack_chain(
            ip, fp, kind, self._path, self._col_of_dof, self.columns, self._lo, self._hi
        )
        self._entry = None
        self.weights = np.ones(self.columns.size)
        self._weights_name: str | None = "uniform"
        if weights is not None:
            self.set_weights(weights)
        self._pose_shape = (sk.n_dofs,)
        self._moves = self.columns.size > 0
        # the options and overrides packed last (a fresh object: the first solve packs)
        self._opts: object = object()
        self._kw: dict = {}
        self.options = DEFAULT_OPTIONS
        self._maxit = 0
        self._out_size = 0

    def set_weights(self, weights: str | dict[str, float] | None) -> None:
        """How readily each bone of the chain moves: the step is the minimum of
        ``sum(dq_k^2 / w_k)`` instead of ``sum(dq_k^2)``, so a bone of weight 0.2 moves about
        five times less than one of weight 1 for the same effect.

        ``None`` or ``"uniform"``: every weight 1 (the plain pseudo-inverse of the
        homework). ``"natural"``: the trunk, neck and clavicles stiff (0.1), the limbs free
        (1), which looks like a person reaching. A dict {bone name: weight > 0} sets the
        bones it names (others 1)."""
        w = dof_weights(self.skeleton, self.columns, weights)
        self.weights = w
        self._sqrt_weights[:] = np.sqrt(w)
        self._weights_name = (
            "uniform" if weights is None else weights if isinstance(weights, str) else None
        )

    @property
    def chain_names(self) -> tuple[str, ...]:
        """Bone names of the chain, from the end bone to the start bone."""
        return tuple(self.skeleton.names[i] for i in self.chain)

    @property
    def n_columns(self) -> int:
        """Number of dofs the solver moves (Jacobian columns)."""
        return int(self.columns.size)

    def solve(self, pose, target, options: SolverOptions | None = None, **overrides) -> IKResult:
        """Bend the chain so the end bone's end point reaches ``target``.

        - ``pose``: (D,) start pose, radians (not modified; a warm start from the last
          result is the intended use)
        - ``target``: (3,) file length units, each coordinate within +-:data:`MAX_COORDINATE`
        - ``options``: a :class:`~ikviewer.core.options.SolverOptions` (default
          ``SolverOptions()``); when given, its ``weights`` become the solver's weights
        - ``overrides``: single fields of it by name (``step``, ``epsilon``,
          ``max_iterations``, ``method``, ``damping``, ``cutoff``, ``use_limits``,
          ``max_angle``), checked like the options themselves

        With ``use_limits``, each moving dof stays within its limits, or, where the start
        pose is already beyond one (a real take's pose often is), goes no further beyond
        it than the start; with ``strict_limits`` a value that starts outside its limits
        is first clamped into them (only the moving dofs; the rest of the pose is returned
        as given). A call ends ``converged``, ``unreachable`` (no step improves any more) or
        ``max_iterations`` (the budget ran out while still improving: call again from the
        result to go on).
        """
        # the common case (float64 arrays, as the viewer passes) takes no conversions
        if type(pose) is np.ndarray and pose.dtype is _F64 and pose.shape == self._pose_shape:
            q = pose.copy()
        else:
            q = _as_pose(pose, self.skeleton.n_dofs)
        t = target
        if not (type(t) is np.ndarray and t.dtype is _F64 and t.shape == _S3 and t.strides == _S8):
            t = as_point(target, "target")
        if options is not self._opts or overrides != self._kw:
            self._set_options(options, overrides)
        if not self._moves:
            check_point(t, "target")
            if not np.isfinite(q).all():
                raise InputError("pose holds NaN or infinite values")
            status, it, err, out = self._no_dofs(q, t, self._params[P_EPS])
            return IKResult(q, _STATUS[status], it, err, out)
        # a fresh output array: the result owns it, no copies afterwards
        out = np.empty(self._out_size)
        entry = self._entry
        if entry is not None:
            status, it, err = entry(q, t, self._iw, self._fw, out)
        else:
            status, it, err = self._call(q, t, out)
        if status:  # not converged: checks, chunks beyond HISTORY_CHUNK, the retry
            return self._not_converged(q, t, out, status, it, err)
        return IKResult(q, "converged", it, err, out)

    def _not_converged(self, q, t, out, status: int, it: int, err: float) -> IKResult:
        """The rest of :meth:`solve` after a kernel call that did not converge."""
        if status < 0:
            check_point(t, "target")
            raise InputError("pose holds NaN or infinite values")
        if status == STATUS_MAX_ITERATIONS and it < self._maxit:
            out, status, it, err = self._go_on(q, t, out, it, self._maxit)
        if status == STATUS_UNREACHABLE:
            better = self._retry_from_rest(q, t, err)
            if better is not None:
                return better
        return IKResult(q, _STATUS[status], it, err, out)

    def _retry_from_rest(self, q, t, err: float) -> IKResult | None:
        """Once more from the rest pose before saying unreachable (a drag out of reach and
        back can leave the chain contorted where a fresh start converges): its result
        when it is closer than ``err``, else None (a result solved again stays put)."""
        q2 = q.copy()
        q2[self.columns] = 0.0
        out2 = np.empty(self._out_size)
        status2, it2, err2 = self._call(q2, t, out2)
        if err2 < err * (1.0 - 1e-9):
            return IKResult(q2, _STATUS[status2], it2, err2, out2)
        return None

    def _call(self, q, t, out):
        args = (q, t, self._iw, self._fw, out)
        if self._entry is not None:
            return self._entry(*args)
        if interpreted_call():
            # a process's first solves, before numba is loaded: the same kernel interpreted
            return interpreted("_ik_kernel").ik_solve_packed(*args)
        from ._ik_kernel import ik_solve_packed
        from .warmup import announce_if_cold

        announce_if_cold()
        res = ik_solve_packed(*args)  # compiles or loads on first use
        self._entry = _entry_point(args)
        return res

    def _go_on(self, q, t, out, it, maxit):
        """Budgets above :data:`HISTORY_CHUNK`: go on in chunks, so the history grows with
        the iterations really taken, never by the budget alone."""
        hist = [out[3 : 4 + it].copy()]
        prm = self._params
        status, err = STATUS_MAX_ITERATIONS, float(out[3 + it])
        try:
            while status == STATUS_MAX_ITERATIONS and it < maxit:
                n = min(maxit - it, HISTORY_CHUNK)
                prm[P_MAXIT] = n
                status, k, err = self._call(q, t, out)
                hist.append(out[4 : 4 + k].copy())
                it += k
        finally:
            prm[P_MAXIT] = min(maxit, HISTORY_CHUNK)
        full = np.empty(3 + it + 1)
        full[:3] = out[:3]
        full[3:] = np.concatenate(hist)
        return full, status, it, err

    def _set_options(self, options, overrides):
        """Check the options and pack them for the kernel (cached between calls)."""
        if options == self._opts and overrides == self._kw:
            self._opts = options  # an equal object: nothing to pack
            return
        base = DEFAULT_OPTIONS if options is None else options
        if not isinstance(base, SolverOptions):
            raise InputError(f"options must be a SolverOptions, got {type(base).__name__}")
        bad = set(overrides) - _OVERRIDABLE
        if bad:
            raise InputError(
                f"unknown solve option(s) {', '.join(sorted(bad))}; "
                f"known: {', '.join(sorted(_OVERRIDABLE))}"
            )
        o = base.replace(**overrides) if overrides else base
        if options is not None and o.weights != self._weights_name:
            self.set_weights(o.weights)
        maxit = int(o.max_iterations)
        prm = self._params
        prm[P_STEP] = o.step
        prm[P_EPS] = o.epsilon
        prm[P_DAMP] = o.damping * self.height
        prm[P_CUTOFF] = o.cutoff
        prm[P_METHOD] = METHODS[o.method]
        prm[P_MAXIT] = min(maxit, HISTORY_CHUNK)
        # 1: the ASF limits widened to take in the start pose; 2: strictly the ASF limits
        prm[P_LIMITS] = (2.0 if o.strict_limits else 1.0) if o.use_limits else 0.0
        prm[P_SIGMA0] = SIGMA0 * self.height
        prm[P_HEIGHT] = self.height
        prm[P_TOP] = self._top
        prm[P_REACH] = self.reach
        prm[P_MAXANG] = o.max_angle
        self._maxit = maxit
        self._out_size = 3 + min(maxit, HISTORY_CHUNK) + 1
        self.options = o
        self._opts, self._kw = options, dict(overrides)

    def jacobian(self, pose) -> np.ndarray:
        """(3, K) float64: d(end point)/d(dof) for the solver's dofs (``columns``) at
        ``pose`` (D,), file length units per radian."""
        from ._ik_kernel import chain_fk, jacobian

        q = self.skeleton.check_pose(pose)
        if q.ndim != 1:
            raise InputError(f"jacobian takes one pose of shape ({q.shape[-1]},), got {q.shape}")
        n = self._path.size
        a, g = np.empty((n, 3, 3)), np.empty((n, 3, 3))
        s, e = np.empty((n, 3)), np.empty((n, 3))
        ip, fp, kind = self._packed
        cs = np.empty((self.skeleton.n_dofs, 2))
        chain_fk(q, self._path, ip, fp, kind, a, g, s, e, np.empty((3, 3)), cs)
        jac = np.zeros((3, self.columns.size))
        jacobian(
            cs, self._path, ip, kind, self._col_of_dof, a, s, e[-1].copy(), jac, np.empty((3, 3))
        )
        return jac

    def _no_dofs(self, q, t, epsilon):
        from .fk import forward_kinematics

        p = forward_kinematics(self.skeleton, q).ends[self.end]
        err = float(np.linalg.norm(t - p))
        out = np.array([p[0], p[1], p[2], err])
        return (STATUS_CONVERGED if err < epsilon else STATUS_UNREACHABLE), 0, err, out


_TRUNK = (
    "root",
    "lowerback",
    "upperback",
    "thorax",
    "lowerneck",
    "upperneck",
    "neck",
    "head",
    "lclavicle",
    "rclavicle",
    "lhipjoint",
    "rhipjoint",
    "spine",
    "chest",
)


def dof_weights(skeleton: Skeleton, columns: np.ndarray, weights) -> np.ndarray:
    """(K,) weight of each dof in ``columns`` for ``weights`` (``None``/"uniform",
    "natural" or a dict {bone: weight > 0}; see :meth:`IKSolver.set_weights`)."""
    sk = skeleton
    w = np.ones(columns.size)
    if isinstance(weights, str):
        if weights == "natural":
            for c, d in enumerate(columns):
                if _is_trunk(sk.names[sk.dof_bone[d]]):
                    w[c] = NATURAL_TRUNK_WEIGHT
        elif weights != "uniform":
            raise InputError(f"weights must be 'uniform', 'natural' or a dict, got {weights!r}")
    elif weights is not None:
        try:
            items = dict(weights).items()
        except (TypeError, ValueError):
            raise InputError(
                f"weights must be 'uniform', 'natural' or a dict, got {weights!r}"
            ) from None
        for name, value in items:
            b = sk.bone_index(name)
            try:
                v = float(value)
            except (TypeError, ValueError):
                v = math.nan
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"weight of bone {name!r} must be > 0, got {value}")
            w[sk.dof_bone[columns] == b] = v
    return w


def _is_trunk(name: str) -> bool:
    n = name.lower()
    return n in _TRUNK or "spine" in n or "clavicle" in n or "neck" in n


def _entry_point(args: tuple, kernel=None):
    """The compiled ``kernel``'s (default: the IK loop's) entry point for these argument
    types. Calling it skips numba's per-call type dispatch (about 1 us of a 20 us solve);
    the solver's own arrays keep their types, so it is found once per solver."""
    import numba

    from ._ik_kernel import ik_solve_packed

    kernel = ik_solve_packed if kernel is None else kernel
    compiled = kernel.overloads.get(tuple(numba.typeof(a) for a in args))
    return compiled.entry_point if compiled is not None else kernel


def solve_ik(
    skeleton: Skeleton,
    pose,
    start: str | int,
    end: str | int,
    target,
    *,
    include_root: bool = False,
    weights: str | dict[str, float] | None = None,
    options: SolverOptions | None = None,
    **overrides,
) -> IKResult:
    """One-shot solve: the same as ``IKSolver(skeleton, start, end, include_root,
    weights).solve(pose, target, options, **overrides)``.

    The solver's set-up is kept per skeleton, chain and thread, so calling this in a
    loop costs about what a kept :class:`IKSolver` does. ``weights`` (when given) wins
    over ``options.weights``.
    """
    solver = _cached_solver(skeleton, start, end, bool(include_root))
    if weights is None:
        w = options.weights if options is not None else "uniform"
    elif isinstance(weights, str):
        w = weights
        if options is not None and options.weights != w:
            options = options.replace(weights=w)
    else:
        solver.set_weights(weights)
        kw = (options or DEFAULT_OPTIONS).solve_kwargs() | overrides
        return solver.solve(pose, target, **kw)
    if solver._weights_name != w:
        solver.set_weights(w)
    return solver.solve(pose, target, options, **overrides)


_CACHE = threading.local()
#: chains kept per skeleton and thread by solve_ik (the oldest is dropped beyond this)
CACHED_CHAINS = 16


def _cached_solver(skeleton: Skeleton, start, end, include_root: bool) -> IKSolver:
    per_skeleton = getattr(_CACHE, "solvers", None)
    if per_skeleton is None:
        per_skeleton = _CACHE.solvers = weakref.WeakKeyDictionary()
    chains = per_skeleton.get(skeleton)
    if chains is None:
        chains = per_skeleton[skeleton] = {}
    key = (start, end, include_root)
    solver = chains.get(key)
    if solver is None:
        solver = IKSolver(skeleton, start, end, include_root=include_root)
        if len(chains) >= CACHED_CHAINS:
            del chains[next(iter(chains))]
        chains[key] = solver
    return solver

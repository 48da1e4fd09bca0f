"""The solver's options: one type, one set of defaults, for the API, the CLI and the viewer.

``SolverOptions`` is frozen; derive variants with :func:`dataclasses.replace` or
:meth:`SolverOptions.replace`. ``PRESETS`` holds the named variants a user can pick
(``ikviewer solve --preset NAME``, the viewer's preset combo); ``"default"`` is
``SolverOptions()`` itself.

Every field means the same in every solve (chain, full body, clip), its unit stated:
``epsilon`` in file length units, ``angle_epsilon`` and ``max_angle`` in radians,
``damping`` as a fraction of the skeleton's height. The solvers' constants are in
:mod:`ikviewer.core.solver_constants`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass

from ..errors import InputError
from .solver_constants import MAX_ITERATIONS_LIMIT

#: the solve methods, in the order menus list them
METHODS: tuple[str, ...] = ("pinv", "dls", "dls-adaptive")
#: the joint-weight presets (a dict {bone: weight} is also accepted by the solver)
WEIGHTS: tuple[str, ...] = ("uniform", "natural")
#: how a full-body solve ranks its effectors: "strict" (pins, then goals, then posture,
#: each in what the levels above leave free) or "weighted" (one weighted sum)
PRIORITIES: tuple[str, ...] = ("strict", "weighted")


@dataclass(frozen=True)
class SolverOptions:
    """How a solve runs.

    - ``method``: one of :data:`METHODS`: ``"pinv"`` (SVD pseudo-inverse, singular values
      below ``cutoff`` x the largest ignored), ``"dls"`` (damped least squares, lambda =
      ``damping`` x skeleton height) or ``"dls-adaptive"`` (damping only near singular
      poses: singular values below 0.1 x height)
    - ``step``: fraction of the Gauss-Newton step taken per iteration, > 0 ((0, 1] useful)
    - ``epsilon``: converged when the error is below this, file length units, >= 0
    - ``max_iterations``: the iteration budget of one call, integer in [0, 1e6]
    - ``damping``: DLS damping as a fraction of the skeleton's height, >= 0 (the
      full-body and clip solves: the goals' starting Levenberg-Marquardt damping)
    - ``cutoff``: relative singular-value cut-off of ``pinv``, in [0, 1)
    - ``use_limits``: keep the moving dofs within their limits: each dof's ASF range
      widened to the range the take itself goes through (a clip's solve) or to take in the
      start pose (a single pose's solve), so that no dof goes further beyond a limit than
      the source does; or within the ASF ranges alone with ``strict_limits``
    - ``max_angle``: trust region, radians per dof per iteration (> 0; ``inf`` = none)
    - ``weights``: one of :data:`WEIGHTS`
    - ``angle_epsilon``: an orientation goal is converged when its error is below this,
      radians, >= 0 (chain solves have no orientation goal)
    - ``priorities``: one of :data:`PRIORITIES` (a chain solve has one task: the same
      either way)
    - ``strict_limits``: solves take the ASF limits as they are, not widened to the
      take's range (clip solves) or to the start pose (single-pose solves): a dof that
      starts beyond a limit is put onto it
    """

    method: str = "pinv"
    step: float = 1.0
    epsilon: float = 1e-3
    max_iterations: int = 100
    damping: float = 0.05
    cutoff: float = 1e-4
    use_limits: bool = True
    max_angle: float = 1.0
    weights: str = "uniform"
    angle_epsilon: float = 1e-3
    priorities: str = "strict"
    strict_limits: bool = False

    def __post_init__(self) -> None:
        check_options(self)

    def replace(self, **changes) -> SolverOptions:
        """A copy with ``changes`` applied (checked like the original)."""
        return dataclasses.replace(self, **changes)

    def solve_kwargs(self) -> dict:
        """The keyword arguments of ``IKSolver.solve`` (everything but ``weights`` and the
        full-body fields)."""
        return {
            "step": self.step,
            "epsilon": self.epsilon,
            "max_iterations": self.max_iterations,
            "method": self.method,
            "damping": self.damping,
            "cutoff": self.cutoff,
            "use_limits": self.use_limits,
            "max_angle": self.max_angle,
        }


def check_options(o: SolverOptions) -> None:
    """Raise :class:`InputError` naming the first option out of its range."""
    if o.method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, got {o.method!r}")
    if o.weights not in WEIGHTS:
        raise InputError(f"weights must be one of {', '.join(WEIGHTS)}, got {o.weights!r}")
    if not (_is_real(o.step) and o.step > 0 and math.isfinite(o.step)):
        raise InputError(f"step must be a positive number, got {o.step!r}")
    if not (_is_real(o.epsilon) and o.epsilon >= 0 and math.isfinite(o.epsilon)):
        raise InputError(f"epsilon must be a number >= 0, got {o.epsilon!r}")
    if not (_is_real(o.damping) and o.damping >= 0 and math.isfinite(o.damping)):
        raise InputError(f"damping must be a number >= 0, got {o.damping!r}")
    if not (_is_real(o.cutoff) and 0 <= o.cutoff < 1):
        raise InputError(f"cutoff must be in [0, 1), got {o.cutoff!r}")
    if not (_is_real(o.max_angle) and o.max_angle > 0):
        raise InputError(f"max_angle must be a number > 0 (radians), got {o.max_angle!r}")
    m = o.max_iterations
    if not (_is_real(m) and math.isfinite(m) and m == int(m) and 0 <= m <= MAX_ITERATIONS_LIMIT):
        raise InputError(
            f"max_iterations must be an integer in [0, {MAX_ITERATIONS_LIMIT}], got {m!r}"
        )
    if not (_is_real(o.angle_epsilon) and o.angle_epsilon >= 0 and math.isfinite(o.angle_epsilon)):
        raise InputError(f"angle_epsilon must be a number >= 0 (radians), got {o.angle_epsilon!r}")
    if o.priorities not in PRIORITIES:
        raise InputError(f"priorities must be one of {', '.join(PRIORITIES)}, got {o.priorities!r}")
    if not isinstance(o.use_limits, bool):
        raise InputError(f"use_limits must be True or False, got {o.use_limits!r}")
    if not isinstance(o.strict_limits, bool):
        raise InputError(f"strict_limits must be True or False, got {o.strict_limits!r}")


def _is_real(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


#: named variants; "natural" is the stiff-trunk look (trunk, neck, clavicles weight 0.1)
PRESETS: dict[str, SolverOptions] = {
    "default": SolverOptions(),
    "natural": SolverOptions(method="dls-adaptive", weights="natural"),
}

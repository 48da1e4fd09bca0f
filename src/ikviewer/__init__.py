"""ikviewer: interactive Jacobian inverse kinematics on Acclaim ASF/AMC skeletons.

The API a script or notebook uses::

    import ikviewer as ik
    sk = ik.load_skeleton("01.asf")
    mo = ik.load_motion("01_01.amc", sk)          # mo.values: (frames, dofs), radians
    fk = ik.forward_kinematics(sk, mo.values)     # fk.ends: (frames, bones, 3)
    res = ik.solve_ik(sk, mo.pose(0), "lowerback", "rfingers", target=(5, 15, -10))
    ik.save_motion(mo, "copy.amc")

Importing this package imports no numpy, numba or GL: each name is imported from its
module at first use (PEP 562), so ``import ikviewer`` and the command line start fast and
a one-shot script loads only what it uses. To export a new name, add it to ``_EXPORTS``
below (name -> module, relative to this package); ``__all__`` follows from the table
(the error types, light, are imported at once).
"""

from __future__ import annotations

import importlib

from .errors import (  # noqa: F401
    AmcError,
    AsfError,
    BvhError,
    IkViewerError,
    InputError,
    ParseError,
)

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    "format_amc": ".core.amc",
    "load_motion": ".core.amc",
    "parse_amc": ".core.amc",
    "save_motion": ".core.amc",
    "format_asf": ".core.asf",
    "load_skeleton": ".core.asf",
    "parse_asf": ".core.asf",
    "save_skeleton": ".core.asf",
    "FKResult": ".core.fk",
    "forward_kinematics": ".core.fk",
    "IKResult": ".core.ik",
    "IKSolver": ".core.ik",
    "solve_ik": ".core.ik",
    "load_bvh": ".core.bvh",
    "parse_bvh": ".core.bvh",
    "format_bvh": ".core.bvh_write",
    "save_bvh": ".core.bvh_write",
    "load_files": ".core.formats",
    "save_motion_file": ".core.formats",
    "BodySolver": ".core.body",
    "solve_body": ".core.body",
    "BodyResult": ".core.effectors",
    "Effector": ".core.effectors",
    "EffectorResult": ".core.effectors",
    "PRESETS": ".core.options",
    "SolverOptions": ".core.options",
    "Motion": ".core.skeleton",
    "RetargetOptions": ".core.retarget",
    "retarget": ".core.retarget",
    "Skeleton": ".core.skeleton",
}

__all__ = sorted(
    [
        *_EXPORTS,
        "AmcError",
        "AsfError",
        "BvhError",
        "IkViewerError",
        "InputError",
        "ParseError",
        "__version__",
    ]
)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'ikviewer' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))

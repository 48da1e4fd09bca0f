"""ikviewer: interactive Jacobian inverse kinematics on Acclaim ASF/AMC skeletons.

The API a script or notebook uses::

    import ikviewer as ik
    sk = ik.load_skeleton("01.asf")
    mo = ik.load_motion("01_01.amc", sk)          # mo.values: (frames, dofs), radians
    fk = ik.forward_kinematics(sk, mo.values)     # fk.ends: (frames, bones, 3)
    res = ik.solve_ik(sk, mo.pose(0), "lowerback", "rfingers", target=(5, 15, 5))
    ik.save_motion(mo, "copy.amc")

Importing this package imports only numpy and numba (no GL).
"""

from .core.amc import format_amc, load_motion, parse_amc, save_motion
from .core.asf import format_asf, load_skeleton, parse_asf, save_skeleton
from .core.bvh import load_bvh, parse_bvh
from .core.bvh_write import format_bvh, save_bvh
from .core.fk import FKResult, forward_kinematics
from .core.formats import load_files, save_motion_file
from .core.ik import IKResult, IKSolver, solve_ik
from .core.skeleton import Motion, Skeleton
from .errors import AmcError, AsfError, BvhError, IkViewerError, InputError, ParseError

__version__ = "0.1.0"

__all__ = [
    "AmcError",
    "AsfError",
    "BvhError",
    "FKResult",
    "IKResult",
    "IKSolver",
    "IkViewerError",
    "InputError",
    "Motion",
    "ParseError",
    "Skeleton",
    "__version__",
    "format_amc",
    "format_asf",
    "format_bvh",
    "forward_kinematics",
    "load_bvh",
    "load_files",
    "load_motion",
    "load_skeleton",
    "parse_amc",
    "parse_asf",
    "parse_bvh",
    "save_bvh",
    "save_motion",
    "save_motion_file",
    "save_skeleton",
    "solve_ik",
]

"""Editing whole clips: constraints over time, foot contacts, foot-skate cleanup.

Pure functions on arrays (a timeline can draw ``Contact`` ranges and constraint weights
and preview ``ClipEdit.values``); ``docs/clip-editing.md`` explains the method.
"""

from .cleanup import Cleanup, contact_constraints, max_dof_steps
from .constraints import Constraint, Key, constraint_weights, held_track
from .contacts import (
    DEFAULT_FEET,
    Contact,
    ContactThresholds,
    contact_signals,
    contact_slide,
    default_feet,
    detect_contacts,
    point_speed,
)
from .edit import cleanup_feet, edit_clip
from .goals import GoalSolver
from .jsonio import (
    constraints_path,
    constraints_to_dict,
    load_constraints,
    parse_constraints,
    save_constraints,
)
from .solve import ClipEdit, solve_clip

__all__ = [
    "DEFAULT_FEET",
    "ClipEdit",
    "Cleanup",
    "Constraint",
    "Contact",
    "ContactThresholds",
    "GoalSolver",
    "Key",
    "cleanup_feet",
    "constraint_weights",
    "constraints_path",
    "constraints_to_dict",
    "load_constraints",
    "parse_constraints",
    "save_constraints",
    "contact_constraints",
    "contact_signals",
    "contact_slide",
    "default_feet",
    "detect_contacts",
    "edit_clip",
    "held_track",
    "max_dof_steps",
    "point_speed",
    "solve_clip",
]


def warm_up() -> float:
    """Compile (or load from numba's cache) the clip kernels on a tiny clip; returns the
    seconds it took. ``ikviewer.core.warmup`` should call this too."""
    import time

    import numpy as np

    from ..asf import parse_asf
    from ..warmup import _ASF

    t0 = time.perf_counter()
    sk = parse_asf(_ASF)
    values = np.zeros((4, sk.n_dofs))
    values[:, -1] = np.linspace(0.0, 0.3, 4)
    pin = Constraint("b", 1, 2, "pin", 1, 1, orient=True)
    solve_clip(sk, values, [pin, Constraint("b", 3, 3, "goal")])
    return time.perf_counter() - t0
